"""GGX specular: the Trowbridge-Reitz distribution (Walter et al. 2007) with Smith height-correlated
masking-shadowing (Heitz 2014) and Schlick's Fresnel, alpha = roughness² (glTF / Filament): the float64 numpy twin
of shaders/material/ggx.glsl (same names, same clamps), and its pre-integrated table.

Policy of the Blinn-Phong lobe (equations.md section 7): N·L ≤ 0 gives 0, N·E is clamped to [EPS, 1], the half
vector is N when L = −E. Image-based lighting: the prefiltered chain at the Blinn-Phong power of the same width
(`ggx_bp_power`) times `ggx_ambient`, the lobe integrated under constant radiance (`ggx_table`).
"""

from __future__ import annotations

import functools

import numpy as np

from .ambient_brdf import table_lookup
from .specular import EPS, dot, half_vector, schlick

ALPHA_MIN = 1.0e-3   # alpha floor: roughness 0 would be a delta lobe


def ggx_alpha(roughness):
    """alpha = max(roughness², ALPHA_MIN)."""
    r = np.asarray(roughness, dtype=np.float64)
    return np.maximum(r * r, ALPHA_MIN)


def ggx_d(n_dot_h, sin2_h, a):
    """Walter 2007 Eq 33: D(h) = a²/(π (|n×h|² + (n·h)² a²)²), 0 for n·h ≤ 0."""
    nh = np.asarray(n_dot_h, dtype=np.float64)
    a2 = np.asarray(a, dtype=np.float64) ** 2
    d = sin2_h + nh * nh * a2
    return np.where(nh > 0.0, a2 / (np.pi * d * d), 0.0)


def ggx_visibility(n_dot_l, n_dot_e, a):
    """Heitz 2014 Eq 99 over 4 N·L N·E: V = 0.5/(N·E sqrt((N·L)²(1−a²)+a²) + N·L sqrt((N·E)²(1−a²)+a²))."""
    a2 = np.asarray(a, dtype=np.float64) ** 2
    lambda_l = n_dot_e * np.sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2)
    lambda_e = n_dot_l * np.sqrt(n_dot_e * n_dot_e * (1.0 - a2) + a2)
    return 0.5 / (lambda_l + lambda_e)


