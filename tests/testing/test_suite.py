"""`lookdev test`: suites of cases against EXR goldens: --update, pass/fail exit codes, JUnit XML, the report,
goldens from another renderer, and bad suites that get a clear error and write nothing."""

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from lookdev.cli import main
from lookdev.errors import LookdevError
from lookdev.io.images import read_image, write_exr_atomic
from lookdev.testing.suite import load_suite
from lookdev.testing.run import renderer_family

TWO_CASES = """
[defaults]
size = "96x54"
tolerance = { flip_mean = 0.01 }
params = { shininess = 40.0 }

[[case]]
name = "ball"
mesh = "shaderball"
environment = "studio"
config = "bp-lambert"
params = { base_color = [0.8, 0.3, 0.2] }

[[case]]
name = "teapot"
mesh = "teapot"
environment = "none"
lights = [{ direction = [1.0, 1.0, 1.0] }]
tolerance = { max_abs = 0.02, fraction = 1e-4 }
"""


def write_suite(folder: Path, text: str = TWO_CASES) -> Path:
    path = folder / "suite.toml"
    path.write_text(text)
    return path


def tree(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.stat().st_mtime_ns for p in folder.rglob("*")}


def test_defaults_merge_into_cases(tmp_path):
    suite = load_suite(write_suite(tmp_path))
    ball, teapot = suite.cases
    assert ball.scene.params["shininess"] == 40.0 and ball.scene.params["base_color"] == (0.8, 0.3, 0.2)
    assert (ball.scene.width, ball.scene.height) == (96, 54)
    assert ball.tolerance == {"flip_mean": 0.01} and teapot.tolerance == {"max_abs": 0.02, "fraction": 1e-4}
    assert teapot.scene.environment is None and len(teapot.scene.lights) == 1
    assert suite.golden_path(ball) == tmp_path / "golden" / "ball.exr"


@pytest.mark.gpu
def test_update_then_pass_then_fail(tmp_path, gl_ctx, capsys):
    path = write_suite(tmp_path)
    assert main(["test", str(path), "--update"]) == 0
    golden, meta = read_image(tmp_path / "golden" / "ball.exr")
    assert golden.shape == (54, 96, 3) and np.isfinite(golden).all() and golden.max() > 0
    assert "llvmpipe" in meta["lookdev:renderer"] or meta["lookdev:renderer"]
    assert '"base_color": [0.8, 0.3, 0.2]' in meta["lookdev:settings"]

    junit = tmp_path / "junit.xml"
    assert main(["test", str(path), "--junit", str(junit)]) == 0
    assert "PASS  ball" in capsys.readouterr().out
    suite = ET.parse(junit).getroot().find("testsuite")
    assert [tc.get("name") for tc in suite.iter("testcase")] == ["ball", "teapot"]
    assert suite.get("tests") == "2" and suite.get("failures") == "0"

    write_suite(tmp_path, TWO_CASES.replace("[0.8, 0.3, 0.2]", "[0.3, 0.3, 0.8]"))
    report = tmp_path / "report"
    assert main(["test", str(path), "--junit", str(junit), "--report", str(report)]) == 1
    out = capsys.readouterr().out
    assert "FAIL  ball" in out and "PASS  teapot" in out and "params.base_color" in out
    suite = ET.parse(junit).getroot().find("testsuite")
    failing = {tc.get("name"): tc.find("failure") for tc in suite.iter("testcase")}
    assert suite.get("failures") == "1" and failing["teapot"] is None
    assert "flip_mean" in failing["ball"].get("message")
    for name in ("reference.png", "new.png", "flip.png", "new.exr"):
        assert (report / "ball" / name).is_file()
    assert not (report / "teapot").exists()
    md = (report / "report.md").read_text()
    assert "ball/flip.png" in md and "| flip_mean |" in md
    assert "ball/flip.png" in (report / "report.html").read_text()
    flip = read_image(report / "ball" / "flip.png")[0]
    assert flip.shape == (54, 96, 3) and flip.max() > 0.2

    # --update --case rewrites that golden only; the suite passes again
    teapot_before = (tmp_path / "golden" / "teapot.exr").stat().st_mtime_ns
    assert main(["test", str(path), "--update", "--case", "ball"]) == 0
    assert (tmp_path / "golden" / "teapot.exr").stat().st_mtime_ns == teapot_before
    assert main(["test", str(path)]) == 0


