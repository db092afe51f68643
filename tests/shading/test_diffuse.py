"""Diffuse models (lookdev/shading/diffuse.py) against equations.md §3-§7: numpy only, float64.

Values quoted from equations.md (the project's math reference, shared/docs/) ("EQ.md"); each comparison is tight enough that a wrong constant
in the model under test fails it.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from lookdev.registry.config import CHOICES, ShaderConfig
from lookdev.registry.models import DIFFUSE
from lookdev.shading import albedo, diffuse_ibl
from lookdev.shading import diffuse as d

Z = np.array([0.0, 0.0, 1.0])
SIGMA_MODELS = {  # name -> (model, albedo closed form) in the σ form
    "on_qualitative": (d.on_qualitative, albedo.albedo_qon),
    "on_eq25": (d.on_eq25, albedo.albedo_eq25),
    "on_eq24": (lambda N, L, E, rho, s: d.on_eq24(N, L, E, rho, s, clamp=False), albedo.albedo_eq24),
    "fon": (d.fon, albedo.albedo_fon),
    "eon": (d.eon, albedo.albedo_eon),
}
ALL_MODELS = {
    "lambert": lambda N, L, E, rho, s: d.lambert(N, L, E, rho),
    "on_full": d.on_full, "on_qualitative": d.on_qualitative, "on_qualitative_shininess": d.on_qualitative_shininess,
    "on_eq24": d.on_eq24, "on_eq24_shininess": d.on_eq24_shininess, "on_eq25": d.on_eq25,
    "on_eq25_shininess": d.on_eq25_shininess, "fon": d.fon, "eon": d.eon,
}
# the models of the Oren-Nayar roughness pair (sigma / shininess) and Lambert, by their declarations; a model with
# its own roughness parameter is tested by tests/registry/test_registry.py and its own test file
PAIR_MODELS = [v.name for v in DIFFUSE.values if v.reads_sigma]
DISPATCH = [ShaderConfig(diffuse=m, roughness_source=r) for m in CHOICES["diffuse"] for r in ("sigma", "shininess")
            if DIFFUSE.variant(m).reads_sigma or not DIFFUSE.variant(m).roughness]


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _hemisphere(rng, n, normal=Z, min_cos=0.02):
    """Random unit vectors with N·v ≥ min_cos around each normal (n, 3)."""
    normal = np.broadcast_to(normal, (n, 3))
    v = _unit(rng.normal(size=(n, 3)))
    v = np.where((np.sum(v * normal, -1) < 0)[:, None], v - 2 * np.sum(v * normal, -1)[:, None] * normal, v)
    cos = np.sum(v * normal, -1)
    return _unit(v + np.maximum(min_cos - cos, 0)[:, None] * normal * 2)


def _in_plane(theta_deg):
    t = np.radians(np.atleast_1d(theta_deg))
    return np.stack([np.sin(t), 0 * t, np.cos(t)], -1)


# -- §6: directional albedo --------------------------------------------------------------------------------------
TABLE6 = {  # σ -> N·E -> (full ON, full without L2, QON, Eq 25, Eq 24), ρ = 1
    0.25: {0.001: (1.048, 0.993, 1.013, 1.009, 0.956), 0.5: (0.993, 0.938, 0.975, 0.977, 0.956),
           1.0: (0.976, 0.920, 0.920, 0.956, 0.956)},
    0.5: {0.001: (1.026, 0.914, 0.950, 0.956, 0.861), 0.5: (0.927, 0.815, 0.883, 0.899, 0.861),
          1.0: (0.896, 0.785, 0.785, 0.861, 0.861)},
    1.0: {0.001: (0.936, 0.786, 0.830, 0.816, 0.697), 0.5: (0.813, 0.662, 0.747, 0.744, 0.697),
          1.0: (0.775, 0.624, 0.624, 0.697, 0.697)},
}


@pytest.mark.parametrize("sigma", sorted(TABLE6))
def test_albedo_table_of_section6_by_quadrature(sigma):
    mu = np.array(sorted(TABLE6[sigma]))
    want = np.array([TABLE6[sigma][m] for m in mu])
    full = albedo.albedo_quadrature(d.on_full, mu, sigma, rho=[1.0, 0.5, 0.0])  # E(ρ) = ρ E1 + ρ² E2
    got = np.stack([
        full[:, 0],
        4.0 * full[:, 1] - full[:, 0],  # E1: the full model without L2
        albedo.albedo_quadrature(d.on_qualitative, mu, sigma),
        albedo.albedo_quadrature(d.on_eq25, mu, sigma),
        albedo.albedo_quadrature(d.on_eq24, mu, sigma, False),
    ], -1)
    np.testing.assert_allclose(got, want, rtol=5e-3)


@pytest.mark.parametrize("name", sorted(SIGMA_MODELS))
def test_albedo_closed_forms_match_quadrature(name):
    model, closed = SIGMA_MODELS[name]
    mu = np.array([0.001, 0.05, 0.3, 0.5, 0.8, 1.0])
    for sigma in (0.1, 0.25, 0.5, 1.0):
        np.testing.assert_allclose(albedo.albedo_quadrature(model, mu, sigma), closed(mu, sigma), atol=1e-9)


def test_albedo_shininess_closed_forms_match_quadrature():
    mu = np.array([0.001, 0.3, 1.0])
    for s in (0.0, 2.0, 20.0):
        np.testing.assert_allclose(albedo.albedo_quadrature(d.on_qualitative_shininess, mu, s),
                                   albedo.albedo_qon_shininess(mu, s), atol=1e-9)
        np.testing.assert_allclose(albedo.albedo_quadrature(d.on_eq25_shininess, mu, s),
                                   albedo.albedo_eq25_shininess(mu, s), atol=1e-9)
        np.testing.assert_allclose(albedo.albedo_quadrature(d.on_eq24_shininess, mu, s, False),
                                   albedo.albedo_eq24_shininess(mu, s), atol=1e-9)


def test_albedo_rgb_models_match_quadrature():
    """EON and the full model are non-linear in ρ (ρ_ms, L2 ∝ ρ²): check the closed forms per channel."""
    mu, rho = np.array([0.001, 0.4, 1.0]), np.array([0.2, 0.6, 0.95])
    for r in (0.3, 1.0):
        np.testing.assert_allclose(albedo.albedo_quadrature(d.eon, mu, r, rho=rho), albedo.albedo_eon(mu, r, rho), atol=1e-9)
    for sigma in (0.25, 0.5):
        np.testing.assert_allclose(albedo.albedo_quadrature(d.on_full, mu, sigma, rho=rho),
                                   albedo.albedo_on_full(mu, sigma, rho), atol=1e-6)
    # σ = 1: the single-scatter clamp of Eq 27 (negative at grazing, opposite directions) adds ≤ 3e-4
    gap = albedo.albedo_quadrature(d.on_full, mu, 1.0, rho=rho) - albedo.albedo_on_full(mu, 1.0, rho)
    assert np.all(gap > -1e-9) and gap.max() < 3.5e-4


def test_full_on_k_fit_and_inter_reflection_albedo():
    mu = np.linspace(0.0, 1.0, 1001)
    exact = albedo.on_full_k(mu, n=128)
    assert np.abs(albedo.on_full_k_fit(mu) - exact).max() <= d.ON_FULL_K_FIT_ERROR
    assert albedo.on_full_k(np.array([0.0]), n=128)[0] == pytest.approx(d.ON_FULL_K0, abs=1e-12)
    assert albedo.on_full_k(np.array([1.0]))[0] == 0.0
    # L2 alone (ρ² part) has albedo 0.17σ²/(σ²+0.13) at every μ
    rho = np.array([0.0, 1.0, 0.5])
    quad = albedo.albedo_quadrature(d.on_full, mu[::250], 0.5, rho=rho)
    e2 = 2.0 * (quad[:, 1] - 2.0 * quad[:, 2])  # E(ρ) = ρ E1 + ρ² E2
    np.testing.assert_allclose(e2, 0.17 * 0.25 / 0.38, atol=1e-9)


def test_eq24_clamp_only_adds_energy_at_grazing():
    mu = np.array([0.001, 0.5, 1.0])
    clamped = albedo.albedo_quadrature(d.on_eq24, mu, 1.0)
    assert clamped[2] == pytest.approx(0.69697, abs=1e-5)  # s_q = 0 at N·E = 1: the clamp never acts
    assert clamped[0] == pytest.approx(0.7534, abs=2e-4)  # vs C1' = 0.697 unclamped
    assert np.all(clamped >= albedo.albedo_eq24(mu, 1.0) - 1e-12)


def test_fon_albedo_reaches_one_at_grazing_and_eon_white_furnace():
    for r in (0.25, 0.5, 1.0):
        assert albedo.albedo_fon(np.array(0.0), r) == pytest.approx(1.0, abs=1e-14)  # A_F (1 + r c1) = 1
        mu = np.array([0.001, 0.2, 0.5, 0.9, 1.0])
        np.testing.assert_allclose(albedo.albedo_quadrature(d.eon, mu, r), 1.0, atol=1e-3)
        np.testing.assert_allclose(albedo.albedo_eon(mu, r), 1.0, atol=1e-12)
        fast = (1 + r * (1 - mu) * (0.0571085289 + (1 - mu) * (0.491881867 + (1 - mu) * (
            -0.332181442 + (1 - mu) * 0.0714429953)))) / (1 + d.C1_FON * r)
        np.testing.assert_allclose(albedo.albedo_fon(mu, r), fast, atol=4e-4)  # EON fast form: 3.5e-4 at r = 1


# -- §3: the qualitative model and its forms ---------------------------------------------------------------------
@pytest.mark.parametrize("sigma", [0.0, 0.1, 0.25, 0.5, 1.0, 2.0])
def test_eq10_eq11_eq20_agree(sigma):
    rng = np.random.default_rng(10)
    N = _unit(rng.normal(size=(2000, 3)))
    L, E = _hemisphere(rng, 2000, N), _hemisphere(rng, 2000, N)
    rho = rng.uniform(0, 1, (2000, 3))
    eq20 = d.on_qualitative(N, L, E, rho, sigma)
    np.testing.assert_allclose(d.on_eq10(N, L, E, rho, sigma), eq20, rtol=0, atol=1e-12)
    np.testing.assert_allclose(d.on_eq11(N, L, E, rho, sigma), eq20, rtol=0, atol=1e-12)
    assert eq20.max() > 0.05


@pytest.mark.parametrize("s", [0.5, 2.0, 10.0, 100.0, 1000.0])
def test_sigma_forms_equal_shininess_forms_by_eq21(s):
    rng = np.random.default_rng(21)
    L, E = _hemisphere(rng, 2000), _hemisphere(rng, 2000)
    sigma = d.sigma_from_shininess(s)
    assert sigma == pytest.approx(np.sqrt(2.0 / s), rel=1e-15)
    for sig_form, shi_form in ((d.on_qualitative, d.on_qualitative_shininess), (d.on_eq24, d.on_eq24_shininess),
                               (d.on_eq25, d.on_eq25_shininess)):
        np.testing.assert_allclose(shi_form(Z, L, E, 1.0, s), sig_form(Z, L, E, 1.0, sigma), rtol=0, atol=1e-6)


IN_PLANE = {  # EQ.md §3, ρ = 0.9, θi = 60°, σ = 1, at view +80°, 0°, −40°, −80°
    "on_eq25": (0.2007, 0.0998, 0.0669, 0.0494),
    "on_full": (0.2010, 0.1088, 0.0740, 0.0469),
    "on_qualitative": (0.1903, 0.0894, 0.0894, 0.0894),
}


@pytest.mark.parametrize("name", sorted(IN_PLANE))
def test_in_plane_table(name):
    """Convention that reproduces the table: N = +z, L = (sin 60°, 0, cos 60°), E = (sin v, 0, cos v) with the view
    angle v positive on the light's side (backward scattering, cos Δφ = +1); the value is Lr with E0 = 1, i.e.
    f_r·cos θi, the models' own output. The mirrored sign and f_r alone do not match."""
    model = {"on_eq25": d.on_eq25, "on_full": d.on_full, "on_qualitative": d.on_qualitative}[name]
    L = _in_plane(60.0)
    lr = model(Z, L, _in_plane([80.0, 0.0, -40.0, -80.0]), 0.9, 1.0)[:, 0]
    np.testing.assert_allclose(lr, IN_PLANE[name], atol=6e-5)
    mirrored = model(Z, L, _in_plane([-80.0, 0.0, 40.0, 80.0]), 0.9, 1.0)[:, 0]
    assert not np.allclose(mirrored, IN_PLANE[name], atol=1e-3)
    assert not np.allclose(lr / 0.5, IN_PLANE[name], atol=1e-3)


