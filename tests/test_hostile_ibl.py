"""Hostile input for the image-based lighting choices (issue 9): ibl_samples out of range (command line, scene and
preset files, the viewer's slider, its layout preset), unknown diffuse_ibl / specular_ibl values, environment
choices on a scene without an environment, environments too small, not latlong, odd-sized or non-finite for the
irradiance table, the prefiltered chain and env_lights, the stop rules of `render --reference`, and `--jobs` /
`--scheduler`. Each ends in `lookdev: error: ...` naming the problem, exit 2, no traceback and nothing written,
or in a correct, finite image (window cases: the viewer's lane says why)."""

import numpy as np
import pytest

from lookdev.cli import main
from lookdev.config import USER_CHOICES, ShaderConfig, parse_config
from lookdev.errors import LookdevError
from lookdev.models import DIFFUSE_IBL, SPECULAR_IBL
from lookdev.scene import Scene, load_scene
from lookdev.shading.params import BY_NAME as PARAMS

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


# -- environments ---------------------------------------------------------------------------------------------
TIERS = ("bp-lambert", "bp-lambert:diffuse_ibl=irradiance_map", "bp-lambert:specular_ibl=importance",
         "bp-lambert:specular_ibl=split_sum_fitted", "bp-lambert:specular_ibl=split_sum_dominant",
         "bp-lambert:env_lights=true", "bp-lambert:specular_ibl=importance,env_lights=true", "layered-bp-lambert")


def env_file(tmp_path, name, rgb):
    from lookdev.imageio import write_exr_atomic

    path = tmp_path / f"{name}.exr"
    write_exr_atomic(path, np.asarray(rgb, np.float32))
    return path


@pytest.mark.gpu
@pytest.mark.parametrize("shape, message", [
    ((1, 1), "1x1 is too small for an environment (at least 8x4)"),
    ((1, 2), "2x1 is too small for an environment"),
    ((2, 3), "3x2 is too small for an environment"),
    ((37, 75), "75x37 is not 2:1"),
    ((64, 8), "8x64 is not 2:1"),
])
def test_environments_too_small_or_not_latlong_are_refused_by_every_tier(tmp_path, capsys, shape, message):
    env = env_file(tmp_path, "env", np.full(shape + (3,), 0.7))
    for config in TIERS:
        assert_refused(capsys, tmp_path, ["render", "--size", SMALL, "--env", env, "--config", config, "--out",
                                          tmp_path / "a.exr"], message)
    assert_refused(capsys, tmp_path, ["render", "--size", SMALL, "--env", env, "--reference", "--spp", "128",
                                      "--light", "0,1,0,0", "--out", tmp_path / "a.exr"], message)


def _render(capsys, tmp_path, env, config, *extra):
    from lookdev.imageio import read_image

    out = tmp_path / "out.exr"
    rc, err = run(capsys, "render", "--size", SMALL, "--env", env, "--config", config, "--light", "0,1,0,0",
                  "--no-background", *extra, "--out", out)
    assert rc == 0, err
    image = read_image(out)[0]
    out.unlink()
    return image, err


