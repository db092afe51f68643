"""Maps longer than the working size are reduced while read (lookdev/maps/reduce.py): the exact area average, the
mean kept, a note naming the reduction, bad texels still an error; the reduced load of a small working size
equals the block mean of the whole-file load."""

from __future__ import annotations

import numpy as np
import OpenImageIO as oiio
import pytest

from lookdev.maps import reduce as mapreduce
from lookdev.errors import AssetError


def write(path, pixels, fmt="uint8"):
    h, w, c = pixels.shape
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(w, h, c, fmt))
    out.write_image(pixels)
    out.close()


def test_sizes():
    assert mapreduce.reduced_map_size(4096, 4096) is None
    assert mapreduce.reduced_map_size(16384, 16384) == (4096, 4096)
    assert mapreduce.reduced_map_size(16384, 2000) == (4096, 500)
    assert mapreduce.reduced_map_size(3, 20000, most=4096) == (1, 4096)


@pytest.mark.parametrize("shape, out", [((64, 96, 3), (24, 16)), ((50, 70, 1), (28, 20)), ((7, 9, 3), (4, 3))])
def test_area_average_keeps_the_mean_and_equals_block_means(shape, out):
    rng = np.random.default_rng(1)
    img = rng.random(shape).astype(np.float32)
    h, w, c = shape
    got = mapreduce.reduce_rows(lambda a, b: img[a:b], w, h, out[0], out[1], c, band_rows=5)
    assert got.shape == (out[1], out[0], c)
    assert got.mean(dtype=np.float64) == pytest.approx(img.mean(dtype=np.float64), rel=1e-6)
    if h % out[1] == 0 and w % out[0] == 0:
        ky, kx = h // out[1], w // out[0]
        blocks = img.reshape(out[1], ky, out[0], kx, c).mean(axis=(1, 3), dtype=np.float64)
        np.testing.assert_allclose(got, blocks, rtol=1e-6, atol=1e-7)


def test_a_large_map_loads_reduced_with_a_note(tmp_path, monkeypatch):
    from lookdev.maps import textures

    rng = np.random.default_rng(2)
    pixels = rng.integers(0, 256, (64, 128, 4), dtype=np.uint8)
    pixels[..., 3] = 0                                   # alpha 0 everywhere: dropped, not multiplied in
    write(tmp_path / "big.png", pixels)
    whole = textures.load_texture(tmp_path / "big.png", "color", "map for 'base_color'")
    monkeypatch.setattr(mapreduce, "MAP_WORKING_SIZE", 32)
    small = textures.load_texture(tmp_path / "big.png", "color", "map for 'base_color'")
    assert small.size == (32, 16) and small.reduced_from == (128, 64)
    assert "reduced on load from 128x64" in small.summary()
    linear = textures.srgb_to_linear(pixels[..., :3].astype(np.float32) / 255.0)   # the unassociated colour
    blocks = linear.reshape(16, 4, 32, 4, 3).mean(axis=(1, 3), dtype=np.float64)
    np.testing.assert_allclose(small.texels, blocks, rtol=1e-5, atol=1e-6)
    assert whole.size == (128, 64)


def test_a_reduced_map_with_a_nan_texel_is_still_an_error(tmp_path, monkeypatch):
    from lookdev.maps import textures

    pixels = np.ones((40, 40, 3), np.float32)
    pixels[13, 7] = np.nan
    write(tmp_path / "nan.exr", pixels, "float")
    monkeypatch.setattr(mapreduce, "MAP_WORKING_SIZE", 16)
    with pytest.raises(AssetError, match="map for 'roughness'.*1 texels are NaN or Inf"):
        textures.load_texture(tmp_path / "nan.exr", "scalar", "map for 'roughness'", channel=0)