def test_eq24_in_plane_goes_to_zero_backward():
    lr = d.on_eq24(Z, _in_plane(60.0), _in_plane([80.0, 0.0, -80.0]), 0.9, 1.0)[:, 0]
    raw = d.on_eq24(Z, _in_plane(60.0), _in_plane([-80.0]), 0.9, 1.0, clamp=False)[0, 0]
    np.testing.assert_allclose(lr[:2], IN_PLANE["on_eq25"][:2], atol=6e-5)  # equal to Eq 25 where s_q ≥ 0
    assert raw == pytest.approx(-0.0010, abs=1e-4) and lr[2] == 0.0  # EQ.md §3: −0.001 before the clamp


# -- limits and symmetries ---------------------------------------------------------------------------------------
def _stress_pairs(rng, n=3000):
    L = _unit(rng.normal(size=(n, 3)))
    E = _unit(rng.normal(size=(n, 3)))
    L[:10] = _in_plane(np.linspace(0, 90, 10))
    E[10:20] = _in_plane(-np.linspace(0, 90, 10))
    return L, E


@pytest.mark.parametrize("name", [m for m in ALL_MODELS if m != "lambert" and "shininess" not in m])
def test_sigma_zero_is_lambert_exactly(name):
    rng = np.random.default_rng(0)
    L, E = _stress_pairs(rng)
    rho = rng.uniform(0, 1, (len(L), 3))
    np.testing.assert_array_equal(ALL_MODELS[name](Z, L, E, rho, 0.0), d.lambert(Z, L, E, rho))


