"""Physically based Blinn-Phong specular (Gotanda 2010, restated as Eq 1 of Gotanda 2012): the float64 numpy twin
of shaders/material/specular.glsl. Same names, same clamps, same order of operations.

Inputs are unit vectors of shape (n, 3) (the dispatchers in `lookdev.shading.model` normalise them) or their dot
products of shape (n,); colours are (3,) or (n, 3). Every function returns radiance per unit irradiance
(f_spec * N.L), never a bare BRDF.

Back-facing policy (equations.md section 7): N.L <= 0 gives exactly 0. N.E is *clamped* to [EPS, 1] rather than
zeroed, so a normal-mapped or interpolated normal that tilts slightly away from the eye keeps a continuous
highlight instead of a black rim; H, N.H and L.H are still computed from the actual vectors.
"""

from __future__ import annotations

import numpy as np

from ..registry import constants
from ..registry.choice import reads_config

EPS = constants.EPS   # fp32 epsilon of equations.md section 7: floor of N.E and of max(N.L, N.E)
TINY = 1e-30          # floor of n.h inside log2 (finite in fp32)
H_MIN_LENGTH = 1e-5   # |L + E| below this: L = -E, H is undefined and N is used instead


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.sum(a * b, axis=-1)


def safe_normalize(v: np.ndarray) -> np.ndarray:
    """v/|v|; a zero vector stays zero (so every cosine with it is 0 and the shading is 0, never NaN)."""
    v = np.asarray(v, dtype=np.float64)
    length = np.sqrt(dot(v, v))
    return v / np.maximum(length, TINY)[..., None]


def bp_norm_exact(s):
    """Eq 1 exact normalisation (Gotanda 2010; equations.md section 1): K(s) = (s+2) / (4 pi (2 - 2^(-s/2))),
    the reciprocal of the integral of (n.h)^s over the incident hemisphere with the eye along n."""
    s = np.asarray(s, dtype=np.float64)
    with np.errstate(under="ignore"):
        return (s + 2.0) / (4.0 * np.pi * (2.0 - np.exp2(-0.5 * s)))


def bp_norm_linear(s):
    """Eq 1 linear normalisation (Gotanda 2010/2012, equations.md section 1): 0.0397436 s + 0.0856832."""
    return 0.0397436 * np.asarray(s, dtype=np.float64) + 0.0856832


def bp_norm(cfg, s):
    """Eq 1 normalisation of the configuration (the normalization choice, lookdev/registry/models.py)."""
    from ..registry.config import twin_call
    return twin_call(cfg, "normalization", "norm", shininess=s)


def schlick(f0, cos_theta):
    """Schlick's Fresnel approximation F0 + (1 - F0)(1 - cos)^5 (Eq 1's F_spec), cos clamped to [0, 1].
    f0 (3,) or (n, 3), cos_theta (n,) -> (n, 3)."""
    c = np.clip(np.asarray(cos_theta, dtype=np.float64), 0.0, 1.0)[..., None]
    f0 = np.asarray(f0, dtype=np.float64)
    return f0 + (1.0 - f0) * (1.0 - c) ** 5


def half_vector(N: np.ndarray, L: np.ndarray, E: np.ndarray) -> np.ndarray:
    """h = (L + E)/|L + E| (Eq 1), with N when L = -E (equations.md section 7: guard the length)."""
    v = L + E
    length = np.sqrt(dot(v, v))
    h = v / np.maximum(length, TINY)[..., None]
    return np.where((length < H_MIN_LENGTH)[..., None], np.broadcast_to(N, h.shape), h)


def bp_power(n_dot_h, s):
    """(n.h)^s of Eq 1 as exp2(s log2(max(n.h, TINY))): defined for n.h <= 0, equals 1 for s = 0 (0 * finite),
    no fp32 banding at huge s (equations.md section 7)."""
    nh = np.maximum(np.asarray(n_dot_h, dtype=np.float64), TINY)
    with np.errstate(under="ignore"):
        return np.exp2(np.asarray(s, dtype=np.float64) * np.log2(nh))


def bp_lobe(cfg, n_dot_l, n_dot_e, n_dot_h, s):
    """Eq 1 specular lobe times N.L with the Fresnel factor left out:
    K(s) (n.h)^s N.L / max(N.L, N.E), N.E clamped to >= EPS (so the max is >= EPS); 0 where N.L <= 0. -> (n,)"""
    nl = np.asarray(n_dot_l, dtype=np.float64)
    ne = np.maximum(np.asarray(n_dot_e, dtype=np.float64), EPS)
    nl_pos = np.maximum(nl, 0.0)
    with np.errstate(under="ignore"):
        lobe = bp_norm(cfg, s) * bp_power(n_dot_h, s) * nl_pos / np.maximum(nl_pos, ne)
    return np.where(nl > 0.0, lobe, 0.0)


@reads_config
def specular_radiance(cfg, N, L, E, f0, s):
    """Eq 1 specular (Gotanda 2010): K(s) F_schlick(F0, L.h) (n.h)^s N.L / max(N.L, N.E), per unit irradiance.
    N, L, E unit (n, 3); f0 (3,) or (n, 3); s scalar or (n,). -> (n, 3)"""
    h = half_vector(N, L, E)
    lobe = bp_lobe(cfg, dot(N, L), dot(N, E), dot(N, h), s)
    with np.errstate(under="ignore"):
        return lobe[..., None] * schlick(f0, dot(L, h))
