"""The viewer's "export material" action: the focused lane's material to MaterialX / USD / glTF, its notes in the
message log, and a refusal (bad extension, an output that is an input) that writes nothing."""

import pytest

from lookdev import ASSET_DIR
from lookdev.scene.scene import Light, Scene

pytest.importorskip("MaterialX")


@pytest.fixture
def app():
    from lookdev.viewer.app import ViewerApp

    scene = Scene(mesh=str(ASSET_DIR / "meshes" / "bunny.ply"), environment=None,
                  lights=[Light((0.3, 1.0, 0.5))], width=320, height=180)
    a = ViewerApp(scene, size=(320, 180), vsync=False, strict=True, warm_up=False)
    yield a
    a.close()


@pytest.mark.window
def test_export_writes_the_focused_lanes_material(app, tmp_path):
    from lookdev.interchange.readback import material_of_file

    act = app.actions
    assert act.add_lane("layered-bp-lambert") == 1 and act.focus(1)
    app.frame()
    path = act.export_material(str(tmp_path / "look.mtlx"))
    assert path is not None and path.is_file()
    text, values, _, _ = material_of_file(path)
    assert text.startswith("layered-bp-lambert")
    assert any("export note" in m.text for m in app.state.messages)
    assert act.export_material(str(tmp_path / "look.gltf")) is not None
    assert (tmp_path / "look.bin").is_file()


@pytest.mark.window
def test_bad_exports_write_nothing(app, tmp_path):
    act = app.actions
    assert act.export_material(str(tmp_path / "look.obj")) is None
    assert "must end in" in app.state.messages[-1].text
    # the mesh itself as the output of a glTF export: refused
    mesh = tmp_path / "bunny.gltf"
    from lookdev.cli import main

    assert main(["export", "--mesh", str(ASSET_DIR / "meshes" / "teapot.ply"), "--to", "gltf",
                 "--out", str(mesh)]) == 0
    before = mesh.read_bytes()
    assert act.load_mesh(str(mesh))
    assert act.export_material(str(mesh)) is None
    assert "refusing to overwrite an input" in app.state.messages[-1].text
    assert mesh.read_bytes() == before