@pytest.mark.parametrize("cfg", [c for c in DISPATCH if c.roughness_source == "sigma"], ids=lambda c: c.diffuse)
def test_dispatcher_sigma_zero_is_lambert_exactly(cfg):
    rng = np.random.default_rng(1)
    L, E = _stress_pairs(rng)
    got = d.diffuse_radiance(cfg, Z, L, E, [0.3, 0.6, 0.9], 0.0, 50.0)
    np.testing.assert_array_equal(got, d.lambert(Z, L, E, [0.3, 0.6, 0.9]))


@pytest.mark.parametrize("name", sorted(ALL_MODELS))
def test_reciprocity(name):
    """Every model here is reciprocal: f_r(L, E) = f_r(E, L) for N·L, N·E ≥ EPS."""
    rng = np.random.default_rng(2)
    N = _unit(rng.normal(size=(3000, 3)))
    L, E = _hemisphere(rng, 3000, N, 1e-3), _hemisphere(rng, 3000, N, 1e-3)
    rho = np.array([0.3, 0.7, 1.0])
    for p in (0.3, 1.0, 4.0):
        fwd = ALL_MODELS[name](N, L, E, rho, p) / np.sum(N * L, -1)[:, None]
        rev = ALL_MODELS[name](N, E, L, rho, p) / np.sum(N * E, -1)[:, None]
        np.testing.assert_allclose(fwd, rev, rtol=1e-11, atol=1e-13)


