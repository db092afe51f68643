"""lookdev.environment.sh: basis, projection, irradiance, rotation (numpy only)."""

import math
import re
from pathlib import Path

import numpy as np
import pytest

from lookdev.environment import latlong, sh

ROOT = Path(__file__).resolve().parents[2]

# Ramamoorthi and Hanrahan 2001, Grace Cathedral radiance coefficients (equations.md §4)
GRACE = np.array([
    [0.78908, 0.43710, 0.54161], [0.39499, 0.34989, 0.60488], [-0.33974, -0.18236, -0.26940],
    [-0.29213, -0.05562, 0.00944], [-0.11141, -0.05090, -0.12231], [-0.26240, -0.22401, -0.47479],
    [-0.15570, -0.09471, -0.14733], [0.56014, 0.21444, 0.13915], [0.21205, -0.05432, -0.30374],
])


def random_dirs(n, seed=0):
    d = np.random.default_rng(seed).normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def image_of(fn, h, w):
    """Evaluate fn(directions (h, w, 3)) -> (h, w, 3) at the texel centres."""
    return fn(latlong.texel_directions(h, w))


def brute_project(img, bands, sub=6):
    """Brute-force projection of the piecewise-constant image: each texel's basis integral by sub x sub
    Gauss-Legendre points in (theta, phi), evaluated with the per-point basis (no separability)."""
    h, w, _ = img.shape
    x, gw = np.polynomial.legendre.leggauss(sub)
    theta = (np.arange(h)[:, None] + (x + 1) / 2) * np.pi / h                 # (h, sub)
    phi = (np.arange(w)[:, None] + (x + 1) / 2) * 2 * np.pi / w - np.pi       # (w, sub)
    wt = np.sin(theta) * gw * np.pi / (2 * h)
    wp = np.broadcast_to(gw * np.pi / w, phi.shape)
    d = latlong.dir_from_uv(phi[None, None, :, :] / (2 * np.pi) + 0.5, theta[:, :, None, None] / np.pi)
    y = sh.basis(d, bands)                                                     # (h, sub, w, sub, k)
    cell = np.einsum("aibjk,ai,bj->abk", y, wt, wp)
    return np.einsum("abk,abc->kc", cell, img.astype(np.float64))


def point_project(img, bands):
    """The naive projection: the basis at texel centres times the exact texel solid angles."""
    h, w, _ = img.shape
    y = sh.basis(latlong.texel_directions(h, w), bands)
    return np.einsum("hwk,hwc,h->kc", y, img.astype(np.float64), latlong.texel_solid_angles(h, w))


def smooth_env(d):
    """A smooth, positive, not band-limited environment."""
    return np.stack([np.exp(1.5 * d[..., 0]), 1.0 + d[..., 1] ** 2, np.exp(-d[..., 2] - 0.5 * d[..., 1])], -1)


# -- basis -------------------------------------------------------------------------------------------------
def test_basis_matches_the_standard_formulas():
    d = random_dirs(50)
    x, y, z = d.T
    b = sh.basis(d, 3)
    expect = np.stack([np.full_like(x, 0.282095), 0.488603 * y, 0.488603 * z, 0.488603 * x, 1.092548 * x * y,
                       1.092548 * y * z, 0.315392 * (3 * z * z - 1), 1.092548 * x * z, 0.546274 * (x * x - y * y)], 1)
    np.testing.assert_allclose(b, expect, atol=2e-6)


def test_basis_constants_are_full_precision():
    assert sh.normalisation(0, 0) == pytest.approx(1.0 / math.sqrt(4.0 * math.pi), rel=1e-15)
    assert sh.normalisation(1, 1) == pytest.approx(math.sqrt(3.0 / (4.0 * math.pi)), rel=1e-15)
    assert 3.0 * sh.normalisation(2, 2) == pytest.approx(math.sqrt(15.0 / (16.0 * math.pi)), rel=1e-15)
    # Y30 = sqrt(7/(16 pi)) (5 z^3 - 3 z) and Y44 = (3/16) sqrt(35/pi) (x^4 - 6 x^2 y^2 + y^4)
    d = random_dirs(20, seed=3)
    x, y, z = d.T
    b = sh.basis(d, 5)
    np.testing.assert_allclose(b[:, sh.index(3, 0)], math.sqrt(7 / (16 * math.pi)) * (5 * z**3 - 3 * z), rtol=1e-13,
                               atol=1e-15)
    y44 = 3 / 16 * math.sqrt(35 / math.pi) * (x**4 - 6 * x * x * y * y + y**4)
    np.testing.assert_allclose(b[:, sh.index(4, 4)], y44, rtol=1e-13, atol=1e-15)


def test_basis_is_orthonormal_for_five_bands():
    h, w = 256, 512
    y = sh.basis(latlong.texel_directions(h, w), 5).reshape(h, w, -1)
    gram = np.einsum("hwk,hwl,h->kl", y, y, latlong.texel_solid_angles(h, w))
    np.testing.assert_allclose(gram, np.eye(25), atol=2e-4)


