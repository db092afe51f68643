"""`lookdev compare`: FLIP as flip-evaluator computes it, the pixel metrics, thresholds as exit codes, and bad
input as a clean error that writes nothing."""

import json
import math
import subprocess
import sys
from pathlib import Path

import flip_evaluator
import numpy as np
import pytest

from lookdev.cli import main
from lookdev.testing.compare import METRICS, compare_arrays, magma, parse_threshold
from lookdev.errors import LookdevError
from lookdev.io.images import read_image, write_exr_atomic, write_png_atomic

ROOT = Path(__file__).resolve().parents[2]


def images(tmp_path, w=64, h=48):
    """Two PNGs that differ in a soft blob, and two EXRs (linear, values above 1) likewise."""
    y, x = np.mgrid[0:h, 0:w]
    base = np.stack([x / w, y / h, 0.5 * np.ones_like(x)], -1)
    blob = np.exp(-((x - w / 2) ** 2 + (y - h / 2) ** 2) / 60.0)[..., None] * np.array([0.3, -0.2, 0.1])
    ref8 = np.round(base * 255).astype(np.uint8)
    test8 = np.round(np.clip(base + blob, 0, 1) * 255).astype(np.uint8)
    write_png_atomic(tmp_path / "a.png", ref8)
    write_png_atomic(tmp_path / "b.png", test8)
    write_exr_atomic(tmp_path / "a.exr", (base * 4).astype(np.float32))
    write_exr_atomic(tmp_path / "b.exr", (np.maximum(base + blob, 0) * 4).astype(np.float32))
    return ref8, test8


def run_json(capsys, *args):
    code = main(["compare", *args, "--json"])
    return code, json.loads(capsys.readouterr().out)


def test_ldr_metrics_match_flip_evaluator_and_numpy(tmp_path, capsys):
    ref8, test8 = images(tmp_path)
    code, out = run_json(capsys, str(tmp_path / "a.png"), str(tmp_path / "b.png"))
    assert code == 0 and out["dynamic_range"] == "LDR"
    ref, test = ref8.astype(np.float32) / 255, test8.astype(np.float32) / 255
    flip_map, mean, _ = flip_evaluator.evaluate(ref, test, "LDR", applyMagma=False)
    assert abs(out["flip_mean"] - mean) < 1e-3 and out["flip_mean"] > 0.005
    rmse = float(np.sqrt(np.mean((test.astype(np.float64) - ref) ** 2)))
    assert out["rmse"] == pytest.approx(rmse, rel=1e-6)
    assert out["psnr"] == pytest.approx(20 * math.log10(1 / rmse), rel=1e-6)
    assert out["max_abs"] == pytest.approx(np.abs(test - ref).max(), rel=1e-6)
    assert out["fraction"] == pytest.approx(float((flip_map > 0.1).mean()))
    assert set(METRICS) <= set(out)


def test_hdr_exr_uses_hdr_flip(tmp_path, capsys):
    images(tmp_path)
    code, out = run_json(capsys, str(tmp_path / "a.exr"), str(tmp_path / "b.exr"))
    assert code == 0 and out["dynamic_range"] == "HDR"
    ref, test = read_image(tmp_path / "a.exr")[0], read_image(tmp_path / "b.exr")[0]
    _, mean, _ = flip_evaluator.evaluate(ref, test, "HDR", applyMagma=False)
    assert abs(out["flip_mean"] - mean) < 1e-3
    assert out["psnr"] == pytest.approx(10 * math.log10(ref.max() ** 2 / out["rmse"] ** 2), rel=1e-6)


def test_identical_images(tmp_path, capsys):
    images(tmp_path)
    code, out = run_json(capsys, str(tmp_path / "a.png"), str(tmp_path / "a.png"), "--threshold", "psnr=60")
    assert code == 0
    assert out["identical"] and out["psnr"] is None and out["flip_mean"] == 0 and out["rmse"] == 0
    ref = read_image(tmp_path / "a.exr")[0]        # identical images skip FLIP: flip-evaluator gives 0 too
    assert flip_evaluator.evaluate(ref, ref.copy(), "HDR")[1] == 0


def test_thresholds_set_the_exit_code(tmp_path, capsys):
    images(tmp_path)
    a, b = str(tmp_path / "a.png"), str(tmp_path / "b.png")
    _, out = run_json(capsys, a, b)
    mean = out["flip_mean"]
    assert run_json(capsys, a, b, "--threshold", f"flip_mean={mean * 1.01}")[0] == 0
    code, over = run_json(capsys, a, b, "--threshold", f"flip_mean={mean * 0.99}", "--threshold", "rmse=1")
    assert code == 1 and len(over["failures"]) == 1 and over["failures"][0].startswith("flip_mean")
    assert run_json(capsys, a, b, "--threshold", f"psnr={out['psnr'] + 1}")[0] == 1     # psnr is a lower bound
    assert run_json(capsys, a, b, "--threshold", f"psnr={out['psnr'] - 1}")[0] == 0
    assert main(["compare", a, b, "--threshold", "max_abs=0.001"]) == 1
    assert "over threshold: max_abs" in capsys.readouterr().out