STIFF_VECTORS = {
    "normal": Z, "grazing": np.array([1.0, 0.0, 0.0]), "grazing_1e-6": _unit(np.array([1.0, 0.0, 1e-6])),
    "below_1e-6": _unit(np.array([1.0, 0.0, -1e-6])), "backfacing": _unit(np.array([0.3, 0.2, -0.9])),
    "antinormal": -Z, "oblique": _unit(np.array([-0.7, 0.1, 0.2])), "zero": np.zeros(3),
}


def _stiff_grid():
    vs = list(STIFF_VECTORS.values())
    L = np.array([a for a in vs for _ in vs])
    E = np.array([b for _ in vs for b in vs])
    return L, E


@pytest.mark.parametrize("cfg", DISPATCH, ids=lambda c: f"{c.diffuse}-{c.roughness_source}")
def test_stiff_cases_finite_and_nonnegative(cfg):
    L, E = _stiff_grid()
    for scale in (1.0, 1e-3, 1e3):  # unnormalised normals
        for sigma, shininess in ((0.0, 0.0), (10.0, 1e5), (0.5, 0.0), (10.0, 0.0), (0.0, 1e5)):
            out = d.diffuse_radiance(cfg, scale * Z, 7.0 * L, 0.2 * E, [1.0, 0.5, 0.0], sigma, shininess)
            assert out.shape == (len(L), 3)
            assert np.all(np.isfinite(out)) and np.all(out >= 0.0), (scale, sigma, shininess)
            # back-facing light gives 0
            assert np.all(out[np.sum(L * Z, -1) <= 0] == 0.0)


