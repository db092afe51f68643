"""layered_ibl = refracted (lookdev/shading/coat_ibl.py): its hemispherical means against dense quadrature, its
limits, and the bottom diffuse under an environment against the numeric integral of the exact Eq 2 + Eq 4 light
path. The GPU side is checked against these twins by tests/registry/test_registry.py (every layered_ibl operation)."""

from dataclasses import replace

import numpy as np
import pytest

from lookdev.environment import latlong, sh
from lookdev.registry.config import ShaderConfig, parse_config
from lookdev.errors import LookdevError
from lookdev.shading import coat_ibl, layered

LAYERED = ShaderConfig(diffuse="lambert", layered=True, absorption="exact", bottom_fresnel="exact")


def _dense_mean(alpha, n1, n=256):
    """int_0^1 T(mu) a(mu) 2 mu dmu by a 256-point Gauss-Legendre rule (the integrand is smooth for n1 > 1)."""
    x, w = np.polynomial.legendre.leggauss(n)
    mu, w = 0.5 * (x + 1.0), 0.5 * w
    t = layered.top_transmittance(mu, n1)[:, None] * coat_ibl.refracted_absorption(alpha, mu, n1)
    return np.sum((w * 2.0 * mu * 1.0)[:, None] * t, axis=0)


@pytest.mark.parametrize("n1", [1.2, 1.5, 2.0, 3.0])
@pytest.mark.parametrize("alpha", [0.02, 0.2, 1.0])
def test_mean_transmitted_absorption_matches_dense_quadrature(n1, alpha):
    a = np.full(3, alpha)
    np.testing.assert_allclose(coat_ibl.mean_transmitted_absorption(a, n1), _dense_mean(a, n1), rtol=2e-4)


def test_no_absorption_is_the_identity_and_absorption_darkens():
    ne = np.array([1e-4, 0.3, 1.0])
    np.testing.assert_array_equal(coat_ibl.ibl_absorption_lambert_refracted(np.zeros(3), ne, 1.5), 1.0)
    np.testing.assert_array_equal(coat_ibl.ibl_absorption_mirror_refracted(np.zeros(3), ne, 1.5), 1.0)
    lam = coat_ibl.ibl_absorption_lambert_refracted(np.array([0.02, 0.05, 0.12]), ne, 1.5)
    assert np.all((lam > 0.0) & (lam < 1.0)) and np.all(np.diff(lam[:, 2]) > 0.0)
    # refracted: even at grazing view the path is 1/cos theta_t <= 1/sqrt(1 - 1/n1^2) long
    assert lam[0, 0] > np.exp(-0.02 * 2.0 / np.sqrt(1.0 - 1.0 / 1.5 ** 2)) - 1e-12


def test_mirror_factor_is_eq2_at_the_mirror_configuration():
    ne = np.linspace(1e-4, 1.0, 7)
    alpha = np.array([0.02, 0.05, 0.12])
    np.testing.assert_allclose(coat_ibl.ibl_absorption_mirror_refracted(alpha, ne, 1.5),
                               layered.absorption_exact(alpha, ne, ne, 1.5), rtol=1e-12)


def _sky(h=32, w=64):
    d = latlong.texel_directions(h, w)
    sun = 60.0 * (np.sum((d - latlong.dir_from_uv(0.3, 0.35)) ** 2, axis=-1) < 0.05)[..., None]
    return 0.2 + 1.5 * np.maximum(d[..., 1:2], 0.0) + sun * np.array([1.0, 0.8, 0.6])