def ggx_radiance(N, L, E, f0, roughness):
    """GGX specular per unit irradiance, D V F N·L (Walter 2007 Eq 20, Heitz 2014 G2). N, L, E unit (n, 3);
    f0 (3,) or (n, 3); roughness scalar or (n,). -> (n, 3)"""
    nl = dot(N, L)
    ne = np.maximum(dot(N, E), EPS)
    h = half_vector(N, L, E)
    c = np.cross(N, h)
    a = ggx_alpha(roughness)
    nl_pos = np.maximum(nl, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        lobe = ggx_d(dot(N, h), dot(c, c), a) * ggx_visibility(nl_pos, ne, a) * nl_pos
    lobe = np.where(nl > 0.0, lobe, 0.0)
    return lobe[..., None] * schlick(f0, dot(L, h))


def ggx_bp_power(roughness):
    """The Blinn-Phong power of the same lobe width, s = 2/a² − 2 (Walter 2007 section 5.2)."""
    a = ggx_alpha(roughness)
    return np.maximum(2.0 / (a * a) - 2.0, 0.0)


@functools.lru_cache(maxsize=2)
def ggx_table(n_mu: int = 32, n_r: int = 32, n_quad: int = 64) -> np.ndarray:
    """The GGX lobe integrated under constant radiance: float32 (n_r, n_mu, 2) of (A, B) with
    ∫ f_r N·L dL = F0 A + B (Schlick F0 + (1 − F0) Fc: A = ∫ D V (1 − Fc) N·L, B = ∫ D V Fc N·L, Fc = (1 − L·h)⁵).
    Row i: roughness i/(n_r−1); column j: N·E = max(j/(n_mu−1), EPS). Quadrature: GGX importance sampling of h
    (pdf D(h) n·h) on an n_quad² Gauss-Legendre grid, deterministic. Read-only, cached."""
    x, w = np.polynomial.legendre.leggauss(n_quad)
    u = 0.5 * (x + 1.0)
    wu = 0.5 * w
    u1, u2 = np.meshgrid(u, u, indexing="ij")
    weight = np.outer(wu, wu).ravel()
    out = np.zeros((n_r, n_mu, 2))
    mu = np.maximum(np.linspace(0.0, 1.0, n_mu), EPS)
    for i, r in enumerate(np.linspace(0.0, 1.0, n_r)):
        a = float(ggx_alpha(r))
        cos_h = np.sqrt((1.0 - u1) / (1.0 + (a * a - 1.0) * u1)).ravel()    # inverse CDF of D(h) n.h
        sin_h = np.sqrt(np.maximum(1.0 - cos_h * cos_h, 0.0))
        phi = (2.0 * np.pi * u2).ravel()
        h = np.stack([sin_h * np.cos(phi), sin_h * np.sin(phi), cos_h], -1)
        for j, m in enumerate(mu):
            e = np.array([np.sqrt(1.0 - m * m), 0.0, m])
            eh = h @ e
            l_z = 2.0 * eh * cos_h - m                                       # N.L of L = reflect(-E, h)
            ok = (l_z > 0.0) & (eh > 0.0)
            # f_r N.L / pdf_L with pdf_L = D n.h / (4 E.h): V N.L 4 E.h / n.h
            est = np.where(ok, ggx_visibility(np.maximum(l_z, 0.0), m, a) * np.maximum(l_z, 0.0) * 4.0 * eh
                           / cos_h, 0.0)
            fc = (1.0 - np.clip(eh, 0.0, 1.0)) ** 5
            out[i, j] = (np.sum(weight * est * (1.0 - fc)), np.sum(weight * est * fc))
    table = out.astype(np.float32)
    table.setflags(write=False)
    return table


def ggx_brdf(NE, roughness, tab: np.ndarray | None = None) -> np.ndarray:
    """Bilinear lookup of (A, B) in `ggx_table()` between texel centres, as the GLSL ggx_brdf. -> (..., 2)"""
    return table_lookup(ggx_table() if tab is None else tab, NE, roughness)


def ggx_ambient(NE, roughness, f0) -> np.ndarray:
    """The GGX lobe under constant radiance, F0 A + B (split-sum pre-integration, Karis 2013), N·E ≥ EPS.
    -> (n, 3)"""
    ab = ggx_brdf(np.maximum(NE, EPS), roughness)
    return np.asarray(f0, dtype=np.float64) * ab[..., 0:1] + ab[..., 1:2]


# -- the lobe's image-based-lighting operations (GLSL names; lookdev/registry/models.py `ggx`) ---------------------------
def _col(x) -> np.ndarray:
    return np.atleast_1d(np.asarray(x, np.float64))


def ggx_prefilter_power(NE, roughness):
    """The chain's Phong power the lobe reads (ggx_bp_power)."""
    return np.broadcast_to(ggx_bp_power(_col(roughness)), _col(NE).shape) * 1.0


def _lookup(table, NE, roughness):
    NE, r = np.broadcast_arrays(_col(NE), _col(roughness))
    return table_lookup(table, NE, r)


def ggx_tap_a(NE, roughness):
    """The tapped split sum's (delta_1..3, q) of the A term (lookdev/shading/lobe_taps.py), (n, 4)."""
    from .lobe_taps import ggx_taps
    return _lookup(ggx_taps()[0], NE, roughness)


def ggx_tap_b(NE, roughness):
    """The same of the B term, (n, 4)."""
    from .lobe_taps import ggx_taps
    return _lookup(ggx_taps()[1], NE, roughness)


def ggx_fit(NE, roughness):
    """The fitted split sum's (delta_A, q_A, delta_B, q_B) (lookdev/shading/lobe_fit.py), (n, 4)."""
    from .lobe_fit import ggx_fit_table
    return _lookup(ggx_fit_table(), NE, roughness)


def ggx_sample_h(u, roughness):
    """cos of the half vector: cos² = (1 − u)/(1 + (a² − 1) u) (Walter et al. 2007 Eq 35)."""
    u, r = np.broadcast_arrays(_col(u), _col(roughness))
    a = ggx_alpha(r)
    return np.sqrt((1.0 - u) / (1.0 + (a * a - 1.0) * u))


def ggx_pdf_h(cos_h, sin2_h, roughness):
    """p_h = D(h) n·h."""
    return ggx_d(_col(cos_h), _col(sin2_h), ggx_alpha(_col(roughness))) * _col(cos_h)


def ggx_sample_weight(nl, ne, eh, cos_h, roughness):
    """f N·L / p_L without Fresnel, up to a constant: V N·L E·h / n·h."""
    nl, ne, eh, c = (_col(v) for v in (nl, ne, eh, cos_h))
    return ggx_visibility(nl, ne, ggx_alpha(_col(roughness))) * nl * eh / np.maximum(c, 1e-30)