def _fake_golden(tmp_path, renderer: str) -> Path:
    path = tmp_path / "golden" / "ball.exr"
    pixels, meta = read_image(path)
    write_exr_atomic(path, pixels, {**meta, "lookdev:renderer": renderer})
    return path


@pytest.mark.gpu
def test_golden_from_another_renderer_is_never_skipped(tmp_path, gl_ctx, capsys):
    one_case = TWO_CASES.split("[[case]]\nname = \"teapot\"")[0]
    path = write_suite(tmp_path, one_case)
    assert main(["test", str(path), "--update"]) == 0
    _fake_golden(tmp_path, "NVIDIA GeForce RTX 4090/PCIe/SSE2 | 4.6.0 NVIDIA 550.54 | NVIDIA Corporation")
    capsys.readouterr()
    assert main(["test", str(path)]) == 1
    out = capsys.readouterr().out
    assert "FAIL  ball" in out and "made on NVIDIA GeForce RTX 4090" in out and "running on" in out
    assert "renderer_tolerance" in out

    write_suite(tmp_path, "renderer_tolerance = { flip_mean = 0.05 }\n" + one_case)
    assert main(["test", str(path)]) == 0
    out = capsys.readouterr().out
    assert "PASS  ball" in out and "renderer_tolerance applies" in out

    _fake_golden(tmp_path, "llvmpipe (LLVM 99.0.0, 256 bits) | 4.5 (Core Profile) Mesa 99.0 | Mesa/X.org")
    assert main(["test", str(path)]) == 0
    assert "same family 'llvmpipe'" in capsys.readouterr().out


def test_renderer_family():
    assert renderer_family("llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core Profile) Mesa 22.3.6 | Mesa/X.org") \
        == "llvmpipe"
    assert renderer_family("NVIDIA GeForce RTX 4090/PCIe/SSE2 | 4.6.0 | NVIDIA Corporation") == "nvidia"
    assert renderer_family("Mesa Intel(R) UHD Graphics 620 (KBL GT2) | 4.6 | Intel") == "intel"
    assert renderer_family("AMD Radeon RX 7900 XTX (radeonsi, navi31) | 4.6 | AMD") == "amd"


BAD_SUITES = [
    ("colour = 1\n" + TWO_CASES, "unknown key(s) colour in the top level"),
    (TWO_CASES.replace('name = "teapot"', 'name = "teapot"\nshiny = true'), "case 'teapot': unknown key(s) shiny"),
    (TWO_CASES.replace('size = "96x54"', "size = 3"), "'size' must be"),
    (TWO_CASES.replace('size = "96x54"', 'size = "0x54"'), "out of range"),
    (TWO_CASES.replace('environment = "none"', "environment = 5"), "'environment' must be a non-empty string"),
    (TWO_CASES.replace('config = "bp-lambert"', 'config = "bp-velvet"'), "unknown configuration"),
    (TWO_CASES.replace("params = { shininess = 40.0 }", 'params = "shiny"'), "[params] must be a table"),
    (TWO_CASES.replace("[0.8, 0.3, 0.2]", "[8.0, 0.3, 0.2]"), "case 'ball'"),
    (TWO_CASES.replace('name = "teapot"', 'name = "ball"'), "case name 'ball' is used twice"),
    (TWO_CASES.replace('name = "teapot"', 'name = "../up"'), "'name' must be a string of letters"),
    (TWO_CASES.replace("flip_mean = 0.01", "flip_mean = 0.01, ssim = 0.9"), "unknown metric 'ssim'"),
    (TWO_CASES.replace("flip_mean = 0.01", 'flip_mean = "low"'), "tolerance.flip_mean must be a finite number"),
    (TWO_CASES.replace("tolerance = { flip_mean = 0.01 }", "tolerance = 0.01"), "must be a table of metric"),
    (TWO_CASES.replace("tolerance = { flip_mean = 0.01 }", ""), "case 'ball': no 'tolerance'"),
    (TWO_CASES.replace('mesh = "teapot"', 'mesh = "kettle.obj"'), "mesh 'kettle.obj' not found"),
    ("golden_dir = 3\n" + TWO_CASES, "'golden_dir' must be a non-empty string"),
    ("renderer_tolerance = { psnr = -1 }\n" + TWO_CASES, "renderer_tolerance.psnr must be a finite number >= 0"),
    ("[defaults]\nsize = \"96x54\"\n", "at least one [[case]]"),
    ("not toml [[", "not valid TOML"),
]


