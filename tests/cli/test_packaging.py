"""The wheel carries everything lookdev needs: built from the repository, installed into a fresh virtual
environment and run from an unrelated folder, the main commands work without the checkout.

The temporary environment gets the wheel itself (`--no-deps`) and borrows the third-party packages of the
environment running the tests through a path file, so the test needs no download beyond the build backend and
takes seconds; the check that `lookdev` is imported from the new environment, not from the checkout, keeps it
honest.
"""

import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _python_packages() -> set[str]:
    """Every folder of lookdev/ that Python imports as a package."""
    return {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "lookdev").rglob("__init__.py")}


def test_every_python_package_is_listed_in_pyproject():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    assert _python_packages() <= listed, f"add to pyproject's packages: {sorted(_python_packages() - listed)}"
    assert {"lookdev.shaders", "lookdev.hdri"} <= listed


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """A venv holding the wheel built from a copy of the checkout; returns (venv bin folder, run folder)."""
    base = tmp_path_factory.mktemp("wheel")
    src = base / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(".venv", ".git", "build", "*.egg-info", "__pycache__",
                                                             "tests", "docs", "out", "stress", ".pytest_cache"))
    dist = base / "dist"
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(dist), str(src)],
                           capture_output=True, text=True)
    assert build.returncode == 0, build.stderr[-3000:]
    (wheel,) = dist.glob("lookdev-*.whl")
    env_dir = base / "venv"
    venv.create(env_dir, with_pip=False)
    py = env_dir / "bin" / "python"
    purelib = subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                             capture_output=True, text=True, check=True).stdout.strip()
    # borrow numpy, moderngl, OpenImageIO, ... from the test environment; the wheel's own files come first
    Path(purelib, "_borrowed_deps.pth").write_text(sysconfig.get_path("purelib") + "\n")
    inst = subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q", "--no-deps",
                           str(wheel)], capture_output=True, text=True)
    assert inst.returncode == 0, inst.stderr[-3000:]
    run_dir = base / "elsewhere"
    run_dir.mkdir()
    return env_dir / "bin", run_dir


def _run(installed, *args, timeout=240):
    bin_dir, run_dir = installed
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LOOKDEV_SHADER_ROOT")}
    return subprocess.run([str(bin_dir / "lookdev"), *args], cwd=run_dir, env=env, capture_output=True,
                          text=True, timeout=timeout)


@pytest.mark.gpu
def test_installed_wheel_imports_from_its_own_environment(installed):
    bin_dir, run_dir = installed
    probe = ("import lookdev; print(lookdev.__file__); print(lookdev.SHADER_DIR); print(lookdev.HDRI_DIR); "
             "from lookdev.scene.presets import PRESET_DIR; print(PRESET_DIR)")
    out = subprocess.run([str(bin_dir / "python"), "-c", probe], cwd=run_dir, capture_output=True, text=True,
                         check=True).stdout.split()
    venv_dir = bin_dir.parent.resolve()
    for path in out:
        assert Path(path).resolve().is_relative_to(venv_dir), f"{path} is not inside the installed wheel"
        assert Path(path).exists()


@pytest.mark.gpu
def test_installed_wheel_renders_the_default_scene(installed):
    result = _run(installed, "render", "--out", "ball.png", "--size", "320x180")
    assert result.returncode == 0, result.stderr
    assert (installed[1] / "ball.png").stat().st_size > 1000


@pytest.mark.gpu
def test_installed_wheel_renders_a_bundled_preset_mesh_and_environment(installed):
    result = _run(installed, "render", "--config", "layered-bp-oren-nayar", "--preset", "skin", "--mesh", "bunny",
                  "--env", "sunset", "--out", "skin.exr", "--size", "160x90")
    assert result.returncode == 0, result.stderr
    assert (installed[1] / "skin.exr").is_file()


@pytest.mark.gpu
def test_installed_wheel_runs_report_and_stress(installed):
    report = _run(installed, "report", "--quick", "--out", "report")
    assert report.returncode == 0, report.stderr
    assert (installed[1] / "report" / "report.md").is_file()
    stress = _run(installed, "stress", "--quick", "--out", "stress")
    assert stress.returncode == 0, stress.stderr


@pytest.mark.gpu
@pytest.mark.window
def test_installed_wheel_opens_the_viewer(installed):
    result = _run(installed, "view", "--frames", "3", "--size", "320x180")
    assert result.returncode == 0, result.stderr