@pytest.mark.gpu
@pytest.mark.parametrize("h, w", [(4, 8), (5, 10), (15, 30)])
def test_the_smallest_and_odd_sized_constant_environments_light_every_tier_alike(tmp_path, capsys, h, w):
    """A constant environment L: the diffuse of white Lambert is L at every pixel in every diffuse tier and in the
    Monte Carlo reference (both sum a small environment on sub-texels), and every specular tier (prefiltered
    chain, lobe samples, env_lights' split) gives the split sum's AmbientBRDF x L."""
    env = env_file(tmp_path, "const", np.full((h, w, 3), 0.7))
    diffuse = ("--set", "base_color=1,1,1", "--set", "specular_scale=0", "--tonemap", "linear")
    for config in ("bp-lambert", "bp-lambert:diffuse_ibl=irradiance_map"):
        image, _ = _render(capsys, tmp_path, env, config, *diffuse)
        mesh = np.abs(image - 0.18).max(axis=-1) > 1e-3         # the no-environment grey is not behind it
        assert mesh.sum() > 300
        np.testing.assert_allclose(image[mesh], 0.7, rtol=2e-3, err_msg=config)   # half floats: 4.9e-4
    # the ground truth too: its control variate sums the split texels (reference_render.integration_environment)
    ref, _ = _render(capsys, tmp_path, env, "bp-lambert", *diffuse, "--reference", "--spp", "256")
    np.testing.assert_allclose(ref[mesh], 0.7, rtol=3e-3)
    base, _ = _render(capsys, tmp_path, env, "bp-lambert:debug_view=specular")
    mesh = base.max(axis=-1) > 0
    assert mesh.sum() > 300
    for config in TIERS[2:7]:
        image, _ = _render(capsys, tmp_path, env, config + ",debug_view=specular")
        assert np.isfinite(image).all()
        np.testing.assert_allclose(image[mesh], base[mesh], rtol=1e-2, atol=1e-3, err_msg=config)


@pytest.mark.gpu
def test_non_finite_negative_and_huge_texels_give_finite_images_in_every_tier(tmp_path, capsys):
    rgb = np.full((32, 64, 3), 0.5)
    rgb[3, 5], rgb[10, 40], rgb[12, 41], rgb[20, 20] = np.nan, np.inf, -np.inf, -4.0
    rgb[6:8, 30:32] = 1e30                                    # a sun past half floats: clamped to 65504
    env = env_file(tmp_path, "hostile", rgb)
    means = {}
    for config in TIERS:
        image, err = _render(capsys, tmp_path, env, config)
        for fixed in ("3 nan", "3 neg_inf", "3 pos_inf", "3 negative", "over_half"):   # counted, and said
            assert fixed in err, err
        assert np.isfinite(image).all() and image.max() > 0.0, config
        means[config] = float(image.mean())
    ref, err = _render(capsys, tmp_path, env, "bp-lambert", "--reference", "--spp", "256")
    assert np.isfinite(ref).all() and "Monte Carlo" not in err
    # the same energy as the ground truth to within the tiers' error under a sun (measured 0.96-1.17x here; the
    # report measures them): a clamped sun that leaked 1e30, or a table that lost it, is off by orders
    for config, mean in means.items():
        if not config.startswith("layered"):
            assert mean == pytest.approx(ref.mean(), rel=0.25), (config, mean, ref.mean())


# -- render --reference --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("args, message", [
    (["--reference", "--spp", "0"], "--spp 0 is out of range: 128 to 65536"),
    (["--reference", "--spp", "-1"], "--spp -1 is out of range"),
    (["--reference", "--spp", "100000000"], "--spp 100000000 is out of range"),
    (["--reference", "--spp", "2.5"], "argument --spp: invalid int value: '2.5'"),
    (["--reference", "--spp", "nan"], "argument --spp: invalid int value: 'nan'"),
    (["--reference", "--noise", "-1"], "--noise -1.0 is out of range: 0.0001 to 0.5"),
    (["--reference", "--noise", "inf"], "--noise inf is out of range"),
    (["--reference", "--noise", "0.9"], "--noise 0.9 is out of range"),
    (["--reference", "--noise", "x"], "argument --noise: invalid float value: 'x'"),
    (["--reference", "--spp", "0", "--noise", "0"], "give one of them"),
    (["--noise", "0.01"], "add --reference"),
    (["--reference", "--env", "none"], "this scene has none (--env none)"),
    (["--reference", "--env", "none", "--light", "0,1,1"], "this scene has none"),
    (["--reference", "--light", "0,1,1"], "remove the directional lights"),
    (["--reference", "--config", "bp-lambert:debug_view=normal"], "not the debug view 'normal'"),
])
def test_bad_reference_stop_rules_and_scenes(tmp_path, capsys, args, message):
    assert_refused(capsys, tmp_path, ["render", "--size", SMALL, *args, "--out", tmp_path / "a.exr"], message)


