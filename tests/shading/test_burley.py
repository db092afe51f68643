"""Burley's diffuse (Burley 2012, "Physically-Based Shading at Disney", section 5.3) against oracles written here
from the paper: the half-vector form of f_d, its closed forms at roughness 0 and at normal incidence, and its
directional albedo by scipy quadrature. GPU against numpy: tests/registry/test_registry.py (the registry's loops)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate

from lookdev.registry.config import parse_config
from lookdev.shading import burley as b
from lookdev.shading import model

Z = np.array([0.0, 0.0, 1.0])


def _oracle(N, L, E, rho, r):
    """f_d N.L straight from the paper: H = normalize(L + E), cos theta_d = L.H (front-facing unit inputs)."""
    H = L + E
    H /= np.linalg.norm(H, axis=-1, keepdims=True)
    cd = np.sum(L * H, -1)
    fd90 = 0.5 + 2.0 * r * cd * cd
    nl, ne = np.sum(N * L, -1), np.sum(N * E, -1)
    f = (1 + (fd90 - 1) * (1 - nl) ** 5) * (1 + (fd90 - 1) * (1 - ne) ** 5) / np.pi
    return np.asarray(rho)[None, :] * (f * nl)[:, None]


def _hemisphere(rng, n):
    v = rng.normal(size=(n, 3))
    v[:, 2] = np.abs(v[:, 2]) + 1e-3
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@pytest.mark.parametrize("r", [0.0, 0.3, 1.0])
def test_matches_the_half_vector_form(r):
    rng = np.random.default_rng(3)
    L, E = _hemisphere(rng, 500), _hemisphere(rng, 500)
    rho = np.array([0.2, 0.5, 0.9])
    np.testing.assert_allclose(b.burley(Z, L, E, rho, r), _oracle(Z, L, E, rho, r), rtol=1e-12, atol=1e-15)


def test_roughness_zero_and_normal_incidence_closed_forms():
    rng = np.random.default_rng(4)
    L, E = _hemisphere(rng, 300), _hemisphere(rng, 300)
    nl, ne = L[:, 2], E[:, 2]
    want = (1 - 0.5 * (1 - nl) ** 5) * (1 - 0.5 * (1 - ne) ** 5) * nl / np.pi   # F_D90 = 0.5 whatever theta_d
    np.testing.assert_allclose(b.burley(Z, L, E, 1.0, 0.0)[:, 0], want, rtol=1e-12)
    for r in (0.0, 0.5, 1.0):                                                    # L = E = N: both factors are 1
        assert b.burley(Z, Z, Z, [0.7, 0.7, 0.7], r)[0, 0] == pytest.approx(0.7 / np.pi, rel=1e-14)


def test_reciprocal_and_zero_below_the_horizon():
    rng = np.random.default_rng(5)
    L, E = _hemisphere(rng, 400), _hemisphere(rng, 400)
    fwd = b.burley(Z, L, E, 1.0, 0.7)[:, 0] / L[:, 2]
    rev = b.burley(Z, E, L, 1.0, 0.7)[:, 0] / E[:, 2]
    np.testing.assert_allclose(fwd, rev, rtol=1e-12)
    below = L * [1, 1, -1]
    assert np.all(b.burley(Z, below, E, 1.0, 0.7) == 0.0)


def _albedo_quad(mu, r):
    """(1/pi) int f_d/rho N.L dL by scipy's adaptive quadrature over (theta_l, phi)."""
    E = np.array([np.sqrt(1 - mu * mu), 0.0, mu])

    def f(phi, theta):
        L = np.array([[np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)]])
        return _oracle(Z[None, :], L, E[None, :], [1.0, 1.0, 1.0], r)[0, 0] * np.sin(theta)

    return integrate.dblquad(f, 0.0, 0.5 * np.pi, 0.0, 2.0 * np.pi, epsabs=1e-9, epsrel=1e-9)[0]


@pytest.mark.parametrize("mu, r", [(1.0, 0.0), (0.5, 0.0), (0.05, 0.0), (1.0, 1.0), (0.5, 0.5), (0.2, 1.0),
                                   (0.03125, 0.25), (0.7, 0.8)])
def test_albedo_table_against_quadrature(mu, r):
    got = b.burley_albedo([mu], 1.0, r)[0, 0]
    assert got == pytest.approx(_albedo_quad(mu, r), abs=3e-3)
    if r == 0.0:                                                          # separable: (41/42)(1 - (1 - mu)^5 / 2)
        assert got == pytest.approx(41 / 42 * (1 - 0.5 * (1 - mu) ** 5), abs=3e-3)


def test_albedo_at_texel_centres_is_the_quadrature_exactly():
    """On the table's own nodes the lookup is the float32 table value: its quadrature against scipy's."""
    for mu, r in ((0.5, 0.5), (1.0, 1.0), (0.25, 0.75)):
        assert b.burley_albedo([mu], 1.0, r)[0, 0] == pytest.approx(_albedo_quad(mu, r), abs=2e-6)


def test_through_the_material_dispatch_with_its_own_parameter():
    cfg = parse_config("bp-lambert:diffuse=burley").specialise(has_env=True, light_count=1, params={})
    assert "diffuse_roughness" in cfg.used_params() and "sigma" not in cfg.used_params()
    assert not cfg.applies("sh_diffuse") and not cfg.applies("roughness_source")
    rng = np.random.default_rng(6)
    L, E = _hemisphere(rng, 50), _hemisphere(rng, 50)
    p = {"base_color": (0.5, 0.5, 0.5), "diffuse_roughness": 0.9, "specular_scale": 0.0}
    cfg = cfg.specialise(has_env=True, light_count=1, params=p)
    np.testing.assert_allclose(model.direct(cfg, p, Z, L, E), _oracle(Z, L, E, [0.5] * 3, 0.9), rtol=1e-12)
