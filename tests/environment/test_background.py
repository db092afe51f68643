"""The background pass honours docs/conventions.md: the default camera looks at the image centre (-Z), and
env_rotation turns the background the same way as the lighting (checked on the axis-coloured environment)."""

import numpy as np
import pytest

from lookdev.environment.image import AXIS_COLOURS, Environment
from lookdev.scene.scene import Scene

pytestmark = pytest.mark.gpu
SIZE = (64, 48)


@pytest.fixture(scope="module")
def renderer(gl_ctx):
    from lookdev.render.renderer import Renderer

    r = Renderer(gl_ctx)
    r.set_environment(Environment.synthetic_axes(64, 128))
    return r


def centre_colour(renderer, **camera_and_params):
    scene = Scene(width=SIZE[0], height=SIZE[1])
    for key in ("yaw", "pitch"):
        if key in camera_and_params:
            setattr(scene.camera, key, camera_and_params.pop(key))
    scene.params.update(camera_and_params)
    renderer.render_hdr(scene, SIZE)
    return renderer.read_hdr(SIZE)[SIZE[1] // 2, SIZE[0] // 2]


@pytest.mark.parametrize("settings, axis", [
    (dict(pitch=0.0), "-z"),                        # default camera on +Z looks towards -Z
    (dict(pitch=0.0, yaw=90.0), "-x"),              # camera on +X looks towards -X
    (dict(pitch=89.0), "-y"),                       # looking down
    (dict(pitch=0.0, env_rotation=90.0), "+x"),     # L'(d) = L(R_y(-90) d): -Z now shows what +X showed
    (dict(pitch=0.0, env_rotation=-90.0), "-x"),
])
def test_background_directions(renderer, settings, axis):
    np.testing.assert_allclose(centre_colour(renderer, **settings), AXIS_COLOURS[axis], atol=1e-3)
