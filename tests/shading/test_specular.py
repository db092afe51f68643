"""Eq 1 physically based Blinn-Phong (lookdev/shading/specular.py) and the single-layer assembly of
lookdev/shading/model.py: numpy only, float64. Values from equations.md (the project's math reference, shared/docs/) section 1 and section 7.
"""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest
from scipy import integrate

from lookdev import SHADER_DIR
from lookdev.registry import constants
from lookdev.registry.config import CONFIGS, ShaderConfig
from lookdev.shading import model
from lookdev.shading import specular as sp
from lookdev.shading.directions import direction, direction_grid
from lookdev.registry.parameters import BY_NAME as PARAMS

EXACT = ShaderConfig(normalization="exact")
LINEAR = ShaderConfig(normalization="linear")
Z = np.array([0.0, 0.0, 1.0])


def _spec(cfg, L, E, f0=0.04, s=64.0, N=Z):
    L, E = np.atleast_2d(L), np.atleast_2d(E)
    return sp.specular_radiance(cfg, np.broadcast_to(N, L.shape), L, E, np.full(3, f0), s)


# -- normalisation ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("s", [0.0, 1.0, 5.0, 10.0, 100.0, 1000.0])
def test_exact_normalisation_integrates_the_lobe_to_one(s):
    # K(s) * int (n.h)^s dw_i with w_o = n: n.h = cos(theta/2); independent adaptive quadrature in theta
    lobe = lambda t: np.cos(0.5 * t) ** s * np.sin(t) * 2.0 * np.pi
    integral, _ = integrate.quad(lobe, 0.0, 0.5 * np.pi, epsabs=0.0, epsrel=1e-12, limit=200)
    assert sp.bp_norm_exact(s) * integral == pytest.approx(1.0, rel=1e-9)


K_TABLE = {  # equations.md section 1: s -> (exact K, linear)
    0: (0.1592, 0.0857), 1: (0.1846, 0.1254), 5: (0.3055, 0.2844), 10: (0.4850, 0.4831),
    30: (1.2733, 1.2780), 100: (4.0585, 4.0600), 1000: (39.868, 39.829),
}


@pytest.mark.parametrize("s", sorted(K_TABLE))
def test_normalisation_table_of_equations_md(s):
    exact, linear = K_TABLE[s]
    assert sp.bp_norm_exact(s) == pytest.approx(exact, abs=6e-5 * max(1.0, exact))
    assert sp.bp_norm_linear(s) == pytest.approx(linear, abs=6e-5 * max(1.0, linear))
    assert sp.bp_norm(EXACT, s) == sp.bp_norm_exact(s) and sp.bp_norm(LINEAR, s) == sp.bp_norm_linear(s)


def test_normalisation_is_finite_at_the_ends_of_the_range():
    assert sp.bp_norm_exact(0.0) == pytest.approx(1.0 / (2.0 * np.pi), rel=1e-15)
    # large s: (s + 2)/(8 pi), the Blinn NDF normalisation (s+2)/(2 pi) times 1/4 (equations.md section 1)
    assert sp.bp_norm_exact(1e5) == pytest.approx((1e5 + 2.0) / (8.0 * np.pi), rel=1e-15)


# -- building blocks ----------------------------------------------------------------------------------------------
def test_power_guards_zero_shininess_and_negative_cosines():
    nh = np.array([-0.5, 0.0, 1e-40, 0.3, 1.0])
    assert np.array_equal(sp.bp_power(nh, 0.0), np.ones(5))
    np.testing.assert_allclose(sp.bp_power(np.array([0.3, 0.99]), 7.5), np.array([0.3, 0.99]) ** 7.5, rtol=1e-13)
    huge = sp.bp_power(np.array([-1.0, 0.5, 0.99, 1.0]), 1e5)
    assert np.all(np.isfinite(huge)) and huge[0] == 0.0 and huge[1] == 0.0 and huge[3] == 1.0
    assert huge[2] == pytest.approx(0.99 ** 1e5, rel=1e-9)


def test_schlick_endpoints_and_clamp():
    f0 = np.array([0.04, 0.5, 1.0])
    np.testing.assert_allclose(sp.schlick(f0, np.array([1.0]))[0], f0, rtol=0, atol=1e-16)
    np.testing.assert_allclose(sp.schlick(f0, np.array([0.0, -0.3])), np.ones((2, 3)), rtol=0, atol=1e-16)
    np.testing.assert_allclose(sp.schlick(f0, np.array([1.7]))[0], f0, atol=1e-16)
    assert sp.schlick(np.array([0.04] * 3), np.array([0.5]))[0, 0] == pytest.approx(0.04 + 0.96 / 32, rel=1e-14)


