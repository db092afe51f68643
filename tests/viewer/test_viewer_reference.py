"""The viewer's ground-truth lane (lookdev/viewer/reference_lane.py): the running estimate against the
integrator's own statistics, the preset and bad input (no GL), and in a real window under Xvfb: accumulation,
restart, sleeping once converged, agreement with `lookdev render --reference`, the difference view's metrics
against numpy, and refused scenes shown in the error overlay."""

import tomllib
from pathlib import Path

import numpy as np
import pytest

from lookdev import ASSET_DIR
from lookdev.errors import LookdevError
from lookdev.reference.montecarlo import MCResult
from lookdev.scene.scene import Light, Scene
from lookdev.viewer.layout_preset import layout_toml, parse_layout
from lookdev.viewer.reference_lane import PER_BATCH, RunningEstimate
from lookdev.viewer.state import ViewerState

SIZE = (192, 108)


# -- no GL --------------------------------------------------------------------------------------------------
def test_running_estimate_is_the_integrators_batch_means_statistic():
    """Sums and squares added in uneven slices give MCResult's mean, standard error (ddof 1) and noise."""
    rng = np.random.default_rng(3)
    batches = rng.gamma(2.0, 0.3, size=(5, 40, 3))
    est = RunningEstimate.empty(40)
    for b in batches:
        est.add(np.arange(0, 17), b[None, :17])
        est.add(np.arange(17, 40), b[None, 17:])
    ref = MCResult(batches.mean(axis=0), batches, 5 * PER_BATCH, 0.0, "")
    assert est.passes == 5
    np.testing.assert_allclose(est.mean, ref.mean, rtol=1e-12)
    np.testing.assert_allclose(est.stderr, ref.stderr, rtol=1e-9)
    assert est.noise_rms_rel == pytest.approx(ref.noise_rms_rel, rel=1e-9)
    one = RunningEstimate.empty(2)
    one.add(np.arange(2), batches[:1, :2])
    assert np.isinf(one.stderr).all()          # one batch: no estimate of the noise


def test_reference_mode_and_noise_target_in_presets_and_their_bad_input():
    state = ViewerState.from_scene(Scene())
    state.add_lane("bp-oren-nayar")
    state.lanes[1].set_mode("reference")
    state.set_reference_noise(0.01)
    assert "Monte Carlo reference" in state.lanes[1].label(1)
    table = tomllib.loads(layout_toml(state))["viewer"]
    plan = parse_layout(table, Scene().params, "p.toml")
    assert plan.modes == ("realtime", "reference") and plan.reference_noise == 0.01
    for bad_noise in (0.0, 0.9, float("nan"), "0.01", True):
        with pytest.raises(LookdevError, match="reference noise target must be a number in"):
            state.set_reference_noise(bad_noise)
        with pytest.raises(LookdevError, match="p.toml: viewer.reference_noise"):
            parse_layout({**table, "reference_noise": bad_noise}, Scene().params, "p.toml")
    assert state.reference_noise == 0.01
    with pytest.raises(LookdevError, match="mode must be one of realtime, reference"):
        state.lanes[0].set_mode("path-traced")
    lanes = [dict(table["lanes"][0]), {**table["lanes"][1], "mode": "groundtruth"}]
    with pytest.raises(LookdevError, match=r"viewer.lanes\[1\].mode must be one of realtime, reference"):
        parse_layout({**table, "lanes": lanes}, Scene().params, "p.toml")


# -- a real window ------------------------------------------------------------------------------------------
@pytest.fixture
def app():
    from lookdev.viewer.app import ViewerApp

    scene = Scene(mesh=str(ASSET_DIR / "meshes" / "bunny.ply"), environment="studio", width=SIZE[0],
                  height=SIZE[1])
    a = ViewerApp(scene, size=SIZE, vsync=False, strict=True, ui=False, warm_up=False)
    yield a
    a.close()


def until(app, done, limit=3000):
    for _ in range(limit):
        app.frame()
        if done():
            return
    raise AssertionError("the reference lane did not get there")


def reference(app, lane=0):
    return app.compositor.references[lane]


