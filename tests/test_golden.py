"""A few golden images, pinned to one renderer (Mesa llvmpipe), compared with a two-number tolerance:
the largest per-channel difference in 8-bit steps, and the share of pixels differing by more than 2 steps.

`pytest tests/test_golden.py --regenerate-goldens` rewrites them; on a mismatch the render and a difference image
amplified 16x are written to tests/_failures/.
"""

from pathlib import Path

import numpy as np
import pytest

from lookdev.gl import renderer_string
from lookdev.scene import Light, Scene

GOLDEN = Path(__file__).parent / "golden"
FAILURES = Path(__file__).parent / "_failures"
PINNED = (GOLDEN / "renderer.txt").read_text().strip() if (GOLDEN / "renderer.txt").exists() else None
SIZE = (320, 180)

# name -> (scene settings, max 8-bit difference, max share of pixels over 2 steps)
CASES = {
    "shaderball_studio_bp_lambert": (dict(mesh="shaderball", environment="studio", config="bp-lambert"), 6, 0.005),
    "bunny_courtyard_layered_on": (dict(mesh="bunny", environment="courtyard", config="layered-bp-oren-nayar",
                                        preset="skin"), 6, 0.005),
    "teapot_lights_bp_on_full": (dict(mesh="teapot", environment=None, config="bp-on-full",
                                      lights=[Light((1.0, 1.0, 1.0)), Light((-1.0, 0.3, -0.5), 0.4)]), 6, 0.005),
}


def render_case(settings):
    from lookdev.gl import headless_context
    from lookdev.headless import Offscreen, load_scene_assets
    from lookdev.presets import load_preset
    from lookdev.renderer import Renderer

    settings = dict(settings)
    preset = settings.pop("preset", None)
    scene = Scene(width=SIZE[0], height=SIZE[1], **settings)
    if preset:
        load_preset(preset, scene)
    ctx = headless_context()
    renderer = Renderer(ctx)
    load_scene_assets(renderer, scene)
    target = Offscreen(ctx, SIZE)
    image = target.frame(renderer, scene)
    target.release()
    return image


@pytest.mark.gpu
@pytest.mark.golden
@pytest.mark.parametrize("name", CASES)
def test_golden(name, gl_ctx, request):
    from lookdev.imageio import read_image, write_png_atomic

    settings, max_diff, max_share = CASES[name]
    image = render_case(settings)
    path = GOLDEN / f"{name}.png"
    here = renderer_string(gl_ctx)
    if request.config.getoption("--regenerate-goldens"):
        if "llvmpipe" not in here:
            pytest.fail(f"goldens are pinned to llvmpipe; refusing to regenerate them on {here}")
        write_png_atomic(path, image, {"lookdev:renderer": here})
        (GOLDEN / "renderer.txt").write_text(here + "\n")
        return
    if PINNED != here:
        pytest.skip(f"goldens are pinned to '{PINNED}', this is '{here}'")
    golden = np.round(read_image(path)[0][..., :3] * 255).astype(np.int16)
    diff = np.abs(image.astype(np.int16) - golden)
    share = float((diff.max(axis=-1) > 2).mean())
    if diff.max() > max_diff or share > max_share:
        FAILURES.mkdir(exist_ok=True)
        write_png_atomic(FAILURES / f"{name}.png", image, {})
        write_png_atomic(FAILURES / f"{name}_diff16.png", np.clip(diff * 16, 0, 255).astype(np.uint8), {})
        pytest.fail(f"{name}: max difference {diff.max()} (allowed {max_diff}), {share:.2%} of pixels over 2 "
                    f"(allowed {max_share:.2%}); images in {FAILURES}")
