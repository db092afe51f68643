"""The irradiance table of `diffuse_ibl = irradiance_map`: the exact clamped-cosine convolution of the environment,

    E(n) = sum over every texel t of the source of L_t max(0, n.w_t) Omega_t,

computed on the GPU when the environment is first used (shaders/environment/irradiance.frag) into a TABLE_W x TABLE_H latlong
table (RGBA float32, bilinear, u repeats), read by shaders/environment/irradiance_map.glsl. The source is the environment
box-downsampled, flux-preserving (`lookdev.environment.latlong.downsample`), to at most SOURCE_W texels across:
the cosine lobe is a radian wide, so 128 texels across move no radiance by more than 1/40 of it (measured by
benchmarks/bench_ibl.py against the full-resolution brute force). An environment of a size no power of two
divides is summed at its own resolution; one narrower than SOURCE_W has each texel split into k x k equal
sub-texels of its radiance (k = ceil(SOURCE_W / width)): the cosine is then evaluated at the sub-texel centres,
so the sum is the exact convolution of the piecewise-constant environment to within 0.1% (at the texel centre
alone, a texel of an 8x4 environment spans 45 degrees and a constant environment came out 5% off pi L).
Every size has a table.

`irradiance_table` and `lookup` are the numpy twins.
"""

from __future__ import annotations

import numpy as np

from . import latlong
from .latlong import downsample

TABLE_W, TABLE_H = 64, 32
SOURCE_W = 128


def split_texels(radiance: np.ndarray, width: int = SOURCE_W) -> np.ndarray:
    """`radiance` with each texel repeated k x k times (k = ceil(width / its width)) when it is narrower than
    `width`, else itself: the same piecewise-constant radiance on finer texels (the exact solid angles of a
    texel's sub-texels sum to its own), so that a sum at texel centres follows the cosine across each texel."""
    w = radiance.shape[1]
    if w >= width:
        return radiance
    k = -(-width // w)
    return np.repeat(np.repeat(np.asarray(radiance, np.float32), k, axis=0), k, axis=1)


def table_source(radiance: np.ndarray) -> np.ndarray:
    """The radiance the table sums: downsampled by the largest power of two that keeps >= SOURCE_W texels
    across and divides both sides (1 for an odd-sized environment); an environment narrower than SOURCE_W with
    its texels split (`split_texels`)."""
    h, w, _ = radiance.shape
    if w < SOURCE_W:
        return split_texels(radiance)
    factor = 1
    while w // (2 * factor) >= SOURCE_W and w % (2 * factor) == 0 and h % (2 * factor) == 0:
        factor *= 2
    return downsample(radiance, factor).astype(np.float32)


def irradiance_table(source: np.ndarray, h: int = TABLE_H, w: int = TABLE_W) -> np.ndarray:
    """numpy twin of shaders/environment/irradiance.frag: E at every table texel centre, (h, w, 3) float64."""
    sh_, sw, _ = source.shape
    dirs = latlong.texel_directions(sh_, sw).reshape(-1, 3)
    flux = np.asarray(source, np.float64).reshape(-1, 3) * np.repeat(latlong.texel_solid_angles(sh_, sw), sw)[:, None]
    normals = latlong.texel_directions(h, w).reshape(-1, 3)
    return (np.maximum(normals @ dirs.T, 0.0) @ flux).reshape(h, w, 3)


def lookup(table: np.ndarray, normals: np.ndarray, rotation_deg: float = 0.0, intensity: float = 1.0) -> np.ndarray:
    """numpy twin of irradiance_map(N): bilinear in the environment's frame, times env_intensity."""
    local = np.asarray(normals, np.float64) @ latlong.rotation_y(rotation_deg)   # R_y(-r) n, row vectors
    return latlong.sample_bilinear(table, local) * intensity
