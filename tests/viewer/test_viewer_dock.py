"""The viewer as an artist meets it, in a real window under Xvfb: the docked layout (pixels, not only layout
numbers), shortcuts from the first frame, errors on the view, non-finite pixels, the idle loop."""

import os
import shutil
import time

import numpy as np
import pytest

from lookdev import ASSET_DIR, SHADER_DIR
from lookdev.scene.scene import Light, Scene
from lookdev.viewer.dock import PANEL_MIN, TIMERS_HEIGHT, Rect, dock_layout, window_size_for

SCREEN = (1600, 1000)        # the screen of the report: the window must fit it


# -- layout numbers (no window) ----------------------------------------------------------------------------
def test_the_docks_and_the_view_tile_the_window():
    layout = dock_layout((1560, 920), 440, TIMERS_HEIGHT)
    p, t, v = layout.panel, layout.timers, layout.view
    assert (p.x, p.y, p.w, p.h) == (0, 0, 440, 920)
    assert (v.x, v.y, v.w, v.h) == (440, 0, 1120, 920 - TIMERS_HEIGHT)
    assert (t.x, t.y, t.w, t.h) == (440, 920 - TIMERS_HEIGHT, 1120, TIMERS_HEIGHT)
    assert p.w * p.h + v.w * v.h + t.w * t.h == 1560 * 920            # no overlap, no gap
    hidden = dock_layout((1560, 920), 440, None)
    assert hidden.timers is None and hidden.view.h == 920              # H hides the timers: the view grows
    assert dock_layout((1560, 920), 10, None).panel.w == PANEL_MIN     # a panel dragged too narrow
    tiny = dock_layout((300, 200), 440, TIMERS_HEIGHT)
    assert tiny.view.w >= 160 and tiny.view.h >= 120                   # the docks give way to the view
    assert window_size_for((1280, 720), SCREEN) == (1560, 920)         # fits the screen
    assert window_size_for((640, 360), (1920, 1080)) == (640 + 440, 360 + TIMERS_HEIGHT)
    assert Rect(10, 20, 30, 40).gl_origin(100) == (10, 40)


# -- a real window -----------------------------------------------------------------------------------------
def frames(app, n=2):
    for _ in range(n):
        app.frame()


def key(app, k):
    from imgui_bundle import imgui

    io = imgui.get_io()
    io.add_key_event(k, True)
    app.frame()
    io.add_key_event(k, False)
    app.frame()


@pytest.mark.window
@pytest.mark.parametrize("lanes", [2, 4])
def test_each_lane_shows_its_whole_mesh_in_its_own_cell_and_no_panel_covers_a_lane(lanes, monkeypatch):
    """The report's case: the shader ball at the default size on a 1600x1000 screen, two and four lanes. The
    window's pixels in each lane's cell are the lane's own image (so no panel or timer is drawn over it) apart
    from its label strip and outline, and the mesh lies inside the cell with a margin on every side."""
    from lookdev.viewer import app as app_module
    from lookdev.viewer.panels import lane_cells

    monkeypatch.setattr(app_module, "screen_size", lambda: SCREEN)
    scene = Scene(mesh="shaderball", environment=None, lights=[Light((0.4, 1.0, 0.6))])
    with app_module.ViewerApp(scene, vsync=False, strict=True, warm_up=False) as app:
        w, h = app.window_size()
        assert w <= SCREEN[0] and h <= SCREEN[1]
        for config in ["bp-oren-nayar", "layered-bp-lambert", "layered-bp-oren-nayar"][: lanes - 1]:
            app.actions.add_lane(config)
        frames(app, 3)
        app.frame(capture_window=True)
        image = app.window_image.astype(np.int16)
        layout = app.dock()
        cells = lane_cells(app.state, layout.view)
        assert len(cells) == lanes
        for lane, (x, y, cw, ch) in cells:
            x, y, cw, ch = int(x), int(y), int(cw), int(ch)
            for dock in (layout.panel, layout.timers):     # the cell is clear of both docks
                assert x >= dock.x + dock.w or y + ch <= dock.y
            shown = image[y: y + ch, x: x + cw]
            own = app.compositor.lanes.targets[lane].read_rgb().astype(np.int16)
            assert own.shape == shown.shape
            inner = (slice(1, ch - 26), slice(1, cw - 1))      # less the outline and the label strip
            assert np.abs(shown[inner] - own[inner]).max() <= 1, f"lane {lane}: something is drawn over it"
            mask = np.abs(own - own[2, 2]).max(axis=2) > 3   # the mesh: what differs from the background
            rows, cols = np.nonzero(mask)
            assert rows.size > 0.05 * mask.size, f"lane {lane}: no mesh"
            margin = 4
            assert rows.min() >= margin and rows.max() < ch - margin, f"lane {lane}: cut at the top or bottom"
            assert cols.min() >= margin and cols.max() < cw - margin, f"lane {lane}: cut left or right"


