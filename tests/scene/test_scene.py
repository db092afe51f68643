"""Scene TOML files: what they may hold, and what a bad one gets."""

import pytest

from lookdev.errors import LookdevError
from lookdev.scene.scene import Scene, load_scene, parse_size


def write(tmp_path, text, name="scene.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_full_scene_round_trip(tmp_path):
    path = write(tmp_path, """
mesh = "bunny"
environment = "none"
config = "layered-bp-lambert:absorption=linear"
[params]
base_color = [0.5, 0.2, 0.1]
coat_shininess = 500
[[lights]]
direction = [1, 1, 1]
weight = 2.0
[camera]
yaw = 30
[view]
tonemap = "neutral"
width = 320
height = 240
""")
    scene = load_scene(path)
    assert scene.environment is None and scene.environment_path() is None
    assert scene.mesh_path().name == "bunny.ply"
    assert scene.params["base_color"] == (0.5, 0.2, 0.1)
    assert scene.lights[0].weight == 2.0 and scene.camera.yaw == 30
    assert (scene.width, scene.height, scene.tonemap) == (320, 240, "neutral")
    assert scene.shader_config().absorption == "linear"


@pytest.mark.parametrize("text, message", [
    ("meshh = 'bunny'", "unknown key.*meshh"),
    ("[params]\nshininess = -1", "'shininess' = -1 is out of its range"),
    ("[params]\nnope = 1", "unknown parameter 'nope'"),
    ("config = 'nope'", "unknown configuration 'nope'"),
    ("[[lights]]\ndirection = [0, 0, 0]", "zero vector"),
    ("[[lights]]\ndirection = [0, 1]", "three numbers"),
    ("[view]\nwidth = 0", "out of range"),
    ("[view]\ntonemap = 'filmic'", "view.tonemap"),
    ("[camera]\nyaw = 'left'", "camera.yaw"),
    ("mesh = ", "not valid TOML"),
])
def test_bad_scene_files_name_the_problem(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(LookdevError, match=message) as info:
        load_scene(path)
    assert str(path) in str(info.value)


def test_missing_and_non_text_scene_files(tmp_path):
    with pytest.raises(LookdevError, match="no such file"):
        load_scene(tmp_path / "missing.toml")
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(LookdevError):
        load_scene(binary)


def test_missing_assets_are_named():
    scene = Scene(mesh="no_such_mesh")
    with pytest.raises(LookdevError, match="mesh 'no_such_mesh' not found.*bunny"):
        scene.mesh_path()


def test_sizes():
    assert parse_size("640x360") == (640, 360)
    for bad in ("640", "axb", "0x10", "10x99999"):
        with pytest.raises(LookdevError):
            parse_size(bad)