def test_half_vector_is_guarded_for_opposite_directions():
    L = np.array([[1.0, 0.0, 0.0], [0.6, 0.0, 0.8]])
    E = np.array([[-1.0, 0.0, 0.0], [-0.6, 0.0, 0.8]])
    h = sp.half_vector(np.broadcast_to(Z, L.shape), L, E)
    np.testing.assert_array_equal(h[0], Z)
    np.testing.assert_allclose(h[1], Z, atol=1e-15)


# -- Eq 1 ---------------------------------------------------------------------------------------------------------
def test_specular_matches_eq1_written_out():
    L = direction(0.6, 0.3)[None]
    E = direction(0.8, 2.0)[None]
    h = (L + E) / np.linalg.norm(L + E)
    nh, lh, nl, ne = h[0, 2], float(np.sum(L * h)), L[0, 2], E[0, 2]
    for cfg, k in ((EXACT, (20 + 2) / (4 * np.pi * (2 - 2 ** -10))), (LINEAR, 0.0397436 * 20 + 0.0856832)):
        want = k * (0.04 + 0.96 * (1 - lh) ** 5) * nh ** 20 * nl / max(nl, ne)
        assert _spec(cfg, L, E, s=20.0)[0, 0] == pytest.approx(want, rel=1e-13)


def test_specular_is_reciprocal():
    d = direction_grid(9, 12, include_grazing=False)
    L, E = d[:, 0], d[:, 1]
    keep = (L[:, 2] > 1e-3) & (E[:, 2] > 1e-3)
    L, E = L[keep], E[keep]
    for cfg in (EXACT, LINEAR):
        for s in (0.0, 8.0, 500.0):
            a = _spec(cfg, L, E, s=s) / L[:, 2:3]
            b = _spec(cfg, E, L, s=s) / E[:, 2:3]
            with np.errstate(under="ignore"):
                np.testing.assert_allclose(a, b, rtol=1e-12, atol=0)


def test_back_facing_policy():
    L = direction(0.7, 0.0)[None]
    # N.L <= 0 gives exactly zero, whatever E
    assert np.all(_spec(EXACT, direction(-0.2, 0.0)[None], direction(0.9, 1.0)[None]) == 0.0)
    assert np.all(_spec(EXACT, direction(0.0, 0.0)[None], direction(0.9, 1.0)[None]) == 0.0)
    # N.E < 0 is clamped to EPS (not zeroed): K F (n.h)^s N.L / max(N.L, EPS) from the actual H
    E = direction(-0.05, np.pi)[None]
    h = (L + E) / np.linalg.norm(L + E)
    want = sp.bp_norm_exact(16.0) * (0.04 + 0.96 * (1 - np.sum(L * h)) ** 5) * h[0, 2] ** 16 * 0.7 / 0.7
    got = _spec(EXACT, L, E, s=16.0)[0, 0]
    assert got > 0.0 and got == pytest.approx(want, rel=1e-12)
    # continuity across the horizon of the eye
    at0 = _spec(EXACT, L, direction(0.0, np.pi)[None], s=16.0)
    just_above = _spec(EXACT, L, direction(1e-9, np.pi)[None], s=16.0)
    np.testing.assert_allclose(at0, just_above, rtol=1e-6)


def test_denominator_is_floored_when_both_directions_graze():
    L = direction(1e-9, 0.0)[None]
    E = direction(1e-9, np.pi / 2)[None]
    value = _spec(EXACT, L, E, s=0.0)
    assert np.all(np.isfinite(value)) and np.all(value <= sp.bp_norm_exact(0.0) * 1e-9 / sp.EPS * 1.0001)


# -- single-layer assembly (model.direct) --------------------------------------------------------------------------
def _params(cfg, **values):
    p = {name: np.asarray(PARAMS[name].default, dtype=np.float64) for name in cfg.used_params()}
    p.update({k: np.asarray(v, dtype=np.float64) for k, v in values.items()})
    return p


def test_single_layer_assembly_is_eq1():
    cfg = CONFIGS["bp-lambert"][0]
    L, E = direction(0.5, 0.0)[None], direction(0.9, 2.5)[None]
    p = _params(cfg, base_color=(0.8, 0.5, 0.2), f0=(0.04, 0.1, 0.9), shininess=30.0, specular_scale=0.7)
    got = model.direct(cfg, p, Z, L, E)
    f0 = np.array([0.04, 0.1, 0.9])
    h = (L[0] + E[0]) / np.linalg.norm(L[0] + E[0])
    fresnel = f0 + (1 - f0) * (1 - np.dot(L[0], h)) ** 5
    specular = sp.bp_norm_exact(30.0) * fresnel * h[2] ** 30 * 0.5 / 0.9
    want = (1 - 0.7 * f0) * np.array([0.8, 0.5, 0.2]) / np.pi * 0.5 + 0.7 * specular
    np.testing.assert_allclose(got[0], want, rtol=1e-13)