@pytest.fixture
def small_app():
    from lookdev.viewer.app import ViewerApp

    scene = Scene(mesh=str(ASSET_DIR / "meshes" / "bunny.ply"), environment=None,
                  lights=[Light((0.3, 1.0, 0.5))], width=480, height=270)
    a = ViewerApp(scene, size=(480, 270), vsync=False, strict=True, warm_up=False)
    yield a
    a.close()


@pytest.mark.window
def test_shortcuts_work_from_the_first_frame_and_the_view_does_not_change_while_idle(small_app):
    from imgui_bundle import imgui

    app = small_app
    frames(app, 2)                                   # no click anywhere: the panel has the keyboard focus
    key(app, imgui.Key.t)
    assert app.state.turntable
    yaw = app.state.scene.camera.yaw
    frames(app, 2)
    assert app.state.scene.camera.yaw != yaw and app.interacting
    key(app, imgui.Key.t)
    assert not app.state.turntable
    for shown in (False, True, False):               # H both ways, whatever window took the focus
        key(app, imgui.Key.h)
        assert app.ui.show_timers is shown
    frames(app, 3)
    app.frame(capture_window=True)
    view = app.dock().view
    crop = (slice(view.y, view.y + view.h), slice(view.x, view.x + view.w))
    before = app.window_image[crop].copy()
    for _ in range(4):
        app.frame(capture_window=True)
        assert app.last_frame_drew == [] and app.idle
        np.testing.assert_array_equal(app.window_image[crop], before)    # (the panel's fps figure may tick)
    # left alone, the loop sleeps on events instead of drawing
    app.settle = 0
    drawn = app.run(max_seconds=0.8)
    assert drawn == 0 and app.sleeps >= 2
    # a text field being typed into keeps its keys
    app.ui.expand_all = True
    frames(app, 2)
    io = imgui.get_io()
    io.want_text_input = True
    app.ui._keys()
    assert not app.state.turntable


def _poison(root, text_from, text_to, what="render/surface.frag"):
    path = root / what
    text = path.read_text()
    assert text_from in text
    path.write_text(text.replace(text_from, text_to))
    os.utime(path, ns=(path.stat().st_mtime_ns + 10**9,) * 2)
    return path, text


@pytest.mark.window
def test_a_broken_shader_shows_on_the_view_and_recovers_when_fixed(tmp_path):
    from lookdev.viewer.app import ViewerApp

    root = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, root)
    scene = Scene(mesh=str(ASSET_DIR / "meshes" / "bunny.ply"), environment=None,
                  lights=[Light((0.3, 1.0, 0.5))], width=480, height=270)
    with ViewerApp(scene, size=(480, 270), vsync=False, strict=True, shader_root=root, warm_up=False) as app:
        frames(app, 3)
        app.frame(capture_window=True)
        clean = app.window_image.copy()
        path, text = _poison(root, "vec3 radiance = vec3(0.0);", "vec3 radiance = vec3(0.0) + no_such_name;")
        line = next(i for i, l in enumerate(path.read_text().splitlines(), 1) if "no_such_name" in l)
        app.actions.reload_shaders()
        frames(app, 2)
        app.frame(capture_window=True)
        shown = [p for p in app.ui.error_overlay.problems(app) if p.kind == "shader"]
        assert shown and f"surface.frag:{line}:" in shown[0].text
        view = app.dock().view
        crop = (slice(view.y, view.y + view.h), slice(view.x, view.x + view.w))
        assert (app.window_image[crop] != clean[crop]).any()          # the overlay is on the view
        path.write_text(text)
        os.utime(path, ns=(path.stat().st_mtime_ns + 2 * 10**9,) * 2)
        app.actions.reload_shaders()
        frames(app, 3)
        app.frame(capture_window=True)
        assert app.ui.error_overlay.problems(app) == []
        assert np.abs(app.window_image[crop].astype(int) - clean[crop]).max() <= 1   # gone, the image back


