"""Display transforms: GLSL against the numpy twin, and their defining properties."""

import numpy as np
import pytest

from lookdev import tonemap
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
    from lookdev.gpu_eval import eval_glsl

    gpu = eval_glsl(["tonemap.glsl"], f"srgb_encode(tonemap_{name}(max(x, vec3(0.0))))", {"x": RGB})
    np.testing.assert_allclose(gpu, tonemap.display(RGB, 0.0, name), atol=2e-6)
