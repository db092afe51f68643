"""Burley's diffuse (Burley 2012, "Physically-Based Shading at Disney", section 5.3): the float64 numpy twin of
shaders/material/burley.glsl (same names, same clamps) and its pre-integrated directional albedo.

    f_d = (ρ/π) (1 + (F_D90 − 1)(1 − cos θl)⁵)(1 + (F_D90 − 1)(1 − cos θv)⁵),   F_D90 = 0.5 + 2 r cos²θd,

θd the angle between L and the half vector, so cos²θd = (1 + L·E)/2; r = diffuse_roughness in [0, 1]. The input
rules are the diffuse models' (lookdev/shading/diffuse.py `_frame`: N·L ≤ 0 gives 0, a back-facing eye is bent
onto the horizon). At r = 0 the model darkens both grazing directions by (1 − ½(1 − μ)⁵); towards r = 1 it
brightens the grazing retro-reflection (F_D90 up to 2.5). It is reciprocal (symmetric in L, E) and is not energy
conserving (its albedo exceeds 1 at grazing view for rough surfaces, as the paper notes).

Directional albedo a(μ, r) = (1/ρ) ∫ f_d N·L dL (the `albedo` operation): no closed form for r > 0 (cos θd couples
the directions), so it is the table `albedo_table` (column μ = N·E, row r, bilinear between texel centres as
table.glsl), integrated by Gauss-Legendre quadrature; its Eq 28 line is endpoint-exact, f = a(1), g = a(0) − a(1).
"""

from __future__ import annotations

import functools

import numpy as np

from .ambient_brdf import table_lookup
from .diffuse import EPS, _frame, _radiance, _rgb, _rows

ALBEDO_ROWS, ALBEDO_COLS = 17, 33      # roughness r = i/(rows-1), N.E = max(j/(cols-1), EPS)
ALBEDO_QUAD = 64                       # Gauss-Legendre nodes per axis (cos theta_l, phi)


def burley_weight(c):
    """Schlick's (1 − c)⁵, c clamped to [0, 1]."""
    m = 1.0 - np.clip(np.asarray(c, np.float64), 0.0, 1.0)
    return m ** 5


def _burley_factor(nl, ne, le, r):
    """f_d π/ρ: the two retro-reflection factors at F_D90 = 0.5 + 2 r cos²θd, cos²θd = (1 + L·E)/2."""
    cos2_d = np.clip(0.5 * (1.0 + le), 0.0, 1.0)
    fd90 = 0.5 + 2.0 * np.clip(r, 0.0, 1.0) * cos2_d
    return (1.0 + (fd90 - 1.0) * burley_weight(nl)) * (1.0 + (fd90 - 1.0) * burley_weight(ne))


def burley(N, L, E, rho, roughness):
    """Burley 2012 f_d·N·L per unit irradiance (module docstring), (n, 3)."""
    nl, ne, sq = _frame(N, L, E)
    r = _rows(roughness, len(nl))
    return _radiance(_rgb(rho, len(nl)), nl * _burley_factor(nl, ne, sq + ne * nl, r))


@functools.lru_cache(maxsize=2)
def albedo_table(rows: int = ALBEDO_ROWS, cols: int = ALBEDO_COLS, n: int = ALBEDO_QUAD) -> np.ndarray:
    """a(μ, r) per unit ρ: float32 (rows, cols, 1), row i roughness i/(rows−1), column j N·E = max(j/(cols−1),
    EPS). Gauss-Legendre over cos θl in [0, 1] and φ in [0, π] (f_d is even in φ). Read-only, cached."""
    x, w = np.polynomial.legendre.leggauss(n)
    c = 0.5 * (x + 1.0)                     # cos theta_l
    wc = 0.5 * w
    phi = 0.5 * np.pi * (x + 1.0)
    wp = 0.5 * np.pi * w
    C, P = np.meshgrid(c, phi, indexing="ij")
    weight = 2.0 * np.outer(wc, wp)         # both halves of the azimuth
    S = np.sqrt(np.maximum(1.0 - C * C, 0.0))
    out = np.zeros((rows, cols, 1))
    for j, mu in enumerate(np.maximum(np.linspace(0.0, 1.0, cols), EPS)):
        le = C * mu + S * np.sqrt(1.0 - mu * mu) * np.cos(P)
        for i, r in enumerate(np.linspace(0.0, 1.0, rows)):
            out[i, j, 0] = np.sum(weight * C * _burley_factor(C, mu, le, r)) / np.pi
    table = out.astype(np.float32)
    table.setflags(write=False)
    return table


def burley_albedo(mu, rho, roughness):
    """The directional albedo per unit ρ from `albedo_table` (the GLSL burley_albedo), (n, 3)."""
    mu = np.atleast_1d(np.asarray(mu, np.float64))
    r = _rows(roughness, len(mu))
    a = table_lookup(albedo_table(), np.clip(mu, 0.0, 1.0), np.clip(r, 0.0, 1.0))[..., 0]
    return np.repeat(a[:, None], 3, axis=1)


def burley_eq28(x, rho, roughness):
    """Eq 28's endpoint-exact line of the albedo: f + g (1 − x), f = a(1), g = a(0) − a(1), (n, 3)."""
    x = np.atleast_1d(np.asarray(x, np.float64))
    f = burley_albedo(np.ones(len(x)), rho, roughness)
    g = burley_albedo(np.zeros(len(x)), rho, roughness) - f
    return f + g * (1.0 - np.clip(x, 0.0, 1.0))[:, None]
