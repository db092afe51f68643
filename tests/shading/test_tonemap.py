"""Display transforms: GLSL against the numpy twin, and their defining properties."""

import numpy as np
import pytest

from lookdev.shading import tonemap
from lookdev.errors import LookdevError

X = np.concatenate([np.linspace(0, 1, 50), np.geomspace(1, 1e4, 30)])
RGB = np.stack([X, X[::-1] * 0.5, np.roll(X, 7)], axis=1)


def test_properties():
    np.testing.assert_allclose(tonemap.srgb_encode(np.array([0.0, 1.0])), [0.0, 1.0], atol=1e-12)
    assert tonemap.srgb_encode(np.array([0.0031308]))[0] == pytest.approx(0.04045, abs=1e-5)
    assert tonemap.reinhard(np.array([1.0]))[0] == 0.5
    out = tonemap.display(RGB, 0.0, "aces")
    assert out.min() >= 0 and out.max() <= 1
    assert np.all(np.diff(tonemap.display(np.stack([X] * 3, 1), 0.0, "neutral")[:, 0]) >= -1e-12)
    np.testing.assert_allclose(tonemap.display(RGB, 1.0, "linear"), tonemap.display(RGB * 2, 0.0, "linear"))
    with pytest.raises(LookdevError, match="unknown tone mapper"):
        tonemap.display(RGB, 0.0, "filmic")


@pytest.mark.gpu
@pytest.mark.parametrize("name", tonemap.TONEMAPPERS)
def test_gpu_matches_numpy(name, gl_ctx):
    from lookdev.render.gpu_eval import eval_glsl

    gpu = eval_glsl(["render/tonemap.glsl"], f"srgb_encode(tonemap_{name}(max(x, vec3(0.0))))", {"x": RGB})
    # AgX's contrast polynomial has coefficients up to 40 that cancel to values under 1: float32 rounding of its
    # terms leaves a few 1e-6 (measured 5.5e-6 at most on llvmpipe)
    np.testing.assert_allclose(gpu, tonemap.display(RGB, 0.0, name), atol=2e-5 if name == "agx" else 2e-6)


def test_agx_formulation():
    """AgX as Wrensch 2023 formulates it (lookdev/shading/tonemap.py): the outset matrix is the inset's inverse, the log
    range is [2^-10, 2^6.5] around middle grey 0.18 as its printed constants say, the contrast fit runs from 0
    to 1 and rises, middle grey lands at half the display range and bright light at white."""
    np.testing.assert_allclose(tonemap.AGX_OUTSET @ tonemap.AGX_INSET, np.eye(3), atol=1e-12)
    grey = tonemap.AGX_MIDDLE_GREY
    assert np.log2(2.0 ** tonemap.AGX_LOG2_MIN * grey) == pytest.approx(tonemap.AGX_MIN_EV, abs=1e-5)
    assert np.log2(2.0 ** tonemap.AGX_LOG2_MAX * grey) == pytest.approx(tonemap.AGX_MAX_EV, abs=1e-5)
    x = np.linspace(0.0, 1.0, 1001)
    curve = tonemap.agx_contrast(x)
    assert curve[0] == pytest.approx(0.0, abs=3e-3) and curve[-1] == pytest.approx(1.0, abs=3e-3)
    assert np.all(np.diff(curve) > 0)
    out = tonemap.display(np.array([[grey] * 3, [1e3] * 3, [0.0] * 3]), 0.0, "agx")
    np.testing.assert_allclose(out[0], 0.5, atol=2e-3)       # middle grey: half the encoded display range
    np.testing.assert_allclose(out[1], 1.0, atol=2e-3)       # past 2^6.5 x middle grey: white
    assert out[2].max() == 0.0
    # a saturated primary stays inside the display range and keeps its hue ordering (no channel goes negative)
    red = tonemap.display(np.array([[50.0, 0.0, 0.0]]), 0.0, "agx")[0]
    assert red[0] > red[1] >= 0.0 and red[0] > red[2] >= 0.0 and red.max() <= 1.0
