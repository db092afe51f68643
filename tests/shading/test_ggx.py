"""GGX (Walter et al. 2007, Heitz 2014) against an independent float64 implementation written from the papers'
printed forms (D with (n.h)^2 (a^2 - 1) + 1, Smith Lambda with tan^2): the numpy twin to 1e-12, `lookdev eval
CONFIG:specular=ggx` (the GPU) to 1e-4 relative RMS on random and near-mirror pairs, roughness 0.05 to 1, F0 0.04
and 1. The registry harness (tests/registry/test_registry.py) compares every GGX operation, GPU against numpy."""

from __future__ import annotations

import numpy as np
import pytest

from lookdev.registry.config import parse_config
from lookdev.shading import ggx

ROUGHNESS = (0.05, 0.1, 0.3, 0.6, 1.0)
F0 = (0.04, 1.0)


def reference(L, E, f0, roughness):
    """Walter 2007 Eq 20/33 and Heitz 2014 Eq 99, as printed: f = D G2 F / (4 N.L N.E), times N.L; N = +z."""
    a = roughness * roughness
    L = L / np.linalg.norm(L, axis=1, keepdims=True)
    E = E / np.linalg.norm(E, axis=1, keepdims=True)
    nl, ne = L[:, 2], E[:, 2]
    h = L + E
    h /= np.linalg.norm(h, axis=1, keepdims=True)
    nh = h[:, 2]
    d = a * a / (np.pi * (nh * nh * (a * a - 1.0) + 1.0) ** 2)

    def smith_lambda(c):
        return 0.5 * (-1.0 + np.sqrt(1.0 + a * a * (1.0 - c * c) / (c * c)))

    g2 = 1.0 / (1.0 + smith_lambda(nl) + smith_lambda(ne))
    fresnel = f0 + (1.0 - f0) * (1.0 - np.sum(L * h, axis=1)) ** 5
    return (d * g2 * fresnel / (4.0 * nl * ne) * nl)[:, None] * np.ones(3)


def _hemisphere(rng, n, min_z=0.02):
    z = rng.uniform(min_z, 1.0, n)
    phi = rng.uniform(0.0, 2.0 * np.pi, n)
    r = np.sqrt(1.0 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], -1)


def pairs(roughness: float, seed: int = 3) -> np.ndarray:
    """Random pairs over the upper hemisphere and near-mirror pairs (E the mirror of L tilted by up to 3 alpha)."""
    rng = np.random.default_rng(seed)
    n = 2048
    L = _hemisphere(rng, n)
    E_random = _hemisphere(rng, n)
    mirror = L * np.array([-1.0, -1.0, 1.0])
    tilt = rng.normal(size=(n, 3)) * 3.0 * roughness * roughness
    E_mirror = mirror + tilt
    E_mirror[:, 2] = np.maximum(E_mirror[:, 2], 0.05)
    E_mirror /= np.linalg.norm(E_mirror, axis=1, keepdims=True)
    dirs = np.concatenate([np.stack([L, E_random], 1), np.stack([L, E_mirror], 1)])
    return np.asarray(dirs, np.float32).astype(np.float64)


@pytest.mark.parametrize("roughness", ROUGHNESS)
@pytest.mark.parametrize("f0", F0)
def test_numpy_twin_matches_the_printed_forms(roughness, f0):
    dirs = pairs(roughness)
    dirs /= np.linalg.norm(dirs, axis=2, keepdims=True)          # the twin takes unit vectors (shading/model.py)
    N = np.tile([0.0, 0.0, 1.0], (len(dirs), 1))
    got = ggx.ggx_radiance(N, dirs[:, 0], dirs[:, 1], np.full(3, f0), roughness)
    ref = reference(dirs[:, 0], dirs[:, 1], f0, roughness)
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-12 * ref.max())


@pytest.mark.gpu
@pytest.mark.parametrize("f0", F0)
def test_lookdev_eval_ggx_matches_an_independent_float64_ggx(f0, gl_ctx):
    from lookdev.render.gpu_eval import eval_direct

    cfg = parse_config("bp-lambert:specular=ggx,debug_view=specular")
    for roughness in ROUGHNESS:
        dirs = pairs(roughness)
        params = {"roughness": roughness, "f0": (f0, f0, f0), "specular_scale": 1.0}
        gpu = eval_direct(cfg, params, dirs, ctx=gl_ctx)
        ref = reference(dirs[:, 0], dirs[:, 1], f0, roughness)
        rel_rms = np.sqrt(np.mean((gpu - ref) ** 2) / np.mean(ref ** 2))
        assert rel_rms <= 1e-4, (roughness, f0, rel_rms)


def test_reciprocal_and_zero_below_the_horizon():
    rng = np.random.default_rng(4)
    L, E = _hemisphere(rng, 500), _hemisphere(rng, 500)
    N = np.tile([0.0, 0.0, 1.0], (500, 1))
    f_le = ggx.ggx_radiance(N, L, E, np.full(3, 0.5), 0.4) / L[:, 2:3]
    f_el = ggx.ggx_radiance(N, E, L, np.full(3, 0.5), 0.4) / E[:, 2:3]
    np.testing.assert_allclose(f_le, f_el, rtol=1e-10)
    below = L * np.array([1.0, 1.0, -1.0])
    assert np.all(ggx.ggx_radiance(N, below, E, np.full(3, 0.5), 0.4) == 0.0)


def test_pre_integrated_table_is_energy_bounded_and_a_mirror_at_zero_roughness():
    t = ggx.ggx_table().astype(np.float64)
    total = t.sum(-1)
    assert np.all(t >= 0.0) and np.all(total <= 1.0 + 1e-6)
    np.testing.assert_allclose(total[0, 1:], 1.0, atol=1e-3)          # alpha -> 0: all energy reflected
    assert total[-1, -1] < total[len(t) // 2, -1] < total[0, -1]       # rougher loses more to masking


def test_pre_integrated_table_matches_a_brute_force_integral():
    """Uniform-hemisphere Monte Carlo of the directional albedo (F0 = 1) at three entries of the table."""
    rng = np.random.default_rng(6)
    n = 400000
    L = _hemisphere(rng, n, min_z=0.0)
    N = np.tile([0.0, 0.0, 1.0], (n, 1))
    for mu, roughness in ((1.0, 1.0), (0.5, 1.0), (1.0, 0.7)):
        E = np.tile([np.sqrt(1.0 - mu * mu), 0.0, mu], (n, 1))
        albedo = ggx.ggx_radiance(N, L, E, np.ones(3), roughness)[:, 0].mean() * 2.0 * np.pi
        assert ggx.ggx_brdf(mu, roughness).sum() == pytest.approx(albedo, rel=1e-2)