@pytest.mark.window
def test_a_nan_shader_shows_the_count_and_the_magenta_debug_view(tmp_path):
    from lookdev.viewer.app import ViewerApp

    root = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, root)
    # NaN on the left 240 pixel columns of the mesh, exactly (intBitsToFloat: no constant folding doubt)
    _poison(root, "    o_color = vec4(radiance, 1.0);\n}",
            "    o_color = vec4(gl_FragCoord.x < 240.0 ? vec3(intBitsToFloat(0x7fc00000)) : radiance, 1.0);\n}")
    scene = Scene(mesh=str(ASSET_DIR / "meshes" / "bunny.ply"), environment=None,
                  lights=[Light((0.3, 1.0, 0.5))], width=480, height=270)
    with ViewerApp(scene, size=(480, 270), vsync=False, strict=True, shader_root=root, warm_up=False) as app:
        app.state.scene.camera.yaw = 90.0
        frames(app, 3)
        size = app.view_size()
        hdr = app.renderer.read_hdr(size)
        expected = int(np.isnan(hdr).any(axis=2).sum())
        assert 0 < expected < size[0] * size[1] // 2
        count = app.compositor.nonfinite.counts[0]
        assert (count.nan, count.inf) == (expected, 0)
        shown = [p.text for p in app.ui.error_overlay.problems(app) if p.kind == "nonfinite"]
        assert shown == [f"lane A: {expected} non-finite pixel(s): {expected} NaN, 0 Inf in the last frame"]
        app.renderer.mark_nonfinite = True           # the overlay's checkbox: a uniform, redrawn at once
        compiles = app.renderer.programs.compile_count
        app.frame()
        assert app.last_frame_drew == [0] and app.renderer.programs.compile_count == compiles
        rgb = app.compositor.lanes.targets[0].read_rgb()
        magenta = (rgb == (255, 0, 255)).all(axis=2)
        assert int(magenta.sum()) == expected
        assert not magenta[:, 240:].any()            # only where the NaNs are



@pytest.mark.window
def test_a_bool_choice_is_a_checkbox_that_selects_its_program():
    """Every structural choice that applies has its widget, derived from its declaration: env_lights (a bool) is a
    checkbox in the configuration panel under an environment; a click turns it on in the lane's configuration."""
    from imgui_bundle import imgui

    from lookdev.viewer.app import ViewerApp
    from lookdev.viewer.panels import ITEM_RECTS

    scene = Scene(mesh=str(ASSET_DIR / "meshes" / "bunny.ply"), environment="studio", lights=[],
                  width=480, height=270)
    app = ViewerApp(scene, size=(480, 720), vsync=False, strict=True, warm_up=False)
    try:
        app.ui.show_timers = False
        ITEM_RECTS.pop("env_lights", None)
        frames(app, 3)
        assert "env_lights" in ITEM_RECTS and not app.state.lanes[0].cfg.env_lights
        x0, y0, x1, y1 = ITEM_RECTS["env_lights"]
        io = imgui.get_io()
        x, y = x0 + 0.5 * (y1 - y0), (y0 + y1) / 2            # the box, left of its label
        app.window.glfw.set_cursor_pos(app.window.handle, x, y)
        io.add_mouse_pos_event(x, y), app.frame()
        io.add_mouse_button_event(0, True), app.frame()
        io.add_mouse_button_event(0, False), app.frame()
        frames(app, 2)
        assert app.state.lanes[0].cfg.env_lights
        assert "env_lights=true" in app.state.lanes[0].config_text
    finally:
        app.close()

