"""Gotanda 2010 AmbientBRDF (equations.md section 1): the Eq 1 specular pre-integrated under constant radiance,
and the numpy twin of shaders/material/ambient_brdf.glsl.

    R(mu, s, F0) = integral over the hemisphere of f_spec(L, E) N.L dL  =  F0 A(mu, s) + B(mu, s),   mu = N.E
    A = K(s) int (n.h)^s (1 - (1 - L.h)^5) N.L / max(N.L, N.E) dL,   B = K(s) int (n.h)^s (1 - L.h)^5 ... dL

(Schlick's F = F0 (1 - (1-L.h)^5) + (1-L.h)^5 is affine in F0). The table holds A and B for the *exact*
normalisation K_exact. Both A and B are linear in K(s), which depends on s only (not on L or E), so the linear
normalisation's table is this table times K_linear(s)/K_exact(s) (`norm_ratio`); one table serves both
NORMALIZATION_MODEs.

Table layout, shared with the GLSL lookup and lookdev/render/renderer.py's texture upload (width n_mu, height n_s):
    row i    (texel y): t_i = i/(n_s - 1),  s_i = 2^(t_i log2(1 + S_MAX)) - 1,  i.e.  t = log2(1 + s)/log2(1 + S_MAX)
    column j (texel x): mu_j = j/(n_mu - 1)
so the first and last texel *centres* sit exactly on s = 0, s = S_MAX, mu = 0 and mu = 1. A lookup at (mu, s) reads
texel coordinates x = mu (n_mu - 1), y = t (n_s - 1) and interpolates bilinearly between the four surrounding
texel centres, clamped to the edge: exactly GL_LINEAR + CLAMP_TO_EDGE at the normalised coordinate
((x + 0.5)/n_mu, (y + 0.5)/n_s). The GLSL side does the same interpolation itself from texelFetch in fp32
(hardware filtering weights are 8-bit fixed point on many GPUs, which would cost ~1e-3).

Quadrature (deterministic; ~5e-5 absolute from s = 0 to 1e5, see tests/shading/test_ambient_brdf.py): over the half
vector h = (sin th cos phi, sin th sin phi, c = cos th), E = (sin thE, 0, mu), dL = 4 (h.E) dh and
(n.h)^s dh = c^s dc dphi. With u = c^(s+1) the lobe is uniform: c^s dc = du/(s+1). L = 2(h.E)h - E is above the
horizon (N.L = 2 (h.E) c - mu >= 0) for cos phi >= mu (1 - 2c^2)/(2 c sin th sin thE); below it L is discarded,
so each u node integrates phi over [0, phi_max(c)] only (symmetric in phi, times 2), split where N.L = N.E
(cos phi = mu sin th/(c sin thE)) so that max(N.L, N.E) is smooth on each part. The u range is split where the
horizon starts and stops cutting the lobe (th = (pi/2 -+ thE)/2), where the N.L = N.E split appears (th = thE),
and at graded breakpoints towards u = 0 (c = u^(1/(s+1)) is singular there); each panel is Gauss-Legendre in
v = sqrt(1 - u), which removes the square-root endpoint of sin th at u = 1.
"""

from __future__ import annotations

import functools

import numpy as np

from ..registry import constants
from ..registry.choice import reads_config

from .specular import EPS, bp_norm, bp_norm_exact

S_MAX = constants.S_MAX   # top of the shininess range
_LOG2_S = np.log2(1.0 + S_MAX)


def s_to_t(s):
    """Row coordinate in [0, 1] of a shininess: t = log2(1 + s) / log2(1 + S_MAX)."""
    return np.log2(1.0 + np.asarray(s, dtype=np.float64)) / _LOG2_S


def t_to_s(t):
    """Inverse of `s_to_t`."""
    return np.exp2(np.asarray(t, dtype=np.float64) * _LOG2_S) - 1.0


def _gauss(n: int, a, b):
    """Gauss-Legendre nodes and weights on [a, b] (broadcast over array-valued a, b): (..., n) each."""
    x, w = np.polynomial.legendre.leggauss(n)
    a = np.asarray(a, dtype=np.float64)[..., None]
    b = np.asarray(b, dtype=np.float64)[..., None]
    half = 0.5 * (b - a)
    return a + half * (x + 1.0), half * w


