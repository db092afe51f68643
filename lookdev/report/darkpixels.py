"""Isolated dark pixels: the stress check of the grazing-view case of the layered model.

A pixel is isolated and dark when its luminance is under a quarter of the median of its 3x3 neighbourhood on the
mesh (uncovered pixels are left out of the median). Interpolated normals facing away from the eye on visible
pixels once made the layered configurations black there (shaders/render/visible_normal.glsl); `lookdev stress` renders
the shader ball under a constant environment with every configuration and counts such pixels as problems.
"""

from __future__ import annotations

import warnings

import numpy as np

LUMINANCE = np.array([0.2126, 0.7152, 0.0722])    # ITU-R BT.709
DARK_FRACTION = 0.25
DARK_SIZE = (640, 360)


def isolated_dark(lum: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """Mask (h, w) of covered pixels under DARK_FRACTION of the median of their covered 3x3 neighbourhood."""
    h, w = lum.shape
    padded = np.pad(np.where(covered, lum, np.nan), 1, constant_values=np.nan)
    stack = np.stack([padded[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)     # all-NaN neighbourhoods off the mesh
        median = np.nanmedian(stack, axis=0)
    return covered & (lum < DARK_FRACTION * median)


def count_dark(img: np.ndarray, covered: np.ndarray) -> dict:
    """{"count", "examples" (up to 5 [row, column])} of the isolated dark pixels of a linear image (h, w, 3)."""
    dark = isolated_dark(img @ LUMINANCE, covered)
    return {"count": int(dark.sum()), "examples": np.argwhere(dark)[:5].tolist()}
