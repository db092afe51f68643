"""The interactive viewer: state and layout (no GL), presets, and a real window under Xvfb driven through the
controller the interface's callbacks call (`ViewerActions`).

Screenshots are compared with the headless job's render of the same state (`lookdev.render.headless.render_to_file`)
with a tolerance of 1/255 per channel for the PNG and 1e-6 relative for the EXR; on one Mesa build both
front doors produce identical pixels, so the comparison is in fact exact here.
"""

import dataclasses
import os
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest

from lookdev import ASSET_DIR, SHADER_DIR
from lookdev.registry.config import CHOICES, CONFIGS, parse_config
from lookdev.errors import LookdevError
from lookdev.scene.scene import Light, Scene
from lookdev.viewer.lanes import placements
from lookdev.registry.named_config import config_text
from lookdev.viewer.state import ViewerState


SIZE = (640, 360)


def small_mesh() -> Path:
    return ASSET_DIR / "meshes" / "bunny.ply"   # bundled


# -- state, no GL -------------------------------------------------------------------------------------------
def test_config_text_round_trips_every_choice():
    for name, (cfg, _) in CONFIGS.items():
        assert parse_config(config_text(name, cfg)) == cfg
        for choice, values in CHOICES.items():
            for value in values:
                changed = dataclasses.replace(cfg, **{choice: value})
                # a choice that does not apply is left out of the text: equal up to `canonical`
                assert parse_config(config_text(name, changed)).canonical() == changed.canonical()
        layered = dataclasses.replace(cfg, layered=not cfg.layered, sh_bands=5)
        assert parse_config(config_text(name, layered)) == layered


def test_linked_and_unlinked_values():
    scene = Scene()
    state = ViewerState.from_scene(scene)
    assert state.lanes[0].params is scene.params          # lane 0 writes into the scene's values
    state.add_lane("bp-oren-nayar")
    assert state.set_param(1, "base_color", (0.1, 0.2, 0.3)) == [0, 1]
    assert scene.params["base_color"] == (0.1, 0.2, 0.3)
    state.link("sigma", False)
    assert state.set_param(1, "sigma", 0.9) == [1]
    assert state.lanes[0].params["sigma"] == 0.5 and state.differing("sigma")
    state.link("sigma", True, source=1)                   # relinking copies the source lane's value
    assert state.lanes[0].params["sigma"] == 0.9 and not state.differing("sigma")
    with pytest.raises(LookdevError, match="out of its range"):
        state.set_param(0, "sigma", 11.0)
    with pytest.raises(LookdevError, match="unknown parameter"):
        state.set_param(0, "nope", 1.0)
    state.remove_lane(0)                                  # the surviving lane's values move into the scene's
    assert state.lanes[0].params is scene.params and state.lanes[0].base == "bp-oren-nayar"


def test_lighting_locked_to_the_camera_turns_with_its_orbit():
    scene = Scene(lights=[Light((0.0, 0.0, 1.0))])
    scene.camera.yaw, scene.camera.pitch = 90.0, 0.0
    state = ViewerState.from_scene(scene)
    world = state.lane_scene(0)
    assert world.params["env_rotation"] == 0.0 and world.lights[0].direction == (0.0, 0.0, 1.0)
    state.lighting = "camera"
    locked = state.lane_scene(0)
    assert locked.params["env_rotation"] == pytest.approx(90.0)
    np.testing.assert_allclose(locked.lights[0].direction, scene.camera.eye() / scene.camera.distance, atol=1e-9)
    assert scene.params["env_rotation"] == 0.0            # the stored value is untouched


def test_layouts_cover_the_view_once():
    for n in (1, 2, 3, 4):
        cells = placements("grid", n, (1280, 720))
        assert len(cells) == n and len({p.offset for p in cells}) == n
        assert all(p.size == cells[0].size for p in cells)
    a, b = placements("wipe", 2, (1280, 720), wipe=0.3)
    assert a.lane == 0 and b.lane == 1 and a.size == b.size == (1280, 720)
    assert a.rect() == (0, 0, 384, 720) and b.rect() == (384, 0, 896, 720)
    assert [p.lane for p in placements("wipe", 3, (100, 10), 1.0, (2, 0))] == [2]


