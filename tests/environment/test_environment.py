"""lookdev.environment.image: real HDR files, the bad-texel policy and bad inputs."""

from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest

from lookdev import HDRI_DIR
from lookdev.environment.image import Environment, load_environment, srgb_to_linear
from lookdev.errors import AssetError, LookdevError

SHARED_HDRI = Path(__file__).resolve().parents[3] / "shared" / "data" / "hdri"
# shared/data/README.md: channel maximum of each file; the negative channel values counted when loading them
REAL = {
    "city": (35456.0, 0), "courtyard": (54.84375, 12), "forest": (1437.0, 826), "interior": (35744.0, 1),
    "night": (11600.0, 250), "studio": (616.5, 3), "sunrise": (34560.0, 358), "sunset": (6248.0, 4),
}
BUNDLED = ("studio", "courtyard", "sunset", "city")


def write_raw(path, pixels, fmt="float"):
    """Write pixels with OpenImageIO directly (independent of lookdev.io.images)."""
    pixels = np.ascontiguousarray(pixels)
    h, w, c = pixels.shape
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), oiio.ImageSpec(w, h, c, fmt)), out.geterror()
    assert out.write_image(pixels), out.geterror()
    assert out.close()
    return path


def check_clean(env, h=512, w=1024):
    r = env.radiance
    assert r.shape == (h, w, 3) and r.dtype == np.float32 and r.flags.c_contiguous
    assert np.all(np.isfinite(r)) and r.min() >= 0.0


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_environments(name):
    env = load_environment(HDRI_DIR / f"{name}.exr")
    check_clean(env)
    channel_max, negatives = REAL[name]
    assert env.radiance.max() == channel_max
    assert env.fixed == {"nan": 0, "neg_inf": 0, "pos_inf": 0, "negative": negatives, "over_half": 0}
    assert env.name == name and env.path == HDRI_DIR / f"{name}.exr"
    line = env.summary()
    fixed = f"{negatives} negative" if negatives else "fixed texel values: none"
    assert "\n" not in line and name in line and fixed in line and "1024x512" in line
    assert 0.0 < env.mean < env.max


@pytest.mark.parametrize("name", sorted(REAL))
def test_shared_environments(name):
    if not SHARED_HDRI.is_dir():
        pytest.skip(f"shared data folder {SHARED_HDRI} is missing (CI has it at ../shared beside the repo)")
    env = load_environment(SHARED_HDRI / f"{name}.exr")
    check_clean(env)
    channel_max, negatives = REAL[name]
    assert env.radiance.max() == channel_max
    assert env.fixed["negative"] == negatives and env.fixed["nan"] == env.fixed["pos_inf"] == 0
    if name == "night":
        assert env.radiance.mean() == pytest.approx(0.116, abs=5e-4)     # the README's figure


def test_default_environment_is_bundled():
    assert (HDRI_DIR / "studio.exr").is_file() and (HDRI_DIR / "license.txt").is_file()


def test_bad_texels_are_fixed_and_counted(tmp_path):
    px = np.full((8, 16, 3), 0.5, np.float32)
    px[0, 0, 0] = np.nan
    px[0, 1] = np.nan
    px[1, 0, 2] = -np.inf
    px[2, 3, 1] = np.inf
    px[3, 3] = np.inf
    px[4, 4, 0] = -0.25
    px[5, 5] = 7.0                          # the largest finite value: +Inf becomes this
    env = load_environment(write_raw(tmp_path / "bad.exr", px))
    assert env.fixed == {"nan": 4, "neg_inf": 1, "pos_inf": 4, "negative": 1, "over_half": 0}
    r = env.radiance
    assert np.all(np.isfinite(r)) and r.min() == 0.0
    assert r[0, 0, 0] == 0.0 and np.all(r[0, 1] == 0.0) and r[1, 0, 2] == 0.0 and r[4, 4, 0] == 0.0
    assert r[2, 3, 1] == 7.0 and np.all(r[3, 3] == 7.0)
    assert r[6, 6, 0] == 0.5
    assert "4 nan" in env.summary() and "4 pos_inf" in env.summary()


def test_missing_file(tmp_path):
    with pytest.raises(AssetError, match="missing.exr: no such file"):
        load_environment(tmp_path / "missing.exr")


def test_truncated_exr(tmp_path):
    data = (HDRI_DIR / "studio.exr").read_bytes()
    path = tmp_path / "truncated.exr"
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(AssetError, match="truncated.exr"):
        load_environment(path)


