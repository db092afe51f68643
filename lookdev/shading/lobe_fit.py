"""The split sum's lobe fitted per Fresnel term (specular_ibl = split_sum_fitted): tables of the direction and spread
of the specular lobe in L-space, for the Eq 1 Blinn-Phong lobe (Gotanda 2010) and for GGX (Walter et al. 2007).

The split sum (Gotanda 2010; Karis 2013) reads the prefiltered chain along R at the level of a symmetric lobe of
the BRDF's width. At grazing the lobe weighted by the BRDF is neither centred on R (N.L / max(N.L, N.E), the
horizon and Schlick's Fresnel pull it towards N and the horizon) nor as wide (it is squashed across the plane of
incidence by E.h). Its first moment fixes both a better direction and, through the mean resultant length
rho = |int w L dL| / int w dL, the power of the normalised Phong lobe with that same moment, E[cos] = (p+1)/(p+2):
p = (2 rho - 1)/(1 - rho) (the dominant direction of Lagarde and de Rousiers 2014, "Moving Frostbite to PBR",
taken to its second parameter). The Fresnel terms have different lobes (the B term's (1 - L.h)^5 weighs the far
side), so each gets its own: per (N.E, lobe parameter) the table holds

    (delta_A, q_A, delta_B, q_B),   delta = acos(N.E) - theta, theta the angle of the mean direction from N
                                    towards R (delta: how far it bends from R towards N), q = 0.5 log2(p)

(delta, not theta: theta follows acos(N.E), whose slope is infinite at N.E = 1, which a bilinear table cannot
follow; stored as theta it put the head-on highlights of s = 512 a twentieth of a radian off R, 6% RMS), and the
specular is F0 A chain(d_A, lod_A) + B chain(d_B, lod_B), with lod = 0.5 log2(p0) - q (the chain's level
<-> power mapping, lookdev/environment/prefilter.py) and (A, B) the lobe's own pre-integrated table (AmbientBRDF or the GGX
table): exact under a constant environment, two lookups instead of one.

Quadrature (deterministic): half vectors from the lobe's own distribution on an n x n Gauss-Legendre grid
(Blinn-Phong: c = u^(1/(s+1)), pdf (s+1)/(2 pi) c^s; GGX: cos^2 = (1 - u)/(1 + (a^2 - 1) u), pdf D n.h), L =
reflect(-E, h), weights f N.L / pdf: 4 (E.h) N.L / max(N.L, N.E) (Eq 1, its K cancels) or 4 V N.L E.h / n.h (GGX).
Layout: as the AmbientBRDF table (column mu = j/(n-1), Blinn-Phong row t = log2(1+s)/log2(1+S_MAX), GGX row
roughness = i/(n-1)), read by table_lookup (bilinear between texel centres).
"""

from __future__ import annotations

import functools

import numpy as np

from .ambient_brdf import S_MAX, t_to_s
from .ggx import ggx_alpha, ggx_visibility
from .specular import EPS

P_MIN = 1.0e-3   # the power of a lobe wider than a Phong lobe can be (rho <= 1/2): the chain's widest level


def lobe_samples(mu: float, cos_h: np.ndarray, phi: np.ndarray, weight_fn, quad_w: np.ndarray):
    """(L, w, fc) of the lobe's half-vector nodes at N.E = mu (N = z, E in the xz plane): each node's reflected
    direction L, its weight f N.L / pdf times the quadrature weight (0 below the horizon or behind E) and its
    Schlick factor (1 - E.h)^5; the Fresnel terms A and B weigh the nodes w (1 - fc) and w fc."""
    sin_h = np.sqrt(np.maximum(1.0 - cos_h * cos_h, 0.0))
    h = np.stack([sin_h * np.cos(phi), sin_h * np.sin(phi), cos_h], -1)
    e = np.array([np.sqrt(max(1.0 - mu * mu, 0.0)), 0.0, mu])
    eh = h @ e
    L = 2.0 * eh[:, None] * h - e
    nl = L[:, 2]
    ok = (nl > 0.0) & (eh > 0.0)
    w = np.where(ok, weight_fn(np.maximum(nl, 0.0), np.maximum(eh, 0.0), cos_h), 0.0) * quad_w
    fc = (1.0 - np.clip(eh, 0.0, 1.0)) ** 5
    return L, w, fc


