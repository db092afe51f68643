"""The environment's brightest texels (a sun) split off as exact lights (the `env_lights` choice, lookdev/registry/models.py).

A latlong environment is a sum of texels, each a patch of radiance L_t over its solid angle Omega_t. A sun is a few
texels thousands of times brighter than the sky: no prefiltered chain level and no sample count resolves it (under
filtered importance sampling its flux lands wherever the few samples that see it are blurred to, and the split
sum spreads it by the symmetric lobe), so the specular error under a sun is the error of that sun. As in
structured importance sampling (Agarwal et al. 2003, "Structured importance sampling of environment maps": the
brightest strata become point lights, the rest is integrated separately), the texels brighter than a threshold T
are split by what they carry of the specular integral, not by how bright they are:

    share(B) = sum_{t in B} (lum L_t - lum Lbar_t)+ Omega_t K / lum Lbar_B,    K = (p + 1) / (2 pi)

is the part of a lobe of Phong power p centred on a square block B of b x b texels that B's excess over the
lobe's own average Lbar (the environment convolved with that lobe, a Gaussian of variance 1/p: lobe_average)
carries; K is the normalised lobe's peak, so share is the fraction of the integral of a lobe centred on B. The
lobe is the narrowest in use, p = P_LIGHTS (Eq 1's s = 512, p = s/4), but at least four texels wide (p <= 1/(4
texel)^2, beyond which level 0 of the chain resolves the texels); the blocks are b = 1, 2, 4, ... texels up to half
the lobe's width. A texel whose luminance exceeds Lbar_t and that lies in a block of share >= SHARE is a light
texel: a lamp of 3% of the environment's energy in 0.01% of its solid angle is 25-90% of such a lobe, a smooth sky
has no excess (its share is its curvature's, a fraction of a percent). Each light texel is split at the lobe
average:

    L_t = R_t + (L_t - R_t),   R_t = L_t lum(Lbar_t) / lum(L_t)      (colour kept, luminance down to Lbar_t)

the remainder R (no texel of it carries SHARE of the lobe above the lobe's own level: smooth enough for the
prefiltered chain and for the importance sampler) is prefiltered as the environment is, and each split texel becomes
a light of excess radiance L_t - R_t over the texel, shaded with the full BRDF per pixel: the integral over the
texel of f(N, w, E) N.w (L_t - R_t), as a point of irradiance (L_t - R_t) Omega_t at w_t where the lobe is wide
beside the texel, in sub-cells where it is not (lookdev/shading/env_lights.py): the brute force's own sum
(lookdev/reference/brute_force.py) over those texels. Remainder + lights is the environment exactly; with no light
texel the remainder is the environment, bit for bit, and the tier's image is the one without env_lights.

Where more than MAX_LIGHTS texels are lights (a studio's softboxes are a thousand texels), they are gathered into
square blocks of b x b texels, b doubling up to MAX_BLOCK until at most MAX_LIGHTS blocks hold them; a block's light
carries the summed irradiance of its texels' excess at their luminance-weighted mean direction (exact in flux),
for the lobes wide beside the block, and each texel's own excess (EnvLights.excess) for the lobes that are not,
which integrate the block texel by texel. Still too many: the
MAX_LIGHTS blocks of largest flux are split, the other texels stay whole in the remainder.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import latlong

P_LIGHTS = 128.0    # the Phong power of the narrowest lobe in use (Eq 1's s = 512 at p = s/4)
SHARE = 0.05        # a block carrying this fraction of the lobe centred on it is a light
MAX_LIGHTS = 128    # lights at most (the per-pixel loop of shaders/environment/env_lights.glsl)
MAX_BLOCK = 8       # the widest block of texels one light gathers
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])   # ITU-R BT.709 (lookdev.environment.image.LUMINANCE)


@dataclass(frozen=True)
class EnvLights:
    """The split texels: directions (n, 3) in the environment's own frame, irradiances (L_t - R_t) Omega_t (n, 3),
    the lobe's Phong power p, the light texels' mask (h, w), the remainder radiance (h, w, 3) float32, and each
    light's extent: its block of block x block texels from texel `origins` (n, 2) (column, row) and the excess
    radiance L_t - R_t of each texel of the block, `excess` (n, block * block, 3) row by row (0 where a texel of
    the block is not split), so that a lobe narrower than the block integrates it texel by texel
    (lookdev/shading/env_lights.py)."""

    directions: np.ndarray
    irradiance: np.ndarray
    power: float
    mask: np.ndarray
    remainder: np.ndarray
    origins: np.ndarray
    block: int
    excess: np.ndarray

    @property
    def count(self) -> int:
        return len(self.directions)

    @property
    def shape(self) -> tuple[int, int]:
        """(h, w) of the environment the lights were split from."""
        return self.remainder.shape[:2]

    def table(self) -> np.ndarray:
        """(3 + block^2, max(count, 1), 4) float32, the t_env_lights texture: row 0 the directions, row 1 the
        irradiances, row 2 (column, row, w, h) of the block's first texel and the environment's size, rows
        3 + b r + c the excess radiance of the block's texel (c, r); one zero column when there are no lights
        (the loop then runs zero times)."""
        b = int(self.block)
        out = np.zeros((3 + b * b, max(self.count, 1), 4), np.float32)
        out[0, :self.count, :3] = self.directions
        out[1, :self.count, :3] = self.irradiance
        h, w = self.shape
        out[2, :self.count, 0:2] = self.origins
        out[2, :self.count, 2:4] = (w, h)
        out[3:, :self.count, :3] = np.transpose(self.excess, (1, 0, 2))
        return out


def lobe_power(width: int) -> float:
    """The lobe the split is measured with: P_LIGHTS, but no sharper than four texels (sigma = 1/sqrt(p))."""
    return min(P_LIGHTS, 1.0 / (4.0 * 2.0 * np.pi / width) ** 2)


def lobe_average(lum: np.ndarray, p: float) -> np.ndarray:
    """The luminance (h, w) convolved with a lobe of Phong power p, as the Gaussian of angular variance 1/p it is
    near its peak ((cos theta)^p ~ exp(-p theta^2 / 2)): separable on the latlong grid, sigma / (pi / h) rows along
    v (clamped at the poles) and, per row, sigma / (2 pi sin(theta) / w) columns along u (periodic, by FFT; a
    row's mean where that is wider than the row)."""
    h, w = lum.shape
    sigma = 1.0 / np.sqrt(p)
    rows = sigma / (np.pi / h)
    radius = int(np.ceil(3.0 * rows))
    offsets = np.arange(-radius, radius + 1)
    kernel = np.exp(-0.5 * (offsets / rows) ** 2)
    kernel /= kernel.sum()
    padded = np.pad(lum, ((radius, radius), (0, 0)), mode="edge")
    out = np.zeros_like(lum, dtype=np.float64)
    for k, o in zip(kernel, offsets):
        out += k * padded[radius + o:radius + o + h]
    sin_theta = np.sin(np.pi * (np.arange(h) + 0.5) / h)
    cols = sigma / (2.0 * np.pi * np.maximum(sin_theta, 1e-6) / w)                 # (h,)
    freq = np.fft.rfftfreq(w)                                                        # cycles per texel
    gain = np.exp(-2.0 * (np.pi * cols[:, None] * freq[None, :]) ** 2)
    return np.maximum(np.fft.irfft(np.fft.rfft(out, axis=1) * gain, n=w, axis=1), 0.0)


def light_texels(radiance: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(mask (h, w) of the light texels, the lobe average luminance Lbar (h, w), the lobe's power p) of the
    module docstring's rule."""
    rad = np.asarray(radiance, np.float64)
    h, w, _ = rad.shape
    lum = rad @ LUMINANCE
    p = lobe_power(w)
    mean = lobe_average(lum, p)
    omega = latlong.texel_solid_angles(h, w)[:, None]
    excess = np.maximum(lum - mean, 0.0) * omega * (p + 1.0) / (2.0 * np.pi)
    mask = np.zeros((h, w), bool)
    block = 1
    while block <= MAX_BLOCK and block * 2.0 * np.pi / w <= 0.5 / np.sqrt(p) and h % block == 0 and w % block == 0:
        ex = excess.reshape(h // block, block, w // block, block).sum(axis=(1, 3))
        level = mean.reshape(h // block, block, w // block, block).mean(axis=(1, 3))
        share = ex / np.maximum(level, 1e-30)
        light = np.repeat(np.repeat(share >= SHARE, block, axis=0), block, axis=1)
        mask |= light
        block *= 2
    return mask & (lum > mean), mean, p


def split(radiance: np.ndarray, most: int = MAX_LIGHTS) -> EnvLights:
    """Split the light texels of `radiance` (h, w, 3) into at most `most` lights (module docstring)."""
    rad = np.asarray(radiance, np.float64)
    h, w, _ = rad.shape
    lum = rad @ LUMINANCE
    mask, mean, power = light_texels(rad)
    rows, cols = np.nonzero(mask)
    block = 1
    while block < MAX_BLOCK and len(np.unique((rows // block) * w + cols // block)) > most:
        block *= 2
    ids = (rows // block) * w + cols // block
    scale = (mean[rows, cols] / lum[rows, cols])[:, None]                  # R_t = L_t lum(Lbar_t) / lum(L_t)
    excess = (rad[rows, cols] - rad[rows, cols] * scale) * latlong.texel_solid_angles(h, w)[rows][:, None]
    blocks, inverse = np.unique(ids, return_inverse=True)
    irradiance = np.zeros((len(blocks), 3))
    np.add.at(irradiance, inverse, excess)
    keep = np.argsort(irradiance @ LUMINANCE, kind="stable")[::-1][:most]   # the most flux first
    kept = np.isin(inverse, keep)
    remainder = np.array(radiance, np.float32, copy=True)
    remainder[rows[kept], cols[kept]] = (rad[rows[kept], cols[kept]] * scale[kept]).astype(np.float32)
    d = latlong.texel_directions(h, w)[rows, cols] * (excess @ LUMINANCE)[:, None]
    directions = np.zeros((len(blocks), 3))
    np.add.at(directions, inverse, d)
    directions = directions[keep] / np.maximum(np.linalg.norm(directions[keep], axis=1, keepdims=True), 1e-300)
    final = np.zeros((h, w), bool)
    final[rows[kept], cols[kept]] = True
    # each kept block's extent: its first texel and the excess radiance of each of its texels
    slot = np.full(len(blocks), -1, np.int64)
    slot[keep] = np.arange(len(keep))
    origins = np.stack([(blocks[keep] % w) * block, (blocks[keep] // w) * block], axis=1).astype(np.int64)
    texel_excess = np.zeros((len(keep), block * block, 3))
    s = slot[inverse[kept]]
    within = (rows[kept] % block) * block + cols[kept] % block
    texel_excess[s, within] = rad[rows[kept], cols[kept]] * (1.0 - scale[kept])
    return EnvLights(directions, irradiance[keep], power, final, remainder, origins, block, texel_excess)
