"""lookdev.io.images: atomic EXR/PNG writers and the reader."""

import types

import numpy as np
import OpenImageIO as oiio
import pytest

from lookdev.io import images as imageio
from lookdev.errors import AssetError
from lookdev.io.images import read_image, write_exr_atomic, write_png_atomic

META = {"lookdev:model": "on_eq25", "lookdev:sigma": 0.25, "lookdev:renderer": "llvmpipe | 4.5"}


def test_exr_round_trip(tmp_path):
    px = np.random.default_rng(0).normal(size=(6, 10, 3)).astype(np.float32) * 100.0
    path = write_exr_atomic(tmp_path / "out.exr", px, META)
    assert path == tmp_path / "out.exr"
    back, meta = read_image(path)
    np.testing.assert_array_equal(back, px)                     # float EXR is lossless
    for key, value in META.items():
        assert meta[key] == str(value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.exr"]


def test_png_round_trip(tmp_path):
    px = np.random.default_rng(1).integers(0, 256, size=(5, 7, 3), dtype=np.uint8)
    path = write_png_atomic(tmp_path / "out.png", px, META)
    back, meta = read_image(path)
    np.testing.assert_array_equal(np.round(back * 255.0).astype(np.uint8), px)
    for key, value in META.items():
        assert meta[key] == str(value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.png"]


def test_overwrite_replaces(tmp_path):
    path = tmp_path / "a.exr"
    write_exr_atomic(path, np.zeros((2, 4, 3), np.float32), {})
    write_exr_atomic(path, np.ones((2, 4, 3), np.float32), {"v": 2})
    back, meta = read_image(path)
    assert back.min() == 1.0 and meta["v"] == "2"


def test_missing_directory(tmp_path):
    target = tmp_path / "nope" / "out.exr"
    with pytest.raises(AssetError, match="does not exist"):
        write_exr_atomic(target, np.zeros((2, 4, 3), np.float32), {})
    assert not target.parent.exists()
    assert list(tmp_path.iterdir()) == []


def test_bad_pixels_raise_and_keep_the_old_file(tmp_path):
    path = tmp_path / "keep.png"
    write_png_atomic(path, np.full((2, 4, 3), 7, np.uint8), {})
    before = path.read_bytes()
    with pytest.raises(AssetError, match="keep.png: cannot write PNG: pixels must be uint8"):
        write_png_atomic(path, np.zeros((2, 4, 3), np.float32), {})
    with pytest.raises(AssetError, match="shape"):
        write_png_atomic(path, np.zeros((2, 4), np.uint8), {})
    with pytest.raises(AssetError, match="expected a .png"):
        write_png_atomic(tmp_path / "keep.jpg", np.zeros((2, 4, 3), np.uint8), {})
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.png"]


def test_failed_write_leaves_no_partial_file_and_does_not_clobber(tmp_path, monkeypatch):
    path = tmp_path / "keep.exr"
    write_exr_atomic(path, np.full((2, 4, 3), 3.0, np.float32), {"v": 1})
    before = path.read_bytes()

    class FailingOutput:
        """Writes some bytes to its file, then fails like a full disk would."""

        @staticmethod
        def create(name):
            return FailingOutput(name)

        def __init__(self, name):
            self.name = name

        def open(self, name, spec):
            with open(name, "wb") as f:
                f.write(b"partial")
            return True

        def write_image(self, pixels):
            return False

        def geterror(self):
            return "No space left on device"

        def close(self):
            return True

    fake = types.SimpleNamespace(ImageSpec=oiio.ImageSpec, ImageOutput=FailingOutput, geterror=oiio.geterror)
    monkeypatch.setattr(imageio, "oiio", fake)
    with pytest.raises(AssetError, match="keep.exr: cannot write: No space left on device"):
        write_exr_atomic(path, np.zeros((2, 4, 3), np.float32), {})
    with pytest.raises(AssetError, match="fresh.exr: cannot write"):
        write_exr_atomic(tmp_path / "fresh.exr", np.zeros((2, 4, 3), np.float32), {})
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.exr"]


def test_read_errors(tmp_path):
    with pytest.raises(AssetError, match="no such file"):
        read_image(tmp_path / "missing.exr")
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"not a png")
    with pytest.raises(AssetError, match="bad.png: cannot open image"):
        read_image(bad)
