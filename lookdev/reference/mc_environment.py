"""The environment side of the Monte Carlo ground truth (lookdev/reference/montecarlo.py): the exact clamped-cosine
irradiance E(N) of a piecewise-constant latlong environment (the first control variate's integral), the bright texels
summed texel by texel instead of sampled, and the GPU textures of luminance sampling (pdf and CDFs)."""
from __future__ import annotations

import moderngl
import numpy as np

from ..environment.image import LUMINANCE, Environment
from ..environment.latlong import texel_solid_angles

# bright texels summed one by one (bright_texels), at most: by default 64, a sun's few texels (sunset 7, city 6)
# at a small cost per batch (the progressive reference render keeps short batches); `lookdev report` asks for 512,
# which also takes in the studio's area lights (studio, s = 16, 1024 samples: image noise 4.6% with 64, 3.1% with
# 256, 1.25% with 512; each texel costs one BRDF evaluation per point and batch, as one sample does)
SUN_TEXELS = 64
DIFFUSE_SUN_TEXELS = 64  # ... for a program without a specular lobe
SUN_CONTRAST = 100.0     # ... each at least this many times the mean luminance
SUN_FRACTION = 0.01      # ... and this fraction of the brightest
CHUNK_BYTES = 200 << 20  # the irradiance blocks' work per chunk of points (about 20 bytes per point and block)


def cell_vectors(h: int, w: int) -> np.ndarray:
    """V_t = integral of w dw over each latlong texel (docs/conventions.md mapping), (h, w, 3) float64:
    with theta in [t0, t1], phi in [p0, p1] and w = (sin t sin p, cos t, -sin t cos p), dw = sin t dt dp,
    V = (S (cos p0 - cos p1), (sin^2 t1 - sin^2 t0)/2 (p1 - p0), -S (sin p1 - sin p0)),
    S = (t1 - t0)/2 - (sin 2t1 - sin 2t0)/4."""
    t = np.pi * np.arange(h + 1) / h
    p = 2.0 * np.pi * (np.arange(w + 1) / w - 0.5)
    s2 = (t[1:] - t[:-1]) / 2.0 - (np.sin(2 * t[1:]) - np.sin(2 * t[:-1])) / 4.0
    sy = (np.sin(t[1:]) ** 2 - np.sin(t[:-1]) ** 2) / 2.0
    cp, sp = np.cos(p), np.sin(p)
    out = np.empty((h, w, 3))
    out[..., 0] = s2[:, None] * (cp[:-1] - cp[1:])[None, :]
    out[..., 1] = sy[:, None] * (p[1:] - p[:-1])[None, :]
    out[..., 2] = -s2[:, None] * (sp[1:] - sp[:-1])[None, :]
    return out