def test_value_drags_reach_only_warmed_programs():
    from lookdev.viewer.app import reachable_configs

    scene = Scene()
    cfg = parse_config("bp-oren-nayar")
    reach = reachable_configs(cfg, True, 1, scene.params.values)
    assert any(not c.has_specular for c in reach)          # specular_scale dragged to 0
    assert any(c.diffuse == "lambert" for c in reach) is (cfg.roughness_source == "sigma")
    assert cfg.specialise(has_env=True, light_count=1, params=scene.params.values) in reach


# -- presets ------------------------------------------------------------------------------------------------
def test_preset_round_trip_by_name_and_path(tmp_path, monkeypatch):
    from lookdev.scene.presets import load_preset, preset_path, save_preset

    monkeypatch.setenv("LOOKDEV_PRESET_DIR", str(tmp_path / "user"))
    scene = Scene(config="layered-bp-lambert:absorption=linear", environment="none",
                  lights=[Light((0.3, 1.0, 0.2), 0.5)])
    scene.params.update({"base_color": (0.55, 0.06, 0.04), "coat_shininess": 3000.0, "exposure": -1.25})
    scene.camera.yaw, scene.tonemap, scene.background = 33.0, "neutral", False
    path = save_preset(scene, "lacquer-test")
    assert path == tmp_path / "user" / "lacquer-test.toml" and preset_path("lacquer-test") == path
    tomllib.loads(path.read_text())
    for source in ("lacquer-test", str(path)):
        back = load_preset(source, Scene())
        assert back.config == scene.config and back.params.values == scene.params.values
        assert back.environment is None and back.lights == scene.lights
        assert back.camera == scene.camera and back.tonemap == "neutral" and back.background is False
    with pytest.raises(LookdevError, match="may hold letters"):
        save_preset(scene, "bad name!")


def test_an_interrupted_preset_write_leaves_no_partial_file(tmp_path, monkeypatch):
    import lookdev.scene.presets as presets

    target = tmp_path / "look.toml"
    presets.save_preset(Scene(), target)
    before = target.read_text()
    scene = Scene()
    scene.params.set("base_color", (0.1, 0.1, 0.1))

    def crash(src, dst):
        raise KeyboardInterrupt("power cut")

    monkeypatch.setattr(presets.os, "replace", crash)
    with pytest.raises(KeyboardInterrupt):
        presets.save_preset(scene, target)
    assert target.read_text() == before                   # the old preset is intact
    assert sorted(p.name for p in tmp_path.iterdir()) == ["look.toml"]   # and no temporary file is left


# -- a real window ------------------------------------------------------------------------------------------
@pytest.fixture
def app():
    from lookdev.viewer.app import ViewerApp

    scene = Scene(mesh=str(small_mesh()), environment="studio", width=SIZE[0], height=SIZE[1])
    a = ViewerApp(scene, size=SIZE, vsync=False, strict=True, fence_every=1)
    yield a
    a.close()


def frames(app, n=2):
    for _ in range(n):
        app.frame()


def read_png_exr(base: Path):
    from lookdev.io.images import read_image

    png, meta = read_image(base.with_suffix(".png"))
    exr, _ = read_image(base.with_suffix(".exr"))
    return np.rint(png * 255).astype(np.int16), exr, meta


def headless(scene, tmp_path, name, app=None):
    """The headless job's files for `scene`, on its own EGL context (then the window's is current again)."""
    from lookdev.render.context import headless_context
    from lookdev.render.headless import render_to_file

    with headless_context():
        for ext in (".png", ".exr"):
            render_to_file(scene, tmp_path / f"{name}{ext}", log=lambda msg: None)
    if app is not None:
        app.window.make_current()
    return read_png_exr(tmp_path / name)


