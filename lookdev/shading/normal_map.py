"""Numpy twin of shaders/render/normal_map.glsl: the tangent-space mapped normal and the N.E < 0 fix.

    mapped_normal(N, T, w, texel, green_sign, strength)  -> (n, 3)   MikkTSpace convention (Mikkelsen 2008)
    face_viewer(N, E)                                    -> (n, 3)   N.E >= MIN_N_DOT_E
"""

from __future__ import annotations

import math

import numpy as np

MIN_N_DOT_E = 0.01   # NORMAL_MAP_MIN_N_DOT_E


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def mapped_normal(N, T, w, texel, green_sign: float = 1.0, strength: float = 1.0) -> np.ndarray:
    """n = 2 t - 1, n.y *= green sign, n.xy *= strength; normalize(n.x T + n.y B + n.z N), B = w cross(N, T)."""
    N, T = np.asarray(N, np.float64), np.asarray(T, np.float64)
    n = 2.0 * np.asarray(texel, np.float64) - 1.0
    n = n * np.array([strength, green_sign * strength, 1.0])
    B = np.asarray(w, np.float64)[..., None] * np.cross(N, T)
    m = n[..., 0:1] * T + n[..., 1:2] * B + n[..., 2:3] * N
    length2 = (m * m).sum(axis=-1, keepdims=True)
    # a vector without direction (opposite texels filtered together, a texel in the plane at strength 0) is N
    return np.where(length2 > 1e-12, m / np.sqrt(np.maximum(length2, 1e-300)), np.broadcast_to(N, m.shape))


def face_viewer(N, E) -> np.ndarray:
    """Below N.E = c = MIN_N_DOT_E, the nearest unit vector with N.E = c: sqrt(1 - c^2) P + c E, P the unit part
    of N orthogonal to the unit view vector E (E when N = -E); normal_map.glsl."""
    N, E = np.broadcast_arrays(np.asarray(N, np.float64), np.asarray(E, np.float64))
    n_dot_e = (N * E).sum(-1, keepdims=True)
    P = N - n_dot_e * E
    length = np.linalg.norm(P, axis=-1, keepdims=True)
    c = MIN_N_DOT_E
    turned = np.where(length > 1e-6, math.sqrt(1 - c * c) * P / np.maximum(length, 1e-6) + c * E, E)
    return np.where(n_dot_e >= c, N, turned)


def encode(n) -> np.ndarray:
    """The texel (OpenGL +Y convention) that stores the tangent-space unit normal n: t = (n + 1) / 2."""
    return (_unit(np.asarray(n, np.float64)) + 1.0) / 2.0