class _IrradianceBlocks:
    """E(N) = sum_t L_t max(N.V_t, 0) over every texel, by blocks of texels: a block wholly above the horizon of N
    adds N.M_B with M_B = sum_t V_t L_t^T (3x3), one wholly below adds nothing, and only the blocks the horizon
    crosses are summed texel by texel. A block is classified with a bounding cone (centre, half-angle from its
    boundary points, plus a margin), so the result is the texel sum itself, not an approximation of it."""

    def __init__(self, radiance: np.ndarray, block: int = 16):
        h, w, _ = radiance.shape
        vectors = cell_vectors(h, w)
        rows = [(a, min(a + block, h)) for a in range(0, h, block)]
        cols = [(a, min(a + block, w)) for a in range(0, w, block)]
        self.v, self.l, self.m, centres, radii = [], [], [], [], []
        for r0, r1 in rows:
            t = np.linspace(np.pi * r0 / h, np.pi * r1 / h, 9)
            for c0, c1 in cols:
                v = vectors[r0:r1, c0:c1].reshape(-1, 3)
                l = radiance[r0:r1, c0:c1].reshape(-1, 3).astype(np.float64)
                p = 2.0 * np.pi * (np.linspace(c0 / w, c1 / w, 9) - 0.5)
                tt, pp = np.meshgrid(t, p, indexing="ij")
                edge = np.stack([np.sin(tt) * np.sin(pp), np.cos(tt), -np.sin(tt) * np.cos(pp)], -1).reshape(-1, 3)
                centre = v.sum(axis=0)
                centre = centre / max(np.linalg.norm(centre), 1e-30)
                # boundary points sampled at 1/8 of the block side: the margin covers the arcs between them
                radius = np.arccos(np.clip(edge @ centre, -1.0, 1.0)).max() + 2.0 * np.pi / min(h, 2 * w) + 1e-3
                self.v.append(v.astype(np.float64))
                self.l.append(l)
                self.m.append(v.T @ l)
                centres.append(centre)
                radii.append(radius)
        self.centres = np.array(centres)
        self.sin_r = np.sin(np.minimum(np.array(radii), np.pi / 2))
        self.m_all = np.stack(self.m)                   # (B, 3, 3)

    def irradiance(self, normals: np.ndarray) -> np.ndarray:
        """E(N) for unit normals (P, 3), CHUNK_BYTES of per-block work at a time (its memory does not grow with
        P: a points x blocks x 3 array grew to 84 KB per point)."""
        n = np.asarray(normals, np.float64)
        out = np.empty((len(n), 3))
        step = max(1, CHUNK_BYTES // (20 * len(self.centres)))
        for i in range(0, len(n), step):
            out[i:i + step] = self._irradiance(n[i:i + step])
        return out

    def _irradiance(self, n: np.ndarray) -> np.ndarray:
        cos_c = n @ self.centres.T                      # (P, B)
        above = cos_c >= self.sin_r[None, :]
        cross = ~above & (cos_c > -self.sin_r[None, :])
        # sum over the blocks above of N.M_B = sum_i N_i (above @ M[:, i, :]): no (P, B, 3) array
        above_f = above.astype(np.float64)
        out = sum(n[:, i:i + 1] * (above_f @ self.m_all[:, i, :]) for i in range(3))
        for b in np.flatnonzero(cross.any(axis=0)):
            idx = np.flatnonzero(cross[:, b])
            cos = n[idx] @ self.v[b].T
            out[idx] += np.maximum(cos, 0.0) @ self.l[b]
        return out


def bright_texels(lum: np.ndarray, omega: np.ndarray, most: int | None = None) -> np.ndarray:
    """The compact bright sources (a sun) the estimator sums texel by texel instead of sampling: the brightest
    texels, at most `most` (default SUN_TEXELS; 0: none), of luminance at least SUN_CONTRAST times the
    environment's mean and SUN_FRACTION of its maximum; (K, 2) int array of (row, column), brightest first.

    Why: a sun of a few texels holds a small share of the luminance (sunset: 7 texels, 2.3%), so luminance
    sampling seldom picks it, and a sharp specular lobe seldom reaches it; where the sun lies inside the lobe at
    grazing, both techniques are poor and the sample variance is that of a rare large value (sunset, s = 512: 23%
    image noise after 1024 samples, 94% of it in 80 pixels). Summed over its texels, the sun's term has only the
    variance of the BRDF across one texel."""
    if most is not None and (isinstance(most, bool) or not isinstance(most, (int, np.integer)) or most < 0):
        raise ValueError(f"the number of bright texels to sum must be a whole number >= 0, got {most!r}")
    mean = float((lum * omega).sum() / (4.0 * np.pi))
    flat = lum.ravel()
    order = np.argsort(flat)[::-1][:SUN_TEXELS if most is None else most]
    keep = order[(flat[order] >= SUN_CONTRAST * mean) & (flat[order] >= SUN_FRACTION * flat.max())]
    return np.stack(np.unravel_index(keep, lum.shape), axis=1) if len(keep) else np.zeros((0, 2), int)


class EnvironmentSampler:
    """GPU textures of one environment for `MonteCarlo`: the bright texels (`bright_texels`), the radiance without
    them, its luminance pdf and the two CDFs; and the clamped-cosine irradiance E(N) of the control variate (of the
    whole environment)."""

    def __init__(self, ctx, env: Environment, bright: int | None = None, blocks: "_IrradianceBlocks | None" = None):
        full = np.asarray(env.radiance, dtype=np.float64)
        h, w, _ = full.shape
        omega = texel_solid_angles(h, w)[:, None]          # (h, 1), exact (docs/conventions.md)
        bright = bright_texels(np.maximum(full @ LUMINANCE, 0.0), omega, bright)
        rad = full.copy()
        rad[bright[:, 0], bright[:, 1]] = 0.0
        self.bright = bright
        lum = np.maximum(rad @ LUMINANCE, 0.0)
        weight = lum * omega
        total = weight.sum()
        if total <= 0.0 and not len(bright):
            raise ValueError(f"environment {env.name} has no light to sample")
        if total <= 0.0:            # nothing but the bright texels: sample the rest uniformly (it adds 0)
            weight = np.broadcast_to(omega, lum.shape).copy()
            total = weight.sum()
            lum = np.zeros_like(lum)
        rows = weight.sum(axis=1)
        marginal = np.concatenate([[0.0], np.cumsum(rows) / total])
        marginal[-1] = 1.0
        cond = np.zeros((h, w + 1))
        cum = np.cumsum(weight, axis=1)
        nz = rows > 0
        cond[nz, 1:] = cum[nz] / rows[nz, None]
        cond[~nz, 1:] = np.arange(1, w + 1) / w
        cond[:, -1] = 1.0
        self.pdf = weight / omega / total                    # per unit solid angle
        self.size = (w, h)
        self.name = env.name
        self._blocks = blocks if blocks is not None else _IrradianceBlocks(full)
        count = max(len(bright), 1)
        sun = np.zeros((2, count, 3))
        if len(bright):
            sun[0, :, 0], sun[0, :, 1] = bright[:, 1], bright[:, 0]          # (column i, row j)
            sun[0, :, 2] = omega[bright[:, 0], 0]
            sun[1] = full[bright[:, 0], bright[:, 1]]

        def tex(data, comps):
            data = np.ascontiguousarray(data, np.float32)
            t = ctx.texture((data.shape[1], data.shape[0]), comps, data.tobytes(), dtype="f4")
            t.filter = (moderngl.NEAREST, moderngl.NEAREST)
            return t

        self.textures = {
            "t_mc_env": tex(rad, 3),
            "t_mc_env_pdf": tex(self.pdf, 1),
            "t_mc_marginal": tex(marginal[None, :], 1),
            "t_mc_conditional": tex(cond, 1),
            "t_mc_sun": tex(sun, 3),
        }

    def irradiance(self, normals: np.ndarray) -> np.ndarray:
        """E(N) = sum over texels of L_t max(N.V_t, 0) (module docstring), (P, 3) float64."""
        return self._blocks.irradiance(normals)

    def release(self) -> None:
        for t in self.textures.values():
            t.release()
