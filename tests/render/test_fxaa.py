"""FXAA 3.11 (shaders/render/fxaa.frag): it moves an aliased edge about half way to its pixel coverage, leaves flat and
low-contrast images alone, and applies to one-sample frames only (aa_motion)."""

import numpy as np
import pytest

from lookdev.scene.scene import Scene

pytestmark = pytest.mark.gpu
SIZE = (128, 96)


def _fxaa(gl_ctx, image: np.ndarray) -> np.ndarray:
    import moderngl

    from lookdev.render.offscreen import Offscreen
    from lookdev.render.renderer import Renderer

    renderer = Renderer(gl_ctx)
    h, w, _ = image.shape
    luma = np.round(image.astype(np.float64) @ [0.299, 0.587, 0.114]).astype(np.uint8)[..., None]  # as tonemap.frag
    rgba = np.concatenate([image, luma], axis=2)[::-1].copy()     # bottom row first
    tex = gl_ctx.texture((w, h), 4, rgba.tobytes())
    tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
    tex.repeat_x = tex.repeat_y = False
    fbo = gl_ctx.framebuffer(color_attachments=[tex])
    target = Offscreen(gl_ctx, (w, h))
    try:
        renderer.fxaa(tex, fbo, target.fbo, (w, h))
        return target.read_rgb()
    finally:
        target.release()
        fbo.release()
        tex.release()


def _edge(samples_per_side: int) -> np.ndarray:
    """A dark disc on a light ground, each pixel the mean of samples_per_side^2 point samples (1: aliased)."""
    h, w = SIZE[1], SIZE[0]
    c = (np.arange(samples_per_side) + 0.5) / samples_per_side
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    cover = np.zeros((h, w))
    for dy in c:
        for dx in c:
            cover += np.hypot(x + dx - 61.3, y + dy - 47.7) < 33.1
    value = 0.9 - 0.8 * cover / samples_per_side ** 2
    return np.repeat(np.round(value * 255).astype(np.uint8)[..., None], 3, axis=2)


def test_fxaa_nears_the_edge_coverage_and_leaves_flat_pixels(gl_ctx):
    aliased, truth = _edge(1), _edge(16).astype(np.float64)
    filtered = _fxaa(gl_ctx, aliased)
    edge = np.abs(aliased.astype(np.float64) - truth).max(axis=2) > 0
    err = lambda img: float(np.sqrt(np.mean((img.astype(np.float64)[edge] - truth[edge]) ** 2)))
    # measured 0.52 of the aliased error on this disc (benchmarks/bench_aa.py measures the shader ball)
    assert err(filtered) < 0.6 * err(aliased), (err(filtered), err(aliased))
    far = np.ones(edge.shape, bool)
    far[10:86, 20:104] = False                     # far from the disc: untouched
    np.testing.assert_array_equal(filtered[far], aliased[far])


def test_fxaa_leaves_a_low_contrast_ramp_alone(gl_ctx):
    ramp = np.linspace(100, 110, SIZE[0]).round().astype(np.uint8)
    image = np.repeat(np.repeat(ramp[None, :, None], SIZE[1], axis=0), 3, axis=2)
    np.testing.assert_array_equal(_fxaa(gl_ctx, image), image)


def test_aa_motion_applies_to_one_sample_frames_only(gl_ctx):
    from lookdev.render.headless import load_scene_assets
    from lookdev.render.offscreen import Offscreen
    from lookdev.render.renderer import Renderer

    scene = Scene(width=SIZE[0], height=SIZE[1], environment=None)
    renderer = Renderer(gl_ctx)
    load_scene_assets(renderer, scene)
    target = Offscreen(gl_ctx, SIZE)
    try:
        plain = target.frame(renderer, scene)
        scene.aa_motion = "fxaa"
        filtered = target.frame(renderer, scene)
        assert not np.array_equal(plain, filtered)
        scene.samples = 4
        four = target.frame(renderer, scene)
        scene.aa_motion = "none"
        np.testing.assert_array_equal(four, target.frame(renderer, scene))
    finally:
        target.release()