def _moments(mu: float, cos_h: np.ndarray, phi: np.ndarray, weight_fn, quad_w: np.ndarray) -> np.ndarray:
    """(delta_A, q_A, delta_B, q_B) of the lobe at N.E = mu from half-vector nodes and their f N.L / pdf."""
    L, w, fc = lobe_samples(mu, cos_h, phi, weight_fn, quad_w)
    out = []
    for part in (w * (1.0 - fc), w * fc):
        total = part.sum()
        m = part @ L
        rho = np.linalg.norm(m) / total if total > 0.0 else 0.0
        # the angle from N towards R = (-sin, 0, mu): R lies at -x
        theta = float(np.arctan2(-m[0], m[2])) if total > 0.0 else float(np.arccos(mu))
        p = max((2.0 * rho - 1.0) / max(1.0 - rho, 1e-12), P_MIN)
        out += [float(np.arccos(mu)) - theta, 0.5 * np.log2(p)]
    return np.array(out)


def _grid(n: int):
    x, w = np.polynomial.legendre.leggauss(n)
    u = 0.5 * (x + 1.0)
    u1, u2 = np.meshgrid(u, u, indexing="ij")
    return u1.ravel(), (2.0 * np.pi * u2).ravel(), np.outer(0.5 * w, 0.5 * w).ravel()


@functools.lru_cache(maxsize=2)
def bp_fit_table(n_mu: int = 32, n_s: int = 32, n_quad: int = 96) -> np.ndarray:
    """float32 (n_s, n_mu, 4) of the Eq 1 Blinn-Phong lobe (module docstring). Read-only, cached."""
    u1, phi, qw = _grid(n_quad)
    out = np.zeros((n_s, n_mu, 4))
    mus = np.maximum(np.linspace(0.0, 1.0, n_mu), EPS)
    for i, s in enumerate(t_to_s(np.linspace(0.0, 1.0, n_s))):
        with np.errstate(under="ignore"):
            cos_h = np.clip(np.exp(np.log(np.maximum(u1, 1e-300)) / (s + 1.0)), 0.0, 1.0)
        for j, mu in enumerate(mus):
            out[i, j] = _moments(mu, cos_h, phi, lambda nl, eh, c, mu=mu: 4.0 * eh * nl / np.maximum(nl, mu), qw)
    table = out.astype(np.float32)
    table.setflags(write=False)
    return table


@functools.lru_cache(maxsize=2)
def ggx_fit_table(n_mu: int = 32, n_r: int = 32, n_quad: int = 96) -> np.ndarray:
    """float32 (n_r, n_mu, 4) of the GGX lobe (module docstring). Read-only, cached."""
    u1, phi, qw = _grid(n_quad)
    out = np.zeros((n_r, n_mu, 4))
    mus = np.maximum(np.linspace(0.0, 1.0, n_mu), EPS)
    for i, r in enumerate(np.linspace(0.0, 1.0, n_r)):
        a = float(ggx_alpha(r))
        cos_h = np.sqrt((1.0 - u1) / (1.0 + (a * a - 1.0) * u1))
        for j, mu in enumerate(mus):
            out[i, j] = _moments(mu, cos_h, phi, lambda nl, eh, c, mu=mu, a=a:
                                 4.0 * ggx_visibility(nl, mu, a) * nl * eh / np.maximum(c, 1e-30), qw)
    table = out.astype(np.float32)
    table.setflags(write=False)
    return table


__all__ = ["bp_fit_table", "ggx_fit_table", "S_MAX"]
