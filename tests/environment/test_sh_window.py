"""SH deringing window (Sloan 2017): the band weights, a sun's ringing removed, the blur it costs, `lookdev sh
--window` and its bad input."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lookdev.environment import latlong, sh
from lookdev.environment.image import LUMINANCE
from lookdev.io.images import write_exr_atomic
from lookdev.environment.sh_quality import quality
from lookdev.environment.sh_window import auto_width, band_weights, windowed

ROOT = Path(__file__).resolve().parents[2]


def sun_environment() -> np.ndarray:
    """A dim sky and a small, very bright sun 30 degrees above the horizon: 3-band SH ring negative below it."""
    h, w = 64, 128
    rad = np.full((h, w, 3), 0.05, np.float32)
    rad[21, 40:42] = 1.0e3
    return rad


def test_band_weights_are_the_sinc4_window():
    # w_l = (sin(pi l / W) / (pi l / W))^4, by hand: W = 4, l = 1: (sin(pi/4) / (pi/4))^4 = 0.657023...
    w = band_weights(5, 4.0)
    assert w[0] == 1.0
    assert w[1] == pytest.approx((math.sqrt(0.5) / (math.pi / 4)) ** 4, rel=1e-12)
    assert w[1] == pytest.approx(0.657023, abs=1e-6)
    assert w[2] == pytest.approx((1.0 / (math.pi / 2)) ** 4, rel=1e-12)
    assert w[4] == 0.0                                    # l >= W
    assert (band_weights(5, math.inf) == 1.0).all()
    assert (np.diff(band_weights(5, 7.0)) < 0).all()     # monotone: higher bands damped more


def test_window_removes_the_negative_irradiance_of_a_sun_at_a_small_error_cost():
    rad = sun_environment()
    coeffs = sh.project(rad, 3)
    normals = latlong.texel_directions(128, 256).reshape(-1, 3)
    raw = sh.irradiance(coeffs, normals) @ LUMINANCE
    assert raw.min() < 0.0                                # the unwindowed reconstruction rings negative
    width = auto_width(coeffs)
    assert 3.0 <= width < 64.0
    fixed = sh.irradiance(windowed(coeffs, width), normals) @ LUMINANCE
    assert fixed.min() >= -1e-3 * raw.max()               # no negative irradiance (bisection tolerance)
    q_raw, q_win = quality(rad, coeffs), quality(rad, windowed(coeffs, width))
    assert q_win.min_luminance > q_raw.min_luminance
    # it is the widest window that derings: a slightly weaker one still rings
    assert (sh.irradiance(windowed(coeffs, 1.1 * width), normals) @ LUMINANCE).min() < 0.0
    # the cost: the window blurs, so the error against the exact irradiance grows (8.32% -> 8.37% here)
    assert q_raw.rms_rel < q_win.rms_rel < q_raw.rms_rel + 0.01
    # the DC band (the mean irradiance) is untouched
    assert np.array_equal(windowed(coeffs, width)[0], coeffs[0])


def test_window_commutes_with_rotation():
    coeffs = sh.project(sun_environment(), 4)
    a = windowed(sh.rotate_y(coeffs, 70.0), 6.0)
    b = sh.rotate_y(windowed(coeffs, 6.0), 70.0)
    assert np.allclose(a, b, atol=1e-9)


def lookdev(*args):
    return subprocess.run([sys.executable, "-m", "lookdev", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=300)


@pytest.fixture(scope="module")
def sun_exr(tmp_path_factory):
    path = tmp_path_factory.mktemp("env") / "sun.exr"
    write_exr_atomic(path, sun_environment())
    return path


def test_sh_window_command(sun_exr):
    result = lookdev("sh", str(sun_exr), "--window", "auto", "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["irradiance"]["min_luminance"] < 0.0
    assert data["window"]["min_luminance"] >= 0.0
    assert data["window"]["rms_rel"] > data["irradiance"]["rms_rel"]
    text = lookdev("sh", str(sun_exr), "--window", "4").stdout
    assert "width 4 bands, band weights 1.0000, 0.6570, 0.1643" in text


@pytest.mark.parametrize("value, message", [
    ("0.5", "--window 0.5 is out of range"),
    ("nan", "out of range"),
    ("wide", "--window expects auto, none or a width"),
])
def test_sh_window_bad_input(sun_exr, value, message):
    result = lookdev("sh", str(sun_exr), "--window", value)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert message in result.stderr, result.stderr


def test_renderer_applies_the_window_as_a_value(gl_ctx):
    """diffuse_ibl = sh with sh_window = W: the GPU's Lambert diffuse is (rho / pi) E of the windowed, rotated
    coefficients (the numpy twin), and changing W compiles nothing."""
    from lookdev.environment.image import Environment
    from lookdev.reference.ibl_measure import render, shading_points, sphere_renderer, sphere_scene

    size = (48, 48)
    env = Environment.from_array(sun_environment(), "sun")
    r = sphere_renderer(env, gl_ctx, subdivisions=4)
    base = {"specular_scale": 0.0, "env_rotation": 30.0}
    plain = render(r, sphere_scene("bp-lambert", {**base, "sh_window": 0.0}), size)
    compiled = r.programs.compile_count
    scene = sphere_scene("bp-lambert", {**base, "sh_window": 4.0})
    img = render(r, scene, size)
    assert r.programs.compile_count == compiled
    points = shading_points(r, scene, size)
    coeffs = sh.rotate_y(windowed(env.sh_coefficients(3), 4.0), 30.0)
    rho = np.array(sphere_scene("bp-lambert", {}).params["base_color"])
    expect = rho / np.pi * np.maximum(sh.irradiance(coeffs, points.normals), 0.0)
    gpu = img[points.mask]
    assert np.abs(gpu - expect).max() <= 2e-3 * expect.max()
    assert np.abs(plain[points.mask] - expect).max() > 0.05 * expect.max()   # the window did change the image