@pytest.mark.window
def test_the_reference_lane_accumulates_restarts_on_a_change_and_sleeps_once_converged(app):
    act = app.actions
    app.frame()
    assert act.set_choice(0, "mode", "reference") and act.set_reference_noise(0.06)
    seen = []                                   # (samples, noise) after each pass
    def record():
        ref = reference(app)
        if ref.noise is not None and (not seen or seen[-1][0] != ref.samples):
            seen.append((ref.samples, ref.noise))
        return len(seen) >= 6 or ref.converged
    until(app, record)
    assert app.last_frame_drew == [0] or reference(app).converged   # accumulating frames draw the lane
    samples = [s for s, _ in seen]
    assert samples == sorted(samples) and samples[0] == 2 * PER_BATCH and len(set(samples)) == len(samples)
    assert seen[-1][1] < 0.8 * seen[0][1]      # the noise falls (as 1/sqrt(samples))
    assert "spp, noise" in reference(app).status()
    # a value change restarts it from nothing
    before = reference(app).key
    assert act.set_param(0, "shininess", 300.0)
    app.frame()
    assert reference(app).key != before and reference(app).samples == 0 and app.last_frame_drew == [0]
    until(app, lambda: reference(app).converged)
    ref = reference(app)
    assert ref.noise <= 0.06 and "converged" in ref.status()
    image = app.compositor.lanes.targets[0].read_rgb()
    assert np.isfinite(ref.image()).all() and image.max() > 0
    # converged and nothing changing: no lane drawn, the loop sleeps on events
    app.frame()
    assert app.last_frame_drew == [] and app.idle
    sleeps = app.sleeps
    assert not all(app.step() for _ in range(6)) and app.sleeps > sleeps
    # the camera is a change too; while it is being dragged only the real-time placeholder is drawn
    app.force_interactive = True
    act.orbit(10.0, 0.0)
    app.frame()
    ref = reference(app)
    assert ref.samples == 0 and ref.estimate is None and not ref.comparable and app.last_frame_drew == [0]
    assert "restarts when the view is still" in ref.status()
    app.force_interactive = False
    app.frame()
    assert ref.estimate is not None and ref.estimate.count.sum() > 0 and app.last_frame_drew == [0]


def _headless_reference(scene, path: str) -> float:
    """`render_reference` of `scene` at 1024 samples per pixel into `path`; its relative noise."""
    from lookdev.reference.render import ReferenceTarget, render_reference

    _, mc, _ = render_reference(scene, Path(path), ReferenceTarget(spp=1024), log=lambda m: None)
    return float(mc.noise_rms_rel)


@pytest.mark.window
def test_the_reference_lane_matches_the_headless_reference_within_the_noise(app, tmp_path):
    from lookdev.io.images import read_pixels

    act = app.actions
    assert act.set_param(0, "env_intensity", 1.6) and act.set_param(0, "exposure", 0.5)
    assert act.set_param(0, "env_rotation", 70.0)
    assert act.set_choice(0, "mode", "reference") and act.set_reference_noise(0.03)
    until(app, lambda: reference(app).converged)
    ref = reference(app)
    shot = act.screenshot(tmp_path / "view")
    assert shot is not None
    viewer, _ = read_pixels(tmp_path / "view.exr")
    # the headless path in this process, on its cached EGL context, beside the window (lookdev/render/context.py)
    mc_noise = _headless_reference(app.state.lane_scene(0, SIZE), str(tmp_path / "headless.exr"))
    headless, _ = read_pixels(tmp_path / "headless.exr")
    assert viewer.shape == headless.shape == (SIZE[1], SIZE[0], 3)
    mesh = np.abs(viewer - headless).max(axis=-1) > 1e-6
    background = ~mesh
    assert mesh.sum() > 1000
    np.testing.assert_allclose(viewer[background], headless[background], rtol=1e-5, atol=1e-6)
    d = viewer[mesh] - headless[mesh]
    rel = np.sqrt(np.mean(d ** 2)) / np.sqrt(np.mean(headless[mesh] ** 2))
    allowed = 3.0 * np.hypot(ref.noise, mc_noise)
    assert rel <= allowed, (rel, ref.noise, mc_noise)
    mean_ratio = viewer[mesh].mean() / headless[mesh].mean()   # a wrong intensity or exposure shows here
    assert abs(mean_ratio - 1.0) < 0.02


