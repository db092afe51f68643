"""The environment's brightest texels (a sun) split off as exact lights (the `env_lights` choice, lookdev/models.py).

A latlong environment is a sum of texels, each a patch of radiance L_t over its solid angle Omega_t. A sun is a few
texels thousands of times brighter than the sky: no prefiltered chain level and no sample count resolves it (under
filtered importance sampling its flux lands wherever the few samples that see it are blurred to, and the split
sum spreads it by the symmetric lobe), so the specular error under a sun is the error of that sun. As in
structured importance sampling (Agarwal et al. 2003, "Structured importance sampling of environment maps": the
brightest strata become point lights, the rest is integrated separately), the texels brighter than a threshold T
are split:

    L_t = R_t + (L_t - R_t),   R_t = L_t min(1, T / lum(L_t))      (colour kept, luminance capped at T)

the remainder R (luminance at most T everywhere: smooth enough for the prefiltered chain) is prefiltered as the
environment is, and each split texel becomes a directional light of irradiance (L_t - R_t) Omega_t at its centre
direction w_t, shaded with the full BRDF per pixel: sum_t f(N, w_t, E) N.w_t (L_t - R_t) Omega_t, the brute
force's own sum (lookdev/ibl_reference.py) over those texels. Remainder + lights is the environment exactly.

T is RATIO times the 99th percentile luminance. Where more than MAX_LIGHTS texels exceed it (a studio's softboxes
are a thousand texels), they are gathered into square blocks of b x b texels, b doubling up to MAX_BLOCK until at
most MAX_LIGHTS blocks hold them; a block's light carries the summed irradiance of its texels' excess at their
luminance-weighted mean direction (exact in flux; the direction is off by at most half a block, MAX_BLOCK/2
texels, beside lobes wider than that). Still too many: the MAX_LIGHTS blocks of largest flux are split, the other
texels stay whole in the remainder. Measured on the studio environment (shininess 16 / 512, f0 0.04, 64 samples):
the softboxes left in the remainder kept importance sampling 8.5% / 5.6% off the brute force; split, 1.3% / 0.5%.
An environment without a texel above T has no lights (the remainder is the environment).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import latlong

RATIO = 16.0        # T / 99th percentile luminance
MAX_LIGHTS = 128    # lights at most (the per-pixel loop of shaders/env_lights.glsl)
MAX_BLOCK = 8       # the widest block of texels one light gathers
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])   # ITU-R BT.709 (lookdev.environment.LUMINANCE)


@dataclass(frozen=True)
class EnvLights:
    """The split texels: directions (n, 3) in the environment's own frame, irradiances (L_t - R_t) Omega_t (n, 3),
    the threshold T, and the remainder radiance (h, w, 3) float32."""

    directions: np.ndarray
    irradiance: np.ndarray
    threshold: float
    remainder: np.ndarray

    @property
    def count(self) -> int:
        return len(self.directions)

    def table(self) -> np.ndarray:
        """(2, max(count, 1), 4) float32: row 0 the directions, row 1 the irradiances (the t_env_lights texture;
        one zero texel when there are no lights, the loop then runs zero times)."""
        out = np.zeros((2, max(self.count, 1), 4), np.float32)
        out[0, :self.count, :3] = self.directions
        out[1, :self.count, :3] = self.irradiance
        return out


def split(radiance: np.ndarray, ratio: float = RATIO, most: int = MAX_LIGHTS) -> EnvLights:
    """Split the texels of `radiance` (h, w, 3) brighter than T into at most `most` lights (module docstring)."""
    rad = np.asarray(radiance, np.float64)
    h, w, _ = rad.shape
    lum = rad @ LUMINANCE
    threshold = ratio * float(np.quantile(lum, 0.99))
    bright = lum > threshold
    rows, cols = np.nonzero(bright)
    block = 1
    while block < MAX_BLOCK and len(np.unique((rows // block) * w + cols // block)) > most:
        block *= 2
    ids = (rows // block) * w + cols // block
    excess = (rad[rows, cols] - rad[rows, cols] * (threshold / lum[rows, cols])[:, None]) \
        * latlong.texel_solid_angles(h, w)[rows][:, None]
    blocks, inverse = np.unique(ids, return_inverse=True)
    irradiance = np.zeros((len(blocks), 3))
    np.add.at(irradiance, inverse, excess)
    keep = np.argsort(irradiance @ LUMINANCE, kind="stable")[::-1][:most]   # the most flux first
    kept = np.isin(inverse, keep)
    remainder = rad.copy()
    remainder[rows[kept], cols[kept]] *= (threshold / lum[rows[kept], cols[kept]])[:, None]
    d = latlong.texel_directions(h, w)[rows, cols] * (excess @ LUMINANCE)[:, None]
    directions = np.zeros((len(blocks), 3))
    np.add.at(directions, inverse, d)
    directions = directions[keep] / np.maximum(np.linalg.norm(directions[keep], axis=1, keepdims=True), 1e-300)
    return EnvLights(directions, irradiance[keep], threshold, remainder.astype(np.float32))
