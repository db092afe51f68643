"""Hostile input for the image-based lighting choices (issue 9): ibl_samples out of range (command line, scene and
preset files, the viewer's slider, its layout preset), unknown diffuse_ibl / specular_ibl values, and the
environment's choices on a scene without an environment (refused by render, sheets and presets; drawn without
them, and said, by the viewer, beside a refused reference lane). Each ends in `lookdev: error: ...` naming the
problem, exit 2, no traceback and nothing written. Environments: tests/environment/test_hostile_environments.py; the
reference's stop rules and --jobs / --scheduler: tests/reference/test_hostile_reference_batches.py."""

import numpy as np
import pytest

from lookdev.cli import main
from lookdev.registry.config import USER_CHOICES, ShaderConfig, parse_config
from lookdev.errors import LookdevError
from lookdev.registry.models import DIFFUSE_IBL, SPECULAR_IBL
from lookdev.scene.scene import Scene, load_scene
from lookdev.registry.parameters import BY_NAME as PARAMS

SMALL = "48x27"
NO_ENV = ("--env", "none", "--light", "0,1,1")


def run(capsys, *args):
    try:
        rc = main([str(a) for a in args])
    except SystemExit as exc:            # argparse's own usage errors
        rc = exc.code
    return rc, capsys.readouterr().err


def assert_refused(capsys, tmp_path, args, message):
    """Exit 2, an error line naming the problem (`lookdev: error:`, or argparse's `lookdev render: error:`), no
    traceback, nothing in `tmp_path` but the inputs."""
    before = set(tmp_path.iterdir())
    rc, err = run(capsys, *args)
    assert rc == 2, err
    assert "error: " in err and message in err, err
    assert "Traceback" not in err
    assert set(tmp_path.iterdir()) == before, "a refused command wrote a file"


def env_file(tmp_path, name, rgb):
    from lookdev.io.images import write_exr_atomic

    path = tmp_path / f"{name}.exr"
    write_exr_atomic(path, np.asarray(rgb, np.float32))
    return path


def write(path, text):
    path.write_text(text)
    return path


# -- ibl_samples ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("value, message", [
    ("0", "'ibl_samples' = 0 is out of its range [1, 256]"),
    ("-1", "'ibl_samples' = -1 is out of its range [1, 256]"),
    ("257", "'ibl_samples' = 257 is out of its range [1, 256]"),
    ("1e9", "is out of its range [1, 256]"),
    ("2.5", "'ibl_samples' must be an integer, got 2.5"),
    ("nan", "'ibl_samples' must be finite"),
    ("inf", "'ibl_samples' must be finite"),
    ("1e400", "'ibl_samples' must be finite"),
    ("abc", "cannot read 'abc' as a number"),
    ("", "takes one number"),
])
def test_ibl_samples_out_of_range_on_the_command_line(tmp_path, capsys, value, message):
    for config in ("bp-lambert", "bp-lambert:specular_ibl=importance"):
        assert_refused(capsys, tmp_path, ["render", "--size", SMALL, "--config", config, "--set",
                                          f"ibl_samples={value}", "--out", tmp_path / "a.png"], message)


@pytest.mark.parametrize("value, message", [
    ("0", "'ibl_samples' = 0 is out of its range [1, 256]"),
    ("300", "'ibl_samples' = 300 is out of its range"),
    ("2.5", "'ibl_samples' must be an integer, got 2.5"),
    ('"32"', "'ibl_samples' must be a number, got '32'"),
    ("true", "'ibl_samples' must be a number, got True"),
    ("inf", "'ibl_samples' must be finite"),
])
def test_ibl_samples_out_of_range_in_scene_and_preset_files(tmp_path, capsys, value, message):
    scene = write(tmp_path / "s.toml", f'config = "bp-lambert:specular_ibl=importance"\n[params]\n'
                                       f"ibl_samples = {value}\n")
    with pytest.raises(LookdevError) as info:
        load_scene(scene)
    assert message in str(info.value) and "s.toml" in str(info.value)
    assert_refused(capsys, tmp_path, ["render", scene, "--size", SMALL, "--out", tmp_path / "a.png"], message)
    assert_refused(capsys, tmp_path, ["render", "--preset", scene, "--size", SMALL, "--out", tmp_path / "a.png"],
                   message)


