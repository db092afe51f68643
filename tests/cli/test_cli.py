"""The command line: every bad input gets a message naming the problem, exit status 2 and no traceback."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def lookdev(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "lookdev", *args], capture_output=True, text=True,
                          cwd=cwd or ROOT, timeout=300)


def assert_clean_error(result, message):
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert message in result.stderr, result.stderr


def test_configs_and_params_listings():
    result = lookdev("configs", "--json")
    assert result.returncode == 0
    assert "layered-bp-oren-nayar" in json.loads(result.stdout)
    result = lookdev("params", "layered-bp-lambert", "--json")
    names = [p["name"] for p in json.loads(result.stdout)]
    assert "coat_ior" in names and "f0" not in names


@pytest.mark.parametrize("args, message", [
    (["render", "--mesh", "missing.obj", "--out", "{tmp}/a.png"], "mesh 'missing.obj' not found"),
    (["render", "--env", "missing.exr", "--out", "{tmp}/a.png"], "environment 'missing.exr' not found"),
    (["render", "--config", "nope", "--out", "{tmp}/a.png"], "unknown configuration 'nope'"),
    (["render", "--set", "shininess=-3", "--out", "{tmp}/a.png"], "out of its range"),
    (["render", "--set", "colour=1", "--out", "{tmp}/a.png"], "unknown parameter 'colour'"),
    (["render", "--size", "big", "--out", "{tmp}/a.png"], "--size must be WIDTHxHEIGHT"),
    (["render", "--out", "{tmp}/a.jpg"], "must end in .png or .exr"),
    (["render", "--out", "{tmp}/no/such/dir/a.png"], "does not exist"),
    (["render", "--scene", "{tmp}/missing.toml", "--out", "{tmp}/a.png"], "no such file"),
    (["render", "--timings", "{tmp}/no/t.json", "--out", "{tmp}/a.png"], "--timings"),
    (["render", "--preset", "velvet", "--out", "{tmp}/a.png"], "preset 'velvet' not found"),
    (["render", "--light", "0,0,0", "--out", "{tmp}/a.png"], "zero vector"),
    (["render", "--light", "1,2", "--out", "{tmp}/a.png"], "X,Y,Z[,WEIGHT]"),
    (["render", "--light", "1,a,2", "--out", "{tmp}/a.png"], "numbers"),
    (["render", "--light", "0,1,0,-2", "--out", "{tmp}/a.png"], "weight = -2 is out of its range [0, 10000]"),
    (["params", "nope"], "unknown configuration"),
    (["sh", "missing.exr"], "not found"),
    (["sh", "studio", "--bands", "9"], "--bands must be in [1, 5]"),
    (["eval", "bp-lambert", "--dirs", "{tmp}/missing.npy", "--out", "{tmp}/o.npy"], "no such file"),
    (["eval", "bp-lambert", "--dirs", "{tmp}/bad_shape.npy", "--out", "{tmp}/o.npy"], "shape (n, 2, 3)"),
    (["eval", "bp-lambert", "--dirs", "{tmp}/not_npy.npy", "--out", "{tmp}/o.npy"], "not a readable .npy"),
    (["eval", "bp-lambert", "--dirs", "{tmp}/nan.npy", "--out", "{tmp}/o.npy"], "NaN or Inf"),
    (["eval", "bp-lambert", "--dirs", "{tmp}/ints.npy", "--out", "{tmp}/o.npy"], "float array"),
])
def test_bad_input_is_a_clean_error(tmp_path, args, message):
    np.save(tmp_path / "bad_shape.npy", np.zeros((4, 3)))
    np.save(tmp_path / "nan.npy", np.full((2, 2, 3), np.nan))
    np.save(tmp_path / "ints.npy", np.zeros((2, 2, 3), np.int32))
    (tmp_path / "not_npy.npy").write_text("hello")
    result = lookdev(*[a.format(tmp=tmp_path) for a in args])
    assert_clean_error(result, message)
    assert not (tmp_path / "a.png").exists() and not (tmp_path / "o.npy").exists()


def test_unknown_flag_is_an_argparse_error():
    result = lookdev("render", "--frobnicate")
    assert result.returncode == 2 and "unrecognized arguments" in result.stderr


@pytest.mark.gpu
@pytest.mark.parametrize("config", ["bp-lambert", "layered-bp-oren-nayar:absorption=linear"])
def test_eval_gpu_matches_reference(tmp_path, config):
    from lookdev.shading.directions import direction_grid

    np.save(tmp_path / "dirs.npy", direction_grid(7, 9))
    outs = []
    for extra in ([], ["--reference"]):
        out = tmp_path / f"out{len(outs)}.npy"
        result = lookdev("eval", config, "--dirs", str(tmp_path / "dirs.npy"), "--out", str(out),
                         "--set", "shininess=80", "--set", "base_ior=1.9", *extra)
        assert result.returncode == 0, result.stderr
        outs.append(np.load(out))
    gpu, ref = outs
    assert gpu.shape == ref.shape == (len(np.load(tmp_path / "dirs.npy")), 3)
    scale = np.maximum(np.abs(ref), 1e-3 * np.abs(ref).max())
    assert (np.abs(gpu - ref) / scale).max() < 1e-4


def test_sh_listing_names_its_convention_and_matches_the_projection():
    from lookdev import HDRI_DIR
    from lookdev.environment import sh
    from lookdev.environment.image import load_environment

    result = lookdev("sh", "studio", "--bands", "3", "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert "ordered by l, then m from -l to l" in data["convention"] and "+Y up" in data["convention"]
    coeffs = np.array(data["coefficients"])
    assert coeffs.shape == (9, 3)
    np.testing.assert_allclose(coeffs, sh.project(load_environment(HDRI_DIR / "studio.exr").radiance, 3), rtol=1e-12)
    text = lookdev("sh", "studio", "--bands", "2").stdout
    assert text.count("\nL1") == 3


def test_info_reports_the_renderer():
    result = lookdev("info")
    assert result.returncode == 0 and "GL renderer:" in result.stdout and "moderngl" in result.stdout


@pytest.mark.gpu
def test_lights_from_the_command_line(tmp_path):
    from lookdev.io.images import read_image

    out = tmp_path / "lit.exr"
    result = lookdev("render", "--mesh", "bunny", "--env", "none", "--light", "0,1,1", "--light=-1,0.2,0.5,0.5",
                     "--size", "64x48", "--out", str(out))
    assert result.returncode == 0, result.stderr
    image, meta = read_image(out)
    assert json.loads(meta["lookdev:settings"])["lights"][1] == {"direction": [-1.0, 0.2, 0.5], "weight": 0.5}
    assert image.max() > 0.5
