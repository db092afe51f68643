"""The cached headless EGL context (lookdev/render/context.py) beside a glfw window in one process: a thread has one current
GL context, and the window's replaces the headless one. `headless_context()` makes it current again, so headless
work after a window opened (a report, then the viewer, then `render --reference`) draws with the programs and
textures it made before, and the window draws correctly after it."""

import numpy as np
import pytest

from lookdev import ASSET_DIR
from lookdev.scene.scene import Scene

SIZE = (96, 54)


def _scene():
    return Scene(mesh=str(ASSET_DIR / "meshes" / "bunny.ply"), environment="studio", width=SIZE[0],
                 height=SIZE[1])


def _reference(tmp_path, name):
    """`render_reference` at 256 samples per pixel (the integrator is deterministic): its pixels and noise."""
    from lookdev.io.images import read_pixels
    from lookdev.reference.render import ReferenceTarget, render_reference

    _, mc, _ = render_reference(_scene(), tmp_path / f"{name}.exr", ReferenceTarget(spp=256), log=lambda m: None)
    return read_pixels(tmp_path / f"{name}.exr")[0], float(mc.noise_rms_rel)


@pytest.mark.window
def test_headless_work_after_a_window_opened_draws_on_its_own_context(tmp_path):
    from lookdev.render.context import headless_context
    from lookdev.viewer.app import ViewerApp

    first, noise = _reference(tmp_path, "first")     # the cached context, its shared programs built
    assert 0.0 < noise < 0.1
    ctx = headless_context()
    with ViewerApp(_scene(), size=SIZE, vsync=False, strict=True, ui=False, warm_up=False) as app:
        for _ in range(3):
            app.frame()
        lane = app.compositor.lanes.targets[0].read_rgb().copy()
        assert lane.max() > 0
        during, during_noise = _reference(tmp_path, "during")    # the window's context was current
        assert headless_context() is ctx
        np.testing.assert_array_equal(during, first)
        assert during_noise == noise
        app.actions.set_param(0, "exposure", 0.25)    # a change: the lane draws again, on its own context
        app.frame()
        app.actions.set_param(0, "exposure", 0.0)
        app.frame()
        np.testing.assert_array_equal(app.compositor.lanes.targets[0].read_rgb(), lane)
    after, _ = _reference(tmp_path, "after")          # the window closed: the headless context is current
    np.testing.assert_array_equal(after, first)