def test_heatmap_is_flips_magma_map(tmp_path, capsys):
    ref8, test8 = images(tmp_path)
    assert main(["compare", str(tmp_path / "a.png"), str(tmp_path / "b.png"), "--heatmap",
                 str(tmp_path / "heat.png")]) == 0
    heat = np.round(read_image(tmp_path / "heat.png")[0] * 255).astype(int)
    theirs, _, _ = flip_evaluator.evaluate(ref8 / np.float32(255), test8 / np.float32(255), "LDR")
    diff = np.abs(heat - np.round(theirs * 255).astype(int)).max(axis=-1)
    assert (diff == 0).mean() > 0.99 and diff.max() <= 4     # a FLIP value on a LUT boundary may step once
    assert main(["compare", str(tmp_path / "a.exr"), str(tmp_path / "b.exr"), "--heatmap",
                 str(tmp_path / "strip.png"), "--strip"]) == 0
    strip = read_image(tmp_path / "strip.png")[0]
    assert strip.shape == (48, 3 * 64 + 4, 3)


def test_magma_lut_matches_flip():
    rng = np.random.default_rng(3)
    ref = rng.random((20, 30, 3), dtype=np.float32)
    test = np.clip(ref + rng.normal(0, 0.2, ref.shape), 0, 1).astype(np.float32)
    raw = flip_evaluator.evaluate(ref, test, "LDR", applyMagma=False)[0][..., 0]
    coloured = flip_evaluator.evaluate(ref, test, "LDR", applyMagma=True)[0]
    assert np.array_equal(magma(raw), np.round(coloured * 255).astype(np.uint8))


def test_failures_name_the_broken_bound():
    ref = np.zeros((4, 4, 3), np.float32)
    comparison = compare_arrays(ref, ref + 0.5, hdr=False)
    assert comparison.failures({"max_abs": 0.4}) == ["max_abs 0.5 > 0.4"]
    assert comparison.failures({"max_abs": 0.5}) == []
    with pytest.raises(LookdevError, match="differ in size"):
        compare_arrays(ref, np.zeros((4, 5, 3), np.float32), hdr=False)


@pytest.mark.parametrize("text, message", [("flip=0.1", "unknown metric 'flip'"), ("rmse", "METRIC=VALUE"),
                                           ("rmse=abc", "METRIC=VALUE"), ("rmse=-1", "finite number >= 0"),
                                           ("rmse=nan", "finite number >= 0")])
def test_bad_threshold(text, message):
    with pytest.raises(LookdevError, match=message):
        parse_threshold(text)


@pytest.mark.parametrize("args, message", [
    (["{tmp}/missing.png", "{tmp}/b.png"], "no such file"),
    (["{tmp}/a.png", "{tmp}/small.png"], "differ in size"),
    (["{tmp}/a.png", "{tmp}/garbage.png"], "cannot open image"),
    (["{tmp}/a.png", "{tmp}/b.exr"], "give two PNGs or two EXRs"),
    (["{tmp}/a.png", "{tmp}/b.png", "--threshold", "psnr"], "METRIC=VALUE"),
    (["{tmp}/a.png", "{tmp}/b.png", "--threshold", "ssim=0.9"], "unknown metric 'ssim'"),
    (["{tmp}/a.png", "{tmp}/b.png", "--heatmap", "{tmp}/no/dir/h.png"], "does not exist"),
    (["{tmp}/a.png", "{tmp}/b.png", "--heatmap", "{tmp}/h.jpg"], "must end in .png"),
    (["{tmp}/a.png", "{tmp}/b.png", "--strip"], "--strip needs --heatmap"),
    (["{tmp}/a.png", "{tmp}/b.png", "--flip-threshold", "2"], "--flip-threshold must be a number in [0, 1]"),
])
def test_bad_input_is_a_clean_error_and_writes_nothing(tmp_path, capsys, args, message):
    images(tmp_path)
    write_png_atomic(tmp_path / "small.png", np.zeros((10, 10, 3), np.uint8))
    (tmp_path / "garbage.png").write_bytes(b"not an image at all")
    before = sorted(p.name for p in tmp_path.rglob("*"))
    assert main(["compare", *[a.replace("{tmp}", str(tmp_path)) for a in args]]) == 2
    err = capsys.readouterr().err
    assert err.startswith("lookdev: error:") and message in err, err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before


def test_command_line_json(tmp_path):
    """The installed command, end to end: the JSON's mean FLIP is flip-evaluator's."""
    images(tmp_path)
    result = subprocess.run([sys.executable, "-m", "lookdev", "compare", str(tmp_path / "a.png"),
                             str(tmp_path / "b.png"), "--json"], capture_output=True, text=True, cwd=ROOT,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    direct = flip_evaluator.evaluate(str(tmp_path / "a.png"), str(tmp_path / "b.png"), "LDR")[1]
    assert abs(out["flip_mean"] - direct) < 1e-3 and {"rmse", "psnr"} <= set(out)
