"""Importance sampling of a latlong environment by luminance (PBRT 4, Pharr, Jakob and Humphreys 2023, sec. 12.5
"Image infinite lights": a piecewise-constant 2D distribution, marginal over rows and conditional over columns;
here each texel weighted by its exact solid angle, so the density is per solid angle with no sin(theta) term).

A texel t is drawn with probability P_t = lum(L_t) Omega_t / sum_t' lum(L_t') Omega_t', then a direction
uniformly over its solid angle (u uniform in the texel's columns, cos(theta) uniform between its rows' edges), so
the density per solid angle is

    p_env(w) = lum(L_t(w)) / sum_t' lum(L_t') Omega_t'

The points are the first `count` of the Halton sequence in bases 2 and 3 (progressive: any prefix is evenly
spread), so every pixel of the renderer draws the same `count` environment samples: a table built once per
environment (EnvSamples.table, the t_env_samples texture of shaders/material/specular_ibl.glsl), read in order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import latlong
from .image import LUMINANCE


def radical_inverse(i: np.ndarray, base: int) -> np.ndarray:
    """The radical inverse of the integers i in `base` (the Halton sequence's coordinate), float64 in [0, 1)."""
    i = np.asarray(i, np.int64).copy()
    out = np.zeros(i.shape)
    f = 1.0 / base
    while np.any(i > 0):
        out += f * (i % base)
        i //= base
        f /= base
    return out


@dataclass(frozen=True)
class EnvSamples:
    """The first `count` luminance samples of an environment: directions (n, 3) in its own frame, their density
    per solid angle pdf (n,), their texels' radiance (n, 3); `scale` = 1 / sum lum Omega (p_env = lum x scale)."""

    directions: np.ndarray
    pdf: np.ndarray
    radiance: np.ndarray
    scale: float

    @property
    def count(self) -> int:
        return len(self.directions)

    def table(self) -> np.ndarray:
        """(2, max(count, 1), 4) float32, the t_env_samples texture: row 0 (direction, pdf), row 1 (radiance,
        scale); one zero texel when there is nothing to sample (scale 0: no environment sample is read)."""
        out = np.zeros((2, max(self.count, 1), 4), np.float32)
        out[0, :self.count, :3] = self.directions
        out[0, :self.count, 3] = self.pdf
        out[1, :self.count, :3] = self.radiance
        out[1, :, 3] = self.scale
        return out

    def first(self, count: int) -> "EnvSamples":
        """The first `count` samples (a prefix of the Halton sequence is itself evenly spread)."""
        return EnvSamples(self.directions[:count], self.pdf[:count], self.radiance[:count], self.scale)


def pdf_scale(radiance: np.ndarray) -> float:
    """1 / sum_t lum(L_t) Omega_t (0 for a black environment: nothing to sample)."""
    h, w, _ = radiance.shape
    total = float(np.sum((np.asarray(radiance, np.float64) @ LUMINANCE) * latlong.texel_solid_angles(h, w)[:, None]))
    return 1.0 / total if total > 0.0 else 0.0


def env_samples(radiance: np.ndarray, count: int) -> EnvSamples:
    """The first `count` samples of `radiance` (h, w, 3) by luminance (module docstring)."""
    rad = np.asarray(radiance, np.float64)
    h, w, _ = rad.shape
    lum = np.maximum(rad @ LUMINANCE, 0.0)
    omega = latlong.texel_solid_angles(h, w)
    weight = lum * omega[:, None]                                     # (h, w)
    scale = pdf_scale(rad)
    if scale == 0.0 or count <= 0:
        return EnvSamples(np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)), scale)
    rows = weight.sum(axis=1)
    cdf_rows = np.concatenate([[0.0], np.cumsum(rows)])
    cdf_rows /= cdf_rows[-1]
    i = np.arange(count)
    x, y = radical_inverse(i, 2), radical_inverse(i, 3)
    j = np.clip(np.searchsorted(cdf_rows, y, side="right") - 1, 0, h - 1)
    while np.any(rows[j] <= 0.0):                                     # a zero-width step: the next row with weight
        j = np.where(rows[j] <= 0.0, np.minimum(j + 1, h - 1), j)
    fy = (y - cdf_rows[j]) / np.maximum(cdf_rows[j + 1] - cdf_rows[j], 1e-300)
    cdf_cols = np.concatenate([np.zeros((h, 1)), np.cumsum(weight, axis=1)], axis=1)
    cdf_cols /= np.maximum(cdf_cols[:, -1:], 1e-300)
    c = np.array([np.searchsorted(cdf_cols[jj], xx, side="right") - 1 for jj, xx in zip(j, x)])
    c = np.clip(c, 0, w - 1)
    while np.any(weight[j, c] <= 0.0):
        c = np.where(weight[j, c] <= 0.0, np.minimum(c + 1, w - 1), c)
    fx = (x - cdf_cols[j, c]) / np.maximum(cdf_cols[j, c + 1] - cdf_cols[j, c], 1e-300)
    fx, fy = np.clip(fx, 0.0, 1.0), np.clip(fy, 0.0, 1.0)
    u = (c + fx) / w
    top, bottom = np.cos(np.pi * j / h), np.cos(np.pi * (j + 1) / h)
    cos_t = top + fy * (bottom - top)                                 # uniform in cos(theta): uniform in solid angle
    v = np.arccos(np.clip(cos_t, -1.0, 1.0)) / np.pi
    dirs = latlong.dir_from_uv(u, v)
    return EnvSamples(dirs, lum[j, c] * scale, rad[j, c], scale)