@pytest.mark.parametrize("name", sorted(ALL_MODELS))
def test_stiff_cases_direct_models(name):
    L, E = _stiff_grid()
    for p in (0.0, 1e-6, 0.5, 10.0, 1e5):
        out = ALL_MODELS[name](np.array([0.0, 0.0, 3.0]), L, E, 1.0, p)
        assert np.all(np.isfinite(out)) and np.all(out >= 0.0), p


def test_unnormalised_inputs_are_normalised():
    rng = np.random.default_rng(3)
    L, E = _hemisphere(rng, 500), _hemisphere(rng, 500)
    cfg = ShaderConfig(diffuse="on_eq25")
    ref = d.diffuse_radiance(cfg, Z, L, E, 0.8, 0.7, 0.0)
    np.testing.assert_allclose(d.diffuse_radiance(cfg, 5 * Z, 0.1 * L, 30 * E, 0.8, 0.7, 0.0), ref, rtol=1e-13)


def test_backfacing_eye_is_bent_to_the_horizon():
    """An eye below the surface shades like one just above the horizon in the same azimuth (EQ.md §7)."""
    L = _in_plane(50.0)
    below = d.on_eq25(Z, L, _unit(np.array([[0.8, 0.0, -0.3]])), 1.0, 0.8)
    horizon = d.on_eq25(Z, L, _unit(np.array([[1.0, 0.0, d.EPS]])), 1.0, 0.8)
    np.testing.assert_allclose(below, horizon, rtol=1e-7)


# -- Eq 21, 28, 29 -----------------------------------------------------------------------------------------------
def test_eq21_shininess_to_sigma():
    assert d.sigma_from_shininess(2.0) == 1.0
    assert d.sigma_from_shininess(8.0) == 0.5
    assert np.isfinite(d.sigma_from_shininess(0.0)) and d.sigma_from_shininess(0.0) > 1e3


def test_eq29_values():
    np.testing.assert_allclose(diffuse_ibl.eq29_scale([0, 0, 1, 1], [0, 1, 0, 1]), [1.0, 1.0, 0.7, 0.4], atol=1e-15)
    np.testing.assert_allclose(diffuse_ibl.eq29_scale(0.5, [0.0, 1.0]), [0.85, 0.70], atol=1e-15)
    np.testing.assert_allclose(diffuse_ibl.eq29_scale(1.0, [0.0, 1.0], half=True), [0.85, 0.70], atol=1e-15)
    assert diffuse_ibl.eq29_scale(5.0, 1.0) == pytest.approx(0.4) and diffuse_ibl.eq29_scale(1.0, -0.5) == pytest.approx(0.7)
    assert diffuse_ibl.eq29_scale(1.0, 3.0) == pytest.approx(0.4)


def _eq28_error(cfg, sigma, rho=1.0):
    mu = np.linspace(0.0, 1.0, 4001)
    f, g = diffuse_ibl.eq28_coefficients(cfg, rho, sigma, 0.0, len(mu))
    return np.abs(f + g * (1 - mu)[:, None] - diffuse_ibl.directional_albedo(cfg, mu, rho, sigma, 0.0)).max()


