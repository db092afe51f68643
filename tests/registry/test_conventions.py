"""docs/conventions.md, checked: the latlong mapping, the rotation sign, and the axis-coloured environment."""

import numpy as np
import pytest

from lookdev.environment import latlong, sh
from lookdev.environment.image import AXIS_COLOURS, Environment

AXES = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0), "+z": (0, 0, 1), "-z": (0, 0, -1)}


def nearest_texel(img, d):
    h, w = img.shape[:2]
    u, v = latlong.uv_from_dir(np.asarray(d, dtype=np.float64))
    return img[min(int(v * h), h - 1), min(int(u * w), w - 1)]


def test_mapping_landmarks():
    np.testing.assert_allclose(latlong.dir_from_uv(0.5, 0.5), [0, 0, -1], atol=1e-15)    # image centre: -Z
    np.testing.assert_allclose(latlong.dir_from_uv(0.75, 0.5), [1, 0, 0], atol=1e-15)    # +X
    np.testing.assert_allclose(latlong.dir_from_uv(0.25, 0.5), [-1, 0, 0], atol=1e-15)   # -X
    np.testing.assert_allclose(latlong.dir_from_uv(0.0, 0.5), [0, 0, 1], atol=1e-15)     # left edge: +Z
    np.testing.assert_allclose(latlong.dir_from_uv(0.3, 0.0), [0, 1, 0], atol=1e-15)     # top row: +Y


def test_uv_round_trip_and_range():
    rng = np.random.default_rng(0)
    u, v = rng.random(1000), rng.uniform(0.001, 0.999, 1000)
    u2, v2 = latlong.uv_from_dir(latlong.dir_from_uv(u, v) * 3.0)     # length does not matter
    np.testing.assert_allclose(u2, u, atol=1e-12)
    np.testing.assert_allclose(v2, v, atol=1e-12)
    uu, vv = latlong.uv_from_dir(np.array([[0, 1, 0], [0, -1, 0], [0, 0, 1.0], [-1e-300, 1e-300, 1.0]]))
    assert np.all((uu >= 0) & (uu < 1)) and np.allclose(vv, [0, 1, 0.5, 0.5])


def test_texel_grid():
    d = latlong.texel_directions(4, 8)
    assert d.shape == (4, 8, 3) and d.dtype == np.float64
    np.testing.assert_allclose(np.linalg.norm(d, axis=-1), 1.0)
    assert np.all(d[0, :, 1] > 0.9) and np.all(d[-1, :, 1] < -0.9)
    for h, w in [(4, 8), (7, 10), (512, 1024)]:
        omega = latlong.texel_solid_angles(h, w)
        assert omega.shape == (h,)
        assert omega.sum() * w == pytest.approx(4 * np.pi, rel=1e-14)


def test_rotation_sign():
    r = latlong.rotation_y(90.0)
    np.testing.assert_allclose(r @ [0, 0, 1], [1, 0, 0], atol=1e-15)     # +Z -> +X
    np.testing.assert_allclose(r @ [1, 0, 0], [0, 0, -1], atol=1e-15)    # +X -> -Z: counter-clockwise from above
    np.testing.assert_allclose(latlong.rotation_y(30) @ latlong.rotation_y(-30), np.eye(3), atol=1e-15)
    # rotating about +Y moves a latlong image along u: R_y(a) d(phi) = d(phi - a)
    d = latlong.dir_from_uv(0.6, 0.3)
    u, _ = latlong.uv_from_dir(latlong.rotation_y(36.0) @ d)
    assert u == pytest.approx(0.5, abs=1e-12)


def test_bilinear_sampling_wraps_in_u_and_clamps_in_v():
    h, w = 4, 8
    img = np.arange(h * w * 3, dtype=np.float64).reshape(h, w, 3)
    # at u = 0 (the seam) the lookup averages the first and last columns of the row
    j = 1
    v = (j + 0.5) / h
    d = latlong.dir_from_uv(0.0, v)
    np.testing.assert_allclose(latlong.sample_bilinear(img, d), (img[j, 0] + img[j, -1]) / 2, atol=1e-9)
    # above the first row's centres the lookup clamps to the top row
    top = latlong.sample_bilinear(img, latlong.dir_from_uv((3 + 0.5) / w, 0.1 / h))
    np.testing.assert_allclose(top, img[0, 3], atol=1e-9)
    # texel centres return the texel
    dirs = latlong.texel_directions(h, w)
    np.testing.assert_allclose(latlong.sample_bilinear(img, dirs), img, atol=1e-9)
    np.testing.assert_allclose(latlong.sample_bilinear(img[..., 0], dirs), img[..., 0], atol=1e-9)


@pytest.mark.parametrize("h,w", [(64, 128), (32, 64)])
def test_synthetic_axes_colours(h, w):
    env = Environment.synthetic_axes(h, w)
    img = env.radiance
    assert img.shape == (h, w, 3) and img.dtype == np.float32
    colours = {tuple(c) for c in AXIS_COLOURS.values()}
    assert len(colours) == 6                                     # each axis has its own colour
    for name, axis in AXES.items():
        np.testing.assert_array_equal(nearest_texel(img, axis), AXIS_COLOURS[name], err_msg=name)
    np.testing.assert_array_equal(img[0], np.broadcast_to(AXIS_COLOURS["+y"], (w, 3)))        # top row: +Y
    np.testing.assert_array_equal(img[h // 2, w // 2], AXIS_COLOURS["-z"])                    # centre: -Z
    np.testing.assert_array_equal(img[h // 2, int(0.75 * w)], AXIS_COLOURS["+x"])             # u = 0.75: +X
    np.testing.assert_array_equal(img[h // 2, int(0.25 * w)], AXIS_COLOURS["-x"])
    np.testing.assert_array_equal(img[h // 2, 0], AXIS_COLOURS["+z"])                         # edges: +Z


def test_synthetic_axes_sh_linear_band():
    c = sh.project(Environment.synthetic_axes(64, 128).radiance, 3)
    red, green, blue = 0, 1, 2
    x, y, z = sh.index(1, 1), sh.index(1, -1), sh.index(1, 0)
    assert c[x, red] > 0.1 and c[x, red] > 3 * abs(c[y, red])      # red faces +X (and dimly -Y, -Z)
    assert c[y, green] > 0.1                                         # green faces +Y
    assert c[z, blue] > 0.1                                          # blue faces +Z
    assert c[x, green] < 0 and c[x, blue] < 0                        # -X is dim cyan


def test_environment_rotation_sign_on_the_synthetic_environment():
    h, w = 64, 128
    img = Environment.synthetic_axes(h, w).radiance
    # rotate by +90 degrees: L'(d) = L(R_y(-90) d); the +Z (blue) face turns to +X
    rotated = np.roll(img, -w // 4, axis=1)
    np.testing.assert_array_equal(nearest_texel(rotated, (1, 0, 0)), AXIS_COLOURS["+z"])
    via_sampling = latlong.sample_bilinear(img, np.array([1.0, 0.0, 0.0]) @ latlong.rotation_y(-90.0).T)
    np.testing.assert_allclose(via_sampling, AXIS_COLOURS["+z"], atol=1e-6)
    c = sh.project(img, 3)
    np.testing.assert_allclose(sh.rotate_y(c, 90.0), sh.project(rotated, 3), atol=1e-12)