@pytest.mark.window
def test_the_difference_view_against_the_reference_lane_reports_what_numpy_computes(app):
    act = app.actions
    assert act.add_lane() == 1 and act.set_choice(1, "mode", "reference") and app.state.reference == 1
    assert act.set_layout("difference") and act.set_reference_noise(0.08)
    until(app, lambda: reference(app, 1).converged)
    for _ in range(3):
        app.frame()
    metrics = app.compositor.wait_metrics()
    a = app.compositor.lanes.targets[0].read_rgb().astype(np.float64) / 255.0
    b = app.compositor.lanes.targets[1].read_rgb().astype(np.float64) / 255.0
    rmse = np.sqrt(np.mean((a - b) ** 2))
    assert 0.0 < rmse < 0.2
    assert metrics[0][0] == pytest.approx(rmse, rel=1e-6)
    assert metrics[0][1] == pytest.approx(20.0 * np.log10(1.0 / rmse), rel=1e-6)
    assert app.compositor.shown_target(app.state, 0) is app.compositor.heat.targets[0]   # the heat map
    meta = app.image_metadata()
    assert '"mode": "reference"' in meta["lookdev:lanes"] and '"samples_per_pixel"' in meta["lookdev:lanes"]


@pytest.mark.window
def test_refused_reference_scenes_show_the_reason_and_the_other_lane_keeps_drawing(app, tmp_path):
    import trimesh

    from lookdev.io.images import write_png_atomic
    from lookdev.viewer.maps_panel import MapActions
    from lookdev.viewer.overlay import ErrorOverlay

    act = app.actions
    assert act.add_lane() == 1 and act.set_choice(1, "mode", "reference")
    texture = tmp_path / "albedo.png"
    write_png_atomic(texture, np.full((8, 8, 3), 128, np.uint8), {})
    boxes = []
    for i, colour in enumerate(([1.0, 0.0, 0.0, 1.0], [0.0, 0.2, 1.0, 1.0])):
        box = trimesh.creation.box()
        box.apply_translation([1.6 * i, 0.0, 0.0])
        box.visual = trimesh.visual.TextureVisuals(
            uv=np.zeros((len(box.vertices), 2)),
            material=trimesh.visual.material.PBRMaterial(baseColorFactor=colour, metallicFactor=0.0))
        boxes.append(box)
    parts = tmp_path / "two.glb"
    trimesh.Scene(boxes).export(parts)

    def no_env():
        assert act.load_environment("none")

    def lights():
        app.state.scene.lights = [Light((0.0, 1.0, 0.0))]

    def maps():                                  # on a mesh with texture coordinates, its parts' own off
        assert act.load_mesh(str(parts))
        app.state.scene.mesh_materials = False
        assert MapActions(app).set_map("base_color", str(texture))

    def part_materials():
        assert act.load_mesh(str(parts))

    cases = ((no_env, "this scene has none"), (lights, "remove the directional lights"),
             (maps, "texture maps"), (part_materials, "add --no-mesh-materials"))
    for make, reason in cases:
        scene = app.state.scene
        saved = (scene.environment, list(scene.lights), dict(scene.maps), scene.mesh)
        make()
        shininess = 20.0 + len(reason)
        assert act.set_param(0, "shininess", shininess)          # linked: both lanes change
        app.frame()
        app.frame()
        lane = app.state.lanes[1]
        assert lane.error and reason in lane.error and lane.error.startswith("reference lane:")
        texts = [p.text for p in ErrorOverlay().problems(app)]
        assert any(reason in t and t.startswith("lane B") for t in texts), texts
        image = app.compositor.lanes.targets[1].read_rgb()
        assert image.max() > 0                                    # not a black lane
        assert app.state.lanes[0].error is None and 0 in app.compositor.keys
        assert act.set_param(0, "shininess", shininess + 1.0)
        app.frame()
        assert 0 in app.last_frame_drew                          # the real-time lane keeps drawing
        assert 0 not in app.compositor.metrics                   # nothing compared with a refused lane
        # put the scene back
        if scene.environment != saved[0]:
            assert act.load_environment(saved[0])
        scene.lights, scene.maps, scene.mesh_materials = saved[1], saved[2], True
        if scene.mesh != saved[3]:
            assert act.load_mesh(saved[3])
    app.frame()
    until(app, lambda: reference(app, 1).samples > 0)
    assert app.state.lanes[1].error is None                      # accepted again once the scene allows it


