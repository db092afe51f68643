"""The Beckmann lobe (Walter et al. 2007) against oracles written here from the paper: D's normalisation
(the projected distribution integrates to 1, Eq 25 with Eq 4), the rational G1 (Eq 27) against Smith's exact
erf form (Eq 26 with Eq 27's b), the BRDF in its angle form, the Phong power of section 5.2, Eq 28's sampling
against D cos, and the pre-integrated table against scipy quadrature. GPU against numpy: tests/registry/test_registry.py
(every operation) and tests/shading/test_lobe_ibl.py (every specular IBL technique)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate, special

from lookdev.registry.config import parse_config
from lookdev.shading import beckmann as b
from lookdev.shading import model

Z = np.array([0.0, 0.0, 1.0])


def _d_oracle(theta, a):
    """Walter 2007 Eq 25 in the angle: exp(-tan^2/a^2) / (pi a^2 cos^4)."""
    c = np.cos(theta)
    return np.exp(-np.tan(theta) ** 2 / a ** 2) / (np.pi * a * a * c ** 4)


def _g1_exact(cos_v, a):
    """Smith's G1 for Beckmann, exact: 2 / (1 + erf(b) + exp(-b^2) / (b sqrt(pi))), b = 1/(a tan theta)."""
    bb = cos_v / (a * np.sqrt(1.0 - cos_v * cos_v))
    return 2.0 / (1.0 + special.erf(bb) + np.exp(-bb * bb) / (bb * np.sqrt(np.pi)))


@pytest.mark.parametrize("a", [0.05, 0.2, 0.5, 1.0])
def test_distribution_is_normalised(a):
    """int D(m) (n.m) dw_m = 1 (Walter 2007 Eq 4), by scipy quadrature of the oracle and of the twin."""
    ours = lambda t: float(b.beckmann_d(np.cos(t), np.sin(t) ** 2, a)) * np.cos(t) * np.sin(t) * 2 * np.pi
    ref = lambda t: _d_oracle(t, a) * np.cos(t) * np.sin(t) * 2 * np.pi
    hi = min(0.5 * np.pi, np.arctan(8.0 * a)) if a < 0.5 else 0.5 * np.pi - 1e-9
    assert integrate.quad(ref, 0.0, hi, limit=200)[0] == pytest.approx(1.0, abs=1e-6)
    assert integrate.quad(ours, 0.0, hi, limit=200)[0] == pytest.approx(1.0, abs=1e-6)
    t = np.linspace(0.0, hi, 50)
    np.testing.assert_allclose(b.beckmann_d(np.cos(t), np.sin(t) ** 2, a), _d_oracle(t, a), rtol=1e-12)


def test_g1_rational_approximation_against_the_exact_form():
    """Eq 27 against the erf form: within 0.4% relative (measured 0.33%: the approximation's own error), exactly 1
    from b = 1.6 on, 0 at grazing."""
    worst = 0.0
    for a in (0.05, 0.3, 0.7, 1.0):
        c = np.linspace(1e-3, 0.999, 4000)
        worst = max(worst, float(np.max(np.abs(b.beckmann_g1(c, a) / _g1_exact(c, a) - 1.0))))
        bb = c / (a * np.sqrt(1 - c * c))
        assert np.all(b.beckmann_g1(c[bb >= 1.6], a) == 1.0)
    assert worst < 4e-3, worst
    assert b.beckmann_g1(0.0, 0.3) == 0.0 and b.beckmann_g1(1.0, 0.3) == 1.0