def test_bottom_diffuse_against_the_numeric_integral_of_the_light_path():
    """The lacquer's coat (n1 1.5 over n2 1.7, alpha (0.02, 0.05, 0.12)) under a sky with a sun: the bottom diffuse
    of layered_ibl_terms with the exact irradiance, against (1 - k F0b)(rho/pi) T(N.E) a(N.E) sum_t L_t T(N.w_t)
    a(w_t) (N.w_t)+ Omega_t; refracted must beat the exponential and linear forms by far."""
    rad = _sky()
    h, w, _ = rad.shape
    dirs = latlong.texel_directions(h, w).reshape(-1, 3)
    flux = rad.reshape(-1, 3) * np.repeat(latlong.texel_solid_angles(h, w), w)[:, None]
    rng = np.random.default_rng(5)
    N = rng.normal(size=(400, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    E = rng.normal(size=(400, 3))
    E += (np.abs(np.sum(E * N, 1)) - np.sum(E * N, 1))[:, None] * N        # front-facing
    E /= np.linalg.norm(E, axis=1, keepdims=True)
    alpha, n1, n2, k = np.array([0.02, 0.05, 0.12]), 1.5, 1.7, 1.0
    rho = np.array([0.55, 0.06, 0.04])
    ne = np.maximum(np.sum(N * E, 1), layered.EPS)
    nl = N @ dirs.T
    mu = np.clip(nl, 0.0, 1.0)
    path = layered.top_transmittance(mu.ravel(), n1).reshape(mu.shape)[..., None] \
        * coat_ibl.refracted_absorption(alpha, mu.ravel(), n1).reshape(mu.shape + (3,)) * mu[..., None]
    received = np.einsum("ptc,tc->pc", path * (nl > 0.0)[..., None], flux)
    truth = (1.0 - k * layered.f0_interface(n1, n2)) * rho / np.pi \
        * (layered.top_transmittance(ne, n1)[:, None] * coat_ibl.refracted_absorption(alpha, ne, n1)) * received
    irradiance = np.maximum(nl, 0.0) @ flux
    bands = sh.irradiance_bands(sh.project(rad.astype(np.float32), 3), N)

    def bottom(cfg, shape=None):
        _, diffuse, _ = layered.layered_ibl_terms(cfg, N, E, rho / np.pi * irradiance, lambda R, s: np.zeros_like(R),
                                                  40.0, k, n1, n2, 3000.0, alpha, shape)
        return np.sqrt(np.mean((diffuse - truth) ** 2) / np.mean(truth ** 2))

    cfg = replace(LAYERED, layered_ibl="refracted")
    refracted = bottom(cfg, coat_ibl.shape_factor(alpha, n1, irradiance, bands[1], bands[2]))
    unshaped = bottom(cfg)
    exponential = bottom(replace(LAYERED, layered_ibl="exponential"))
    linear = bottom(replace(LAYERED, layered_ibl="linear"))
    # measured: refracted 2.6%, without the shape factor 4.5%, exponential 7.1%, linear 4.8%
    assert refracted < 0.035 and refracted < 0.7 * unshaped and refracted < 0.6 * min(exponential, linear), \
        (refracted, unshaped, exponential, linear)


def test_band_ratios_are_zero_without_coat_and_positive_with_it():
    d1, d2 = coat_ibl.band_ratios(np.zeros(3), 1.0 + 1e-9)
    np.testing.assert_allclose([d1, d2], 0.0, atol=2e-3)          # T = 1, a = 1 at n1 -> 1: a clamped cosine
    d1, d2 = coat_ibl.band_ratios(np.array([0.02, 0.05, 0.12]), 1.5)
    assert np.all(d1 > 0.0) and np.all(d2 > d1)                  # a narrower lobe passes more of bands 1 and 2
    x, w = np.polynomial.legendre.leggauss(256)
    mu, w = 0.5 * (x + 1.0), 0.5 * w
    t = layered.top_transmittance(mu, 1.5)[:, None] * coat_ibl.refracted_absorption(np.full(3, 0.2), mu, 1.5)
    m0, m2 = (np.sum((w * 2 * mu * f)[:, None] * t, axis=0) for f in (1.0, 1.5 * mu * mu - 0.5))
    np.testing.assert_allclose(coat_ibl.band_ratios(np.full(3, 0.2), 1.5)[1], 4.0 * m2 / m0 - 1.0, rtol=1e-3)


def test_shape_factor_is_one_under_a_constant_environment_and_never_negative():
    alpha = np.array([0.02, 0.05, 0.12])
    e = np.full((4, 3), 2.0)
    np.testing.assert_array_equal(coat_ibl.shape_factor(alpha, 1.5, e, np.zeros((4, 3)), np.zeros((4, 3))), 1.0)
    f = coat_ibl.shape_factor(alpha, 1.5, np.array([[1.0] * 3, [0.0] * 3]), np.full((2, 3), -50.0), np.zeros((2, 3)))
    assert np.all(f >= 0.0) and np.all(f[1] == 1.0) and np.all(np.isfinite(f))


def test_refracted_is_a_layered_choice_with_a_clear_error():
    assert parse_config("layered-bp-lambert:layered_ibl=refracted").layered_ibl == "refracted"
    with pytest.raises(LookdevError, match="'layered_ibl' does not apply"):
        parse_config("bp-lambert:layered_ibl=refracted")
    with pytest.raises(LookdevError, match="layered_ibl='refraction' is not one of .*refracted"):
        parse_config("layered-bp-lambert:layered_ibl=refraction")