def test_the_viewer_slider_clamps_ibl_samples_and_the_state_refuses_bad_values():
    from lookdev.viewer.layout_preset import layout_toml, parse_layout
    from lookdev.viewer.state import ViewerState
    from lookdev.viewer.widgets import clamp_value

    decl = PARAMS["ibl_samples"]
    assert (decl.lo, decl.hi) == (1, 256)
    # the slider's range is the declaration's; a typed or dragged value is clamped into it, an integer
    assert [clamp_value(decl, v) for v in (0, -5, 1e9, 2.6, 256.4, 17)] == [1, 1, 256, 3, 256, 17]
    state = ViewerState.from_scene(Scene(environment=None))
    for bad, message in ((0, "out of its range [1, 256]"), (300, "out of its range"), (2.5, "must be an integer"),
                         (float("nan"), "must be finite"), ("32", "must be a number"), (True, "must be a number")):
        with pytest.raises(LookdevError, match=message.replace("[", r"\[").replace("]", r"\]")):
            state.set_param(0, "ibl_samples", bad)
    assert state.lanes[0].params["ibl_samples"] == decl.default
    state.add_lane("bp-lambert:specular_ibl=importance")
    import tomllib

    table = tomllib.loads(layout_toml(state))["viewer"]
    assert parse_layout(table, Scene().params, "p.toml").lanes[1][0].cfg.specular_ibl == "importance"
    for bad in (0, 257, 2.5):
        lanes = [dict(table["lanes"][0]), {**table["lanes"][1], "params": {"ibl_samples": bad}}]
        with pytest.raises(LookdevError, match=r"p.toml: viewer.lanes\[1\].params: parameter 'ibl_samples'"):
            parse_layout({**table, "lanes": lanes}, Scene().params, "p.toml")


# -- unknown choice values ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("choice", [SPECULAR_IBL, DIFFUSE_IBL], ids=lambda c: c.name)
def test_unknown_ibl_choice_values_name_the_values_the_registry_declares(tmp_path, capsys, choice):
    from lookdev.viewer.layout_preset import parse_layout
    from lookdev.viewer.state import ViewerState

    allowed = f"is not one of {', '.join(choice.names)}"
    for bad in ("nope", "SPLIT_SUM", "Sh", "1", "importance sampling"):
        text = f"bp-lambert:{choice.name}={bad}"
        with pytest.raises(LookdevError, match="configuration choice " + choice.name):
            parse_config(text)
        assert_refused(capsys, tmp_path, ["render", "--size", SMALL, "--config", text, "--out", tmp_path / "a.png"],
                       allowed)
    scene = write(tmp_path / "s.toml", f'config = "bp-lambert:{choice.name}=nope"\n')
    assert_refused(capsys, tmp_path, ["render", scene, "--size", SMALL, "--out", tmp_path / "a.png"], allowed)
    table = {"lanes": [{"config": "bp-lambert"}, {"config": f"bp-lambert:{choice.name}=nope"}]}
    with pytest.raises(LookdevError, match=r"p.toml: viewer.lanes\[1\].config: configuration choice") as info:
        parse_layout(table, Scene().params, "p.toml")
    assert allowed in str(info.value)
    lane = ViewerState.from_scene(Scene()).lanes[0]
    with pytest.raises(LookdevError, match=allowed):
        lane.set_choice(choice.name, "nope")
    assert getattr(lane.cfg, choice.name) == choice.default


# -- environment choices without an environment --------------------------------------------------------------------
def _environment_only_choices():
    """(choice, a value other than its default) of every user choice whose declaration needs an environment."""
    base = ShaderConfig(diffuse="lambert")
    out = []
    for c in USER_CHOICES:
        if c.applies(base) and not c.applies(ShaderConfig(diffuse="lambert", has_env=False)):
            value = (not c.default) if c.kind == "bool" else next(v for v in c.names if v != c.default)
            out.append((c.name, str(value).lower() if c.kind == "bool" else value))
    return out


def test_the_registry_says_which_choices_need_an_environment():
    found = dict(_environment_only_choices())
    assert {"diffuse_ibl", "specular_ibl", "env_lights"} <= set(found)
    for name, value in found.items():
        cfg = parse_config(f"bp-lambert:{name}={value}")
        assert cfg.environment_choices() == (f"{name}={value}",)
    assert parse_config("bp-lambert").environment_choices() == ()
    assert parse_config("bp-lambert:sh_bands=5").environment_choices() == ()       # sh_bands has no such rule
    both = parse_config("bp-lambert:specular_ibl=importance,env_lights=true").environment_choices()
    assert both == ("specular_ibl=importance", "env_lights=true")