def test_eq28_values():
    eq25 = ShaderConfig(diffuse="on_eq25")
    f, g = diffuse_ibl.eq28_coefficients(eq25, 1.0, 1.0, 0.0)
    assert f[0, 0] == pytest.approx(1 - 0.5 / 1.65) and g[0, 0] == pytest.approx(0.287793 * 0.45 / 1.09, rel=2e-6)
    fs, gs = diffuse_ibl.eq28_coefficients(replace(eq25, roughness_source="shininess"), 1.0, 0.0, 2.0)
    assert fs[0, 0] == pytest.approx(1 - 1 / 3.3) and gs[0, 0] == pytest.approx(0.287793 / 2.42222, rel=2e-6)
    errors = [_eq28_error(eq25, s) for s in (0.25, 0.5, 1.0)]
    np.testing.assert_allclose(errors, [0.006, 0.011, 0.014], atol=6e-4)
    qon = ShaderConfig(diffuse="on_qualitative")
    assert 0.009 < _eq28_error(qon, 0.25) < 0.011 and 0.022 < _eq28_error(qon, 1.0) < 0.024


@pytest.mark.parametrize("name", PAIR_MODELS)
def test_eq28_endpoint_exact_and_within_documented_error(name):
    cfg = ShaderConfig(diffuse=name)
    for sigma in (0.0, 0.3, 1.0, 10.0):
        for rho in (0.0, 0.7, 1.0):
            f, g = diffuse_ibl.eq28_coefficients(cfg, rho, sigma, 0.0, 2)
            ends = diffuse_ibl.directional_albedo(cfg, np.array([1.0, 0.0]), rho, sigma, 0.0)
            np.testing.assert_allclose(f[0], ends[0], atol=1e-12)
            np.testing.assert_allclose((f + g)[1], ends[1], atol=1e-12 if name != "on_full" else 2e-5)
            assert _eq28_error(cfg, sigma, rho) <= d.EQ28_MAX_ERROR[name]


# -- SH image-based lighting -------------------------------------------------------------------------------------
def _white(bands=3):
    """Constant unit radiance: only the DC irradiance band, π."""
    def irradiance_bands(n):
        out = np.zeros((bands, len(n), 3))
        out[0] = np.pi
        return out
    return irradiance_bands


def _ibl_views(n=9):
    return _in_plane(np.linspace(0.0, 89.9, n)), np.array([0.0, 0.05, 0.2, 0.5, 0.8, 1.0])


EXACT_REFERENCE = {  # model evaluated by quadrature, tolerance of the EXACT mode against it
    "on_qualitative": (d.on_qualitative, 1e-9), "on_eq25": (d.on_eq25, 1e-9),
    "on_eq24": (lambda N, L, E, rho, s: d.on_eq24(N, L, E, rho, s, clamp=False), 1e-9),
    "fon": (d.fon, 1e-9), "eon": (d.eon, 1e-9), "on_full": (d.on_full, 4e-4),
}


@pytest.mark.parametrize("name", sorted(EXACT_REFERENCE))
def test_ibl_white_environment_exact_matches_albedo(name):
    model, tol = EXACT_REFERENCE[name]
    E, _ = _ibl_views()
    mu = E[:, 2]
    rho = np.array([0.25, 0.6, 0.9])
    for sigma in (0.3, 1.0):
        cfg = ShaderConfig(diffuse=name, sh_diffuse="exact")
        got = diffuse_ibl.diffuse_ibl(cfg, Z, E, rho, sigma, 0.0, _white())
        want = albedo.albedo_quadrature(model, mu, sigma, rho=rho)
        np.testing.assert_allclose(got, want, atol=tol)