def test_text_file_renamed_exr(tmp_path):
    path = tmp_path / "notes.exr"
    path.write_text("this is not an image\n")
    with pytest.raises(AssetError, match="notes.exr: cannot open image"):
        load_environment(path)


def test_square_image_is_not_an_environment(tmp_path):
    path = write_raw(tmp_path / "square.exr", np.ones((100, 100, 3), np.float32))
    with pytest.raises(AssetError, match=r"square.exr: not an equirectangular environment: 100x100"):
        load_environment(path)


def test_aspect_tolerance_and_minimum_size(tmp_path):
    assert load_environment(write_raw(tmp_path / "ok.exr", np.ones((100, 201, 3), np.float32))).width == 201
    with pytest.raises(AssetError, match="not an equirectangular"):
        load_environment(write_raw(tmp_path / "off.exr", np.ones((100, 203, 3), np.float32)))
    with pytest.raises(AssetError, match="too small"):
        load_environment(write_raw(tmp_path / "tiny.exr", np.ones((2, 4, 3), np.float32)))


def test_asset_error_is_a_lookdev_error():
    assert issubclass(AssetError, LookdevError)


def test_ldr_png_is_linearised_from_srgb(tmp_path):
    px = np.zeros((8, 16, 3), np.uint8)
    px[..., 0] = 128
    px[..., 1] = 10
    px[..., 2] = 255
    env = load_environment(write_raw(tmp_path / "ldr.png", px, "uint8"))
    # IEC 61966-2-1: ((128/255 + 0.055) / 1.055)^2.4, 10/255/12.92 (linear segment), 1
    np.testing.assert_allclose(env.radiance[0, 0], [((128 / 255 + 0.055) / 1.055) ** 2.4, 10 / 255 / 12.92, 1.0],
                               rtol=1e-6)
    assert env.fixed == {"nan": 0, "neg_inf": 0, "pos_inf": 0, "negative": 0, "over_half": 0}


def test_grey_and_alpha_channels(tmp_path):
    grey = np.full((8, 16, 1), 0.25, np.float32)
    env = load_environment(write_raw(tmp_path / "grey.exr", grey))
    np.testing.assert_array_equal(env.radiance, np.full((8, 16, 3), 0.25, np.float32))
    rgba = np.concatenate([np.full((8, 16, 3), 0.5, np.float32), np.zeros((8, 16, 1), np.float32)], axis=2)
    env = load_environment(write_raw(tmp_path / "rgba.exr", rgba))
    np.testing.assert_array_equal(env.radiance, np.full((8, 16, 3), 0.5, np.float32))


def test_hdr_format(tmp_path):
    px = np.random.default_rng(0).uniform(0.0, 50.0, (8, 16, 3)).astype(np.float32)
    env = load_environment(write_raw(tmp_path / "radiance.hdr", px))
    # RGBE shares one exponent per pixel: each channel is exact to ~1/256 of the pixel's largest channel
    assert np.all(np.abs(env.radiance - px) <= px.max(axis=2, keepdims=True) / 128)


def test_srgb_decode_endpoints():
    np.testing.assert_allclose(srgb_to_linear(np.array([0.0, 0.04045, 1.0])), [0.0, 0.04045 / 12.92, 1.0],
                               rtol=1e-6)


def test_constant_and_synthetic():
    env = Environment.constant(2.0)
    assert env.radiance.shape == (64, 128, 3) and env.radiance.flags.c_contiguous
    assert env.mean == pytest.approx(2.0, rel=1e-6) and env.max == pytest.approx(2.0, rel=1e-6)
    env = Environment.constant((1.0, 0.0, 0.0), h=8, w=16)
    assert env.mean == pytest.approx(0.2126, rel=1e-6)
    with pytest.raises(ValueError):
        Environment.constant(-1.0)
    axes = Environment.synthetic_axes(16, 32)
    assert axes.radiance.shape == (16, 32, 3) and axes.name == "synthetic_axes"


def test_mean_is_solid_angle_weighted():
    px = np.zeros((64, 128, 3), np.float32)
    px[:32] = 1.0                            # the upper hemisphere lit: half of the sphere's solid angle
    assert Environment.from_array(px, "half").mean == pytest.approx(0.5, rel=1e-6)
    px[:] = 0.0
    px[0] = 1.0                              # one polar row: tiny solid angle, though 1/64 of the texels
    assert Environment.from_array(px, "cap").mean < 1e-3