@pytest.mark.parametrize("name, value", _environment_only_choices())
def test_environment_choices_are_refused_without_an_environment(tmp_path, capsys, name, value):
    message = f"configuration choice {name}={value} needs an environment: this scene has none"
    config = f"bp-lambert:{name}={value}"
    assert_refused(capsys, tmp_path, ["render", "--size", SMALL, *NO_ENV, "--config", config, "--out",
                                      tmp_path / "a.png"], message)
    scene = write(tmp_path / "s.toml", f'config = "{config}"\nenvironment = "none"\n'
                                       "[[lights]]\ndirection = [0, 1, 1]\n")
    assert_refused(capsys, tmp_path, ["render", scene, "--size", SMALL, "--out", tmp_path / "a.png"], message)
    assert_refused(capsys, tmp_path, ["render", "--preset", scene, "--size", SMALL, "--light", "0,1,1",
                                      "--out", tmp_path / "a.png"], message)
    assert_refused(capsys, tmp_path, ["sheet", "--size", SMALL, *NO_ENV, "--configs", f"bp-lambert;{config}",
                                      "--out", tmp_path / "sheet.png"], message)


@pytest.mark.gpu
def test_environment_choices_render_with_an_environment(tmp_path, capsys):
    config = ",".join(f"{n}={v}" for n, v in _environment_only_choices() if n != "specular_ibl")
    rc, err = run(capsys, "render", "--size", SMALL, "--config", f"bp-lambert:{config},specular_ibl=importance",
                  "--out", tmp_path / "a.png")
    assert rc == 0, err


# -- the viewer ----------------------------------------------------------------------------------------------------
@pytest.mark.window
def test_a_preset_without_an_environment_in_the_viewer(tmp_path):
    """Lanes loaded from a preset whose environment is none: a reference lane is refused and says why, an
    env_lights lane draws the image of the same configuration without it and says so, the plain lane draws."""
    from lookdev.viewer.app import ViewerApp
    from lookdev.viewer.overlay import ErrorOverlay

    preset = write(tmp_path / "p.toml", 'config = "bp-lambert"\nenvironment = "none"\n'
                   "[[lights]]\ndirection = [0, 1, 1]\n[viewer]\nlayout = \"grid\"\n"
                   '[[viewer.lanes]]\nconfig = "bp-lambert"\n'
                   '[[viewer.lanes]]\nconfig = "bp-lambert:env_lights=true,specular_ibl=importance"\n'
                   '[[viewer.lanes]]\nconfig = "bp-lambert"\nmode = "reference"\n')
    with ViewerApp(Scene(environment="studio", width=144, height=54), size=(144, 54), vsync=False, strict=True,
                   ui=False, warm_up=False) as app:
        assert app.actions.load_preset(str(preset))
        assert app.renderer.env is None and len(app.state.lanes) == 3
        for _ in range(3):
            app.frame()
        lanes = app.state.lanes
        assert lanes[0].error is None
        assert "env_lights=true" in lanes[1].error and "needs an environment" not in lanes[1].error
        assert "specular_ibl=importance, env_lights=true need an environment" in lanes[1].error
        assert "drawn without them" in lanes[1].error
        assert lanes[2].error.startswith("reference lane:") and "this scene has none" in lanes[2].error
        texts = [p.text for p in ErrorOverlay().problems(app)]
        assert any(t.startswith("lane B") and "need an environment" in t for t in texts), texts
        assert any(t.startswith("lane C") and "this scene has none" in t for t in texts), texts
        targets = app.compositor.lanes.targets
        a, b = targets[0].read_rgb(), targets[1].read_rgb()
        assert a.max() > 0
        np.testing.assert_array_equal(b, a)          # the fallback is the configuration without them
        assert app.actions.load_environment("studio")
        for _ in range(3):
            app.frame()
        assert lanes[1].error is None                # with an environment the choices apply again
        env = app.renderer.env
        for shape, message in (((2, 3), "3x2 is too small for an environment"), ((37, 75), "is not 2:1")):
            bad = env_file(tmp_path, f"bad{shape[1]}", np.full(shape + (3,), 0.5))
            assert not app.actions.load_environment(str(bad))
            assert message in app.state.messages[-1].text and app.state.messages[-1].level == "error"
            assert app.renderer.env is env           # the current environment is kept


@pytest.mark.window
def test_view_falls_back_visibly_and_refuses_bad_values(tmp_path, capsys):
    rc, err = run(capsys, "view", "--size", "96x54", *NO_ENV, "--config", "bp-lambert:env_lights=true",
                  "--frames", "2")
    assert rc == 0, err
    assert_refused(capsys, tmp_path, ["view", "--size", "96x54", "--set", "ibl_samples=0", "--frames", "1"],
                   "'ibl_samples' = 0 is out of its range")
    assert_refused(capsys, tmp_path, ["view", "--size", "96x54", "--config", "bp-lambert:specular_ibl=nope",
                                      "--frames", "1"], "is not one of")