def _hemisphere(rng, n):
    v = rng.normal(size=(n, 3))
    v[:, 2] = np.abs(v[:, 2]) + 1e-2
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@pytest.mark.parametrize("r", [0.1, 0.5, 1.0])
def test_radiance_is_walter_eq20_in_angles(r):
    rng = np.random.default_rng(2)
    L, E = _hemisphere(rng, 400), _hemisphere(rng, 400)
    a = max(r * r, 1e-3)
    H = (L + E) / np.linalg.norm(L + E, axis=-1, keepdims=True)
    theta_h = np.arccos(np.clip(H[:, 2], -1, 1))
    f0 = np.array([0.04, 0.5, 1.0])
    fresnel = f0 + (1 - f0) * (1 - np.sum(L * H, -1))[:, None] ** 5
    got = b.beckmann_radiance(Z, L, E, f0, r)
    g = _g1_exact(L[:, 2], a) * _g1_exact(E[:, 2], a)
    want = fresnel * (_d_oracle(theta_h, a) * g / (4 * E[:, 2]))[:, None]
    assert np.all(np.abs(got - want) <= 8e-3 * np.abs(want) + 1e-12)   # the rational G1's error, twice

    def g1_eq27(c):                                                      # Eq 27 as printed, b = 1/(a tan theta)
        bb = 1.0 / (a * np.tan(np.arccos(c)))
        return np.where(bb < 1.6, (3.535 * bb + 2.181 * bb ** 2) / (1 + 2.276 * bb + 2.577 * bb ** 2), 1.0)
    want = fresnel * (_d_oracle(theta_h, a) * g1_eq27(L[:, 2]) * g1_eq27(E[:, 2]) / (4 * E[:, 2]))[:, None]
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-14)


def test_phong_power_and_sampling():
    for r in (0.2, 0.6, 1.0):
        a = r * r
        assert b.beckmann_bp_power(r) == pytest.approx(2 / a ** 2 - 2)
        # Eq 28: P(theta_m < t) = 1 - exp(-tan^2 t / a^2) is the CDF of D cos
        u = np.linspace(0.0, 0.99, 23)
        t = np.arccos(b.beckmann_sample_h(u, r))
        cdf = [integrate.quad(lambda x: _d_oracle(x, a) * np.cos(x) * np.sin(x) * 2 * np.pi, 0.0, ti)[0] for ti in t]
        np.testing.assert_allclose(cdf, u, atol=1e-7)


def _albedo_quad(mu, r, f0):
    E = np.array([np.sqrt(1 - mu * mu), 0.0, mu])

    def f(phi, theta):
        L = np.array([[np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)]])
        return b.beckmann_radiance(Z[None], L, E[None], np.full(3, f0), r)[0, 0] * np.sin(theta)

    return integrate.dblquad(f, 0.0, 0.5 * np.pi, 0.0, 2.0 * np.pi, epsabs=2e-5, epsrel=1e-4)[0]   # << the 2e-3 asserted


@pytest.mark.parametrize("mu, r", [(1.0, 0.5), (0.5, 0.5), (0.2, 1.0), (0.8, 0.3)])
def test_table_is_the_integral_of_the_lobe(mu, r):
    """F0 A + B at F0 = 0 and 1 against scipy's quadrature of the BRDF (the table's own quadrature is
    independent: Gauss-Legendre over Eq 28's sampling)."""
    ab = b.beckmann_brdf([mu], r)[0]
    assert ab[1] == pytest.approx(_albedo_quad(mu, r, 0.0), abs=2e-3)
    assert ab[0] + ab[1] == pytest.approx(_albedo_quad(mu, r, 1.0), abs=2e-3)
    assert ab[0] + ab[1] <= 1.0 + 1e-6                  # single scattering: no energy gain


def test_through_the_material_dispatch():
    cfg = parse_config("bp-lambert:specular=beckmann").specialise(has_env=True, light_count=1, params={})
    assert "roughness" in cfg.used_params() and "shininess" not in cfg.used_params()
    assert cfg.label().startswith("beckmann + lambert")
    rng = np.random.default_rng(3)
    L, E = _hemisphere(rng, 40), _hemisphere(rng, 40)
    p = {"base_color": (0.0, 0.0, 0.0), "roughness": 0.4, "f0": (0.04, 0.04, 0.04)}
    np.testing.assert_allclose(model.direct(cfg, p, Z, L, E), b.beckmann_radiance(Z, L, E, np.full(3, 0.04), 0.4),
                               rtol=1e-12, atol=1e-15)
