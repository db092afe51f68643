"""The lobe-free parts of specular image-based lighting, the numpy twins of shaders/material/specular_ibl.glsl's
(same names, same clamps): the chain's sampling, the importance sample's level and read, the dominant direction,
the fitted and tapped reads, the Hammersley points and the tangent frame. The one ladder over a lobe's declared
operations is lookdev/shading/lobe_ibl.py. `chain` is the prefiltered environment as a list of float arrays
(h_k, w_k, 3), level 0 first (lookdev/environment/prefilter.py; the GPU chain read back), sampled as the GPU does:
bilinear per level (u wraps, v clamps), linear between levels.
"""

from __future__ import annotations

import numpy as np

from ..environment import latlong


def hammersley(n: int) -> np.ndarray:
    """(n, 2) Hammersley points (i/n, radical inverse of i in base 2), as specular_ibl_hammersley."""
    i = np.arange(n, dtype=np.uint32)
    bits = i.copy()
    bits = ((bits << 16) | (bits >> 16)) & 0xFFFFFFFF
    bits = ((bits & 0x55555555) << 1) | ((bits & 0xAAAAAAAA) >> 1)
    bits = ((bits & 0x33333333) << 2) | ((bits & 0xCCCCCCCC) >> 2)
    bits = ((bits & 0x0F0F0F0F) << 4) | ((bits & 0xF0F0F0F0) >> 4)
    bits = ((bits & 0x00FF00FF) << 8) | ((bits & 0xFF00FF00) >> 8)
    return np.stack([i / n, bits.astype(np.float64) * 2.3283064365386963e-10], axis=-1)


def lod_for_phong(p, p0: float, max_lod: float):
    """env_lod_for_phong: the level whose Phong power p0 / 4^lod is p, clamped to the chain."""
    return np.clip(0.5 * np.log2(p0 / np.maximum(p, 1e-6)), 0.0, max_lod)


def chain_sample(chain: list[np.ndarray], d: np.ndarray, lod: np.ndarray) -> np.ndarray:
    """textureLod of the chain (trilinear) in directions d (n, 3) at levels lod (n,) -> (n, 3)."""
    lod = np.clip(np.asarray(lod, np.float64), 0.0, len(chain) - 1)
    lo = np.floor(lod).astype(np.int64)
    hi = np.minimum(lo + 1, len(chain) - 1)
    f = (lod - lo)[:, None]
    out = np.zeros(d.shape[:1] + (3,))
    for level in np.unique(np.concatenate([lo, hi])):
        value = latlong.sample_bilinear(chain[level], d)
        out += np.where((lo == level)[:, None], (1.0 - f) * value, 0.0)
        out += np.where((hi == level)[:, None], f * value, 0.0)
    return out


def nearest_texel(img: np.ndarray, d: np.ndarray) -> np.ndarray:
    """texelFetch of the latlong texel that holds each direction d (n, 3): the piecewise-constant environment
    (u wraps, v clamps), as specular_ibl_texel."""
    h, w = img.shape[:2]
    u, v = latlong.uv_from_dir(d)
    i = np.floor(u * w).astype(np.int64) % w
    j = np.clip(np.floor(v * h).astype(np.int64), 0, h - 1)
    return img[j, i]


def specular_ibl_dominant(N, R, s: float) -> np.ndarray:
    """The lobe's dominant direction (Lagarde and de Rousiers 2014, Listing 22): normalize(mix(N, R, t)),
    t = (1 - a)(sqrt(1 - a) + a), a^2 = 2 / (s + 2) the GGX width of the Blinn-Phong power (Walter et al. 2007)."""
    a = np.sqrt(2.0 / (s + 2.0))
    t = (1.0 - a) * (np.sqrt(1.0 - a) + a)
    d = N + t * (R - N)
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def _tangent_frame(N: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T, B) around each unit N as specular_ibl.glsl builds them: T = normalize(up x N), up = +Y unless N is
    nearly +-Y (then +X), B = N x T."""
    up = np.where((np.abs(N[:, 1]) < 0.999)[:, None], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0])
    T = np.cross(up, N)
    T /= np.linalg.norm(T, axis=1, keepdims=True)
    return T, np.cross(N, T)


def _towards_r(N, E):
    """(N, N.E, t) per point: t the unit direction in the plane of incidence, perpendicular to N, towards R (0 where
    E is along N and the plane is undefined)."""
    N = np.asarray(N, np.float64)
    E = np.asarray(E, np.float64)
    ne = np.sum(N * E, axis=1)
    t = ne[:, None] * N - E
    length = np.linalg.norm(t, axis=1, keepdims=True)
    return N, ne, np.where(length > 1e-6, t / np.maximum(length, 1e-300), 0.0)


def specular_ibl_fitted(N, E, fit, ab, f0, chain, p0: float) -> np.ndarray:
    """The split sum per Fresnel term (specular_ibl_fitted, lookdev/shading/lobe_fit.py): F0 A chain(d_A, lod_A) +
    B chain(d_B, lod_B), d = cos(theta) N + sin(theta) t with t the in-plane direction towards R and theta =
    acos(N.E) - delta, lod = 0.5 log2(p0) - q. fit (n, 4), ab (n, 2) the lobe's (A, B)."""
    N, ne, t = _towards_r(N, E)
    max_lod = float(len(chain) - 1)
    lod0 = 0.5 * np.log2(p0)
    parts = []
    theta_r = np.arccos(np.clip(ne, 0.0, 1.0))
    for delta, q in ((fit[:, 0], fit[:, 1]), (fit[:, 2], fit[:, 3])):
        theta = theta_r - delta
        d = np.cos(theta)[:, None] * N + np.sin(theta)[:, None] * t
        parts.append(chain_sample(chain, d, np.clip(lod0 - q, 0.0, max_lod)))
    return np.asarray(f0, np.float64) * ab[:, 0:1] * parts[0] + ab[:, 1:2] * parts[1]


def specular_ibl_taps(N, E, tap_a, tap_b, ab, f0, chain, p0: float) -> np.ndarray:
    """The tapped split sum (specular_ibl_taps, lookdev/shading/lobe_taps.py): F0 A taps_A + B taps_B, each the mean
    over k of the chain along d_k = cos(theta_k) N + sin(theta_k) t, theta_k = acos(N.E) - delta_k, t the in-plane
    direction towards R, at lod = 0.5 log2(p0) - q. tap_a, tap_b (n, TAPS + 1) rows (delta_1 .. delta_TAPS, q);
    ab (n, 2) the lobe's (A, B)."""
    N, ne, t = _towards_r(N, E)
    theta_r = np.arccos(np.clip(ne, 0.0, 1.0))
    lod0 = 0.5 * np.log2(p0)
    parts = []
    for tap in (tap_a, tap_b):
        taps = tap.shape[1] - 1
        lod = np.clip(lod0 - tap[:, taps], 0.0, float(len(chain) - 1))
        total = np.zeros((len(N), 3))
        for k in range(taps):
            theta = theta_r - tap[:, k]
            total += chain_sample(chain, np.cos(theta)[:, None] * N + np.sin(theta)[:, None] * t, lod)
        parts.append(total / taps)
    return np.asarray(f0, np.float64) * ab[:, 0:1] * parts[0] + ab[:, 1:2] * parts[1]
