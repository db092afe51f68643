"""Hostile input, round two: outputs that would overwrite inputs, camera and light values out of range, strict
TOML types, loader failures with the wrong message, and what the command line does with a closed pipe. Each case
ends in `lookdev: error: ...`, exit 2, no traceback and nothing written (or in a correct result)."""

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from lookdev import HDRI_DIR
from lookdev.cli import main
from lookdev.errors import AssetError, LookdevError
from lookdev.mesh.load import from_trimesh, load_mesh
from lookdev.scene.scene import load_scene

ROOT = Path(__file__).resolve().parents[2]


def run(capsys, *args):
    rc = main([str(a) for a in args])
    return rc, capsys.readouterr().err


def digest(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def assert_refused(capsys, args, message):
    rc, err = run(capsys, *args)
    assert rc == 2, err
    assert err.startswith("lookdev: error: ") and message in err, err


# -- outputs that resolve to inputs ---------------------------------------------------------------------------

def test_render_refuses_to_overwrite_its_environment(tmp_path, capsys):
    env = tmp_path / "env.exr"
    shutil.copy(HDRI_DIR / "studio.exr", env)
    before = digest(env)
    assert_refused(capsys, ["render", "--env", env, "--out", env], "refusing to overwrite an input")
    (tmp_path / "link.exr").symlink_to(env)
    assert_refused(capsys, ["render", "--env", env, "--out", tmp_path / "link.exr"], "is the environment")
    os.link(env, tmp_path / "hard.exr")
    assert_refused(capsys, ["render", "--env", tmp_path / "hard.exr", "--out", env], "is the environment")
    assert digest(env) == before


def test_render_refuses_timings_onto_the_scene_file_or_the_output(tmp_path, capsys):
    scene = tmp_path / "s.toml"
    scene.write_text('environment = "none"\n[[lights]]\ndirection = [0, 1, 1]\n')
    before = digest(scene)
    assert_refused(capsys, ["render", scene, "--timings", scene, "--out", tmp_path / "a.png"], "is the scene file")
    assert digest(scene) == before
    assert_refused(capsys, ["render", scene, "--timings", tmp_path / "a.png", "--out", tmp_path / "a.png"],
                   "are the same file")
    assert_refused(capsys, ["render", scene, "--timings", tmp_path, "--out", tmp_path / "a.png"], "is a folder")
    assert not (tmp_path / "a.png").exists()


def test_eval_refuses_to_overwrite_its_directions(tmp_path, capsys):
    dirs = tmp_path / "d.npy"
    np.save(dirs, np.tile([[0.0, 0.0, 1.0]], (4, 2, 1)))
    before = digest(dirs)
    assert_refused(capsys, ["eval", "bp-lambert", "--dirs", dirs, "--out", dirs], "is the --dirs file")
    assert digest(dirs) == before


def test_eval_npz_is_a_clean_error(tmp_path, capsys):
    np.savez(tmp_path / "d.npz", a=np.zeros((2, 2, 3)))
    assert_refused(capsys, ["eval", "bp-lambert", "--dirs", tmp_path / "d.npz", "--out", tmp_path / "o.npy"],
                   "an .npz archive")
    assert not (tmp_path / "o.npy").exists()


@pytest.mark.parametrize("command, existing", [("report", "report.md"), ("stress", "stress.json")])
def test_report_and_stress_never_replace_files_they_did_not_write(tmp_path, capsys, command, existing):
    (tmp_path / existing).write_text("committed\n")
    assert_refused(capsys, [command, "--quick", "--out", tmp_path, "--no-progress"], "pass --force")
    assert (tmp_path / existing).read_text() == "committed\n"
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert_refused(capsys, [command, "--quick", "--out", blocker / "sub", "--no-progress"],
                   "cannot create the folder")


def test_the_report_default_folder_is_protected_from_the_repository_root(capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    if not (ROOT / "docs" / "report.md").exists():
        pytest.skip("no committed docs/report.md")
    before = digest(ROOT / "docs" / "report.md")
    assert_refused(capsys, ["report", "--quick", "--no-progress"], "docs' already holds report.md")
    assert digest(ROOT / "docs" / "report.md") == before


def test_view_shader_root_must_be_a_folder(tmp_path, capsys):
    assert_refused(capsys, ["view", "--shader-root", tmp_path / "missing"], "is not a folder")


def test_closed_stdout_is_quiet():
    # stdout is a pipe whose reader is already gone (`lookdev sh studio | head` once head has quit)
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        proc = subprocess.run([sys.executable, "-m", "lookdev", "sh", "studio", "--bands", "5"], stdout=write_end,
                              stderr=subprocess.PIPE, text=True, cwd=ROOT, timeout=120)
    finally:
        os.close(write_end)
    assert "Traceback" not in proc.stderr and "BrokenPipeError" not in proc.stderr, proc.stderr
    assert proc.returncode == 141


# -- scene files: camera, lights, strict types ----------------------------------------------------------------

def scene_file(tmp_path, text):
    path = tmp_path / "scene.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, message", [
    ("camera = 5", "[camera] must be a table"),
    ("camera = [1, 2]", "[camera] must be a table"),
    ("view = 'big'", "[view] must be a table"),
    ("params = 3", "[params] must be a table"),
    ("[camera]\nfov_y = 0", "'camera.fov_y' = 0 is out of its range (0, 180)"),
    ("[camera]\nfov_y = 180", "'camera.fov_y' = 180 is out of its range (0, 180)"),
    ("[camera]\nfov_y = -20", "'camera.fov_y' = -20 is out of its range"),
    ("[camera]\ndistance = 0", "'camera.distance' = 0 is out of its range (0, 1000)"),
    ("[camera]\ndistance = -2", "'camera.distance' = -2 is out of its range"),
    ("[camera]\ndistance = 1e308", "'camera.distance' = 1e+308 is out of its range"),
    ("[camera]\ndistance = inf", "'camera.distance' must be a finite number"),
    ("[camera]\npitch = 90", "'camera.pitch' = 90 is out of its range [-89, 89]"),
    ("[camera]\nyaw = true", "'camera.yaw' must be a finite number"),
    ("[[lights]]\ndirection = [1e308, 1, 0]", "direction components must be within"),
    ("[[lights]]\ndirection = [0, 1, 0]\nweight = 1e308", "weight = 1e+308 is out of its range [0, 10000]"),
    ("[[lights]]\ndirection = [0, 1e-9, 0]", "zero vector"),
    ("[params]\nbase_color = \"111\"", "'base_color' must be an RGB triple of numbers, got '111'"),
    ("[params]\nbase_color = [true, false, true]", "'base_color' must be an RGB triple of numbers"),
    ("[params]\nshininess = \"64\"", "'shininess' must be a number, got '64'"),
    ("[params]\nshininess = true", "'shininess' must be a number"),
    ("params = " + "[" * 5000 + "]" * 5000, "nested too deeply"),
])
def test_bad_scene_values(tmp_path, text, message):
    path = scene_file(tmp_path, text)
    with pytest.raises(LookdevError) as info:
        load_scene(path)
    assert message in str(info.value) and str(path) in str(info.value)


def test_bad_scene_value_on_the_command_line(tmp_path, capsys):
    path = scene_file(tmp_path, "[camera]\nfov_y = 0")
    assert_refused(capsys, ["render", path, "--out", tmp_path / "a.png"], "camera.fov_y")
    assert not (tmp_path / "a.png").exists()


def test_large_light_components_normalise_without_overflow():
    from lookdev.scene.scene import light_from_table

    light = light_from_table({"direction": [1e30, 1e30, 0.0]}, "l")
    np.testing.assert_allclose(light.unit(), [2 ** -0.5, 2 ** -0.5, 0.0])


def test_camera_ranges_accept_their_insides(tmp_path):
    scene = load_scene(scene_file(tmp_path, "[camera]\nfov_y = 179.5\ndistance = 999\npitch = -89\nyaw = 720"))
    assert scene.camera.fov_y == 179.5 and scene.camera.distance == 999 and scene.camera.pitch == -89


# -- meshes ---------------------------------------------------------------------------------------------------

def test_folder_and_device_as_mesh(tmp_path):
    folder = tmp_path / "m.ply"
    folder.mkdir()
    with pytest.raises(AssetError, match="is a folder"):
        load_mesh(folder)
    if Path("/dev/zero").exists():
        with pytest.raises(AssetError, match="not a regular file"):
            load_mesh("/dev/zero")


def test_garbage_binary_stl_says_what_is_wrong(tmp_path):
    path = tmp_path / "junk.stl"
    path.write_bytes(bytes(range(256)) * 7)
    with pytest.raises(AssetError) as info:
        load_mesh(path)
    assert "charset" not in str(info.value) and "junk.stl" in str(info.value)


def test_draco_compressed_glb_loads(tmp_path):
    from trimesh.exchange.gltf import export_glb

    ball = trimesh.creation.icosphere(subdivisions=2)
    data = export_glb(trimesh.Scene(ball), extension_draco=True)
    assert b"KHR_draco_mesh_compression" in data
    path = tmp_path / "draco.glb"
    path.write_bytes(data)
    mesh = load_mesh(path)
    assert mesh.triangles == len(ball.faces)
    np.testing.assert_allclose(np.linalg.norm(mesh.file_positions(), axis=1), 1.0, atol=1e-3)   # 14-bit quantised


@pytest.mark.parametrize("offset, scale", [(1e5, 1.0), (1e7, 1.0), (0.0, 1e20), (0.0, 1e-20), (-3e9, 1e4)])
def test_far_huge_and_tiny_meshes_frame_like_the_unit_mesh(offset, scale):
    ball = trimesh.creation.icosphere(subdivisions=3)
    unit = from_trimesh(ball, "unit")
    moved = from_trimesh(trimesh.Trimesh(ball.vertices * scale + offset, ball.faces, process=False), "moved")
    assert len(np.unique(moved.positions, axis=0)) == len(ball.vertices)
    np.testing.assert_allclose(moved.positions, unit.positions, atol=2e-6)
    np.testing.assert_allclose(moved.normals, unit.normals, atol=1e-5)
    assert moved.radius == pytest.approx(scale, rel=1e-6)


def test_mesh_whose_extent_overflows_is_refused():
    ball = trimesh.creation.icosphere(subdivisions=1)
    huge = trimesh.Trimesh(np.sign(ball.vertices) * 1.5e308, ball.faces, process=False)
    with pytest.raises(AssetError, match="extent is not finite"):
        from_trimesh(huge, "huge")


# -- environments ---------------------------------------------------------------------------------------------

def test_environment_values_beyond_half_floats_are_clamped_and_counted():
    from lookdev.environment import sh
    from lookdev.environment.image import HALF_MAX, Environment

    rgb = np.full((16, 32, 3), 0.5, np.float32)
    rgb[3, 4] = 3e38
    env = Environment.from_array(rgb, "hot")
    assert env.fixed["over_half"] == 3 and env.radiance.max() == HALF_MAX
    assert "3 over_half" in env.summary()
    assert np.isfinite(sh.project(env.radiance, 3)).all()


@pytest.mark.gpu
def test_render_of_an_overflowing_environment_succeeds(tmp_path, capsys):
    from lookdev.io.images import write_exr_atomic

    rgb = np.full((64, 128, 3), 0.5, np.float32)
    rgb[10:12, 20:24] = 3e38
    write_exr_atomic(tmp_path / "hot.exr", rgb)
    rc, err = run(capsys, "render", "--env", tmp_path / "hot.exr", "--size", "64x36", "--out", tmp_path / "a.exr")
    assert rc == 0, err
    assert "over_half" in err and "bug in a shading model" not in err


# -- temporaries of killed writes -----------------------------------------------------------------------------

def test_stale_temporary_of_a_killed_write_is_removed_by_the_next_write(tmp_path):
    from lookdev.io.atomic import write_text_atomic

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    out = tmp_path / "result.json"
    stale = tmp_path / f".result.json.lookdev-{dead.pid}-abcd1234.tmp"
    live = tmp_path / f".result.json.lookdev-{os.getpid()}-efgh5678.tmp"     # a write in progress: kept
    other = tmp_path / ".other.json.lookdev-1-x.tmp"                         # another destination: kept
    for p in (stale, live, other):
        p.write_bytes(b"\0" * 1024)
    write_text_atomic(out, "{}")
    assert out.read_text() == "{}"
    assert not stale.exists() and live.exists() and other.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([out.name, live.name, other.name])


def write_double_ply(path: Path, vertices: np.ndarray, faces: np.ndarray) -> None:
    """An ASCII PLY with double-precision positions (trimesh writes float32, which would quantise the file)."""
    lines = ["ply", "format ascii 1.0", f"element vertex {len(vertices)}", "property double x", "property double y",
             "property double z", f"element face {len(faces)}", "property list uchar int vertex_indices",
             "end_header"]
    lines += [" ".join(repr(float(c)) for c in v) for v in vertices]
    lines += ["3 " + " ".join(str(int(i)) for i in f) for f in faces]
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.gpu
def test_huge_far_and_tiny_meshes_render_like_the_unit_mesh(tmp_path, capsys):
    from lookdev.io.images import read_image

    ball = trimesh.creation.icosphere(subdivisions=3)
    images = {}
    for label, scale, offset in (("unit", 1.0, 0.0), ("huge", 1e30, 0.0), ("tiny", 1e-20, 0.0),
                                 ("far", 1.0, 1e7)):
        path = tmp_path / f"{label}.ply"
        write_double_ply(path, ball.vertices * scale + offset, ball.faces)
        assert load_mesh(path).file_positions().max() == pytest.approx(scale + offset, rel=1e-6)
        out = tmp_path / f"{label}.exr"
        rc, err = run(capsys, "render", "--mesh", path, "--env", "none", "--light", "0,1,1", "--size", "64x48",
                      "--out", out)
        assert rc == 0, err
        images[label] = read_image(out)[0]
    for label in ("huge", "tiny", "far"):
        np.testing.assert_allclose(images[label], images["unit"], atol=2e-3, err_msg=label)
