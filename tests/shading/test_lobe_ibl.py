"""The one specular IBL ladder's numpy twin (lookdev/shading/lobe_ibl.py, every technique over the lobe's declared
operations), for every declared lobe by its registry name, against oracles that share nothing with it: a
Gauss-Legendre quadrature of the lobe's BRDF under constant radiance (every technique is exact there), and under a
linear sky, whose prefiltered chain is known in closed form, the brute force of the lobe
(lookdev/reference/brute_force.py `lobe`): importance sampling converges to it, the split sums are within their
measured bounds of it. On the GPU, the GLSL ladder of every declared lobe against the twin (each technique)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from lookdev.environment import latlong
from lookdev.environment.prefilter import chain_layout
from lookdev.reference import brute_force as ibl_reference
from lookdev.registry.config import CHOICES, ShaderConfig, twin_call, uniform_scope
from lookdev.shading.lobe_ibl import lobe_ibl
from lookdev.shading.model import uniforms

BASE = ShaderConfig(has_env=True, light_count=0)
PARAMS = {"shininess": 40.0, "roughness": 0.35}
F0 = np.array([0.04, 0.5, 1.0])


def _directions(n=40, seed=4):
    """Shading points with N.E > 0.1 (the visible normals, lookdev/shading/visible_normal.py)."""
    rng = np.random.default_rng(seed)
    N = rng.normal(size=(6 * n, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    E = N + 0.9 * rng.normal(size=(6 * n, 3))
    E /= np.linalg.norm(E, axis=1, keepdims=True)
    keep = np.sum(N * E, axis=1) > 0.1
    return N[keep][:n], E[keep][:n]


def _rel(got, want):
    return float(np.sqrt(np.sum((got - want) ** 2) / np.sum(want ** 2)))


def hemisphere_integral(cfg, params, N, E, f0, n=96):
    """int f N.L dL of the lobe's `radiance` operation at each (N, E): Gauss-Legendre in the half vector's angle
    from N (n nodes on [0, pi/2]) times 2n equal steps in its azimuth, dL = 4 (E.h) dh (Walter et al. 2007 Eq 14)."""
    x, w = np.polynomial.legendre.leggauss(n)
    theta, w_theta = 0.25 * np.pi * (x + 1.0), 0.25 * np.pi * w
    phi = (np.arange(2 * n) + 0.5) * np.pi / n
    th, ph = (a.ravel() for a in np.meshgrid(theta, phi, indexing="ij"))
    weight = (np.outer(w_theta, np.full(2 * n, np.pi / n)).ravel() * np.sin(th))
    out = np.zeros((len(N), 3))
    with uniform_scope(uniforms(cfg, params)):
        for i, (normal, eye) in enumerate(zip(N, E)):
            t = np.cross(normal, [0.3, 0.1, 0.9])
            t /= np.linalg.norm(t)
            b = np.cross(normal, t)
            h = (np.cos(th)[:, None] * normal + np.sin(th)[:, None] * (np.cos(ph)[:, None] * t
                                                                      + np.sin(ph)[:, None] * b))
            eh = h @ eye
            L = 2.0 * eh[:, None] * h - eye
            m = len(h)
            f = np.asarray(twin_call(cfg, "specular", "radiance", N=np.tile(normal, (m, 1)), L=L,
                                     E=np.tile(eye, (m, 1)), f0=f0), np.float64)
            out[i] = np.sum(f * (np.where(eh > 0.0, 4.0 * eh, 0.0) * weight)[:, None], axis=0)
    return out


@pytest.mark.parametrize("lobe", CHOICES["specular"])
def test_constant_environment_is_the_integral_of_the_lobe_for_every_technique(lobe):
    """Under constant radiance c every technique gives c int f N.L dL: the split sums by construction (the
    environment factors out), importance sampling at any sample count (its weights are normalised). All five agree
    to rounding; the integral, from the lobe's pre-integrated table, is within 0.1% of the quadrature (measured:
    0.03% for each lobe)."""
    cfg = replace(BASE, specular=lobe)
    N, E = _directions(24)
    layout = chain_layout(128, 64)
    chain = [np.full((64 >> k, 128 >> k, 3), 0.7) for k in range(layout.levels)]
    want = 0.7 * hemisphere_integral(cfg, PARAMS, N, E, F0)
    got = {mode: lobe_ibl(replace(cfg, specular_ibl=mode), dict(PARAMS, ibl_samples=3), N, E, F0, chain,
                          layout.p0) for mode in CHOICES["specular_ibl"]}
    for mode, value in got.items():
        np.testing.assert_allclose(value, got["split_sum_classic"], rtol=1e-9, atol=1e-12, err_msg=mode)
    assert _rel(got["split_sum_classic"], want) < 1e-3, _rel(got["split_sum_classic"], want)


def _sky(d, gradient_scale=1.0):
    """The linear sky L(w) = (1 + g (0.5 w.x + 0.3 w.y - 0.2 w.z)) (1, 0.8, 0.6), positive everywhere."""
    return (1.0 + gradient_scale * (d @ np.array([0.5, 0.3, -0.2])))[..., None] * np.array([1.0, 0.8, 0.6])


def linear_sky_chain(width=128, height=64):
    """(level 0 image, chain, p0): level 0 the sky at its texel centres (the piecewise-constant environment the
    brute force sums), level k >= 1 the sky convolved with the normalised Phong lobe of power p_k = p0 / 4^k
    (lookdev/environment/prefilter.py): the lobe's mean of w is (p + 1) / (p + 2) times its axis, so a linear sky
    stays linear with its gradient scaled by that factor (the Phong lobe's first moment, in closed form)."""
    layout = chain_layout(width, height)
    chain = [_sky(latlong.texel_directions(height >> k, width >> k),
                  1.0 if k == 0 else (layout.power(k) + 1.0) / (layout.power(k) + 2.0)) for k in range(layout.levels)]
    return chain[0], chain, layout.p0


@pytest.fixture(scope="module")
def linear_sky():
    level0, chain, p0 = linear_sky_chain()
    N, E = _directions(40, seed=9)
    want = {}
    for lobe in CHOICES["specular"]:
        a, b = ibl_reference.lobe(replace(BASE, specular=lobe), PARAMS, level0, N, E)
        want[lobe] = F0 * a + b
    return chain, p0, N, E, want


@pytest.mark.parametrize("lobe", CHOICES["specular"])
def test_importance_converges_to_the_brute_force_under_a_linear_sky(lobe, linear_sky):
    """Importance sampling of every declared lobe (its sample_h, pdf_h and weight operations) is consistent: its
    error falls with the sample count and is within 0.5% of the brute force at 512 samples (measured: 0.05%
    Blinn-Phong, 0.25% GGX, 0.04% Beckmann)."""
    chain, p0, N, E, want = linear_sky
    cfg = replace(BASE, specular=lobe, specular_ibl="importance")
    errs = [_rel(lobe_ibl(cfg, dict(PARAMS, ibl_samples=n), N, E, F0, chain, p0), want[lobe]) for n in (8, 64, 512)]
    assert errs[2] < 5e-3 and errs[2] < errs[1] < errs[0], errs


# the split sums' bounds against the brute force under the linear sky, 40 points with N.E > 0.1: the environment
# read along R (or the lobe's direction) and the lobe's integral, which for a linear sky miss only part of the
# lobe's first moment. Measured at shininess 40 / roughness 0.35, the worst of the three lobes: taps 1.5% (GGX),
# fitted 0.5% (Blinn-Phong), dominant 2.5% (GGX), classic 3.5% (GGX)
SPLIT_SUM_BOUND = {"split_sum": 0.025, "split_sum_fitted": 0.01, "split_sum_dominant": 0.04,
                   "split_sum_classic": 0.05}


@pytest.mark.parametrize("mode", sorted(SPLIT_SUM_BOUND))
@pytest.mark.parametrize("lobe", CHOICES["specular"])
def test_split_sums_are_near_the_brute_force_under_a_linear_sky(lobe, mode, linear_sky):
    chain, p0, N, E, want = linear_sky
    got = lobe_ibl(replace(BASE, specular=lobe, specular_ibl=mode), PARAMS, N, E, F0, chain, p0)
    assert np.all(np.isfinite(got)) and np.all(got > 0.0)
    assert _rel(got, want[lobe]) < SPLIT_SUM_BOUND[mode], _rel(got, want[lobe])


def test_every_split_sum_has_a_bound():
    assert set(SPLIT_SUM_BOUND) == set(CHOICES["specular_ibl"]) - {"importance"}


@pytest.mark.gpu
@pytest.mark.parametrize("mode", CHOICES["specular_ibl"])
@pytest.mark.parametrize("lobe", CHOICES["specular"])
def test_gpu_ladder_matches_numpy_for_every_lobe(lobe, mode, gl_ctx):
    from lookdev.registry.param import ParamValues
    from lookdev.registry.parameters import ALL as ALL_PARAMS

    from test_specular_ibl import directions, environment, gpu_specular_ibl

    cfg = replace(BASE, specular=lobe, specular_ibl=mode)
    values = ParamValues.defaults(ALL_PARAMS)
    values.update({"roughness": 0.35, "shininess": 40.0, "ibl_samples": 16, "f0": (0.04, 0.5, 1.0)})
    N, E = directions(200)
    gpu, chain, p0 = gpu_specular_ibl(gl_ctx, cfg, environment(), N, E, values.values)
    ref = lobe_ibl(cfg, values.values, N, E, np.array([0.04, 0.5, 1.0]), chain, p0)
    assert np.all(np.isfinite(gpu)) and np.all(gpu >= 0.0)
    err = np.sqrt(np.mean((gpu - ref) ** 2) / np.mean(ref ** 2))
    assert err < 3e-3, err