@pytest.mark.window
def test_a_log_control_spans_its_range_in_one_drag_has_fine_control_and_resets(small_app):
    """Shininess from 1 to 10^5 in one drag of the widget's width (the report: 64 -> 6266 in 48 pixels), a
    hundred times finer with Alt, and the right-click reset to the declared default."""
    from imgui_bundle import imgui

    from lookdev.viewer.panels import ITEM_RECTS

    app = small_app
    io = imgui.get_io()
    app.ui.show_timers = False                           # the panel's full height: shininess in sight
    frames(app, 3)
    assert ITEM_RECTS["shininess"][3] < app.window_size()[1]

    def move(x, y):
        app.window.glfw.set_cursor_pos(app.window.handle, x, y)   # the real pointer (Xvfb) ...
        io.add_mouse_pos_event(x, y)                               # ... and the event it produces
        app.frame()

    def drag(dx, alt=False, steps=12):
        x0, y0, x1, y1 = ITEM_RECTS["shininess"]
        x, y = x0 + 2.0, (y0 + y1) / 2
        move(x, y)
        io.add_mouse_button_event(0, True), app.frame()
        if alt:
            io.add_key_event(imgui.Key.mod_alt, True)
        for i in range(1, steps + 1):
            move(x + dx * i / steps, y)
        move(x + dx, y)                                  # held at the end: a late pointer event catches up
        io.add_mouse_button_event(0, False), app.frame()
        time.sleep(imgui.get_io().mouse_double_click_time)      # the next press is not a double click
        if alt:
            io.add_key_event(imgui.Key.mod_alt, False)
        app.frame()
        return x1 - x0

    assert app.actions.set_param(0, "shininess", 1.0)
    frames(app, 2)
    width = ITEM_RECTS["shininess"][2] - ITEM_RECTS["shininess"][0]
    drag(width)
    full = app.state.lanes[0].params["shininess"]
    assert full > 10 ** 4.7                              # one width: five decades (less imgui's drag threshold)
    assert app.actions.set_param(0, "shininess", 1.0)
    frames(app, 2)
    drag(width / 2)
    half = app.state.lanes[0].params["shininess"]
    assert 10 ** 2.2 < half < 10 ** 2.6                  # half the width: half the decades
    assert app.actions.set_param(0, "shininess", 64.0)
    frames(app, 2)
    drag(48.0)
    coarse = app.state.lanes[0].params["shininess"]
    assert 64.0 * 2 < coarse < 64.0 * 10 ** 1.6          # 48 pixels: about a decade, not 64 -> 6266 ...
    assert app.actions.set_param(0, "shininess", 64.0)
    frames(app, 2)
    drag(48.0, alt=True)
    fine = app.state.lanes[0].params["shininess"]
    assert 64.0 < fine < 64.0 * 1.1                      # ... and with Alt a hundred times finer
    # right click, then the menu's only item: back to the declared default
    x0, y0, x1, y1 = ITEM_RECTS["shininess"]
    move((x0 + x1) / 2, (y0 + y1) / 2)
    io.add_mouse_button_event(1, True), app.frame()
    io.add_mouse_button_event(1, False), app.frame()
    frames(app, 1)
    r0x, r0y, r1x, r1y = ITEM_RECTS["reset shininess"]                 # the popup's menu item
    move((r0x + r1x) / 2, (r0y + r1y) / 2)
    io.add_mouse_button_event(0, True), app.frame()
    io.add_mouse_button_event(0, False), app.frame()
    assert app.state.lanes[0].params["shininess"] == 64.0 and fine != 64.0


@pytest.mark.window
def test_the_up_axis_combo_turns_the_mesh_and_bad_values_change_nothing(small_app):
    app = small_app
    frames(app, 2)
    before = app.renderer.mesh.mesh.positions.copy()
    assert app.actions.set_up("z") and app.state.scene.up == "z"
    app.frame()
    assert app.last_frame_drew == [0]
    turned = app.renderer.mesh.mesh.positions
    np.testing.assert_allclose(turned[:, 1], before[:, 2])
    np.testing.assert_allclose(turned[:, 2], -before[:, 1])
    mesh = app.renderer.mesh
    assert not app.actions.set_up("x") and app.state.scene.up == "z" and app.renderer.mesh is mesh
    assert "one of y, z" in app.state.messages[-1].text