@pytest.mark.parametrize("name", PAIR_MODELS)
@pytest.mark.parametrize("mode", ["eq28", "eq28_29", "eq28_29_half"])
def test_ibl_white_environment_eq28_within_documented_error(name, mode):
    E, _ = _ibl_views(41)
    rho = np.array([0.0, 0.6, 1.0])
    for sigma in (0.25, 1.0):
        cfg = ShaderConfig(diffuse=name, sh_diffuse=mode)
        got = diffuse_ibl.diffuse_ibl(cfg, Z, E, rho, sigma, 0.0, _white())
        want = rho * diffuse_ibl.directional_albedo(cfg, E[:, 2], rho, sigma, 0.0)
        assert np.abs(got - want).max() <= d.EQ28_MAX_ERROR[name]


@pytest.mark.parametrize("name", CHOICES["diffuse"])
def test_ibl_lambert_and_none_are_plain_irradiance(name):
    rng = np.random.default_rng(4)
    bands = rng.normal(size=(4, 50, 3)) * [[[1.0]], [[0.3]], [[0.1]], [[0.05]]] + [[[3.0]], [[0]], [[0]], [[0]]]
    N, E = _unit(rng.normal(size=(50, 3))), _unit(rng.normal(size=(50, 3)))
    rho = np.array([0.2, 0.5, 0.8])
    cfg = ShaderConfig(diffuse=name, sh_diffuse="none")
    got = diffuse_ibl.diffuse_ibl(cfg, N, E, rho, 0.7, 3.0, lambda n: bands)
    np.testing.assert_allclose(got, rho / np.pi * np.maximum(bands.sum(0), 0), rtol=1e-14)


def test_ibl_band_weights_and_clamp():
    n = 5
    E = _in_plane(np.linspace(0, 80, n))
    for mode, half in (("eq28_29", False), ("eq28_29_half", True), ("eq28", None), ("exact", None)):
        cfg = ShaderConfig(diffuse="on_eq25", sh_diffuse=mode)

        def linear_only(normals):
            out = np.zeros((3, len(normals), 3))
            out[1] = 2.0
            out[2] = 0.5
            return out
        got = diffuse_ibl.diffuse_ibl(cfg, Z, E, 1.0, 0.5, 0.0, linear_only)
        s = np.ones(n) if half is None else diffuse_ibl.eq29_scale(0.5, E[:, 2], half)
        np.testing.assert_allclose(got[:, 0], (2.0 * s + 0.5) / np.pi, rtol=1e-14)
    negative = diffuse_ibl.diffuse_ibl(ShaderConfig(diffuse="on_eq25", sh_diffuse="eq28"), Z, E, 1.0, 1.0, 0.0,
                             lambda normals: np.stack([np.full((len(normals), 3), 1.0),
                                                       np.full((len(normals), 3), -0.9)]))
    assert np.all(negative >= 0) and negative.min() == 0.0  # max(0, E) after the DC scale


def test_ibl_shininess_roughness_and_stiff_inputs():
    rng = np.random.default_rng(5)
    N = _unit(rng.normal(size=(64, 3))) * 4.0
    E = rng.normal(size=(64, 3))
    E[:3] = [0, 0, 0], -N[1], N[2]
    positive = lambda n: np.abs(rng.normal(size=(3, len(n), 3)))
    for name in CHOICES["diffuse"]:
        for mode in CHOICES["sh_diffuse"]:
            for source in ("sigma", "shininess"):
                cfg = ShaderConfig(diffuse=name, sh_diffuse=mode, roughness_source=source)
                for sigma, shi in ((0.0, 0.0), (10.0, 1e5)):
                    out = diffuse_ibl.diffuse_ibl(cfg, N, E, [1.0, 0.5, 0.0], sigma, shi, positive)
                    assert np.all(np.isfinite(out)) and np.all(out >= 0)
    # shininess 2 ⇔ σ = 1: the full model's exact DC scale agrees between the two roughness sources
    a = diffuse_ibl.diffuse_ibl(ShaderConfig(diffuse="on_full", sh_diffuse="exact"), Z, E[3:], 0.5, 1.0, 0.0, _white())
    b = diffuse_ibl.diffuse_ibl(ShaderConfig(diffuse="on_full", sh_diffuse="exact", roughness_source="shininess"),
                      Z, E[3:], 0.5, 0.0, 2.0, _white())
    np.testing.assert_allclose(a, b, rtol=1e-14)
