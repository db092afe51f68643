"""A layered lane in a real window (Xvfb): the widgets of specular_ibl, env_lights and ibl_samples appear from
their declarations, the layered_ibl combo brings its companion, the lane draws every tier with lights without an
error, and its Monte Carlo reference lane runs."""

import numpy as np
import pytest

from lookdev import ASSET_DIR
from lookdev.scene.scene import Scene

pytestmark = pytest.mark.window


def test_a_layered_lane_has_the_tier_widgets_and_draws_every_tier():
    from lookdev.registry.config import CHOICES
    from lookdev.viewer.app import ViewerApp
    from lookdev.viewer.panels import ITEM_RECTS

    scene = Scene(mesh=str(ASSET_DIR / "meshes" / "bunny.ply"), environment="studio", lights=[],
                  config="layered-bp-oren-nayar", width=240, height=135)
    app = ViewerApp(scene, size=(480, 900), vsync=False, strict=True, warm_up=False)
    try:
        act = app.actions
        app.ui.show_timers = False
        for name in ("specular_ibl", "env_lights", "layered_ibl", "ibl_samples"):
            ITEM_RECTS.pop(name, None)
        assert act.set_choice(0, "specular_ibl", "importance")
        for _ in range(3):
            app.frame()
        assert {"specular_ibl", "env_lights", "layered_ibl", "ibl_samples"} <= set(ITEM_RECTS)
        assert act.set_choice(0, "layered_ibl", "refracted")
        assert app.state.lanes[0].cfg.sh_diffuse == "bent"
        assert act.set_choice(0, "env_lights", True)
        images = []
        for mode in CHOICES["specular_ibl"]:
            assert act.set_choice(0, "specular_ibl", mode)
            for _ in range(2):
                app.frame()
            assert app.state.lanes[0].error is None, app.state.lanes[0].error
            images.append(app.compositor.lanes.targets[0].read_rgb().astype(np.float64))
        assert all(img.max() > 0 for img in images) and not np.array_equal(images[0], images[-1])
        # the ground truth of the same layered lane
        assert act.set_choice(0, "mode", "reference") and act.set_reference_noise(0.08)
        for _ in range(3000):
            app.frame()
            if app.compositor.references[0].converged:
                break
        assert app.compositor.references[0].converged and app.state.lanes[0].error is None
    finally:
        app.close()