@pytest.mark.window
def test_screenshot_matches_the_headless_render_and_values_do_not_recompile(app, tmp_path):
    act = app.actions
    frames(app, 3)
    assert len(app.state.lanes) == 1 and app.last_frame_drew == [] and app.state.lanes[0].error is None
    while app._warm_queue:                                # let the idle frames warm the value variants
        app.frame()
    compiles = app.renderer.programs.compile_count
    for name, value in (("base_color", (0.2, 0.5, 0.8)), ("shininess", 400.0), ("specular_scale", 0.0),
                        ("specular_scale", 0.7), ("env_rotation", 45.0), ("exposure", 0.5)):
        assert act.set_param(0, name, value)
        app.frame()
        assert app.last_frame_drew == [0]                 # the frame that took the change shows it
    assert app.renderer.programs.compile_count == compiles  # value changes never compiled
    assert not act.set_param(0, "shininess", -1.0)        # validated by the declaration, nothing written
    assert app.state.lanes[0].params["shininess"] == 400.0 and "out of its range" in app.state.messages[-1].text
    assert act.set_choice(0, "config", "bp-oren-nayar") and act.set_choice(0, "tonemap", "neutral")
    app.frame()
    assert app.renderer.programs.compile_count > compiles  # structure does select (compile) programs
    shot = act.screenshot(tmp_path / "view")
    assert [p.suffix for p in shot] == [".png", ".exr"]
    png, exr, meta = read_png_exr(tmp_path / "view")
    ref_png, ref_exr, ref_meta = headless(app.state.lane_scene(0, SIZE), tmp_path, "headless", app)
    assert png.shape == ref_png.shape == (SIZE[1], SIZE[0], 3)
    assert np.abs(png - ref_png).max() <= 1
    np.testing.assert_allclose(exr, ref_exr, rtol=1e-6, atol=1e-7)
    assert meta["lookdev:settings"] == ref_meta["lookdev:settings"]
    assert meta["lookdev:config"] == "bp-oren-nayar" and meta["lookdev:version"] == ref_meta["lookdev:version"]
    assert meta["lookdev:renderer"].split(" | ")[0] == ref_meta["lookdev:renderer"].split(" | ")[0]


@pytest.mark.window
def test_lanes_wipe_difference_metrics_and_timers(app, tmp_path):
    act = app.actions
    frames(app, 2)
    assert act.add_lane("bp-oren-nayar") == 1 and act.add_lane("bp-lambert") == 2
    assert act.set_choice(1, "sh_bands", 5) and act.set_choice(1, "sh_diffuse", "eq28_29")
    frames(app, 2)
    metrics = app.compositor.wait_metrics()
    assert metrics[2] == (0.0, float("inf"))              # the same configuration: identical pixels
    assert 0.0 < metrics[1][0] < 0.2 and 10.0 < metrics[1][1] < 100.0
    # every lane is the headless render of its own state, wherever it sits in the grid
    act.screenshot(tmp_path / "grid")
    grid, _, meta = read_png_exr(tmp_path / "grid")
    cell = placements("grid", 3, SIZE)[1]
    ref, _, _ = headless(app.state.lane_scene(1, cell.size), tmp_path, "lane1", app)
    top = SIZE[1] - cell.offset[1] - cell.size[1]
    lane1 = grid[top: top + cell.size[1], cell.offset[0]: cell.offset[0] + cell.size[0]]
    assert np.abs(lane1 - ref).max() <= 1
    assert '"lane": "B"' in meta["lookdev:lanes"] and meta["lookdev:layout"] == "grid"

    assert act.set_layout("difference")
    frames(app, 2)
    act.screenshot(tmp_path / "diff")
    diff, _, _ = read_png_exr(tmp_path / "diff")
    cells = placements("grid", 3, SIZE)
    c2 = cells[2]
    top = SIZE[1] - c2.offset[1] - c2.size[1]
    assert diff[top: top + c2.size[1], c2.offset[0]: c2.offset[0] + c2.size[0]].max() <= 1   # black: equal

    assert act.remove_lane(2) and act.set_layout("wipe") and act.set_wipe(0.25)
    frames(app, 2)
    act.screenshot(tmp_path / "wipe")
    wipe, _, _ = read_png_exr(tmp_path / "wipe")
    full0, _, _ = headless(app.state.lane_scene(0, SIZE), tmp_path, "lane0", app)
    full1, _, _ = headless(app.state.lane_scene(1, SIZE), tmp_path, "lane1full", app)
    x = SIZE[0] // 4
    assert np.abs(wipe[:, :x] - full0[:, :x]).max() <= 1 and np.abs(wipe[:, x:] - full1[:, x:]).max() <= 1

    report = app.timers.report()
    fenced = report["sections_ms"]["frame/lane1"]["fenced"]
    assert fenced["min"] > 0.0 and report["sections_ms"]["frame"]["fenced"]["min"] > 0.0
    assert app.timers.interval.min > 0.0
    if app.software:
        assert report["warning"] and report["shown_method"] == "fenced"
    rel = app.timers.relative(["frame/lane0", "frame/lane1"], "frame/lane0")
    assert rel["frame/lane0"] == pytest.approx(1.0) and rel["frame/lane1"] > 0.0