def test_reference_refuses_texture_maps(tmp_path, capsys):
    from lookdev.imageio import write_png_atomic

    texture = tmp_path / "albedo.png"
    write_png_atomic(texture, np.full((8, 8, 3), 128, np.uint8), {})
    assert_refused(capsys, tmp_path, ["render", "--size", SMALL, "--reference", "--spp", "128",
                                      "--map", f"base_color={texture}", "--out", tmp_path / "a.exr"],
                   "texture maps (--map, [maps]) are not supported")


# -- report --jobs / --scheduler -----------------------------------------------------------------------------------
@pytest.mark.parametrize("args, message", [
    (["--jobs", "0"], "--jobs must be a whole number >= 1, got 0"),
    (["--jobs", "-3"], "--jobs must be a whole number >= 1, got -3"),
    (["--jobs", "abc"], "argument --jobs/-j: invalid int value: 'abc'"),
    (["--jobs", "1.5"], "argument --jobs/-j: invalid int value: '1.5'"),
    (["--scheduler", "nope"], "--scheduler must be tcp://HOST:PORT"),
    (["--scheduler", "tcp://"], "a host and a port in [1, 65535] are needed"),
    (["--scheduler", "tls://"], "a host and a port in [1, 65535] are needed"),
    (["--scheduler", "tcp://localhost:notaport"], "a host and a port"),
    (["--scheduler", "tcp://localhost:0"], "a host and a port"),
    (["--scheduler", "tcp://localhost:70000"], "a host and a port"),
    (["--scheduler", "tcp://:8786"], "a host and a port"),
    (["--scheduler", "tcp://[::1"], "a host and a port"),
    (["--scheduler", "inproc://x"], "--scheduler must be tcp://HOST:PORT"),
    (["--scheduler", ""], "--scheduler must be tcp://HOST:PORT"),
])
def test_bad_report_jobs_and_scheduler(tmp_path, capsys, args, message):
    assert_refused(capsys, tmp_path, ["report", "--quick", "--no-progress", *args, "--out", tmp_path / "r"],
                   message)


def test_a_scheduler_needing_tls_settings_is_a_clean_error():
    from lookdev.executor import Executor

    with pytest.raises(LookdevError, match="cannot reach the Dask scheduler 'tls://127.0.0.1:9'"):
        Executor(1, "tls://127.0.0.1:9").preflight()


def test_a_local_cluster_starts_no_more_workers_than_items():
    pytest.importorskip("distributed")
    from lookdev.executor import Executor

    assert Executor(10 ** 6, scheduler="local").map(abs, [-1, -2]) == [1, 2]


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


# -- lookdev sh ----------------------------------------------------------------------------------------------------
def _strict_json(text):
    import json

    def refuse(constant):
        raise AssertionError(f"{constant} in the JSON")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize("shape", [(32, 64), (4, 8)])
def test_sh_quality_of_black_and_tiny_environments_is_a_number(tmp_path, capsys, shape):
    """A black environment's SH irradiance is exactly its (zero) irradiance: error 0, not 0/0; the smallest
    constant one is exact too."""
    for name, value in (("black", 0.0), ("constant", 0.7)):
        env = env_file(tmp_path, name, np.full(shape + (3,), value))
        rc = main(["sh", str(env), "--json", "--window", "auto"])
        out = capsys.readouterr()
        assert rc == 0, out.err
        assert "RuntimeWarning" not in out.err
        result = _strict_json(out.out)
        for part in ("irradiance", "window"):
            assert result[part]["rms_rel"] == pytest.approx(0.0, abs=2e-4)
            assert result[part]["min_luminance"] == pytest.approx(np.pi * value, rel=1e-3)
    for bad, message in (("6", "--bands must be in [1, 5], got 6"), ("0", "--bands must be in [1, 5], got 0")):
        assert_refused(capsys, tmp_path, ["sh", env, "--bands", bad], message)
    for bad in ("-1", "nan", "inf", "1e9", "0"):
        assert_refused(capsys, tmp_path, ["sh", env, "--window", bad], f"--window {bad} is out of range")
