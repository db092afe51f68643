"""The viewer's frame loop as a user meets it, in a real window under Xvfb: the header's fps counts the frames
that drew (not the idle loop's waits), a compile error shared by several program variants is listed once with
the variants named, input imgui has queued is processed before the loop sleeps, and the timers strip fits its
text."""

from __future__ import annotations

import os
import shutil

import pytest

from lookdev import ASSET_DIR, SHADER_DIR
from lookdev.scene.scene import Light, Scene


def make_app(size=(480, 270), **kw):
    from lookdev.viewer.app import ViewerApp

    scene = Scene(mesh=str(ASSET_DIR / "meshes" / "bunny.ply"), environment=None,
                  lights=[Light((0.3, 1.0, 0.5))], width=size[0], height=size[1])
    return ViewerApp(scene, size=size, vsync=False, strict=True, warm_up=False, **kw)


def until_asleep(app, turns=40):
    """Turns of the loop until it sleeps on events (nothing left to draw)."""
    for _ in range(turns):
        if not app.step():
            return
    raise AssertionError("the loop never went to sleep")


@pytest.mark.window
def test_the_header_fps_counts_drawn_frames_not_idle_waits():
    with make_app() as app:
        app.always_redraw = True
        for _ in range(4):
            app.frame()
        app.always_redraw = False
        fps, frame_ms = app.frame_rate.fps, app.frame_rate.frame_ms
        assert fps and abs(fps * frame_ms - 1000.0) < 1e-6
        until_asleep(app)
        sleeps = app.sleeps
        app.run(max_frames=3)                            # the loop asleep: 3 waits of up to IDLE_WAIT_S
        assert app.sleeps == sleeps + 3
        app.always_redraw = True
        app.frame()                                      # a frame after the waits: the waits are not its time
        interval_fps = 1000.0 / app.timers.interval.last
        assert app.frame_rate.fps > interval_fps        # the present interval holds the waits
        assert app.frame_rate.frame_ms < app.timers.interval.last
        assert "fps (" in app.frame_rate.text() and "a frame that drew" in app.frame_rate.text()


@pytest.mark.window
def test_a_compile_error_shared_by_program_variants_is_listed_once_with_the_variants_named(tmp_path):
    root = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, root)
    with make_app(shader_root=root) as app:
        app.actions.add_lane("bp-oren-nayar")
        for _ in range(3):
            app.frame()
        include = root / "render" / "visible_normal.glsl"
        text = include.read_text()
        include.write_text(text + "\nnot_glsl_at_all;\n")
        os.utime(include, ns=(include.stat().st_mtime_ns + 10**9,) * 2)
        app.actions.reload_shaders()
        app.frame()
        failed = {**app.renderer.programs.errors, **app.renderer.programs.never_built}
        assert len(failed) >= 2                          # the lanes' programs each include the broken file
        err = app.shader_error_text()
        messages = set(failed.values())
        for message in messages:
            assert err.count(message) == 1               # each message once
        assert err.count("visible_normal.glsl:") == len(messages) < len(failed)
        assert "program variants: " in err
        assert "lane A (bp-lambert)" in err and "lane B (bp-oren-nayar)" in err     # named by their lanes
        assert len(err) < 2 * sum(map(len, messages)) + 400         # the message once, not once per variant
        shader_problems = [p for p in app.ui.error_overlay.problems(app) if p.kind == "shader"]
        assert len(shader_problems) == 1
        include.write_text(text)
        os.utime(include, ns=(include.stat().st_mtime_ns + 2 * 10**9,) * 2)
        app.actions.reload_shaders()
        app.frame()
        assert app.shader_error_text() is None


