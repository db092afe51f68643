"""Supersampling (lookdev/scene/supersample.py, lookdev/render/accumulation.py): the sequence, the mean in linear HDR, the
edges it smooths, and the sample count through every front door (command line, scene, suite, golden)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lookdev.errors import LookdevError
from lookdev.scene.scene import Scene
from lookdev.scene.supersample import SAMPLES, jitter_matrix, r2_offsets

ROOT = Path(__file__).resolve().parents[2]
SIZE = (96, 64)


def test_r2_offsets_cover_the_pixel_from_its_centre():
    offsets = r2_offsets(64)
    np.testing.assert_array_equal(offsets[0], [0.0, 0.0])          # one sample is the unjittered frame
    assert offsets.min() >= -0.5 and offsets.max() < 0.5
    # low discrepancy: every cell of a 4 x 4 grid over the pixel holds 4 +- 2 of the 64 samples
    cells = np.floor((offsets + 0.5) * 4).astype(int)
    counts = np.bincount(cells[:, 0] * 4 + cells[:, 1], minlength=16)
    assert counts.min() >= 2 and counts.max() <= 6
    np.testing.assert_allclose(offsets.mean(axis=0), 0.0, atol=0.02)
    np.testing.assert_array_equal(r2_offsets(16), offsets[:16])     # a prefix: progressive counts agree


def test_jitter_moves_the_image_by_the_offset_in_pixels():
    m = jitter_matrix((0.25, -0.5), (200, 100))
    clip = np.array([0.1, 0.2, 0.3, 2.0])
    moved = m @ clip
    ndc_shift = moved[:2] / moved[3] - clip[:2] / clip[3]
    np.testing.assert_allclose(ndc_shift * np.array([200, 100]) / 2.0, [0.25, -0.5], atol=1e-12)


@pytest.mark.parametrize("value", [0, -3, 100000, 2.5, "4", True, None])
def test_bad_counts_are_refused(value):
    with pytest.raises(LookdevError, match="samples"):
        SAMPLES.check(value)


@pytest.mark.parametrize("text", ["0", "-1", "99999", "2.5", "abc", ""])
def test_bad_command_line_counts_are_clean_errors(tmp_path, text):
    result = subprocess.run([sys.executable, "-m", "lookdev", "render", "--samples", text, "--out",
                             str(tmp_path / "a.png")], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "'--samples'" in result.stderr and "[1, 1024]" in result.stderr, result.stderr
    assert not (tmp_path / "a.png").exists()


def test_scene_file_counts_are_checked(tmp_path):
    from lookdev.scene.scene import load_scene

    path = tmp_path / "s.toml"
    path.write_text("[view]\nsamples = 8\n")
    assert load_scene(path).samples == 8
    for bad in ("0", "2.0", "\"8\"", "5000"):
        path.write_text(f"[view]\nsamples = {bad}\n")
        with pytest.raises(LookdevError, match="view.samples"):
            load_scene(path)


def _renderer(gl_ctx, scene):
    from lookdev.render.headless import load_scene_assets
    from lookdev.render.renderer import Renderer

    renderer = Renderer(gl_ctx)
    load_scene_assets(renderer, scene)
    return renderer


@pytest.mark.gpu
def test_samples_are_the_mean_of_the_jittered_frames(gl_ctx):
    """render_samples is the mean, in linear HDR, of render_hdr at each offset of the sequence; one sample is
    render_hdr itself."""
    scene = Scene(width=SIZE[0], height=SIZE[1])
    renderer = _renderer(gl_ctx, scene)
    frames = []
    for offset in r2_offsets(4):
        renderer.render_hdr(scene, SIZE, jitter=offset)
        frames.append(renderer.read_hdr(SIZE).astype(np.float64))
    renderer.render_samples(scene, SIZE, samples=4)
    mean = renderer.read_hdr(SIZE)
    # the HDR target is half float: the mean is rounded to 11 significant bits
    np.testing.assert_allclose(mean, np.mean(frames, axis=0), rtol=1e-3, atol=1e-4)
    renderer.render_samples(scene, SIZE, samples=1)
    np.testing.assert_array_equal(renderer.read_hdr(SIZE), frames[0])
    assert not np.allclose(frames[0], frames[1])           # the jitter moved the image


@pytest.mark.gpu
def test_sixteen_samples_approach_the_supersampled_image(gl_ctx):
    """The shader ball's ring edges: 16 samples are far nearer a supersampled image (an 8 x 8 grid per pixel,
    independent of the R2 sequence) than one sample is, on the display (measured 0.28 of the one-sample RMSE at
    this size; benchmarks/bench_aa.py measures 1280x720)."""
    from lookdev.scene.supersample import grid_offsets
    from lookdev.shading.tonemap import display

    scene = Scene(width=SIZE[0], height=SIZE[1])
    renderer = _renderer(gl_ctx, scene)
    renderer.render_samples(scene, SIZE, samples=64, offsets=grid_offsets(8))
    reference = display(renderer.read_hdr(SIZE), 0.0, scene.tonemap)
    rmse = {}
    for n in (1, 4, 16):
        renderer.render_samples(scene, SIZE, samples=n)
        rmse[n] = float(np.sqrt(np.mean((display(renderer.read_hdr(SIZE), 0.0, scene.tonemap) - reference) ** 2)))
    assert rmse[16] < 0.6 * rmse[4] < 0.6 * rmse[1] and rmse[16] < 0.35 * rmse[1], rmse


@pytest.mark.gpu
def test_render_records_its_samples_and_a_suite_uses_the_goldens(tmp_path, gl_ctx):
    from lookdev.render.headless import render_to_file
    from lookdev.io.images import read_image
    from lookdev.testing.suite import load_suite
    from lookdev.testing.run import golden_samples, jobs_for

    scene = Scene(width=SIZE[0], height=SIZE[1], samples=4)
    render_to_file(scene, tmp_path / "a.exr")
    _, meta = read_image(tmp_path / "a.exr")
    assert meta["lookdev:samples"] == "4" and json.loads(meta["lookdev:settings"])["samples"] == 4
    golden = tmp_path / "golden"
    golden.mkdir()
    (tmp_path / "a.exr").rename(golden / "ball.exr")
    (tmp_path / "suite.toml").write_text('[[case]]\nname = "ball"\nsize = "96x64"\n'
                                         'tolerance = { flip_mean = 0.01 }\n'
                                         '[[case]]\nname = "own"\nsize = "96x64"\nsamples = 2\n'
                                         'tolerance = { flip_mean = 0.01 }\n')
    suite = load_suite(tmp_path / "suite.toml")
    assert golden_samples(golden / "ball.exr") == 4
    ball, own = jobs_for(suite, suite.cases, update=True)
    assert ball.case.scene.samples == 4            # no samples in the case: the golden's count
    assert own.case.scene.samples == 2             # the case's own count wins
