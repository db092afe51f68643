"""Gotanda 2010 AmbientBRDF (lookdev/shading/ambient_brdf.py): the pre-integrated Eq 1 specular, its table and the
GL-LINEAR-exact lookup. numpy only, float64. equations.md section 1.
"""

from __future__ import annotations


import numpy as np
import pytest

from lookdev.registry.config import ShaderConfig
from lookdev.shading import ambient_brdf as ab
from lookdev.shading import specular as sp

EXACT = ShaderConfig(normalization="exact")
LINEAR = ShaderConfig(normalization="linear")


F0S = np.array([0.0, 1.0, 0.04])   # one brute-force pass evaluates these three F0 as the three colour channels


def brute_force(cfg, mu, s, n=300):
    """R(mu, s, F0) for F0 in F0S = int f_spec N.L dL by a midpoint rule over L in polar coordinates around the
    mirror direction (an independent parametrisation: no half vector, no Jacobian), integrating
    specular_radiance itself."""
    E = np.array([np.sqrt(1.0 - mu * mu), 0.0, mu])
    N = np.array([0.0, 0.0, 1.0])
    R = 2.0 * mu * N - E
    t1 = np.array([R[2], 0.0, -R[0]])                 # unit, orthogonal to R, in the plane of incidence
    t2 = np.cross(R, t1)
    theta_max = np.pi if s < 30 else min(np.pi, 14.0 / np.sqrt(s))   # (n.h)^s < 1e-20 beyond
    th = (np.arange(n) + 0.5) / n * theta_max
    ph = (np.arange(2 * n) + 0.5) / (2 * n) * 2.0 * np.pi
    TH, PH = np.meshgrid(th, ph, indexing="ij")
    L = (np.cos(TH)[..., None] * R + (np.sin(TH) * np.cos(PH))[..., None] * t1
         + (np.sin(TH) * np.sin(PH))[..., None] * t2).reshape(-1, 3)
    dw = (np.sin(TH) * (theta_max / n) * (np.pi / n)).reshape(-1)
    with np.errstate(under="ignore"):
        f = sp.specular_radiance(cfg, np.broadcast_to(N, L.shape), L, np.broadcast_to(E, L.shape), F0S, s)
        return np.sum(f * dw[:, None], axis=0)


CASES = [(mu, s) for mu in (0.1, 0.5, 1.0) for s in (0.0, 1.0, 64.0, 4096.0)] + [(0.02, 64.0), (0.3, 1e5)]


@pytest.mark.parametrize("mu,s", CASES)
def test_integral_against_brute_force(mu, s):
    a, b = ab.ambient_brdf_integral(mu, s)
    np.testing.assert_allclose(F0S * a + b, brute_force(EXACT, mu, s), atol=1e-4, rtol=1e-4)


def test_quadrature_is_converged():
    mu = np.linspace(0.0, 1.0, 9)[None, :]
    s = np.array([0.0, 0.7, 5.0, 64.0, 900.0, 4096.0, 1e5])[:, None]
    np.testing.assert_allclose(ab.ambient_brdf_integral(mu, s), ab.ambient_brdf_integral(mu, s, 32, 32),
                               atol=5e-5, rtol=0)


def test_linear_normalisation_is_the_exact_table_rescaled():
    # A and B are linear in K(s): the linear mode's integral is the exact one times K_linear/K_exact
    for mu, s in ((0.5, 1.0), (0.9, 64.0), (0.2, 8.0)):
        want = brute_force(LINEAR, mu, s)
        a, b = ab.ambient_brdf_integral(mu, s)
        ratio = sp.bp_norm_linear(s) / sp.bp_norm_exact(s)
        np.testing.assert_allclose((F0S * a + b) * ratio, want, rtol=2e-4)
        assert ab.norm_ratio(LINEAR, s) == pytest.approx(ratio, rel=1e-15) and ab.norm_ratio(EXACT, s) == 1.0