@pytest.mark.window
def test_a_preset_keeps_the_lane_layout(small_app, tmp_path):
    """Configurations, layout kind, link state and each lane's own values survive a save and a load; a bad
    [viewer] table changes nothing and names its key; `lookdev render --preset` reads the same file."""
    from lookdev.scene.presets import load_preset

    app, act = small_app, small_app.actions
    assert act.add_lane("bp-oren-nayar:sh_diffuse=eq28") == 1 and act.add_lane("layered-bp-lambert") == 2
    assert act.link("shininess", False) and act.set_param(1, "shininess", 400.0)
    assert act.set_layout("difference") and act.set_reference(2) and act.focus(1)
    app.ui.panel_width = 520
    frames(app, 2)
    path = act.save_preset(tmp_path / "compare.toml")
    assert path is not None and "[[viewer.lanes]]" in path.read_text()
    assert load_preset(str(path), Scene()).config.text == "bp-oren-nayar:sh_diffuse=eq28"   # an ordinary preset too
    # back to one lane, then reopen the comparison
    act.remove_lane(2), act.remove_lane(1), act.set_layout("grid"), act.link("shininess", True)
    app.ui.panel_width = 440
    assert act.load_preset(str(path))
    state = app.state
    assert [l.config_text for l in state.lanes] == ["bp-lambert", "bp-oren-nayar:sh_diffuse=eq28",
                                                    "layered-bp-lambert"]
    assert state.layout == "difference" and state.reference == 2 and state.focus == 1
    assert "shininess" not in state.linked and "base_color" in state.linked
    assert [l.params["shininess"] for l in state.lanes] == [64.0, 400.0, 64.0]
    assert state.lanes[0].params is state.scene.params and app.ui.panel_width == 520
    frames(app, 2)
    assert set(app.compositor.keys) == {0, 1, 2}                        # every lane drawn
    # bad tables: named, nothing changed
    before = [(l.config_text, dict(l.params.values)) for l in state.lanes]
    for bad, message in (("[viewer]\nlayout = \"tiles\"\n[[viewer.lanes]]\nconfig = \"bp-lambert\"\n",
                          "viewer.layout must be one of"),
                         ("[viewer]\n[[viewer.lanes]]\nconfig = \"bp-lambert\"\n[viewer.lanes.params]\n"
                          "shininess = -3.0\n", "viewer.lanes[0].params"),
                         ("[viewer]\nfocus = 5\n[[viewer.lanes]]\nconfig = \"bp-lambert\"\n", "viewer.focus"),
                         ("[viewer]\ncolour = 1\n", "unknown key(s) colour"),
                         ("viewer = 3\n", "[viewer] must be a table")):
        bad_path = tmp_path / "bad.toml"
        bad_path.write_text(bad)
        assert not act.load_preset(str(bad_path))
        assert message in state.messages[-1].text and "nothing changed" in state.messages[-1].text
        assert [(l.config_text, dict(l.params.values)) for l in state.lanes] == before


def test_the_proxy_mesh_is_lighter_and_framed_like_the_mesh():
    from lookdev.mesh.lod import PROXY_TRIANGLES, proxy_mesh
    from lookdev.mesh.load import load_mesh

    mesh = load_mesh(ASSET_DIR / "meshes" / "shaderball.ply")
    proxy = proxy_mesh(mesh)
    assert proxy is not None and proxy.triangles <= PROXY_TRIANGLES < mesh.triangles / 2
    lo, hi = mesh.positions.min(axis=0), mesh.positions.max(axis=0)
    assert (proxy.positions >= lo - 1e-3 * mesh.radius).all() and (proxy.positions <= hi + 1e-3 * mesh.radius).all()
    assert np.allclose(np.linalg.norm(proxy.normals, axis=1), 1.0, atol=1e-4)
    small = proxy_mesh(proxy)
    assert small is None                                 # light enough: no proxy of a proxy


