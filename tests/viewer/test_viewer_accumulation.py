"""The viewer's progressive supersampling: a still view adds jittered samples one a frame up to the panel's count
and then sleeps; any change restarts it; compared lanes accumulate in step; the result is the headless one."""

import numpy as np
import pytest

from lookdev import ASSET_DIR
from lookdev.scene.scene import Light, Scene

SIZE = (160, 96)
pytestmark = [pytest.mark.window, pytest.mark.accumulation]


@pytest.fixture
def app():
    from lookdev.viewer.app import ViewerApp

    scene = Scene(mesh=str(ASSET_DIR / "meshes" / "shaderball.ply"), environment=None,
                  lights=[Light((0.3, 1.0, 0.5))], width=SIZE[0], height=SIZE[1])
    a = ViewerApp(scene, size=SIZE, vsync=False, strict=True, ui=False, warm_up=False)
    yield a
    a.close()


def test_a_still_view_accumulates_to_the_count_then_sleeps_and_a_change_restarts(app):
    from lookdev.render.headless import load_scene_assets
    from lookdev.render.offscreen import Offscreen
    from lookdev.render.renderer import Renderer

    state, comp = app.state, app.compositor
    assert state.still_samples == 16                  # the shipped default
    app.actions.set_still_samples(6)
    counts = []
    for _ in range(6):
        app.frame()
        counts.append(comp.shown[0])
        assert app.last_frame_drew == [0]
    assert counts == [1, 2, 3, 4, 5, 6]
    app.frame()
    assert app.last_frame_drew == [] and app.idle     # converged: nothing drawn, the loop may sleep
    shown = comp.lanes.targets[0].read_rgb()
    # the lane shows what `lookdev render --samples 6` makes of the same scene
    scene = state.lane_scene(0, SIZE)
    scene.samples = 6
    renderer = Renderer(app.ctx)
    load_scene_assets(renderer, scene)
    target = Offscreen(app.ctx, SIZE)
    try:
        headless = target.frame(renderer, scene, state.lanes[0].cfg)
    finally:
        target.release()
        renderer.set_environment(None)
    assert np.abs(shown.astype(int) - headless.astype(int)).max() <= 1
    # a change restarts the sum from one sample
    assert app.actions.set_param(0, "shininess", 300.0)
    app.frame()
    assert comp.shown[0] == 1 and app.last_frame_drew == [0]
    # while the view moves (the turntable), one sample a frame and no accumulation
    app.actions.set_turntable(True)
    for _ in range(3):
        app.frame()
        assert comp.shown[0] == 1
    app.actions.set_turntable(False)
    app.frame()
    app.frame()
    assert comp.shown[0] == 2


def test_compared_lanes_accumulate_in_step(app):
    state, comp = app.state, app.compositor
    app.actions.set_still_samples(4)
    app.actions.add_lane()
    assert app.actions.link("shininess", False, 1)      # lane B's shininess its own
    assert app.actions.set_layout("difference")
    for _ in range(5):
        app.frame()
    assert comp.shown[0] == comp.shown[1] == 4
    assert app.actions.set_param(1, "shininess", 500.0)   # one lane changes: both start again, in step
    app.frame()
    assert comp.shown[0] == comp.shown[1] == 1
    for _ in range(3):
        app.frame()
        assert comp.shown[0] == comp.shown[1]
    assert comp.same_samples(state, 1)
    # while a lane's value is dragged, the other lane is drawn again once at one sample, then left alone
    for _ in range(3):
        app.frame()
    app.actions.set_interactive_scale(1.0)          # full resolution while interacting: no rescale
    app.force_interactive = True
    assert app.actions.set_param(1, "shininess", 600.0)
    app.frame()
    assert comp.shown[0] == comp.shown[1] == 1 and sorted(app.last_frame_drew) == [0, 1]
    assert app.actions.set_param(1, "shininess", 700.0)
    app.frame()
    assert app.last_frame_drew == [1] and comp.same_samples(state, 1)