# Graded breakpoints in u: c = u^(1/(s+1)) is singular at u = 0, so panels shrink geometrically towards it.
_U_BREAKS = (1e-9, 1e-6, 1e-3, 0.1, 0.5)


def _u_panel(mu, sin_e, p, lo, hi, full: bool, n_u: int, n_phi: int) -> np.ndarray:
    """One Gauss-Legendre panel u in [lo, hi] of `ambient_brdf_integral`, without the K/(s+1) factor -> (..., 2)."""
    # u = 1 - v^2: sin th_h ~ sqrt(1 - u) has a square-root endpoint at u = 1, smooth in v
    v, wv = _gauss(n_u, np.sqrt(np.maximum(1.0 - hi, 0.0)), np.sqrt(np.maximum(1.0 - lo, 0.0)))
    u, wu = 1.0 - v * v, 2.0 * v * wv                             # (..., n_u)
    with np.errstate(under="ignore"):
        c = np.exp(np.log(np.maximum(u, 1e-300)) / p[..., None])
    c = np.clip(c, 1e-12, 1.0)
    sin_h = np.sqrt(np.maximum(1.0 - c * c, 0.0))
    if full:
        phi_max = np.full(c.shape, np.pi)
    else:
        denom = 2.0 * c * sin_h * sin_e[..., None]
        bound = mu[..., None] * (1.0 - 2.0 * c * c) / np.maximum(denom, 1e-300)
        phi_max = np.where(denom > 0.0, np.arccos(np.clip(bound, -1.0, 1.0)), 0.0)
    # N.L = N.E at cos phi = mu sin_h / (c sin_e): split phi there so that max(N.L, N.E) is smooth on each part
    kink = np.arccos(np.clip(mu[..., None] * sin_h / np.maximum(c * sin_e[..., None], 1e-300), -1.0, 1.0))
    kink = np.minimum(kink, phi_max)
    out = 0.0
    for a, b in ((0.0, kink), (kink, phi_max)):
        phi, wphi = _gauss(n_phi, a, b)                           # (..., n_u, n_phi)
        h_dot_e = (c * mu[..., None])[..., None] + (sin_h * sin_e[..., None])[..., None] * np.cos(phi)
        h_dot_e = np.clip(h_dot_e, 0.0, 1.0)
        n_dot_l = 2.0 * h_dot_e * c[..., None] - mu[..., None, None]
        nl = np.maximum(n_dot_l, 0.0)
        ratio = nl / np.maximum(np.maximum(nl, mu[..., None, None]), EPS)
        g = 4.0 * h_dot_e * ratio * (n_dot_l > 0.0)              # Jacobian 4 (h.E), Eq 1's N.L / max(N.L, N.E)
        with np.errstate(under="ignore"):
            f5 = (1.0 - h_dot_e) ** 5
        w = 2.0 * wu[..., None] * wphi                            # phi symmetric: [-phi_max, phi_max]
        out = out + np.stack([np.sum(w * g * (1.0 - f5), axis=(-2, -1)), np.sum(w * g * f5, axis=(-2, -1))], -1)
    return out


def ambient_brdf_integral(mu, s, n_u: int = 8, n_phi: int = 8) -> np.ndarray:
    """AmbientBRDF (Gotanda 2010; equations.md section 1) by the half-vector quadrature of the module docstring,
    exact normalisation. mu, s broadcastable arrays -> (..., 2) holding (A, B). n_u nodes per u panel."""
    mu, s = np.broadcast_arrays(np.asarray(mu, dtype=np.float64), np.asarray(s, dtype=np.float64))
    mu = np.clip(mu, 0.0, 1.0)
    theta_e = np.arccos(mu)
    sin_e = np.sqrt(np.maximum(1.0 - mu * mu, 0.0))
    p = s + 1.0
    with np.errstate(under="ignore"):
        u_lo = np.cos(0.25 * np.pi + 0.5 * theta_e) ** p    # below: every L under the horizon
        u_mid = np.cos(0.25 * np.pi - 0.5 * theta_e) ** p   # above: no L under the horizon
        u_kink = mu ** p                                      # th_h = th_E: where the N.L = N.E split starts
    total = np.zeros(mu.shape + (2,))
    for lo, hi, full in ((u_lo, u_mid, False), (u_mid, np.ones_like(mu), True)):
        inner = np.sort(np.stack(np.broadcast_arrays(u_kink, *_U_BREAKS)), axis=0)
        edges = [lo] + [np.clip(b, lo, hi) for b in inner] + [hi]
        for a, b in zip(edges[:-1], edges[1:]):
            total += _u_panel(mu, sin_e, p, a, b, full, n_u, n_phi)
    return total * (bp_norm_exact(s) / p)[..., None]