@pytest.mark.window
def test_every_panel_builds_in_every_layout(app):
    app.ui.expand_all = True
    act = app.actions
    act.add_lane("layered-bp-oren-nayar")
    for layout in ("grid", "wipe", "difference"):
        act.set_layout(layout)
        act.focus(1)
        frames(app, 2)
    act.set_choice(1, "background", "blurred")
    act.set_choice(1, "lighting", "camera")
    act.set_turntable(True, 30.0)
    frames(app, 2)
    assert app.state.background_mode == "blurred" and app.state.lanes[1].params["background_blur"] > 0
    assert not [m for m in app.state.errors() if "interface error" in m.text]


@pytest.mark.window
def test_file_errors_keep_the_scene_and_show_a_message(app, tmp_path):
    act = app.actions
    frames(app, 2)
    mesh, env = app.renderer.mesh, app.renderer.env
    bad = tmp_path / "broken.ply"
    bad.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 99\nend_header\n\x00\x01")
    assert not act.load_mesh(str(bad)) and not act.load_mesh(str(tmp_path / "missing.obj"))
    assert not act.load_environment(str(tmp_path / "missing.exr"))
    app.window._on_drop(None, [str(bad), str(tmp_path / "notes.txt")])    # glfw's drop callback
    app.frame()
    app.frame(capture_window=True)             # an auto-sized imgui window is measured in its first frame
    assert app.renderer.mesh is mesh and app.renderer.env is env
    errors = [m.text for m in app.state.errors()]
    assert len(errors) == 5 and all(("kept" in e) or ("cannot use dropped" in e) for e in errors)
    assert "broken.ply" in errors[0] and "notes.txt" in errors[-1]
    # the errors are drawn over the view (the panel beside it is not): the view is not just the lane image
    view, _ = app.compositor.capture(app.state, SIZE)
    rect = app.dock().view
    assert app.window_image.shape[:2] == app.window_size()[::-1] and rect.size == SIZE
    assert (app.window_image[rect.y: rect.y + rect.h, rect.x: rect.x + rect.w] != view).any()
    shown = [p.text for p in app.ui.error_overlay.problems(app)]
    assert any("notes.txt" in t for t in shown) and len(shown) <= 4   # the latest errors, on the view
    app.ui.error_overlay.dismiss(app.ui.error_overlay.problems(app))
    frames(app, 2)
    assert app.ui.error_overlay.problems(app) == []


