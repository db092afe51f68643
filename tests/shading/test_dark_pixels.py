"""The stiff grazing case of the layered model: no isolated near-black pixels on the shader ball.

Interpolated normals that face away from the eye on visible pixels (silhouettes, the ring edges of the shader ball)
made both layered configurations black there (about 390 and 240 such pixels at 1280x720 with the lacquer and skin
presets); the surface pass now bends them towards the eye first (shaders/render/visible_normal.glsl, numpy twin
lookdev/shading/visible_normal.py). A pixel is isolated and dark when its luminance is under a quarter of the median of
its 3x3 neighbourhood on the mesh (uncovered background pixels are left out of the median).
"""

import numpy as np
import pytest

from lookdev.report.darkpixels import LUMINANCE, isolated_dark
from lookdev.shading.visible_normal import VISIBLE_MIN_NE, visible_normal


def test_isolated_dark_detects_a_single_dark_pixel():
    lum = np.ones((5, 5))
    covered = np.ones((5, 5), bool)
    lum[2, 2] = 0.2
    assert isolated_dark(lum, covered).sum() == 1
    lum[2, 2] = 0.3
    assert not isolated_dark(lum, covered).any()


def test_visible_normal_numpy():
    rng = np.random.default_rng(3)
    N = rng.normal(size=(500, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    E = rng.normal(size=(500, 3))
    E /= np.linalg.norm(E, axis=1, keepdims=True)
    out = visible_normal(N, E)
    ne = (N * E).sum(1)
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, rtol=1e-12)
    keep = ne >= VISIBLE_MIN_NE
    assert keep.any() and (~keep).any()
    np.testing.assert_array_equal(out[keep], N[keep])
    bent_ne = (out[~keep] * E[~keep]).sum(1)
    assert np.all(bent_ne >= VISIBLE_MIN_NE / np.sqrt(1 + VISIBLE_MIN_NE ** 2) - 1e-12)
    # N'.E = c / |N + (c - N.E) E| with |.|^2 = 1 + c^2 - (N.E)^2
    np.testing.assert_allclose(bent_ne, VISIBLE_MIN_NE / np.sqrt(1 + VISIBLE_MIN_NE ** 2 - ne[~keep] ** 2),
                               rtol=1e-12)


@pytest.mark.gpu
def test_visible_normal_glsl_matches_numpy(gl_ctx):
    from lookdev.render.gpu_eval import eval_glsl

    cosines = np.array([1.0, 0.5, 0.2, 0.1, 0.0999, 0.05, 1e-6, 0.0, -1e-6, -0.3, -0.9])
    phi = np.linspace(0.0, 2 * np.pi, 7, endpoint=False)
    c, p = np.meshgrid(cosines, phi, indexing="ij")
    s = np.sqrt(1 - c * c)
    E = np.stack([s * np.cos(p), s * np.sin(p), c], -1).reshape(-1, 3)
    N = np.tile([0.0, 0.0, 1.0], (len(E), 1))
    gpu = eval_glsl(["render/visible_normal.glsl"], "visible_normal(N, E)", {"N": N, "E": E}, {}, 3, ctx=gl_ctx)
    np.testing.assert_allclose(gpu, visible_normal(N, E), atol=2e-6)


@pytest.mark.gpu
@pytest.mark.parametrize("config,preset", [("layered-bp-lambert", "lacquer"), ("layered-bp-oren-nayar", "skin"),
                                           ("bp-lambert", None)])
def test_no_isolated_dark_pixels_on_the_shader_ball(gl_ctx, config, preset):
    from lookdev.render.headless import Offscreen, load_scene_assets
    from lookdev.scene.presets import load_preset
    from lookdev.render.renderer import Renderer
    from lookdev.scene.scene import Scene

    scene = Scene(config=config)
    if preset:
        load_preset(preset, scene)
    assert (scene.width, scene.height) == (1280, 720)
    renderer = Renderer(gl_ctx)
    load_scene_assets(renderer, scene)
    size = (scene.width, scene.height)
    target = Offscreen(gl_ctx, size)
    try:
        target.frame(renderer, scene, scene.shader_config())
        lum = renderer.read_hdr(size).astype(np.float64) @ LUMINANCE
        normal = renderer.gbuffer(size)[0]
        covered = np.frombuffer(normal.read(), np.float32).reshape(size[1], size[0], 4)[::-1, :, 3] > 0.5
    finally:
        target.release()
    assert covered.sum() > 100_000
    dark = isolated_dark(lum, covered)
    where = np.argwhere(dark)[:5].tolist()
    assert dark.sum() == 0, f"{dark.sum()} isolated dark pixels, for example at {where}"