def test_a_hat():
    assert [sh.a_hat(l) for l in range(5)] == pytest.approx(
        [math.pi, 2 * math.pi / 3, math.pi / 4, 0.0, -math.pi / 24], rel=1e-15, abs=0)


def test_invalid_bands_and_counts():
    with pytest.raises(ValueError):
        sh.basis(np.array([0.0, 0.0, 1.0]), 6)
    with pytest.raises(ValueError):
        sh.irradiance(np.zeros((8, 3)), np.array([0.0, 0.0, 1.0]))
    with pytest.raises(ValueError):
        sh.project(np.zeros((4, 8)), 3)


# -- projection --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("bands", [1, 3, 5])
@pytest.mark.parametrize("h", [4, 32, 512])
def test_constant_environment_has_only_l00(bands, h):
    c = np.array([0.5, 1.0, 2.0])
    coeffs = sh.project(np.broadcast_to(c.astype(np.float32), (h, 2 * h, 3)), bands)
    assert coeffs.shape == (bands * bands, 3) and coeffs.dtype == np.float64
    np.testing.assert_allclose(coeffs[0], c * math.sqrt(4 * math.pi), rtol=1e-13)
    np.testing.assert_allclose(coeffs[1:], 0.0, atol=1e-14)


@pytest.mark.parametrize("h,w", [(4, 8), (9, 16), (16, 32), (33, 64)])
@pytest.mark.parametrize("bands", [3, 5])
def test_projection_equals_brute_force_cell_quadrature(h, w, bands):
    img = image_of(smooth_env, h, w).astype(np.float32)
    sub = 12 if h < 16 else 6       # enough Gauss points for the brute force itself to be exact on wide rows
    np.testing.assert_allclose(sh.project(img, bands), brute_project(img, bands, sub), rtol=1e-12, atol=1e-12)


def test_projection_and_point_sampled_quadrature_agree_to_second_order():
    diffs = []
    for h in (16, 32, 64, 128):
        img = image_of(smooth_env, h, 2 * h)
        diffs.append(np.abs(sh.project(img, 5) - point_project(img, 5)).max())
    assert diffs[-1] < 1e-3
    assert all(3.5 < a / b < 4.5 for a, b in zip(diffs, diffs[1:]))   # O(1/h^2)


def test_projection_converges_to_the_exact_coefficients():
    truth = np.random.default_rng(7).normal(size=(25, 3))
    errors = []
    for h in (32, 64, 128):
        img = image_of(lambda d: sh.eval_radiance(truth, d), h, 2 * h)
        errors.append(np.abs(sh.project(img, 5) - truth).max())
    assert errors[-1] < 2e-3
    assert errors[0] / errors[-1] > 10   # second-order midpoint quadrature: ~16x per two doublings


# -- irradiance --------------------------------------------------------------------------------------------
def brute_irradiance(img, normals):
    h, w, _ = img.shape
    d = latlong.texel_directions(h, w).reshape(-1, 3)
    weight = np.repeat(latlong.texel_solid_angles(h, w), w)
    cos = np.maximum(normals @ d.T, 0.0)
    return (cos * weight) @ img.reshape(-1, 3).astype(np.float64)


def test_grace_cathedral_irradiance():
    n = np.array([0.3, -0.5, 0.8])
    e = sh.irradiance(GRACE, n / np.linalg.norm(n))
    np.testing.assert_allclose(e, [0.295998, 0.149978, 0.145360], atol=1e-5)


def test_irradiance_of_a_band_limited_environment_matches_hemisphere_integration():
    # radiance with bands l <= 2 only: 3-band SH irradiance is then exact up to the quadrature error
    rng = np.random.default_rng(2)
    truth = np.zeros((9, 3))
    truth[0] = 3.0
    truth[1:] = 0.3 * rng.normal(size=(8, 3))
    img = image_of(lambda d: sh.eval_radiance(truth, d), 64, 128)
    normals = random_dirs(40, seed=5)
    ref = brute_irradiance(img, normals)
    np.testing.assert_allclose(sh.irradiance(sh.project(img, 3), normals), ref, rtol=3e-3)


def test_five_bands_capture_band_four_irradiance():
    rng = np.random.default_rng(4)
    truth = 0.3 * rng.normal(size=(25, 3))
    truth[0] = 4.0
    img = image_of(lambda d: sh.eval_radiance(truth, d), 64, 128)
    normals = random_dirs(40, seed=6)
    ref = brute_irradiance(img, normals)
    err5 = np.abs(sh.irradiance(sh.project(img, 5), normals) - ref).max()
    err3 = np.abs(sh.irradiance(sh.project(img, 3), normals) - ref).max()
    assert err5 < 0.01 * np.abs(ref).max()
    assert err5 < 0.2 * err3


