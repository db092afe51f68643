"""Contact sheets: wedges, configuration rows and sweeps tile the shared renderer's frames; bad axes are errors."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.gpu


def lookdev(*args):
    return subprocess.run([sys.executable, "-m", "lookdev", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=300)


def test_two_axis_wedge(tmp_path):
    from lookdev.imageio import read_image

    out = tmp_path / "sheet.png"
    result = lookdev("sheet", "--mesh", "bunny", "--vary", "shininess=4,1000", "--vary", "base_color=1:0:0,0:0:1",
                     "--size", "48x32", "--out", str(out))
    assert result.returncode == 0, result.stderr
    image, meta = read_image(out)
    assert image.shape == (2 * 32, 2 * 48, 3)
    tiles = json.loads(meta["lookdev:tiles"])
    assert tiles[1] == {"shininess": 4.0, "base_color": [0.0, 0.0, 1.0]}
    red_tile, blue_tile = image[:32, :48], image[:32, 48:]
    assert red_tile[..., 0].mean() > blue_tile[..., 0].mean()   # the wedge changed what it says


def test_turntable_tiles_differ(tmp_path):
    from lookdev.imageio import read_image

    out = tmp_path / "turn.png"
    assert lookdev("sheet", "--mesh", "teapot", "--turntable", "3", "--size", "40x30", "--out", str(out)).returncode == 0
    image = read_image(out)[0]
    assert image.shape == (90, 40, 3)
    assert not np.array_equal(image[:30], image[30:60])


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
    from lookdev.imageio import read_image

    outs = []
    for jobs in ("1", "2"):
        outs.append(tmp_path / f"sheet{jobs}.png")
        result = lookdev("sheet", "--mesh", "teapot", "--vary", "shininess=4,100,1000", "--size", "40x30",
                         "--jobs", jobs, "--out", str(outs[-1]))
        assert result.returncode == 0, result.stderr
    (one, meta_one), (two, meta_two) = read_image(outs[0]), read_image(outs[1])
    assert one.shape == (3 * 30, 40, 3) and np.array_equal(one, two)
    assert meta_one["lookdev:tiles"] == meta_two["lookdev:tiles"]
