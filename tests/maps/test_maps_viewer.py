"""The viewer's maps and parts section in a real window (Xvfb): a map loaded beside a slider changes the
picture without recompiling on gain edits, a bad map leaves the scene and says why, a part can be overridden
with the current material."""


import pytest

from lookdev.scene.scene import Scene
from tests.maps.test_maps import checker_png
from tests.mesh.test_parts import pbr, two_part_glb

SIZE = (320, 180)


@pytest.mark.window
def test_maps_and_parts_in_the_viewer(tmp_path):
    from lookdev.viewer.app import ViewerApp

    glb = two_part_glb(tmp_path / "two.glb", [pbr(baseColorFactor=[1.0, 0.0, 0.0, 1.0]),
                                              pbr(baseColorFactor=[0.0, 0.0, 1.0, 1.0])])
    checker_png(tmp_path / "checker.png")
    app = ViewerApp(Scene(mesh=str(glb), environment="studio", width=SIZE[0], height=SIZE[1]), size=SIZE,
                    vsync=False, strict=True, fence_every=1)
    try:
        app.ui.expand_all = True
        maps = app.ui.maps_panel.actions
        app.frame()
        before, _ = app.compositor.capture(app.state, SIZE)
        assert not maps.set_map("base_color", str(tmp_path / "missing.png"))
        assert not maps.set_map("shininess", str(tmp_path / "checker.png"))          # 3 channels, scalar map
        assert app.state.scene.maps == {} and len(app.state.errors()) == 2
        assert "missing.png: no such file" in app.state.errors()[0].text
        assert maps.set_map("base_color", str(tmp_path / "checker.png"))
        app.frame()
        mapped, _ = app.compositor.capture(app.state, SIZE)
        assert (mapped != before).any()
        count = app.renderer.programs.compile_count
        assert maps.set_gain("base_color", 0.5) and not maps.set_gain("base_color", 3.0)   # 3: out of [0, 1]
        app.frame()
        assert app.renderer.programs.compile_count == count
        maps.clear_map("base_color")
        from tests.shading.test_normal_map import N_TILTED, constant_normal_map

        constant_normal_map(tmp_path / "n.exr", N_TILTED)
        assert maps.set_map("normal", str(tmp_path / "n.exr"))
        app.frame()                                # the section now shows the normal_strength slider
        assert app.actions.set_param(app.state.focus, "normal_strength", 0.5)
        app.frame()
        maps.clear_map("normal")
        maps.override_part(0, True)
        app.frame()
        overridden, _ = app.compositor.capture(app.state, SIZE)
        assert (overridden != before).any() and 0 in app.state.scene.part_overrides
        assert not [m for m in app.state.errors() if "interface error" in m.text]
    finally:
        app.close()