def test_irradiance_of_a_smooth_environment():
    img = image_of(smooth_env, 64, 128)
    normals = random_dirs(40, seed=8)
    ref = brute_irradiance(img, normals)
    np.testing.assert_allclose(sh.irradiance(sh.project(img, 5), normals), ref, rtol=5e-3)


def test_irradiance_bands_sum_to_irradiance_and_prescaled():
    coeffs = np.random.default_rng(9).normal(size=(25, 3))
    n = random_dirs(30).reshape(5, 6, 3)
    bands = sh.irradiance_bands(coeffs, n)
    assert bands.shape == (5, 5, 6, 3)
    np.testing.assert_allclose(bands.sum(axis=0), sh.irradiance(coeffs, n), atol=1e-12)
    np.testing.assert_allclose(bands[3], 0.0, atol=0)
    pre = sh.prescaled(coeffs)
    assert pre.dtype == np.float32 and pre.shape == (25, 3) and pre.flags.c_contiguous
    np.testing.assert_allclose(sh.basis(n, 5) @ pre.astype(np.float64), sh.irradiance(coeffs, n), rtol=1e-5, atol=1e-6)


def test_min_irradiance():
    const = sh.project(np.ones((32, 64, 3), np.float32))
    np.testing.assert_allclose(sh.min_irradiance(const), np.pi, rtol=1e-12)
    sun = np.zeros((64, 128, 3), np.float32)
    sun[10, 40] = 5e4                      # a tiny bright sun rings the 3-band reconstruction below zero
    assert np.all(sh.min_irradiance(sh.project(sun)) < 0.0)


# -- rotation ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("columns", [1, 16, 45, 100])
def test_rotating_coefficients_equals_projecting_the_rotated_image(columns):
    h, w = 64, 128
    img = image_of(smooth_env, h, w)
    degrees = 360.0 * columns / w
    rotated = np.roll(img, -columns, axis=1)        # L'(d) = L(R_y(-r) d): a shift of phi by r
    np.testing.assert_allclose(sh.rotate_y(sh.project(img, 5), degrees), sh.project(rotated, 5), atol=1e-11)


def test_rotation_by_any_angle_matches_the_rotated_function():
    coeffs = np.random.default_rng(11).normal(size=(25, 3))
    d = random_dirs(100, seed=12)
    for degrees in (-130.0, 37.0, 90.0, 271.5):
        lhs = sh.eval_radiance(sh.rotate_y(coeffs, degrees), d)
        rhs = sh.eval_radiance(coeffs, d @ latlong.rotation_y(-degrees).T)
        np.testing.assert_allclose(lhs, rhs, atol=1e-12)


def test_rotation_of_a_projected_image_at_an_arbitrary_angle():
    h, w = 128, 256
    degrees = 37.0
    r_inv = latlong.rotation_y(-degrees)
    img = image_of(smooth_env, h, w)
    rotated = image_of(lambda d: smooth_env(d @ r_inv.T), h, w)
    np.testing.assert_allclose(sh.rotate_y(sh.project(img, 5), degrees), sh.project(rotated, 5), atol=2e-3)


def test_rotation_sign_and_group_properties():
    c = np.zeros((9, 3))
    c[sh.index(1, 0)] = 1.0                          # a lobe towards +Z ...
    turned = sh.rotate_y(c, 90.0)
    np.testing.assert_allclose(turned[sh.index(1, 1)], 1.0, atol=1e-13)   # ... turns to +X
    np.testing.assert_allclose(np.delete(turned, sh.index(1, 1), axis=0), 0.0, atol=1e-13)
    coeffs = np.random.default_rng(13).normal(size=(25, 3))
    np.testing.assert_allclose(sh.rotate_y(coeffs, 360.0), coeffs, atol=1e-12)
    np.testing.assert_allclose(sh.rotate_y(sh.rotate_y(coeffs, 25.0), 50.0), sh.rotate_y(coeffs, 75.0), atol=1e-12)
    for l in range(5):
        sl = slice(l * l, (l + 1) ** 2)
        np.testing.assert_allclose(np.linalg.norm(sh.rotate_y(coeffs, 33.0)[sl], axis=0),
                                   np.linalg.norm(coeffs[sl], axis=0), rtol=1e-12)


# -- GLSL twin ---------------------------------------------------------------------------------------------
def test_glsl_normalisation_literals_match():
    text = (ROOT / "shaders" / "environment/sh.glsl").read_text(encoding="utf-8")
    found = {(int(l), int(m)): float(v) for l, m, v in re.findall(r"const float SH_N_(\d)_(\d) = ([0-9.e+-]+);", text)}
    assert set(found) == {(l, m) for l in range(5) for m in range(l + 1)}
    for (l, m), value in found.items():
        assert value == pytest.approx(sh.normalisation(l, m), rel=1e-15)
    assert "uniform vec3 u_sh[SH_COEFFS];" in text
    for l in range(1, 5):
        assert f"#if SH_BANDS > {l}" in text