@functools.lru_cache(maxsize=8)
def table(n_mu: int = 32, n_s: int = 32) -> np.ndarray:
    """The AmbientBRDF texture: float32 (n_s, n_mu, 2) of (A, B), exact normalisation, mapping of the module
    docstring (row i: s = t_to_s(i/(n_s-1)); column j: mu = j/(n_mu-1)). Read-only, cached."""
    mu = np.linspace(0.0, 1.0, n_mu)
    s = t_to_s(np.linspace(0.0, 1.0, n_s))
    out = ambient_brdf_integral(mu[None, :], s[:, None]).astype(np.float32)
    out.setflags(write=False)
    return out


def table_lookup(tab: np.ndarray, x01, y01) -> np.ndarray:
    """Bilinear lookup in a pre-integrated table at coordinates in [0, 1] that put the first and last texel centres
    on 0 and 1, exactly as GL_LINEAR with CLAMP_TO_EDGE (the GLSL `table_lookup`, shaders/material/table.glsl).
    tab (rows, cols, k); x01 (column), y01 (row) broadcastable -> (..., k) float64."""
    rows, cols = tab.shape[:2]
    x01, y01 = np.broadcast_arrays(np.asarray(x01, dtype=np.float64), np.asarray(y01, dtype=np.float64))
    x = np.clip(x01, 0.0, 1.0) * (cols - 1)
    y = np.clip(y01, 0.0, 1.0) * (rows - 1)
    i0 = np.minimum(np.floor(x).astype(int), cols - 2)
    j0 = np.minimum(np.floor(y).astype(int), rows - 2)
    fx = (x - i0)[..., None]
    fy = (y - j0)[..., None]
    t = tab.astype(np.float64)
    bottom = t[j0, i0] * (1.0 - fx) + t[j0, i0 + 1] * fx
    top = t[j0 + 1, i0] * (1.0 - fx) + t[j0 + 1, i0 + 1] * fx
    return bottom * (1.0 - fy) + top * fy


def ambient_brdf_lookup(NE, s, tab: np.ndarray | None = None) -> np.ndarray:
    """Bilinear lookup of (A, B) in `table()` at the texel centres of the module docstring (the GLSL
    `ambient_brdf`). NE, s broadcastable -> (..., 2) float64."""
    return table_lookup(table() if tab is None else tab, NE, s_to_t(np.maximum(np.asarray(s, dtype=np.float64), 0.0)))


def norm_ratio(cfg, s):
    """K(s)/K_exact(s) for the configuration's NORMALIZATION_MODE (1 for exact): the table's scale (Eq 1)."""
    return bp_norm(cfg, s) / bp_norm_exact(s)


@reads_config
def ambient_specular(cfg, NE, s, f0) -> np.ndarray:
    """Gotanda 2010 AmbientBRDF R(N.E, s, F0) = (F0 A + B) K(s)/K_exact(s), N.E clamped to [EPS, 1] (the Eq 1
    back-facing policy). NE (n,), s scalar or (n,), f0 (3,) or (n, 3) -> (n, 3)."""
    ab = ambient_brdf_lookup(np.maximum(NE, EPS), s)
    scale = norm_ratio(cfg, s)
    return (np.asarray(f0, dtype=np.float64) * ab[..., 0:1] + ab[..., 1:2]) * np.asarray(scale)[..., None]
