"""End to end: the headless render writes images with provenance, and refuses bad input without writing."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lookdev.errors import LookdevError
from lookdev.scene.scene import Light, Scene

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.gpu


def small_scene(**kw):
    return Scene(width=96, height=64, **kw)


def test_png_and_exr_carry_the_settings(tmp_path, gl_ctx):
    from lookdev.render.headless import render_to_file
    from lookdev.io.images import read_image

    scene = small_scene(mesh="bunny", config="bp-oren-nayar")
    scene.params.set("exposure", 1.0)
    render_to_file(scene, tmp_path / "a.png")
    render_to_file(scene, tmp_path / "a.exr")
    png, png_meta = read_image(tmp_path / "a.png")
    exr, exr_meta = read_image(tmp_path / "a.exr")
    assert png.shape == (64, 96, 3) and exr.shape == (64, 96, 3) and exr.dtype == np.float32
    for meta in (png_meta, exr_meta):
        settings = json.loads(meta["lookdev:settings"])
        assert settings["config"] == "bp-oren-nayar" and settings["params"]["exposure"] == 1.0
        assert "llvmpipe" in meta["lookdev:renderer"] or meta["lookdev:renderer"]
        assert meta["lookdev:version"]
    assert np.isfinite(exr).all() and exr.max() > 0
    assert png.std() > 0.01   # not a flat image


def test_without_environment_uses_lights(tmp_path, gl_ctx):
    from lookdev.render.headless import render_to_file
    from lookdev.io.images import read_image

    scene = small_scene(mesh="teapot", environment=None, lights=[Light((0.0, 1.0, 1.0))])
    render_to_file(scene, tmp_path / "t.exr")
    exr, _ = read_image(tmp_path / "t.exr")
    assert exr.max() > 0.18 + 1e-3   # brighter than the plain background somewhere: the lit teapot


def test_black_render_is_refused(tmp_path, gl_ctx):
    from lookdev.render.headless import render_to_file

    scene = small_scene(mesh="bunny", environment=None)
    scene.params.set("exposure", -20.0)
    with pytest.raises(LookdevError, match="black everywhere"):
        render_to_file(scene, tmp_path / "b.png")
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("make_bad, message", [
    (lambda p: p.write_text("not an image"), "environment"),
    (lambda p: p.write_bytes(Path(ROOT / "hdri" / "studio.exr").read_bytes()[:5000]), "environment"),
])
def test_bad_environment_file_on_the_command_line(tmp_path, make_bad, message):
    bad = tmp_path / "bad.exr"
    make_bad(bad)
    result = subprocess.run([sys.executable, "-m", "lookdev", "render", "--env", str(bad), "--size", "64x32",
                             "--out", str(tmp_path / "o.png")], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "bad.exr" in result.stderr
    assert not (tmp_path / "o.png").exists()


@pytest.mark.parametrize("make_bad", [
    lambda p: p.write_text("ply\nformat ascii 1.0\nelement vertex 0\nend_header\n"),
    lambda p: p.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                           "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n"),
    lambda p: p.write_bytes(b"\x00\x01garbage"),
])
def test_bad_mesh_file_on_the_command_line(tmp_path, make_bad):
    bad = tmp_path / "bad.ply"
    make_bad(bad)
    result = subprocess.run([sys.executable, "-m", "lookdev", "render", "--mesh", str(bad), "--size", "64x32",
                             "--out", str(tmp_path / "o.png")], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    assert "bad.ply" in result.stderr
    assert not (tmp_path / "o.png").exists()


def test_default_scene_from_the_command_line(tmp_path):
    result = subprocess.run([sys.executable, "-m", "lookdev", "render", "--size", "160x90", "--out",
                             str(tmp_path / "d.png"), "--timings", str(tmp_path / "t.json")],
                            capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert result.returncode == 0, result.stderr
    timings = json.loads((tmp_path / "t.json").read_text())
    assert timings["frame_ms"]["surface"] > 0 and "finish-fenced" in timings["method"]


def test_culling_does_not_change_the_shader_ball(gl_ctx):
    from lookdev.render.headless import load_scene_assets
    from lookdev.render.renderer import Renderer

    r = Renderer(gl_ctx)
    scene = small_scene(config="layered-bp-lambert")
    load_scene_assets(r, scene)
    images = []
    for two_sided in (False, True):
        scene.two_sided = two_sided
        r.render_hdr(scene, (scene.width, scene.height))
        images.append(r.read_hdr((scene.width, scene.height)))
    np.testing.assert_array_equal(images[0], images[1])   # the shader ball shows no back face