@pytest.mark.window
def test_input_queued_in_imgui_is_processed_before_the_loop_sleeps():
    """A press and release queued in one go (imgui trickles them over frames) and a key tap reach the interface
    without a further event: the loop draws until imgui's queue is empty, then sleeps."""
    from imgui_bundle import imgui

    from lookdev.viewer.widgets import ITEM_RECTS

    with make_app() as app:
        app.actions.add_lane("bp-oren-nayar")
        until_asleep(app)
        io = imgui.get_io()
        io.add_key_event(imgui.Key.t, True)
        io.add_key_event(imgui.Key.t, False)
        assert app.input_pending()
        app.run(max_frames=8)
        assert app.state.turntable and not app.input_pending()
        app.actions.set_turntable(False)
        until_asleep(app)
        x0, y0, x1, y1 = ITEM_RECTS["remove lane 1"]
        x, y = (x0 + x1) / 2, (y0 + y1) / 2
        app.window.glfw.set_cursor_pos(app.window.handle, x, y)     # where glfw's backend reads the pointer
        io.add_mouse_pos_event(x, y)
        io.add_mouse_button_event(0, True)
        io.add_mouse_button_event(0, False)
        app.run(max_frames=8)
        assert len(app.state.lanes) == 1 and app.state.focus == 0 and not app.input_pending()
        until_asleep(app)                                # and once processed, the loop sleeps again


@pytest.mark.window
def test_without_draining_imgui_queue_the_loop_would_sleep_on_it(monkeypatch):
    """The check above is what makes the difference: a loop that sleeps on window events alone leaves a queued
    key where it is."""
    from imgui_bundle import imgui

    with make_app() as app:
        until_asleep(app)
        monkeypatch.setattr(app, "input_pending", lambda: False)
        io = imgui.get_io()
        io.add_key_event(imgui.Key.t, True)
        io.add_key_event(imgui.Key.t, False)
        assert app.run(max_frames=2) == 0 and not app.state.turntable


@pytest.mark.window
@pytest.mark.parametrize("lanes, width", [(1, 480), (4, 480), (4, 1280)])
def test_the_timers_strip_fits_its_text(lanes, width):
    with make_app(size=(width, 270)) as app:
        for _ in range(lanes - 1):
            app.actions.add_lane("bp-oren-nayar")
        app.timers.fence_every, app.always_redraw = 1, True     # every section timed in every frame
        for _ in range(4):
            app.frame()
        fit = app.ui.timers_fit
        assert len(app.timers.stats()) >= 4 * lanes     # a table of many sections
        assert fit["text_overflow_px"] == 0.0           # the text column's last line is inside its box
        assert fit["table_short_px"] == 0.0             # the table is as wide as its columns' text
        assert fit["name_column_px"] >= fit["widest_name_px"] > 0.0


def _focus_the_mesh_field(app):
    app.ui.expand_all = True
    app.ui.focus_field = "mesh file"
    from imgui_bundle import imgui

    for _ in range(8):
        app.frame()
        if imgui.get_io().want_text_input:
            break
    assert imgui.get_io().want_text_input
    until_asleep(app)


@pytest.mark.window
def test_typed_text_queued_in_imgui_reaches_its_field_before_the_loop_sleeps():
    from imgui_bundle import imgui

    with make_app(size=(480, 500)) as app:
        _focus_the_mesh_field(app)
        io = imgui.get_io()
        for ch in "bunny":
            io.add_input_character(ord(ch))
        app.run(max_frames=12)
        assert app.ui.mesh_text == "bunny" and not app.input_pending()


@pytest.mark.window
@pytest.mark.skipif(shutil.which("xdotool") is None, reason="xdotool types as a person would")
def test_text_typed_at_the_keyboard_shows_without_a_further_event():
    """Real X key events (xdotool) while the loop sleeps: every character is in the field once the loop has
    drawn what they woke it for, with no pointer motion after them."""
    import subprocess

    with make_app(size=(480, 500)) as app:
        view = app.dock().view
        subprocess.run(["xdotool", "mousemove", str(view.x + view.w // 2), str(view.y + view.h // 2)],
                       check=True, timeout=30)            # focus follows the pointer
        _focus_the_mesh_field(app)
        subprocess.run(["xdotool", "type", "--delay", "0", "teapot"], check=True, timeout=30)
        app.run(max_seconds=1.5)
        assert app.ui.mesh_text == "teapot"
