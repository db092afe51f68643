"""Layered Blinn-Phong (lookdev/shading/layered.py and its use in lookdev/shading/model.py): numpy only, float64.
Values from equations.md (the project's math reference, shared/docs/) section 2 and section 7.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy import integrate
from scipy.special import expn

from lookdev.registry.config import CONFIGS
from lookdev.shading import layered as ly
from lookdev.shading import model
from lookdev.shading import specular as sp
from lookdev.shading.ambient_brdf import ambient_specular
from lookdev.shading.directions import direction, direction_grid
from lookdev.registry.parameters import BY_NAME as PARAMS

Z = np.array([0.0, 0.0, 1.0])
LAYERED = CONFIGS["layered-bp-lambert"][0]
VARIANTS = [replace(LAYERED, absorption=a, bottom_fresnel=b, normalization=k)
            for a in ("none", "exact", "linear") for b in ("exact", "constant") for k in ("exact", "linear")]
ALPHA = np.full(3, 0.05)


def _params(cfg, **values):
    """Declared defaults, except base_ior = 1.9: a bottom index well away from the coat's, so the bottom
    specular is large (an index-matched bottom, n1 = n2, reflects nothing) and its errors are visible."""
    p = {name: np.asarray(PARAMS[name].default, dtype=np.float64) for name in cfg.used_params()}
    if "base_ior" in p:
        p["base_ior"] = np.asarray(1.9)
    p.update({k: np.asarray(v, dtype=np.float64) for k, v in values.items()})
    return p


def _fresnel_snell(theta_i, n_i, n_t):
    """Independent unpolarised Fresnel from the angles (Born and Wolf): (Rs + Rp)/2, 1 beyond the critical angle."""
    s_t = n_i * np.sin(theta_i) / n_t
    if s_t > 1.0:
        return 1.0
    ci, ct = np.cos(theta_i), np.sqrt(1.0 - s_t * s_t)
    rs = ((n_i * ci - n_t * ct) / (n_i * ci + n_t * ct)) ** 2
    rp = ((n_i * ct - n_t * ci) / (n_i * ct + n_t * ci)) ** 2
    return 0.5 * (rs + rp)


# -- Fresnel ------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("eta", [0.5, 0.9, 1.0, 1.125, 1.5, 3.0])
def test_dielectric_fresnel_against_snell_and_transmittance(eta):
    cosines = np.linspace(0.0, 1.0, 41)[1 if eta == 1.0 else 0:]   # eta = 1 at grazing is 0/0: F = 0 by continuity
    want = np.array([_fresnel_snell(np.arccos(c), 1.0, eta) for c in cosines])
    np.testing.assert_allclose(ly.fresnel_dielectric(cosines, eta), want, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(ly.fresnel_transmittance(cosines, eta), 1.0 - want, rtol=1e-12, atol=1e-12)


def test_fresnel_special_values():
    assert ly.fresnel_dielectric(1.0, 1.5) == pytest.approx(0.04, rel=1e-14)
    assert ly.fresnel_dielectric(0.0, 1.5) == 1.0 and ly.fresnel_transmittance(0.0, 1.5) == 0.0
    assert np.all(ly.fresnel_dielectric(np.linspace(0, 1, 11), 1.0) == 0.0)       # index matched
    assert ly.fresnel_dielectric(0.5, 0.5) == 1.0 and ly.fresnel_transmittance(0.5, 0.5) == 0.0   # TIR
    assert ly.f0_ior(1.5) == pytest.approx(0.04, rel=1e-14)


# -- Eq 2 / Eq 3 ------------------------------------------------------------------------------------------------
EQ23_TABLE = {  # equations.md section 2, n1 = 1.5, alpha' = 0.05, N.L = N.E = mu: mu -> (Eq 2, Eq 3)
    1.0: (0.905, 0.900), 0.7: (0.893, 0.857), 0.5: (0.885, 0.800), 0.3: (0.879, 0.667),
    0.2: (0.876, 0.500), 0.1: (0.875, 0.000), 0.05: (0.875, -1.000),
}


def test_eq2_eq3_table():
    mu = np.array(sorted(EQ23_TABLE))
    want = np.array([EQ23_TABLE[m] for m in mu])
    np.testing.assert_allclose(ly.absorption_exact(ALPHA, mu, mu, 1.5)[:, 0], want[:, 0], atol=6e-4)
    np.testing.assert_allclose(ly.absorption_linear_unclamped(ALPHA, mu, mu)[:, 0], want[:, 1], atol=6e-4)


def test_eq2_is_bounded_by_the_refracted_path():
    mu = np.linspace(1e-6, 1.0, 500)
    ab = ly.absorption_exact(ALPHA, mu, mu, 1.5)[:, 0]
    floor = np.exp(-0.05 * 2.0 / np.sqrt(1.0 - 1.0 / 1.5 ** 2))
    assert np.all(ab >= floor * (1 - 1e-12)) and np.all(np.diff(ab) >= -1e-15)


def test_clamped_eq3_bounds_each_reciprocal_like_refraction():
    mu = np.linspace(0.0, 1.0, 1001)
    clamped = ly.absorption_linear(ALPHA, mu, mu, 1.5)[:, 0]
    r = 1.0 / np.sqrt(1.0 - 1.0 / 1.5 ** 2)
    assert ly.reciprocal_bound(1.5) == pytest.approx(r, rel=1e-14)
    np.testing.assert_allclose(clamped, 1.0 - 0.05 * 2.0 * np.minimum(1.0 / np.maximum(mu, sp.EPS), r), rtol=1e-14)
    # with the bound, linear stays within 0.03 of Eq 2 at every angle (unclamped it reaches -1 at mu = 0.05)
    assert np.max(np.abs(clamped - ly.absorption_exact(ALPHA, mu, mu, 1.5)[:, 0])) < 0.03
    # large absorption: clamped at 0, never negative; n1 <= 1 has no refraction bound (1/EPS)
    assert np.all(ly.absorption_linear(np.full(3, 10.0), mu, mu, 1.5) == 0.0)
    assert ly.reciprocal_bound(1.0) == 1.0 / sp.EPS and ly.reciprocal_bound(0.5) == 1.0 / sp.EPS
    assert ly.reciprocal_bound(1.0 + 1e-12) <= 1.0 / sp.EPS


@pytest.mark.parametrize("n1", [0.5, 1.0, 1.5])
def test_zero_absorption_is_exactly_no_absorption(n1):
    mu = np.array([0.0, 1e-6, 0.3, 1.0])
    zero = np.zeros(3)
    for cfg in (replace(LAYERED, absorption=a, layered_ibl=i) for a in ("exact", "linear")
                for i in ("linear", "exponential")):
        assert np.all(ly.absorption(cfg, zero, mu, mu, n1) == 1.0)
        assert np.all(ly.ibl_absorption_mirror(cfg, zero, mu, n1) == 1.0)
        assert np.all(ly.ibl_absorption_lambert(cfg, zero, mu, n1) == 1.0)


def test_zero_absorption_layered_response_equals_the_no_absorption_program():
    d = direction_grid(6, 8)
    L, E = d[:, 0], d[:, 1]
    bands = lambda n: np.full((3, len(n), 3), 0.7)
    env = lambda R, s: np.stack([1.0 + R[:, 0] ** 2, 1.0 + 0 * s, 2.0 + R[:, 2]], -1)
    for absorption in ("exact", "linear"):
        for ibl_mode in ("linear", "exponential"):
            cfg = replace(LAYERED, absorption=absorption, layered_ibl=ibl_mode)
            none = replace(cfg, absorption="none")
            p = _params(cfg, coat_absorption=(0.0, 0.0, 0.0))
            p_none = _params(none)
            assert np.array_equal(model.direct(cfg, p, Z, L, E), model.direct(none, p_none, Z, L, E))
            assert np.array_equal(model.ibl(cfg, p, np.broadcast_to(Z, E.shape), E, bands, env),
                                  model.ibl(none, p_none, np.broadcast_to(Z, E.shape), E, bands, env))


def test_total_internal_reflection_and_unrefracted_coat_stay_finite():
    mu = np.array([0.0, 1e-6, 0.1, 0.5, 0.9, 1.0])
    for n1 in (0.5, 1.0):
        ab = ly.absorption_exact(np.full(3, 10.0), mu, mu, n1)
        assert np.all(np.isfinite(ab)) and np.all((ab >= 0) & (ab <= 1))
    # n1 = 0.5: below the critical angle (mu < sqrt(1 - 0.25)) the refracted path is 1/EPS: absorbed entirely
    assert np.all(ly.absorption_exact(ALPHA, np.array([0.5]), np.array([0.9]), 0.5) < 1e-200)


# -- Eq 4 / Eq 5 ----------------------------------------------------------------------------------------------------
N1_FIG1, N2_FIG1 = 1.33333, 1.5


def test_figure1_constant_and_top_fresnel():
    assert ly.bottom_fresnel_constant(N1_FIG1, N2_FIG1) == pytest.approx(0.00332, abs=5e-6)
    assert ly.fresnel_dielectric(1.0, N1_FIG1) == pytest.approx(0.0204, abs=5e-5)
    assert ly.fresnel_dielectric(0.0, N1_FIG1) == 1.0


def test_figure1_bottom_term_is_almost_flat():
    # equations.md quotes 0.0032 .. 0.0042 for N.E >= 0.2 on its sample angles (those of the Eq 2/3 table)
    mu = np.array([1.0, 0.7, 0.5, 0.3, 0.2])
    fb = np.round(ly.bottom_fresnel_mirror(N1_FIG1, N2_FIG1, mu), 4)
    assert fb.min() == pytest.approx(0.0032, abs=1e-12) and fb.max() == pytest.approx(0.0042, abs=1e-12)
    dense = ly.bottom_fresnel_mirror(N1_FIG1, N2_FIG1, np.linspace(0.2, 1.0, 801))
    assert dense.min() > 0.0031 and dense.max() < 0.0044
    # ... and falls to zero only in the last few degrees
    assert ly.bottom_fresnel_mirror(N1_FIG1, N2_FIG1, np.array([0.0]))[0] == 0.0
    assert ly.bottom_fresnel_mirror(N1_FIG1, N2_FIG1, np.array([0.1]))[0] > 0.0014


def test_eq4_equals_eq5_at_normal_incidence_and_matches_snell():
    for n1, n2 in ((1.5, 1.5), (1.33333, 1.5), (1.2, 2.4), (2.0, 1.5), (0.5, 1.5)):
        assert ly.bottom_fresnel_mirror(n1, n2, np.array([1.0]))[0] == pytest.approx(
            ly.bottom_fresnel_constant(n1, n2), rel=1e-12, abs=1e-18)
    # non-mirror form: T(theta_L) T(theta_E) F_inner(theta_t of L.h), written with angles
    n1, n2, tl, te, th = 1.4, 1.9, 0.3, 1.1, 0.5
    t_l = 1 - _fresnel_snell(tl, 1.0, n1)
    t_e = 1 - _fresnel_snell(te, 1.0, n1)
    inner = _fresnel_snell(np.arcsin(np.sin(th) / n1), n1, n2)
    got = ly.bottom_fresnel_exact(n1, n2, np.cos(tl), np.cos(te), np.cos(th))
    assert got == pytest.approx(t_l * t_e * inner, rel=1e-12)


def test_index_matched_bottom_has_no_fresnel():
    mu = np.linspace(0.0, 1.0, 11)
    assert np.all(ly.bottom_fresnel_mirror(1.5, 1.5, mu) == 0.0) and ly.bottom_fresnel_constant(1.5, 1.5) == 0.0
    d = direction_grid(5, 6)
    for cfg in VARIANTS:
        _, _, bottom_specular = ly.layered_direct_terms(
            cfg, np.broadcast_to(Z, d[:, 0].shape), d[:, 0], d[:, 1], np.ones((len(d), 3)), 64.0, 1.0,
            1.5, 1.5, 1000.0, ALPHA)
        assert np.all(bottom_specular == 0.0)
    # continuous around n1 = n2: quadratic in (n1 - n2)
    assert ly.bottom_fresnel_constant(1.5, 1.5 + 1e-4) == pytest.approx(
        (1 - 0.04) ** 2 * (1e-4 / 3.0001) ** 2, rel=1e-6)


@pytest.mark.parametrize("n1", [0.5, 0.9, 1.0, 1.2, 1.33333, 1.5, 2.0, 3.0])
def test_mean_top_transmittance_against_adaptive_quadrature(n1):
    points = [np.sqrt(1 - n1 * n1)] if n1 < 1 else None
    want, _ = integrate.quad(lambda m: 2 * m * ly.top_transmittance(m, n1), 0, 1, points=points, limit=400,
                             epsabs=1e-13)
    assert ly.mean_top_transmittance(n1) == pytest.approx(want, abs=2e-5)


def test_gauss_legendre_constants():
    x, w = np.polynomial.legendre.leggauss(8)
    np.testing.assert_allclose(ly.GL8_X, 0.5 * (x + 1.0), rtol=0, atol=1e-16)
    np.testing.assert_allclose(ly.GL8_W, 0.5 * w, rtol=0, atol=1e-16)


# -- Eq 6-9 and E3 ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("ne,want", [(1.0, 3.0), (0.5, 4.0), (0.2, 7.0)])
def test_eq8_closed_form_by_quadrature(ne, want):
    # (1/pi) int (1/N.L + 1/N.E) N.L dL, dL = dmu dphi: independent of the closed form 2 + 1/N.E
    value, _ = integrate.dblquad(lambda m, phi: (1 / m + 1 / ne) * m / np.pi, 0, 2 * np.pi, 1e-12, 1)
    assert value == pytest.approx(want, rel=1e-9)
    # the clamped form with no refraction bound (n1 = 1: R = 1/EPS) is Eq 8 to within 1/R
    assert ly.lambert_reciprocal_average(np.array([ne]), 1.0)[0] == pytest.approx(want, abs=1.01 * sp.EPS)


@pytest.mark.parametrize("n1", [1.2, 1.5, 3.0])
def test_clamped_eq8_by_quadrature(n1):
    r = ly.reciprocal_bound(n1)
    for ne in (1.0, 0.5, 0.05):
        value, _ = integrate.quad(lambda m: 2 * (min(1 / m, r) + min(1 / ne, r)) * m, 0, 1, points=[1 / r])
        assert ly.lambert_reciprocal_average(np.array([ne]), n1)[0] == pytest.approx(value, rel=1e-10)


def test_e3_against_scipy():
    x = np.concatenate([np.linspace(0.0, 10.0, 4001), [1e-12, 0.999999, 1.0, 1.000001]])
    np.testing.assert_allclose(ly.expint_e3(x), expn(3, x), rtol=1e-7, atol=0)
    assert ly.expint_e3(0.0) == 0.5


@pytest.mark.parametrize("alpha", [0.01, 0.05, 0.2])
@pytest.mark.parametrize("ne", [1.0, 0.5, 0.3])
def test_exponential_ibl_forms_by_quadrature(alpha, ne):
    cfg = replace(LAYERED, absorption="exact", layered_ibl="exponential")
    a = np.full(3, alpha)
    # Lambert average (1/pi) int exp(-alpha (1/N.L + 1/N.E)) N.L dL = 2 E3(alpha) exp(-alpha/N.E)
    with np.errstate(under="ignore"):
        want, _ = integrate.quad(lambda m: 2 * m * np.exp(-alpha * (1 / m + 1 / ne)), 1e-12, 1, epsabs=1e-14)
    np.testing.assert_allclose(ly.ibl_absorption_lambert(cfg, a, np.array([ne]), 1.5)[0], want, rtol=1e-7)
    # mirror: exp(-2 alpha/N.E), the unrefracted exponential at N.L = N.E
    np.testing.assert_allclose(ly.ibl_absorption_mirror(cfg, a, np.array([ne]), 1.5)[0],
                               np.exp(-alpha * 2 / ne), rtol=1e-14)


def test_linear_ibl_forms_and_the_grazing_example():
    cfg = replace(LAYERED, absorption="linear", layered_ibl="linear")
    a = np.full(3, 0.2)
    ne = np.array([0.3])
    # equations.md: alpha' = 0.2, N.E = 0.3: linear Eq 9 factor -0.067 (clamped to 0 here), exact 0.361
    assert 1 - 0.2 * (2 + 1 / 0.3) == pytest.approx(-0.067, abs=5e-4)
    exp_cfg = replace(cfg, layered_ibl="exponential")
    assert ly.ibl_absorption_lambert(exp_cfg, a, ne, 1.5)[0, 0] == pytest.approx(0.361, abs=5e-4)
    no_bound = ly.ibl_absorption_lambert(cfg, a, ne, 1.0)[0, 0]
    assert no_bound == 0.0
    with_bound = ly.ibl_absorption_lambert(cfg, a, ne, 1.5)[0, 0]
    r = ly.reciprocal_bound(1.5)
    assert with_bound == pytest.approx(1 - 0.2 * (2 - 1 / r + min(1 / 0.3, r)), rel=1e-14)
    # Eq 7's factor is the direct clamped Eq 3 in the mirror configuration (Eq 6)
    mu = np.linspace(0.0, 1.0, 101)
    np.testing.assert_allclose(ly.ibl_absorption_mirror(cfg, ALPHA, mu, 1.5),
                               ly.absorption_linear(ALPHA, mu, np.maximum(mu, sp.EPS), 1.5), rtol=1e-14)


# -- direct assembly ------------------------------------------------------------------------------------------------
def test_direct_assembly_written_out():
    cfg = replace(LAYERED, absorption="exact", bottom_fresnel="exact")
    L, E = direction(0.6, 0.0)[None], direction(0.8, 2.2)[None]
    rho, k, s, sc, n1, n2 = np.array([0.7, 0.4, 0.2]), 0.8, 40.0, 300.0, 1.45, 1.8
    alpha = np.array([0.05, 0.2, 1.0])
    p = _params(cfg, base_color=rho, specular_scale=k, shininess=s, coat_shininess=sc, coat_ior=n1,
                base_ior=n2, coat_absorption=alpha)
    got = model.direct(cfg, p, Z, L, E)[0]
    nl, ne = 0.6, 0.8
    h = (L[0] + E[0]) / np.linalg.norm(L[0] + E[0])
    nh, lh = h[2], np.dot(L[0], h)
    f0 = ((n1 - 1) / (n1 + 1)) ** 2
    top = sp.bp_norm_exact(sc) * (f0 + (1 - f0) * (1 - lh) ** 5) * nh ** sc * nl / max(nl, ne)
    cos_in = lambda m: np.sqrt(1 - (1 - m * m) / n1 ** 2)
    ab = np.exp(-alpha * (1 / cos_in(nl) + 1 / cos_in(ne)))
    t_l, t_e = 1 - _fresnel_snell(np.arccos(nl), 1, n1), 1 - _fresnel_snell(np.arccos(ne), 1, n1)
    fb = t_l * t_e * _fresnel_snell(np.arcsin(np.sqrt(1 - lh * lh) / n1), n1, n2)
    f0b = ((n1 - n2) / (n1 + n2)) ** 2
    bottom_diffuse = (1 - k * f0b) * t_l * t_e * rho / np.pi * nl
    bottom_specular = k * fb * sp.bp_norm_exact(s) * nh ** s * nl / max(nl, ne)
    np.testing.assert_allclose(got, top + ab * (bottom_diffuse + bottom_specular), rtol=1e-12)


def test_constant_mode_assembly_uses_eq5():
    cfg = replace(LAYERED, absorption="none", bottom_fresnel="constant")
    L, E = direction(0.6, 0.0)[None], direction(0.8, 2.2)[None]
    p = _params(cfg, specular_scale=1.0, coat_ior=1.33333, base_ior=1.5)
    top, bd, bs = ly.layered_direct_terms(cfg, Z[None], L, E, np.ones((1, 3)), 64.0, 1.0, 1.33333, 1.5, 1000.0,
                                          np.zeros(3))
    t = (1 - ly.f0_ior(1.33333)) ** 2
    np.testing.assert_allclose(bd[0], (1 - ly.f0_interface(1.33333, 1.5)) * t, rtol=1e-14)
    h = sp.half_vector(Z[None], L, E)
    lobe = sp.bp_lobe(cfg, L[:, 2], E[:, 2], h[:, 2], 64.0)
    np.testing.assert_allclose(bs[0], ly.bottom_fresnel_constant(1.33333, 1.5) * lobe[0], rtol=1e-14)
    np.testing.assert_allclose(model.direct(cfg, p, Z, L, E)[0], top[0] + bs[0] + bd[0] * 0.8 / np.pi * 0.6,
                               rtol=1e-13)


def test_layer_solo_top_plus_bottom_is_both():
    d = direction_grid(6, 8)
    L, E = d[:, 0], d[:, 1]
    bands = lambda n: np.full((3, len(n), 3), 0.7)
    env = lambda R, s: np.full(R.shape, 1.5)
    for cfg in VARIANTS:
        p = _params(cfg)
        parts = {m: model.direct(replace(cfg, layer_solo=m), p, Z, L, E) for m in ("both", "top", "bottom")}
        np.testing.assert_allclose(parts["top"] + parts["bottom"], parts["both"], rtol=1e-14, atol=0)
        assert parts["top"].max() > 0 and parts["bottom"].max() > 0
        N = np.broadcast_to(Z, E.shape)
        ibl = {m: model.ibl(replace(cfg, layer_solo=m), p, N, E, bands, env) for m in ("both", "top", "bottom")}
        np.testing.assert_allclose(ibl["top"] + ibl["bottom"], ibl["both"], rtol=1e-14, atol=0)


@pytest.mark.parametrize("cfg", VARIANTS, ids=lambda c: f"{c.absorption}-{c.bottom_fresnel}-{c.normalization}")
def test_layered_direct_is_reciprocal(cfg):
    d = direction_grid(8, 10, include_grazing=False)
    keep = (d[:, 0, 2] > 1e-3) & (d[:, 1, 2] > 1e-3)
    L, E = d[keep, 0], d[keep, 1]
    p = _params(cfg)
    a = model.direct(cfg, p, Z, L, E) / L[:, 2:3]
    b = model.direct(cfg, p, Z, E, L) / E[:, 2:3]
    with np.errstate(under="ignore"):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=0)


# -- IBL assembly ---------------------------------------------------------------------------------------------------
def test_layered_ibl_written_out():
    cfg = replace(LAYERED, absorption="linear", layered_ibl="linear", bottom_fresnel="exact")
    E = direction(np.array([0.9, 0.4, 0.05]), np.array([0.0, 1.0, 2.0]))
    N = np.broadcast_to(Z, E.shape)
    rho, k, s, sc, n1, n2, alpha = np.array([0.6, 0.5, 0.4]), 0.9, 50.0, 800.0, 1.5, 2.0, np.full(3, 0.1)
    p = _params(cfg, base_color=rho, specular_scale=k, shininess=s, coat_shininess=sc, coat_ior=n1, base_ior=n2,
                coat_absorption=alpha)
    bands = lambda n: np.stack([np.full((len(n), 3), np.pi), np.zeros((len(n), 3)), np.zeros((len(n), 3))])
    env = lambda R, shininess: (1.0 + R[:, 2:3]) * (1.0 + np.log1p(shininess))[:, None] * np.ones(3)
    got = model.ibl(cfg, p, N, E, bands, env)
    ne = E[:, 2]
    R = 2 * ne[:, None] * Z - E
    top = ambient_specular(cfg, ne, np.full(3, sc), np.full(3, ly.f0_ior(n1))) * env(R, np.full(3, sc))
    fb = ly.bottom_fresnel_mirror(n1, n2, ne)
    ab_m = np.clip(1 - 0.1 * 2 * np.minimum(1 / ne, ly.reciprocal_bound(n1)), 0, 1)
    spec = k * (ab_m * fb)[:, None] * ambient_specular(cfg, ne, np.full(3, s), np.ones(3)) * env(R, np.full(3, s))
    r = ly.reciprocal_bound(n1)
    ab_l = np.clip(1 - 0.1 * (2 - 1 / r + np.minimum(1 / ne, r)), 0, 1)
    t_d = ly.top_transmittance(ne, n1) * ly.mean_top_transmittance(n1)
    diff = ((1 - k * ly.f0_interface(n1, n2)) * ab_l * t_d)[:, None] * rho    # rho/pi * (pi irradiance)
    np.testing.assert_allclose(got, top + spec + diff, rtol=1e-12)


# -- stiff cases (equations.md section 7) ---------------------------------------------------------------------------
STIFF = dict(shininess=(0.0, 1e5), coat_shininess=(0.0, 1e5), coat_absorption=((0, 0, 0), (10, 10, 10)),
             coat_ior=(0.5, 1.0, 1.5, 3.0), base_ior=(1.0, 3.0), specular_scale=(0.0, 1.0),
             base_color=((0, 0, 0), (1, 1, 1)))


def _stiff_dirs():
    cosines = np.array([1.0, 0.5, 1e-6, 0.0, -1e-6, -0.5, -1.0])
    cl, ce, ph = np.meshgrid(cosines, cosines, [0.0, np.pi / 2, np.pi], indexing="ij")
    return direction(cl, 0.0 * ph).reshape(-1, 3), direction(ce, ph).reshape(-1, 3)


@pytest.mark.parametrize("name", [n for n in CONFIGS if CONFIGS[n][0].layered])
def test_layered_stiff_sweep_is_finite_and_non_negative(name):
    L, E = _stiff_dirs()
    normals = (Z, 2.5 * Z, np.array([1e-3, 0.0, 1e-3]))       # unit, long and short (unnormalised) normals
    N = np.concatenate([np.broadcast_to(n, L.shape) for n in normals])
    L, E = np.concatenate([L] * 3), np.concatenate([E] * 3)
    bands = lambda n: np.full((3, len(n), 3), 0.4)
    env = lambda R, s: np.full(R.shape, 2.0)
    base = CONFIGS[name][0]
    variants = [replace(base, absorption=a, bottom_fresnel=b, layered_ibl=i)
                for a in ("exact", "linear") for b in ("exact", "constant") for i in ("linear", "exponential")]
    for cfg in variants:
        for key, values in STIFF.items():
            for value in values:
                p = _params(cfg, **{key: value})
                if key == "coat_ior":   # n1 = n2 = 1 and n1 = n2 = 1.5 included
                    p["base_ior"] = np.asarray(1.0 if value == 1.0 else PARAMS["base_ior"].default)
                out = model.direct(cfg, p, N, L, E)
                ibl = model.ibl(cfg, p, N, E, bands, env)
                assert np.all(np.isfinite(out)) and np.all(out >= 0.0), (cfg.label(), key, value)
                assert np.all(np.isfinite(ibl)) and np.all(ibl >= 0.0), (cfg.label(), key, value)


def test_wrong_constant_would_break_the_tests():
    # sanity of the test tolerances: a 1% error in the Eq 5 constant leaves the Figure 1 tolerance
    assert abs(1.01 * ly.bottom_fresnel_constant(N1_FIG1, N2_FIG1) - 0.00332) > 5e-6
    assert abs(ly.expint_e3(0.5) * (1 + 1e-6) - expn(3, 0.5)) > 1e-7 * expn(3, 0.5)