@pytest.mark.window
def test_interaction_adapts_and_refines_to_the_full_frame(tmp_path):
    """While orbiting, lanes render at the governor's scale with the proxy mesh; the first frame after the
    interaction is the full-resolution frame of the full mesh, identical to the headless render."""
    from lookdev.render.context import headless_context
    from lookdev.render.headless import render_to_file
    from lookdev.io.images import read_image
    from lookdev.viewer.app import ViewerApp

    scene = Scene(mesh="shaderball", environment=None, lights=[Light((0.3, 1.0, 0.5))], width=320, height=180)
    with ViewerApp(scene, size=(320, 180), vsync=False, strict=True, warm_up=False) as app:
        assert app.renderer.proxy is not None
        app.governor.budget_ms = 1e-3                    # a budget nothing meets: the scale must drop
        frames(app, 2)
        app.force_interactive = True
        for _ in range(4):
            app.actions.orbit(3.0, 0.0)
            app.frame()
            assert app.renderer.use_proxy and app.last_frame_drew == [0]
        assert app.last_scale == app.governor.min_scale < 1.0
        assert app.compositor.lanes.targets[0].size == (80, 45)
        app.force_interactive = False
        app.frame()                                      # the refinement: the very next frame
        assert app.last_scale == 1.0 and not app.renderer.use_proxy and app.last_frame_drew == [0]
        shown = app.compositor.lanes.targets[0].read_rgb().astype(int)
        lane_scene = app.state.lane_scene(0, (320, 180))
        with headless_context():
            render_to_file(lane_scene, tmp_path / "ref.png", log=lambda m: None)
        app.window.make_current()
        ref = np.rint(read_image(tmp_path / "ref.png")[0] * 255).astype(int)
        assert np.abs(shown - ref).max() <= 1


def test_the_governor_holds_the_budget_from_measured_costs():
    from lookdev.viewer.adaptive import STEP, ResolutionGovernor

    def settle(gov, cost, frames=12):
        """Frames whose measured cost follows the model cost(scale) = fixed + k scale^2."""
        for _ in range(frames):
            s = gov.choose()
            gov.observe(cost(s), s, True)
        return gov.choose()

    gov = ResolutionGovernor(budget_ms=30.0)
    gov.observe(10.0, None, False)                       # a frame that drew no lane: the fixed cost
    s = settle(gov, lambda s: 10.0 + 80.0 * s * s)       # software: 90 ms at full resolution
    assert 10.0 + 80.0 * s * s <= 30.0 and 10.0 + 80.0 * (s + 2 * STEP) ** 2 > 30.0
    assert settle(ResolutionGovernor(budget_ms=30.0), lambda s: 4.0 + 8.0 * s * s) == 1.0   # a GPU: full
    gov = ResolutionGovernor(budget_ms=30.0)
    gov.observe(5.0, None, False)
    low = settle(gov, lambda s: 5.0 + 400.0 * s * s)
    assert low == gov.min_scale                          # never below the floor
    assert settle(gov, lambda s: 5.0 + 20.0 * s * s) == 1.0   # the load went away: back up
    gov.observe(float("nan"), 1.0, True)
    assert gov.choose() == 1.0                            # a broken measurement is ignored