@pytest.mark.parametrize("text, message", BAD_SUITES)
def test_bad_suite_is_a_clean_error_and_writes_nothing(tmp_path, capsys, text, message):
    path = write_suite(tmp_path, text)
    before = tree(tmp_path)
    for args in (["--update"], []):
        assert main(["test", str(path), *args]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"lookdev: error: {path}") and message in err, err
        assert tree(tmp_path) == before


@pytest.mark.parametrize("args, message", [
    ([], "has no golden"),                              # no golden yet: a broken suite, not a failure
    (["--case", "kettle"], "no case named 'kettle'"),
    (["--update", "--junit", "{tmp}/j.xml"], "--update writes goldens only"),
    (["--jobs", "0"], "--jobs must be a whole number >= 1"),
    (["--scheduler", "localhost:8786"], "--scheduler must be tcp://HOST:PORT"),
])
def test_bad_run_is_a_clean_error(tmp_path, capsys, args, message):
    path = write_suite(tmp_path)
    before = tree(tmp_path)
    assert main(["test", str(path), *[a.replace("{tmp}", str(tmp_path)) for a in args]]) == 2
    err = capsys.readouterr().err
    assert err.startswith("lookdev: error:") and message in err, err
    assert tree(tmp_path) == before


@pytest.mark.parametrize("option, target, message", [
    ("--report", "{tmp}/no/such/report", "does not exist"),
    ("--report", "{tmp}/suite.toml", "exists and is not a folder"),
    ("--junit", "{tmp}/no/such/junit.xml", "does not exist"),
    ("--junit", "{tmp}/golden", "is a folder"),
])
def test_output_that_cannot_be_written_is_refused_before_rendering(tmp_path, capsys, option, target, message):
    path = write_suite(tmp_path)
    (tmp_path / "golden").mkdir()
    for name in ("ball", "teapot"):                    # goldens present, so only the output is wrong
        write_exr_atomic(tmp_path / "golden" / f"{name}.exr", np.ones((54, 96, 3), np.float32))
    before = tree(tmp_path)
    assert main(["test", str(path), option, target.replace("{tmp}", str(tmp_path))]) == 2
    err = capsys.readouterr().err
    assert err.startswith("lookdev: error:") and message in err, err
    assert tree(tmp_path) == before


def test_golden_folder_that_cannot_be_created(tmp_path, capsys):
    path = write_suite(tmp_path, 'golden_dir = "missing/golden"\n' + TWO_CASES)
    before = tree(tmp_path)
    assert main(["test", str(path), "--update"]) == 2
    assert "folder" in capsys.readouterr().err and tree(tmp_path) == before


def test_scene_file_and_preset_resolve_beside_the_suite(tmp_path):
    (tmp_path / "scenes").mkdir()
    (tmp_path / "scenes" / "s.toml").write_text('mesh = "bunny"\n[params]\nshininess = 12.0\n')
    (tmp_path / "red.toml").write_text("[params]\nbase_color = [0.9, 0.1, 0.1]\n")
    path = write_suite(tmp_path, '[[case]]\nname = "a"\nscene = "scenes/s.toml"\npreset = "red.toml"\n'
                                 'tolerance = { rmse = 1e-3 }\nparams = { shininess = 30.0 }\n')
    (case,) = load_suite(path).cases
    assert case.scene.mesh == "bunny" and case.scene.params["shininess"] == 30.0
    assert case.scene.params["base_color"] == (0.9, 0.1, 0.1)
    with pytest.raises(LookdevError, match="no such file"):
        load_suite(write_suite(tmp_path, '[[case]]\nname = "a"\nscene = "nope.toml"\ntolerance = { rmse = 1 }\n'))
