"""`lookdev view --preset saved.toml` restores the saved lanes (validated like `render --preset`, before the
window opens), and `lookdev render --timings -` writes JSON alone on stdout."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from lookdev.cli import main
from lookdev.scene.presets import save_preset
from lookdev.scene.scene import Scene
from lookdev.viewer.layout_preset import apply_layout, layout_toml
from lookdev.viewer.state import ViewerState

from tests.cli.test_hostile_input import ROOT, assert_refused

CONFIGS = ["bp-lambert", "bp-oren-nayar", "bp-lambert:specular_ibl=importance"]


def saved_comparison(path: Path) -> Path:
    """A three-lane wipe comparison saved the way the viewer's Save button does (save_preset + layout_toml)."""
    scene = Scene(environment="studio", width=64, height=36)
    state = ViewerState.from_scene(scene)
    for config in CONFIGS[1:]:
        state.add_lane(config)
    state.layout, state.focus, state.wipe = "wipe", 1, 0.25
    state.linked.discard("shininess")
    state.set_param(2, "shininess", 400.0)
    return save_preset(state.snapshot_scene(), path, extra=layout_toml(state, 500))


@pytest.fixture
def captured(monkeypatch):
    """run_viewer replaced by a recorder: the command line's work up to the window, with no window."""
    calls = []
    import lookdev.viewer.app as app

    monkeypatch.setattr(app, "run_viewer", lambda scene, **kw: calls.append((scene, kw)) or 0)
    return calls


def test_view_preset_restores_the_saved_lanes(tmp_path, captured):
    preset = saved_comparison(tmp_path / "saved.toml")
    assert main(["view", "--preset", str(preset)]) == 0
    (scene, kw), = captured
    plan = kw["layout"]
    assert plan is not None and plan.layout == "wipe" and plan.panel_width == 500
    state = ViewerState.from_scene(scene)
    apply_layout(state, plan)
    assert [lane.config.text for lane in state.lanes] == [c for c in CONFIGS]
    assert state.layout == "wipe" and state.focus == 1 and state.wipe == 0.25
    assert state.lanes[2].params["shininess"] == 400.0
    assert state.lanes[0].params["shininess"] != 400.0


def test_view_preset_without_viewer_table_opens_one_lane(tmp_path, captured):
    preset = tmp_path / "plain.toml"
    preset.write_text('config = "bp-oren-nayar"\n')
    assert main(["view", "--preset", str(preset)]) == 0
    (scene, kw), = captured
    assert kw["layout"] is None and scene.config.text == "bp-oren-nayar"


@pytest.mark.parametrize("viewer, message", [
    ('[viewer]\nlayout = "grid"\n', "must hold 1 to"),
    ('[viewer]\nlayout = "spiral"\n[[viewer.lanes]]\nconfig = "bp-lambert"\n', "viewer.layout must be one of"),
    ('[[viewer.lanes]]\nconfig = "nope"\n', "viewer.lanes[0].config"),
    ('[[viewer.lanes]]\nconfig = "bp-lambert"\n[viewer.lanes.params]\nshininess = -1\n', "viewer.lanes[0].params"),
    ('[viewer]\nfocus = 3\n[[viewer.lanes]]\nconfig = "bp-lambert"\n', "viewer.focus must be a lane index"),
])
def test_view_preset_with_a_bad_viewer_table_is_refused_before_the_window(tmp_path, capsys, captured, viewer,
                                                                          message):
    preset = tmp_path / "bad.toml"
    preset.write_text('config = "bp-lambert"\n' + viewer)
    assert_refused(capsys, ["view", "--preset", preset], message)
    assert captured == []


@pytest.mark.window
def test_view_preset_opens_the_saved_lanes_in_the_window(tmp_path):
    from lookdev.cli import _scene_from_args, build_parser
    from lookdev.viewer.app import ViewerApp
    from lookdev.viewer.layout_preset import preset_layout

    preset = saved_comparison(tmp_path / "saved.toml")
    args = build_parser().parse_args(["view", "--preset", str(preset), "--size", "64x36"])
    scene = _scene_from_args(args)
    with ViewerApp(scene, size=(64, 36), vsync=False, strict=True, warm_up=False,
                   layout=preset_layout(str(preset), scene)) as app:
        app.frame()
        assert [lane.config.text for lane in app.state.lanes] == CONFIGS
        assert app.state.layout == "wipe" and app.ui.panel_width == 500


def test_render_timings_to_stdout_is_json_alone(tmp_path):
    """`lookdev render --timings - | python -m json.tool` works: every message goes to stderr."""
    out = tmp_path / "a.png"
    render = subprocess.run([sys.executable, "-m", "lookdev", "render", "--size", "32x18", "--out", str(out),
                             "--timings", "-"], cwd=tmp_path, capture_output=True, text=True, timeout=120,
                            env={**__import__("os").environ, "PYTHONPATH": str(ROOT)})
    assert render.returncode == 0, render.stderr
    report = json.loads(render.stdout)
    assert set(report) >= {"frame_ms", "load_ms", "process_ms", "renderer"}
    assert "wrote" in render.stderr and out.is_file()
    tool = subprocess.run([sys.executable, "-m", "json.tool"], input=render.stdout, capture_output=True, text=True)
    assert tool.returncode == 0