@pytest.mark.window
def test_panels_build_with_a_reference_lane_and_a_preset_keeps_it(tmp_path):
    from lookdev.viewer.app import ViewerApp

    scene = Scene(mesh=str(ASSET_DIR / "meshes" / "bunny.ply"), environment="studio", width=320, height=180)
    app = ViewerApp(scene, size=(320, 180), vsync=False, strict=True, warm_up=False)
    try:
        act = app.actions
        app.ui.expand_all = True
        assert act.add_lane() == 1 and act.set_choice(1, "mode", "reference")
        assert not act.set_choice(1, "mode", "exact") and "mode must be one of" in app.state.messages[-1].text
        assert not act.set_reference_noise(2.0) and "[0.0001, 0.5]" in app.state.messages[-1].text
        assert act.set_reference_noise(0.04)
        for layout in ("grid", "difference", "wipe"):
            assert act.set_layout(layout)
            for _ in range(3):
                app.frame()
        path = act.save_preset(tmp_path / "gt.toml")
        assert 'mode = "reference"' in Path(path).read_text()
        act.remove_lane(1)
        act.set_reference_noise(0.1)
        assert act.load_preset(str(path))
        assert [lane.mode for lane in app.state.lanes] == ["realtime", "reference"]
        assert app.state.reference_noise == 0.04
        app.frame()
        assert 1 in app.compositor.references
    finally:
        app.close()


@pytest.mark.window
def test_an_integrator_shader_that_does_not_compile_is_the_lanes_error(tmp_path):
    import shutil

    from lookdev import SHADER_DIR
    from lookdev.viewer.app import ViewerApp

    root = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, root)
    frag = root / "reference" / "montecarlo.frag"
    frag.write_text(frag.read_text().replace("void main() {", "void main() { not_glsl;", 1))
    scene = Scene(mesh=str(ASSET_DIR / "meshes" / "bunny.ply"), environment="studio", width=SIZE[0],
                  height=SIZE[1])
    with ViewerApp(scene, size=SIZE, vsync=False, strict=True, ui=False, warm_up=False, shader_root=root) as app:
        assert app.actions.add_lane() == 1 and app.actions.set_choice(1, "mode", "reference")
        for _ in range(3):
            app.frame()
        error = app.state.lanes[1].error
        assert error and error.startswith("reference lane:") and "montecarlo.frag" in error
        assert app.state.lanes[0].error is None
        image = app.compositor.lanes.targets[1].read_rgb()
        assert image.max() > 0                            # the real-time placeholder, not black
        assert app.actions.set_param(0, "shininess", 100.0)
        app.frame()
        assert 0 in app.last_frame_drew


@pytest.mark.window
def test_a_slice_follows_the_time_it_is_given(app):
    """Over budget a frame still integrates the least slice; with time to spare it finishes the pass."""
    from lookdev.viewer.reference_lane import MIN_SLICE

    assert app.actions.set_choice(0, "mode", "reference")
    for _ in range(3):
        app.frame()
    ref, target = reference(app), app.compositor.lanes.targets[0]
    n = len(ref.estimate.count)
    assert n > 4 * MIN_SLICE
    if ref._cursor + MIN_SLICE >= n:          # start from a fresh pass
        assert ref.advance(target, 1e9)
    before, passes = ref._cursor, ref.estimate.passes
    assert ref.advance(target, 0.0) and ref._cursor == before + MIN_SLICE
    assert ref.advance(target, 1e9) and ref._cursor == 0 and ref.estimate.passes == passes + 1
