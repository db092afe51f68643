"""Contact sheets: wedges, configuration rows and sweeps tile the shared renderer's frames; bad axes are errors."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.gpu


def lookdev(*args):
    return subprocess.run([sys.executable, "-m", "lookdev", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=300)


def test_two_axis_wedge(tmp_path):
    from lookdev.io.images import read_image

    out = tmp_path / "sheet.png"
    result = lookdev("sheet", "--mesh", "bunny", "--vary", "shininess=4,1000", "--vary", "base_color=1:0:0,0:0:1",
                     "--size", "48x32", "--no-labels", "--out", str(out))
    assert result.returncode == 0, result.stderr
    image, meta = read_image(out)
    assert image.shape == (2 * 32, 2 * 48, 3)
    tiles = json.loads(meta["lookdev:tiles"])
    assert tiles[1] == {"shininess": 4.0, "base_color": [0.0, 0.0, 1.0]}
    red_tile, blue_tile = image[:32, :48], image[:32, 48:]
    assert red_tile[..., 0].mean() > blue_tile[..., 0].mean()   # the wedge changed what it says


def test_turntable_tiles_differ(tmp_path):
    from lookdev.io.images import read_image

    out = tmp_path / "turn.png"
    assert lookdev("sheet", "--mesh", "teapot", "--turntable", "3", "--size", "40x30", "--no-labels",
                   "--out", str(out)).returncode == 0
    image = read_image(out)[0]
    assert image.shape == (90, 40, 3)
    assert not np.array_equal(image[:30], image[30:60])


def test_labels_name_the_rows_the_columns_and_the_scene(tmp_path):
    """A labelled sheet is the bare grid, pixel for pixel, framed by a title and the axes' labels; every row and
    column label has ink, and the labels are stated in the metadata's terms."""
    from lookdev.io.images import read_image
    from lookdev.batch.sheet_labels import BACKGROUND, scene_title, step_text

    args = ["sheet", "--mesh", "bunny", "--vary", "shininess=4,1000", "--configs", "bp-lambert bp-oren-nayar",
            "--size", "64x48"]
    assert lookdev(*args, "--no-labels", "--out", str(tmp_path / "bare.png")).returncode == 0
    result = lookdev(*args, "--out", str(tmp_path / "labelled.png"))
    assert result.returncode == 0, result.stderr
    bare, _ = read_image(tmp_path / "bare.png")
    image, meta = read_image(tmp_path / "labelled.png")
    x0, y0 = json.loads(meta["lookdev:grid_origin"])
    assert x0 > 0 and y0 > 0 and image.shape[0] == y0 + bare.shape[0] and image.shape[1] >= x0 + bare.shape[1]
    np.testing.assert_array_equal(image[y0:, x0: x0 + bare.shape[1]], bare)   # the tiles are untouched
    ink = np.abs(np.rint(image * 255) - np.array(BACKGROUND)).max(axis=2) > 60
    for i in range(2):                                                         # a row label beside each row
        assert ink[y0 + i * 48: y0 + (i + 1) * 48, :x0].any()
    for j in range(2):                                                         # a column label above each column
        assert ink[y0 // 2: y0, x0 + j * 64: x0 + (j + 1) * 64].any()
    assert ink[: y0 // 2].any()                                                # the title line
    assert step_text("shininess", 4.0) == "shininess = 4" and step_text("camera.yaw", 90.0) == "yaw 90°"
    assert step_text("base_color", (1.0, 0.0, 0.5)) == "base_color = 1, 0, 0.5"
    from lookdev.scene.scene import Scene

    title = scene_title(Scene(mesh="bunny", environment="studio"), {"config"})
    assert title.startswith("bunny under studio") and "bp-lambert" not in title


@pytest.mark.parametrize("args, message", [
    (["--vary", "shininess=4"], "at least two values"),
    (["--vary", "shinyness=1,2"], "unknown parameter"),
    (["--vary", "shininess=1,-2"], "out of its range"),
    (["--configs", "bp-lambert nope"], "unknown configuration"),
    (["--turntable", "100"], "step count"),
    (["--vary", "shininess=1,2", "--configs", "bp-lambert bp-fon", "--turntable", "2"], "one or two axes"),
    ([], "one or two axes"),
    (["--turntable", "2", "--out", "{tmp}/s.exr"], "written as .png"),
    (["--turntable", "2", "--jobs", "0"], "--jobs must be a whole number >= 1"),
    (["--turntable", "2", "--scheduler", "somewhere"], "--scheduler must be tcp://HOST:PORT"),
])
def test_bad_sheets(tmp_path, args, message):
    args = [a.format(tmp=tmp_path) for a in args]
    if "--out" not in args:
        args += ["--out", str(tmp_path / "s.png")]
    result = lookdev("sheet", "--size", "16x16", *args)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert message in result.stderr
    assert not any(tmp_path.iterdir())


def test_tiles_rendered_in_processes_match_in_process(tmp_path):
    from lookdev.io.images import read_image

    outs = []
    for jobs in ("1", "2"):
        outs.append(tmp_path / f"sheet{jobs}.png")
        result = lookdev("sheet", "--mesh", "teapot", "--vary", "shininess=4,100,1000", "--size", "40x30",
                         "--jobs", jobs, "--no-labels", "--out", str(outs[-1]))
        assert result.returncode == 0, result.stderr
    (one, meta_one), (two, meta_two) = read_image(outs[0]), read_image(outs[1])
    assert one.shape == (3 * 30, 40, 3) and np.array_equal(one, two)
    assert meta_one["lookdev:tiles"] == meta_two["lookdev:tiles"]