def test_table_layout_mapping_and_cache():
    ab.table.cache_clear()
    tab = ab.table()
    assert tab.shape == (32, 32, 2) and tab.dtype == np.float32 and not tab.flags.writeable
    assert ab.table() is tab                                          # cached
    # row i <-> s = t_to_s(i/31) with t = log2(1+s)/log2(1+1e5); column j <-> mu = j/31
    for i, j in ((0, 0), (0, 31), (31, 0), (17, 9), (31, 31)):
        s, mu = ab.t_to_s(i / 31), j / 31
        np.testing.assert_allclose(tab[i, j], ab.ambient_brdf_integral(mu, s).astype(np.float32), rtol=0, atol=0)
    assert ab.t_to_s(0.0) == 0.0 and ab.t_to_s(1.0) == pytest.approx(1e5, rel=1e-12)
    assert ab.s_to_t(64.0) == pytest.approx(np.log2(65.0) / np.log2(100001.0), rel=1e-15)


def test_energy_and_positivity():
    tab = ab.table().astype(np.float64)
    assert np.all(tab >= 0.0)
    assert np.max(tab[..., 0] + tab[..., 1]) <= 1.0 + 1e-4        # R(F0 = 1) <= 1: no energy gain
    # at normal view the F0 = 1 albedo is K int (n.h)^s N.L < 1 and tends to 1 for large s
    assert tab[-1, -1].sum() == pytest.approx(1.0, abs=1e-4)
    assert tab[0, -1].sum() == pytest.approx(0.5, abs=1e-4)       # s = 0, mu = 1: (1/2pi) int cos(th/2)^0 N.L dL


def _gl_linear(tab, u, v):
    """GL_LINEAR + CLAMP_TO_EDGE at normalised coordinates (u, v), per the OpenGL 4.5 spec section 8.14.2."""
    h, w = tab.shape[:2]
    x, y = u * w - 0.5, v * h - 0.5
    i0, j0 = np.floor(x).astype(int), np.floor(y).astype(int)
    a, b = x - i0, y - j0
    cl = lambda k, n: np.clip(k, 0, n - 1)
    t = tab.astype(np.float64)
    p = lambda j, i: t[cl(j, h), cl(i, w)]
    return ((1 - a) * (1 - b))[..., None] * p(j0, i0) + (a * (1 - b))[..., None] * p(j0, i0 + 1) \
        + ((1 - a) * b)[..., None] * p(j0 + 1, i0) + (a * b)[..., None] * p(j0 + 1, i0 + 1)


def test_lookup_is_gl_linear_at_texel_centres():
    rng = np.random.default_rng(7)
    mu = np.concatenate([rng.uniform(0, 1, 500), [0.0, 1.0, 1e-6, 0.5]])
    s = np.concatenate([np.exp(rng.uniform(0, np.log(1e5), 500)), [0.0, 1e5, 0.0, 64.0]])
    tab = ab.table()
    u = (mu * 31 + 0.5) / 32
    v = (ab.s_to_t(s) * 31 + 0.5) / 32
    np.testing.assert_allclose(ab.ambient_brdf_lookup(mu, s), _gl_linear(tab, u, v), rtol=0, atol=1e-12)
    # texel centres reproduce the table; outside the range it clamps to the edge
    np.testing.assert_allclose(ab.ambient_brdf_lookup(np.array([0.0, 1.0]), np.array([0.0, 1e5])),
                               tab[[0, 31], [0, 31]], rtol=0, atol=0)
    np.testing.assert_allclose(ab.ambient_brdf_lookup(np.array([-0.3, 2.0]), np.array([-5.0, 1e7])),
                               tab[[0, 31], [0, 31]], rtol=0, atol=0)


def test_lookup_interpolation_error_is_small():
    rng = np.random.default_rng(3)
    mu = rng.uniform(0.05, 1.0, 300)
    s = np.exp(rng.uniform(0, np.log(1e5), 300))
    err = np.abs(ab.ambient_brdf_lookup(mu, s) - ab.ambient_brdf_integral(mu, s))
    assert err.max() < 0.02 and np.median(err) < 2e-3


def test_ambient_specular_combines_f0_and_clamps_the_eye():
    ne = np.array([0.7, -0.2])
    r = ab.ambient_specular(EXACT, ne, np.array([64.0, 64.0]), np.array([0.04, 0.5, 1.0]))
    a, b = ab.ambient_brdf_lookup(np.maximum(ne, sp.EPS), 64.0).T
    np.testing.assert_allclose(r, np.array([0.04, 0.5, 1.0]) * a[:, None] + b[:, None], rtol=1e-15)
    assert np.all(np.isfinite(r)) and np.all(r >= 0)