def test_compiled_out_specular_equals_zero_scale():
    d = direction_grid(5, 6)
    L, E = d[:, 0], d[:, 1]
    for name in ("bp-lambert", "bp-oren-nayar", "bp-eon"):
        cfg = CONFIGS[name][0]
        off = replace(cfg, has_specular=False)
        p_off = _params(off)
        for values in (dict(specular_scale=0.0), dict(specular_scale=0.0, f0=(0.5, 0.2, 1.0))):
            p = _params(cfg, **values)
            assert cfg.specialise(has_env=True, light_count=1, params={k: v.tolist() for k, v in p.items()}) \
                .has_specular is False
            np.testing.assert_allclose(model.direct(cfg, p, Z, L, E), model.direct(off, p_off, Z, L, E),
                                       rtol=1e-14, atol=0)


def test_debug_views_split_diffuse_and_specular():
    d = direction_grid(4, 4)
    L, E = d[:, 0], d[:, 1]
    for name in ("bp-lambert", "layered-bp-lambert"):
        cfg = CONFIGS[name][0]
        p = _params(cfg)
        parts = [model.direct(replace(cfg, debug_view=v), p, Z, L, E) for v in ("diffuse", "specular", "none")]
        np.testing.assert_allclose(parts[0] + parts[1], parts[2], rtol=1e-14)
        assert parts[1].max() > 0.0 and parts[0].max() > 0.0
        lit = L[:, 2] > 0.0
        # the diffuse view is colourless here (grey albedo) and the specular view is the Eq 1 lobe alone
        np.testing.assert_allclose(parts[0][lit, 0], parts[0][lit, 2], rtol=1e-14)


def test_twin_refuses_parameters_the_program_does_not_declare():
    cfg = CONFIGS["layered-bp-lambert"][0]
    with pytest.raises(Exception, match="f0"):
        model.param(cfg, {}, "f0")


# -- stiff cases (equations.md section 7) ---------------------------------------------------------------------------
STIFF = dict(shininess=(0.0, 1e5), f0=((0.0, 0.0, 0.0), (1.0, 1.0, 1.0)), specular_scale=(0.0, 1.0),
             sigma=(0.0, 10.0), base_color=((0.0, 0.0, 0.0), (1.0, 1.0, 1.0)))


def _stiff_dirs():
    cosines = np.array([1.0, 0.5, 1e-6, 0.0, -1e-6, -0.5, -1.0])
    cl, ce, ph = np.meshgrid(cosines, cosines, [0.0, np.pi / 2, np.pi], indexing="ij")
    return direction(cl, 0.0 * ph).reshape(-1, 3), direction(ce, ph).reshape(-1, 3)


@pytest.mark.parametrize("name", [n for n in CONFIGS if not CONFIGS[n][0].layered])
def test_single_layer_stiff_sweep_is_finite_and_non_negative(name):
    cfg = CONFIGS[name][0]
    L, E = _stiff_dirs()
    normals = [Z, 3.0 * Z, np.array([0.0, 1e-3, 2e-3])]      # unnormalised normals
    bands = lambda n: np.full((3, len(n), 3), 0.4)
    env = lambda R, s: np.full(R.shape, 2.0)
    for key, values in STIFF.items():
        for value in values:
            for variant in (cfg, replace(cfg, normalization="linear")):
                if key not in variant.used_params():
                    continue
                p = _params(variant, **{key: value})
                for N in normals:
                    out = model.direct(variant, p, N, L, E)
                    ibl = model.ibl(variant, p, np.broadcast_to(N, E.shape), E, bands, env)
                    assert np.all(np.isfinite(out)) and np.all(out >= 0.0), (key, value)
                    assert np.all(np.isfinite(ibl)) and np.all(ibl >= 0.0), (key, value)


def test_glsl_constants_match_numpy():
    text = (SHADER_DIR / "material" / "specular.glsl").read_text()
    consts = dict(re.findall(r"const float (BP_\w+) = ([-+0-9.eE]+|LOOKDEV_\w+);", text))
    assert consts["BP_EPS"] == "LOOKDEV_EPS" and sp.EPS == constants.EPS    # shared: lookdev/registry/constants.py
    assert float(consts["BP_TINY"]) == sp.TINY
    assert float(consts["BP_H_MIN_LENGTH"]) == sp.H_MIN_LENGTH
    assert "0.0397436 * s + 0.0856832" in text