@pytest.mark.window
def test_hot_reload_in_the_window_keeps_drawing_and_keeps_the_values(tmp_path):
    from lookdev.viewer.app import ViewerApp

    root = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, root)
    scene = Scene(mesh=str(small_mesh()), environment=None, width=SIZE[0], height=SIZE[1],
                  lights=[Light((0.3, 1.0, 0.5))])
    with ViewerApp(scene, size=SIZE, vsync=False, strict=True, shader_root=root, warm_up=False) as app:
        app.actions.set_param(0, "base_color", (0.9, 0.2, 0.1))
        frames(app, 2)
        before, _ = app.compositor.capture(app.state, SIZE)
        lib = root / "render/tonemap.glsl"
        text = lib.read_text()
        lines = text.splitlines()
        n = next(i for i, l in enumerate(lines, 1) if l.startswith("vec3 tonemap_aces"))
        lines[n - 1] = lines[n - 1] + " undeclared_identifier;"
        lib.write_text("\n".join(lines) + "\n")
        os.utime(lib, ns=(lib.stat().st_mtime_ns + 10**9,) * 2)
        app.actions.reload_shaders()
        app.frame()
        err = app.renderer.programs.error_text()
        assert err and f"tonemap.glsl:{n}:" in err
        assert any(f"tonemap.glsl:{n}:" in m.text for m in app.state.errors())
        assert app.state.lanes[0].params["base_color"] == (0.9, 0.2, 0.1)
        after, _ = app.compositor.capture(app.state, SIZE)
        np.testing.assert_array_equal(after, before)     # the last good program keeps drawing
        lib.write_text(text.replace("x *= 0.6;", "x *= 0.3;"))
        os.utime(lib, ns=(lib.stat().st_mtime_ns + 2 * 10**9,) * 2)
        compiles = app.renderer.programs.compile_count
        app.actions.reload_shaders()
        app.frame()
        assert app.renderer.programs.error_text() is None and app.renderer.programs.compile_count > compiles
        assert app.last_frame_drew == [0]
        changed, _ = app.compositor.capture(app.state, SIZE)
        assert (changed != before).any()


@pytest.mark.window
def test_view_command_opens_renders_and_quits():
    from lookdev.cli import main

    assert main(["view", "--mesh", str(small_mesh()), "--env", "none", "--size", "320x180", "--frames", "3"]) == 0
    assert main(["view", "--mesh", "no-such-mesh", "--frames", "1"]) == 2


def test_no_display_is_a_clear_error(monkeypatch):
    from lookdev.viewer.window import Window

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(LookdevError, match="xvfb-run"):
        Window(64, 64)


@pytest.mark.window
def test_mouse_and_keys_go_through_imgui_input(app, tmp_path, monkeypatch):
    """Input events as the glfw backend delivers them: drag to orbit, wheel to zoom, drag the wipe line,
    F12 for a screenshot, F to reset the framing."""
    from imgui_bundle import imgui

    io = imgui.get_io()
    app.ui.show_timers = False
    frames(app, 2)
    cam = app.state.scene.camera
    yaw0 = cam.yaw

    def move(x, y):
        app.window.glfw.set_cursor_pos(app.window.handle, x, y)   # the real pointer (Xvfb) ...
        io.add_mouse_pos_event(x, y)                               # ... and the event it produces
        app.frame()

    def drag(x0, x1, y=200.0, steps=5):
        move(x0, y)
        io.add_mouse_button_event(0, True)
        app.frame()
        for i in range(1, steps + 1):
            move(x0 + (x1 - x0) * i / steps, y)
        frames(app, 2)                                             # hold still, then let go
        io.add_mouse_button_event(0, False)
        app.frame()

    view = app.dock().view                                         # the 3D view, right of the panel
    drag(view.x + 50.0, view.x + 150.0)
    assert cam.yaw != yaw0
    io.add_mouse_wheel_event(0.0, 1.0)
    app.frame()
    assert cam.distance < 3.6
    io.add_key_event(imgui.Key.f, True), app.frame(), io.add_key_event(imgui.Key.f, False), app.frame()
    assert (cam.yaw, cam.distance) == (yaw0, 3.6)

    app.actions.add_lane("bp-oren-nayar")
    app.actions.set_layout("wipe")
    app.actions.set_wipe(0.75)
    frames(app, 2)
    drag(view.x + 0.75 * view.w, view.x + 0.6 * view.w)
    # the line followed the pointer (to within one step of the drag: X delivers warped-pointer events a frame
    # late at times), and the camera did not move
    assert app.state.wipe == pytest.approx(0.6, abs=0.035) and cam.yaw == yaw0

    monkeypatch.chdir(tmp_path)
    io.add_key_event(imgui.Key.f12, True), app.frame(), io.add_key_event(imgui.Key.f12, False), app.frame()
    shots = sorted(p.suffix for p in tmp_path.glob("lookdev-*"))
    assert shots == [".exr", ".png"]
