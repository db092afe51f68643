"""The mesh's up axis: a Z-up mesh turned to the +Y-up world on load (and framed standing), glTF refusing z,
bad values named in the error."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from lookdev.errors import LookdevError
from lookdev.mesh.load import load_mesh
from lookdev.scene.scene import Scene, load_scene
from lookdev.mesh.upaxis import check_up, oriented, z_up_to_y_up

ROOT = Path(__file__).resolve().parents[2]


def tall_z_cylinder(tmp_path) -> Path:
    """A cylinder 4 units tall along +Z (trimesh's default axis), 1 wide: a Z-up 'standing' mesh."""
    path = tmp_path / "post.stl"
    post = trimesh.creation.cylinder(radius=0.5, height=4.0, sections=32)
    post.apply_translation([0.3, -0.2, 2.0])                                # standing on z = 0, off the axis
    post.export(path)
    return path


def test_z_up_becomes_y_up_by_a_rotation_about_x():
    v = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]], np.float32)
    np.testing.assert_array_equal(z_up_to_y_up(v), [[0, 1, 0], [0, 0, -1], [1, 0, 0]])
    r = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], float)                 # the same map as a matrix
    assert np.allclose(r @ r.T, np.eye(3)) and np.isclose(np.linalg.det(r), 1.0)   # a rotation, no mirror


def test_a_z_up_mesh_stands_and_is_framed_standing(tmp_path):
    mesh = load_mesh(tall_z_cylinder(tmp_path))
    file = mesh.file_positions()
    extent = file.max(axis=0) - file.min(axis=0)
    assert extent[2] == pytest.approx(4.0, rel=1e-5)                        # on its side in a Y-up world
    turned = oriented(mesh, "z")
    file = turned.file_positions()
    extent = file.max(axis=0) - file.min(axis=0)
    assert extent[1] == pytest.approx(4.0, rel=1e-5) and extent[2] == pytest.approx(1.0, abs=1e-3)
    np.testing.assert_allclose(file, z_up_to_y_up(mesh.file_positions()), atol=1e-5)
    assert turned.radius == pytest.approx(mesh.radius)
    np.testing.assert_allclose(turned.center, [0.3, 2.0, 0.2], atol=1e-5)
    assert np.allclose(np.linalg.norm(turned.normals, axis=1), 1.0, atol=1e-5)
    assert oriented(mesh, "y") is mesh


@pytest.mark.gpu
def test_rendered_standing_with_up_z(tmp_path, gl_ctx):
    """Headless frames of the post: seen end-on (a disc) without --up z, standing (taller than wide) with it."""
    from lookdev.render.headless import Offscreen, load_scene_assets
    from lookdev.render.renderer import Renderer

    path = tall_z_cylinder(tmp_path)
    shapes = {}
    for up in ("y", "z"):
        scene = Scene(mesh=str(path), environment=None, width=160, height=160, up=up)
        scene.camera.pitch = 0.0
        renderer = Renderer(gl_ctx)
        load_scene_assets(renderer, scene)
        target = Offscreen(gl_ctx, (160, 160))
        try:
            rgb = target.frame(renderer, scene).astype(int)
        finally:
            target.release()
        rows, cols = np.nonzero(np.abs(rgb - rgb[0, 0]).max(axis=2) > 3)
        shapes[up] = (rows.max() - rows.min() + 1, cols.max() - cols.min() + 1)
    h, w = shapes["y"]
    assert abs(h - w) <= 3                                                   # end-on: a disc
    h, w = shapes["z"]
    assert h > 3 * w                                                         # standing up


def test_bad_up_axes_are_named(tmp_path):
    with pytest.raises(LookdevError, match="one of y, z"):
        check_up("x")
    with pytest.raises(LookdevError, match="glTF is \\+Y up"):
        check_up("z", "robot.glb")
    scene_file = tmp_path / "s.toml"
    scene_file.write_text('[view]\nup = "x"\n')
    with pytest.raises(LookdevError, match="view.up.*one of y, z"):
        load_scene(scene_file)
    scene_file.write_text('[view]\nup = "z"\n')
    assert load_scene(scene_file).up == "z"
    result = subprocess.run([sys.executable, "-m", "lookdev", "render", "--up", "x", "--out",
                             str(tmp_path / "a.png")], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert result.returncode == 2 and "--up" in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "a.png").exists()


def test_presets_keep_the_up_axis(tmp_path):
    from lookdev.scene.presets import load_preset, save_preset

    scene = Scene(up="z")
    path = save_preset(scene, tmp_path / "look.toml")
    assert load_preset(str(path), Scene()).up == "z"
