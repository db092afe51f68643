"""The prefiltered environment for specular image-based lighting and background blur.

A latlong mip chain: level 0 is the sharp environment, level k (k >= 1) the environment convolved with the
normalised Phong lobe (R.w)^p_k of power p_k = p0 / 4^k, at half the previous resolution. p0 is the power whose
lobe is two level-0 texels wide (sigma = 1/sqrt(p) radians). A Blinn-Phong power s is looked up at p = s/4
(shaders/environment/env_specular.glsl); powers between levels interpolate trilinearly. The GPU builds it by filtered
importance sampling: level 1 from the source, the narrow levels after it from the level above (lobes compose); `reference_lobe_average` is the brute-force numpy twin the tests compare it with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import latlong

HALF_MAX = 65504.0


@dataclass(frozen=True)
class ChainLayout:
    width: int
    height: int
    levels: int          # number of mip levels, level 0 included
    p0: float            # Phong power of level 0

    def power(self, level: int) -> float:
        return self.p0 / 4.0 ** level

    @property
    def max_lod(self) -> float:
        return float(self.levels - 1)


def chain_layout(width: int, height: int, min_width: int = 8) -> ChainLayout:
    texel_angle = 2.0 * math.pi / width
    p0 = 1.0 / (2.0 * texel_angle) ** 2
    levels = 1
    while width >> levels >= min_width:
        levels += 1
    return ChainLayout(width, height, levels, p0)


def reference_lobe_average(radiance: np.ndarray, directions: np.ndarray, power: float,
                           pairs: int = 4_000_000) -> np.ndarray:
    """Brute force: int L(w) max(0, R.w)^p dw / int max(0, R.w)^p dw over every texel, exact solid angles; the
    directions in blocks of at most `pairs` directions x texels (a few 32 MB arrays, not one per direction and
    texel: 8192 x 32768 of them were 2 GB each)."""
    h, w, _ = radiance.shape
    dirs = latlong.texel_directions(h, w).reshape(-1, 3)
    omega = np.repeat(latlong.texel_solid_angles(h, w), w)
    rad = radiance.reshape(-1, 3).astype(np.float64)
    shape = np.shape(directions)
    directions = np.asarray(directions, np.float64).reshape(-1, 3)
    out = np.empty((len(directions), 3))
    step = max(1, pairs // len(dirs))
    for i in range(0, len(directions), step):
        cos = np.clip(directions[i:i + step] @ dirs.T, 0.0, None)
        weights = np.where(cos > 0, np.exp(power * np.log(np.maximum(cos, 1e-300))), 0.0) * omega
        out[i:i + step] = (weights @ rad) / weights.sum(axis=1, keepdims=True)
    return out.reshape(shape)


def level_sizes(layout: ChainLayout) -> list[tuple[int, int]]:
    """(width, height) of levels 1, 2, ... of the chain."""
    return [(max(1, layout.width >> k), max(1, layout.height >> k)) for k in range(1, layout.levels)]
