"""`compare` in bands and degenerate references: the banded FLIP map equals the whole image's exactly, files are
streamed, flip_mean is the map's float64 mean, a black or near-black HDR reference gives a result (flip-evaluator
alone exits the process on it), and RGBA files drop alpha instead of multiplying it in."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lookdev.testing import flip_bands
from lookdev.testing.compare import compare_arrays, compare_files
from lookdev.io.images import read_image, write_exr_atomic

ROOT = Path(__file__).resolve().parents[2]


def pair(hdr: bool, h=96, w=64, seed=3):
    rng = np.random.default_rng(seed)
    ref = (rng.random((h, w, 3)) * (3.0 if hdr else 1.0)).astype(np.float32)
    ref[30:50] *= 0.1
    test = np.clip(ref * 1.1 + 0.02 * rng.standard_normal(ref.shape), 0.0, None if hdr else 1.0).astype(np.float32)
    return ref, test


@pytest.mark.parametrize("hdr", [False, True])
def test_banded_map_equals_the_whole_images_map(hdr):
    ref, test = pair(hdr)
    parameters = flip_bands.hdr_parameters(ref) if hdr else None
    whole = flip_bands.flip_band(ref, test, hdr, parameters)
    for rows in (flip_bands.HALO, 30, 64):
        assert np.array_equal(flip_bands.flip_map(ref, test, hdr, rows=rows, parameters=parameters), whole)
    banded = compare_arrays(ref, test, hdr, rows=31)
    assert np.array_equal(banded.flip_map, whole)
    assert banded.metrics == pytest.approx(compare_arrays(ref, test, hdr, rows=len(ref)).metrics, rel=1e-12)


def test_a_halo_narrower_than_the_filters_would_show(monkeypatch):
    """The equality above is not trivial: bands with too little context differ from the whole image."""
    ref, test = pair(False)
    whole = flip_bands.flip_band(ref, test, False, None)
    monkeypatch.setattr(flip_bands, "HALO", 3)
    assert not np.array_equal(flip_bands.flip_map(ref, test, False, rows=30), whole)


def test_our_hdr_exposure_range_is_flip_evaluators():
    import flip_evaluator

    ref, test = pair(True)
    _, _, used = flip_evaluator.evaluate(ref, test, "HDR", applyMagma=False)
    ours = flip_bands.hdr_parameters(ref)
    assert ours["startExposure"] == pytest.approx(used["startExposure"], abs=1e-5)
    assert ours["stopExposure"] == pytest.approx(used["stopExposure"], abs=1e-5)


def test_flip_mean_is_the_float64_mean_of_the_map():
    ref, test = pair(False, 160, 130)
    result = compare_arrays(ref, test, False, rows=40)
    assert result.metrics["flip_mean"] == pytest.approx(float(np.mean(result.flip_map, dtype=np.float64)),
                                                        rel=1e-12)


@pytest.mark.parametrize("suffix", [".png", ".exr"])
def test_streamed_files_compare_as_the_arrays(tmp_path, suffix):
    from lookdev.io.images import write_png_atomic

    hdr = suffix == ".exr"
    ref, test = pair(hdr)
    if hdr:
        write_exr_atomic(tmp_path / "a.exr", ref)
        write_exr_atomic(tmp_path / "b.exr", test)
    else:
        ref, test = (np.round(a * 255).astype(np.uint8) for a in (ref, test))
        write_png_atomic(tmp_path / "a.png", ref)
        write_png_atomic(tmp_path / "b.png", test)
        ref, test = (read_image(tmp_path / name)[0] for name in ("a.png", "b.png"))
    streamed = compare_files(tmp_path / f"a{suffix}", tmp_path / f"b{suffix}", rows=29)
    in_memory = compare_arrays(ref, test, hdr)
    assert np.array_equal(streamed.flip_map, in_memory.flip_map)
    assert streamed.metrics == pytest.approx(in_memory.metrics, rel=1e-12)


DEGENERATE = """
import json, sys
import numpy as np
from lookdev.testing.compare import compare_arrays
out = []
for h, w, level in [(8, 8, 0.0), (1, 1, 0.0), (2, 3, 0.0), (64, 64, 1e-10), (5, 7, 1e-30)]:
    ref = np.full((h, w, 3), level, np.float32)
    for test_level in (level, level * 2.0, 0.5):
        test = np.full((h, w, 3), test_level, np.float32)
        out.append([h, w, level, test_level, compare_arrays(ref, test, True).metrics["flip_mean"]])
print(json.dumps(out))
"""


def test_a_black_or_near_black_hdr_reference_gives_a_result():
    """flip-evaluator exits the process (status 255, no message) on these references; here each gives metrics:
    an identical pair 0, a bright test against a black reference a large error. Run in a child process so that a
    regression shows as a failed test, not a dead session."""
    run = subprocess.run([sys.executable, "-c", DEGENERATE], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert run.returncode == 0, (run.returncode, run.stdout, run.stderr)
    for h, w, level, test_level, flip_mean in json.loads(run.stdout):
        assert np.isfinite(flip_mean)
        if test_level == level:
            assert flip_mean == 0.0
        if test_level == 0.5:
            assert flip_mean > 0.5, (h, w, level)


def test_compare_command_on_a_black_reference_reports(tmp_path):
    write_exr_atomic(tmp_path / "black.exr", np.zeros((16, 16, 3), np.float32))
    write_exr_atomic(tmp_path / "grey.exr", np.full((16, 16, 3), 0.2, np.float32))
    run = subprocess.run([sys.executable, "-m", "lookdev", "compare", str(tmp_path / "black.exr"),
                          str(tmp_path / "grey.exr"), "--json", "--threshold", "flip_mean=0.1"],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert run.returncode == 1, (run.returncode, run.stderr)
    out = json.loads(run.stdout)
    assert out["flip_mean"] > 0.5 and out["failures"]


def test_rgba_drops_alpha_instead_of_multiplying_it(tmp_path):
    """Two different colours at alpha 0 are two different images (an associated read made both black)."""
    import OpenImageIO as oiio

    for name, colour in (("red.png", (255, 0, 0)), ("blue.png", (0, 0, 255))):
        pixels = np.zeros((8, 8, 4), np.uint8)
        pixels[..., :3] = colour
        out = oiio.ImageOutput.create(str(tmp_path / name))
        out.open(str(tmp_path / name), oiio.ImageSpec(8, 8, 4, "uint8"))
        out.write_image(pixels)
        out.close()
    result = compare_files(tmp_path / "red.png", tmp_path / "blue.png")
    assert result.metrics["max_abs"] == pytest.approx(1.0)
    assert result.metrics["flip_mean"] > 0.5


@pytest.mark.parametrize("hdr", [False, True])
def test_strip_of_files_in_bands_equals_the_whole_images_strip(tmp_path, hdr):
    from lookdev.testing.compare import display_uint8, load_rgb, strip, strip_files
    from lookdev.io.images import write_png_atomic

    ref, test = pair(hdr)
    suffix = ".exr" if hdr else ".png"
    for name, img in (("a", ref), ("b", test)):
        if hdr:
            write_exr_atomic(tmp_path / f"{name}{suffix}", img)
        else:
            write_png_atomic(tmp_path / f"{name}{suffix}", np.round(img * 255).astype(np.uint8))
    a, b = tmp_path / f"a{suffix}", tmp_path / f"b{suffix}"
    flip_map = compare_files(a, b).flip_map
    whole = strip(display_uint8(load_rgb(a), hdr), display_uint8(load_rgb(b), hdr), flip_map)
    assert np.array_equal(strip_files(a, b, flip_map, hdr, rows=17), whole)
