"""The lookdev_snapshot fixture in a fresh project folder, run the way a user runs it: `pytest` and `pytest -n 2`
(pytest-xdist), with the plugin coming from lookdev's pytest11 entry point."""

import subprocess
import sys
from pathlib import Path

import pytest

USER_TEST = '''
import pytest
from lookdev.scene.scene import Scene

CASES = {"red": [0.8, 0.1, 0.1], "green": [0.1, 0.8, 0.1], "blue": [0.1, 0.1, 0.8]}


@pytest.mark.parametrize("name", CASES)
def test_ball(lookdev_snapshot, name):
    lookdev_snapshot({"mesh": "shaderball", "environment": "studio", "size": "64x36",
                      "params": {"base_color": CASES[name]}}, f"ball_{name}", tolerance={"flip_mean": 0.01})


def test_scene_object(lookdev_snapshot):
    result = lookdev_snapshot(Scene(mesh="teapot", environment=None, width=48, height=32,
                                    lights=[]), "teapot", tolerance={"rmse": 1e-3})
    assert result.passed
'''


def pytest_run(folder: Path, *args: str):
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *args],
                          cwd=folder, capture_output=True, text=True, timeout=600)


@pytest.mark.gpu
def test_fixture_in_a_fresh_project(tmp_path):
    project = tmp_path / "project"
    project.mkdir()
    (project / "test_look.py").write_text(USER_TEST)

    missing = pytest_run(project)
    assert missing.returncode == 1 and "run pytest with --lookdev-update" in missing.stdout, missing.stdout

    update = pytest_run(project, "--lookdev-update")
    assert update.returncode == 0, update.stdout + update.stderr
    assert sorted(p.name for p in (project / "golden").iterdir()) == \
        ["ball_blue.exr", "ball_green.exr", "ball_red.exr", "teapot.exr"]

    assert pytest_run(project).returncode == 0
    parallel = pytest_run(project, "-n", "2")
    assert parallel.returncode == 0 and "4 passed" in parallel.stdout, parallel.stdout + parallel.stderr

    (project / "test_look.py").write_text(USER_TEST.replace("[0.8, 0.1, 0.1]", "[0.1, 0.5, 0.8]"))
    failed = pytest_run(project, "-n", "2")
    assert failed.returncode == 1 and "1 failed, 3 passed" in failed.stdout, failed.stdout
    assert "lookdev_snapshot 'ball_red' differs" in failed.stdout and "flip_mean" in failed.stdout
    diff = [line for line in failed.stdout.splitlines() if "reference | new | FLIP error:" in line]
    image = Path(diff[0].split("FLIP error: ")[1].split(",")[0].strip())
    assert image.name == "ball_red_diff.png" and image.is_file()


@pytest.mark.gpu
def test_bad_snapshot_input_fails_the_test_with_lookdevs_message(tmp_path):
    project = tmp_path / "project"
    project.mkdir()
    (project / "test_bad.py").write_text(
        "def test_unknown_key(lookdev_snapshot):\n"
        "    lookdev_snapshot({'mesh': 'shaderball', 'colour': 1}, 'x')\n\n"
        "def test_unknown_metric(lookdev_snapshot):\n"
        "    lookdev_snapshot({'mesh': 'shaderball'}, 'x', tolerance={'ssim': 0.9})\n\n"
        "def test_bad_name(lookdev_snapshot):\n"
        "    lookdev_snapshot({'mesh': 'shaderball'}, '../x')\n")
    result = pytest_run(project, "--lookdev-update")
    assert result.returncode == 1 and "3 failed" in result.stdout, result.stdout
    for message in ("unknown key(s) colour", "unknown metric 'ssim'", "name must be letters"):
        assert message in result.stdout, result.stdout
    assert "Traceback" not in result.stdout and not (project / "golden").exists()


BLACK_GOLDEN_TEST = '''
def test_black_golden(lookdev_snapshot):
    lookdev_snapshot({"mesh": "teapot", "environment": "studio", "size": "32x18"}, "black")


def test_after():
    pass
'''


@pytest.mark.gpu
def test_a_black_golden_fails_its_test_and_the_session_goes_on(tmp_path):
    """flip-evaluator exits the process on a black HDR reference: the session died with no output. Now the case
    fails with its metrics and the next test runs."""
    import numpy as np

    from lookdev.io.images import write_exr_atomic

    project = tmp_path / "project"
    (project / "golden").mkdir(parents=True)
    (project / "test_black.py").write_text(BLACK_GOLDEN_TEST)
    update = pytest_run(project, "--lookdev-update")
    assert update.returncode == 0, update.stdout + update.stderr
    golden = project / "golden" / "black.exr"
    from lookdev.io.images import read_image

    pixels, attributes = read_image(golden)
    write_exr_atomic(golden, np.zeros_like(pixels[..., :3]), attributes)
    run = pytest_run(project)
    assert run.returncode == 1 and "1 failed, 1 passed" in run.stdout, run.stdout + run.stderr
    assert "lookdev_snapshot 'black' differs" in run.stdout and "flip_mean" in run.stdout