@pytest.mark.window
@pytest.mark.skipif(shutil.which("xdotool") is None, reason="xdotool drives the window as a person would")
def test_real_x_keys_and_drags_as_a_person_makes_them():
    """X events from xdotool (through glfw and imgui's backend, no event injected by hand): T right after
    start-up with no click, H both ways, T after a click in the panel, a drag in the view orbits."""
    import subprocess

    from lookdev.viewer.app import ViewerApp

    def xdo(*args):
        subprocess.run(["xdotool", *args], check=True, timeout=30)

    scene = Scene(mesh=str(ASSET_DIR / "meshes" / "bunny.ply"), environment=None,
                  lights=[Light((0.3, 1.0, 0.5))], width=480, height=270)
    with ViewerApp(scene, size=(480, 270), vsync=False, strict=True, warm_up=False) as app:
        view = app.dock().view
        xdo("mousemove", str(view.x + view.w // 2), str(view.y + view.h // 2))   # focus follows the pointer
        frames(app, 3)

        def key(k):
            xdo("key", k)
            frames(app, 3)

        key("t")
        assert app.state.turntable
        key("t")
        assert not app.state.turntable
        key("h")
        assert not app.ui.show_timers
        key("h")
        assert app.ui.show_timers
        xdo("mousemove", "60", "12", "click", "1")                 # a click in the panel (on its header text)
        frames(app, 3)
        key("t")
        assert app.state.turntable
        key("t")
        yaw = app.state.scene.camera.yaw
        view = app.dock().view
        x, y = view.x + view.w // 2, view.y + view.h // 2
        xdo("mousemove", str(x), str(y), "mousedown", "1")
        app.frame()
        for i in range(1, 6):
            xdo("mousemove", str(x + 15 * i), str(y))
            app.frame()
        xdo("mouseup", "1")
        frames(app, 2)
        assert app.state.scene.camera.yaw != yaw
        # left alone the loop sleeps; a real pointer motion (through glfw's callbacks, which imgui's backend
        # chains) wakes it (glfw ignores the motion of its own warps: xdotool moves the pointer)
        app.settle = 0
        frames(app, 4)
        assert app.run(max_seconds=0.6) == 0
        events = app.window.events
        xdo("mousemove", str(x - 40), str(y - 30))
        assert app.run(max_frames=4) >= 1 and app.window.events > events


@pytest.mark.window
def test_the_view_follows_a_resized_window_and_a_widened_panel(small_app):
    from imgui_bundle import imgui

    app = small_app
    io = imgui.get_io()
    frames(app, 3)
    w, h = app.window_size()
    app.window.set_size(w + 200, h + 100)
    for _ in range(20):                                   # the X server applies the resize asynchronously
        app.window.wait(0.05)
        app.frame()
        if app.window_size() == (w + 200, h + 100):
            break
    frames(app, 2)
    view = app.dock().view
    assert app.window_size() == (w + 200, h + 100) and view.size == (480 + 200, 270 + 100)
    assert app.compositor.lanes.targets[0].size == view.size
    # drag the panel's right edge 80 pixels to the right
    edge, y = app.dock().panel.w - 1, 300

    def move(x):
        app.window.glfw.set_cursor_pos(app.window.handle, x, y)
        io.add_mouse_pos_event(x, y)
        app.frame()

    move(edge)
    io.add_mouse_button_event(0, True), app.frame()
    for dx in range(10, 81, 10):
        move(edge + dx)
    io.add_mouse_button_event(0, False), app.frame()
    frames(app, 2)
    assert abs(app.ui.panel_width - (440 + 80)) <= 10
    assert app.dock().view.x == app.ui.panel_width and app.compositor.lanes.targets[0].size[0] == \
        app.window_size()[0] - app.ui.panel_width


@pytest.mark.window
def test_a_drag_held_still_refines_to_the_full_frame(small_app, monkeypatch):
    from imgui_bundle import imgui

    import lookdev.viewer.app as viewer_app

    # a pause long against one frame on a loaded machine, so that only the deliberate one below counts as still
    REFINE_AFTER_S = 1.0
    monkeypatch.setattr(viewer_app, "REFINE_AFTER_S", REFINE_AFTER_S)
    app = small_app
    io = imgui.get_io()
    app.governor.budget_ms = 1e-3                        # whatever this machine does: a reduced scale
    frames(app, 3)
    view = app.dock().view
    x, y = view.x + view.w / 2, view.y + view.h / 2

    drawn = []

    def move(px):
        app.window.glfw.set_cursor_pos(app.window.handle, px, y)
        io.add_mouse_pos_event(px, y)
        app.frame()
        drawn.append((app.last_frame_drew, app.last_scale))

    move(x)
    io.add_mouse_button_event(0, True), app.frame()
    for i in range(1, 5):
        move(x + 12 * i)
    assert app.interacting and any(lanes == [0] and scale < 1.0 for lanes, scale in drawn[1:])
    frames(app, 3)                                       # a pointer event glfw delivers late is consumed here
    assert app.interacting and app.last_frame_drew == []  # nothing moves: nothing drawn, not yet refined
    time.sleep(REFINE_AFTER_S * 1.5)                     # the button still down, the pointer still
    app.frame()
    assert app.interacting and app.last_scale == 1.0 and app.last_frame_drew == [0]
    assert not app.renderer.use_proxy
    app.frame()
    assert app.last_frame_drew == []                     # and then nothing more to draw
    io.add_mouse_button_event(0, False), app.frame()
