"""The Beckmann microfacet lobe (Walter et al. 2007, "Microfacet Models for Refraction through Rough Surfaces"):
Eq 25's distribution, Smith's separable G = G1(L) G1(E) (Eq 23) with Eq 27's rational G1, Schlick's Fresnel and
Eq 20's BRDF, alpha = roughness² (as GGX): the float64 numpy twin of shaders/material/beckmann.glsl (same names,
same clamps), its image-based-lighting operations (lookdev/registry/models.py `beckmann`) and its pre-integrated tables.

    D(m) = exp(−tan²θm / α²) / (π α² cos⁴θm),    G1 = (3.535 b + 2.181 b²)/(1 + 2.276 b + 2.577 b²) for b < 1.6
                                                      else 1,  b = 1/(α tan θ),
    f N·L = F D G / (4 N·E).

Image-based lighting: the chain at the Blinn-Phong power of the same distribution, s = 2/α² − 2 (Walter 2007
section 5.2: the Phong-Beckmann correspondence), half vectors sampled by tan²θm = −α² ln(1 − u) (Eq 28) with
p_h = D(m) n·m, and the tables of the other lobes built the same way: (A, B) under constant radiance
(`beckmann_table`), the tapped split sum's (`beckmann_taps`, lookdev/shading/lobe_taps.py's quadrature) and the
fitted split sum's (`beckmann_fit_table`, lookdev/shading/lobe_fit.py's moments).
"""

from __future__ import annotations

import functools

import numpy as np

from .ambient_brdf import table_lookup
from .ggx import ALPHA_MIN
from .specular import EPS, dot, half_vector, schlick


def _col(x) -> np.ndarray:
    return np.atleast_1d(np.asarray(x, np.float64))


def beckmann_alpha(roughness):
    """alpha = max(roughness², ALPHA_MIN)."""
    r = np.asarray(roughness, dtype=np.float64)
    return np.maximum(r * r, ALPHA_MIN)


def beckmann_d(n_dot_h, sin2_h, a):
    """Walter 2007 Eq 25: exp(−tan²/a²)/(π a² cos⁴), tan² = sin²/cos²; 0 for n·h ≤ 0."""
    c = np.asarray(n_dot_h, np.float64)
    a2 = np.asarray(a, np.float64) ** 2
    c2 = np.where(c > 0.0, c * c, 1.0)
    with np.errstate(under="ignore"):
        d = np.exp(-np.asarray(sin2_h, np.float64) / (c2 * a2)) / (np.pi * a2 * c2 * c2)
    return np.where(c > 0.0, d, 0.0)


def beckmann_g1(cos_v, a):
    """Walter 2007 Eq 27 (Smith G1, rational approximation), b = 1/(a tan θ); 0 for cos ≤ 0, 1 for b ≥ 1.6."""
    c = np.asarray(cos_v, np.float64)
    a = np.asarray(a, np.float64)
    s = np.sqrt(np.maximum(1.0 - c * c, 0.0))
    full = c >= 1.6 * a * s
    b = c / np.where(full, 1.0, a * s)
    g = (3.535 * b + 2.181 * b * b) / (1.0 + 2.276 * b + 2.577 * b * b)
    return np.where(c <= 0.0, 0.0, np.where(full, 1.0, g))


def beckmann_radiance(N, L, E, f0, roughness):
    """Beckmann specular per unit irradiance, F D G / (4 N·E) (Walter 2007 Eq 20 times N·L). N, L, E unit (n, 3)."""
    nl = dot(N, L)
    ne = np.maximum(dot(N, E), EPS)
    h = half_vector(N, L, E)
    c = np.cross(N, h)
    a = beckmann_alpha(roughness)
    g = beckmann_g1(np.maximum(nl, 0.0), a) * beckmann_g1(ne, a)
    lobe = np.where(nl > 0.0, beckmann_d(dot(N, h), dot(c, c), a) * g / (4.0 * ne), 0.0)
    return lobe[..., None] * schlick(f0, dot(L, h))


def beckmann_bp_power(roughness):
    """The Blinn-Phong power of the same distribution, s = 2/a² − 2 (Walter 2007 section 5.2)."""
    a = beckmann_alpha(roughness)
    return np.maximum(2.0 / (a * a) - 2.0, 0.0)


def beckmann_prefilter_power(NE, roughness):
    """The chain's Phong power the lobe reads (beckmann_bp_power)."""
    return np.broadcast_to(beckmann_bp_power(_col(roughness)), _col(NE).shape) * 1.0


def _cos_h(r, u1):
    """Eq 28's inverse CDF: cos θm of tan²θm = −a² ln(1 − u)."""
    a = float(beckmann_alpha(r))
    return 1.0 / np.sqrt(1.0 - a * a * np.log(np.maximum(1.0 - u1, 1e-300)))


def _weight(r, mu):
    """f N·L / pdf_L of the nodes without Fresnel, 4 G E·h/(4 N·E n·h) (the tables' weight_fn)."""
    a = float(beckmann_alpha(r))
    return lambda nl, eh, c: beckmann_g1(nl, a) * beckmann_g1(mu, a) * eh / (mu * np.maximum(c, 1e-30))


@functools.lru_cache(maxsize=2)
def beckmann_table(n_mu: int = 32, n_r: int = 32, n_quad: int = 64) -> np.ndarray:
    """The lobe under constant radiance: float32 (n_r, n_mu, 2) of (A, B), ∫ f N·L dL = F0 A + B (Schlick F0 +
    (1 − F0) Fc). Row i roughness i/(n_r−1), column j N·E = max(j/(n_mu−1), EPS). Quadrature: Eq 28's sampling
    of h on an n_quad² Gauss-Legendre grid, deterministic. Read-only, cached."""
    from .lobe_fit import _grid, lobe_samples

    u1, phi, qw = _grid(n_quad)
    out = np.zeros((n_r, n_mu, 2))
    for i, r in enumerate(np.linspace(0.0, 1.0, n_r)):
        cos_h = _cos_h(r, u1)
        for j, mu in enumerate(np.maximum(np.linspace(0.0, 1.0, n_mu), EPS)):
            _, w, fc = lobe_samples(mu, cos_h, phi, _weight(r, mu), qw)
            out[i, j] = (np.sum(w * (1.0 - fc)), np.sum(w * fc))
    table = out.astype(np.float32)
    table.setflags(write=False)
    return table


@functools.lru_cache(maxsize=2)
def beckmann_taps() -> np.ndarray:
    """float32 (2, 32, 32, TAPS + 1): the tapped split sum's tables of the lobe (lookdev/shading/lobe_taps.py's
    quadrature), rows roughness = i/31. Read-only, cached."""
    from .lobe_taps import TAPS, _table

    return _table(np.linspace(0.0, 1.0, 32), _cos_h, _weight, 32, 96, TAPS)


def beckmann_taps_a() -> np.ndarray:
    return beckmann_taps()[0]


def beckmann_taps_b() -> np.ndarray:
    return beckmann_taps()[1]


@functools.lru_cache(maxsize=2)
def beckmann_fit_table(n_mu: int = 32, n_r: int = 32, n_quad: int = 96) -> np.ndarray:
    """float32 (n_r, n_mu, 4): the fitted split sum's (delta_A, q_A, delta_B, q_B) of the lobe (lookdev/shading/
    lobe_fit.py's moments). Read-only, cached."""
    from .lobe_fit import _grid, _moments

    u1, phi, qw = _grid(n_quad)
    out = np.zeros((n_r, n_mu, 4))
    for i, r in enumerate(np.linspace(0.0, 1.0, n_r)):
        cos_h = _cos_h(r, u1)
        for j, mu in enumerate(np.maximum(np.linspace(0.0, 1.0, n_mu), EPS)):
            out[i, j] = _moments(mu, cos_h, phi, _weight(r, mu), qw)
    table = out.astype(np.float32)
    table.setflags(write=False)
    return table


def _lookup(table, NE, roughness):
    NE, r = np.broadcast_arrays(_col(NE), _col(roughness))
    return table_lookup(table, NE, r)


def beckmann_brdf(NE, roughness):
    """Bilinear lookup of (A, B) in `beckmann_table()` (the GLSL beckmann_brdf), (n, 2)."""
    return _lookup(beckmann_table(), NE, roughness)


def beckmann_ambient(NE, roughness, f0):
    """The lobe under constant radiance, F0 A + B, N·E ≥ EPS, (n, 3)."""
    ab = beckmann_brdf(np.maximum(NE, EPS), roughness)
    return np.asarray(f0, np.float64) * ab[..., 0:1] + ab[..., 1:2]


def beckmann_tap_a(NE, roughness):
    return _lookup(beckmann_taps()[0], NE, roughness)


def beckmann_tap_b(NE, roughness):
    return _lookup(beckmann_taps()[1], NE, roughness)


def beckmann_fit(NE, roughness):
    return _lookup(beckmann_fit_table(), NE, roughness)


def beckmann_sample_h(u, roughness):
    """cos θm of tan²θm = −a² ln(1 − u) (Walter 2007 Eq 28)."""
    u, r = np.broadcast_arrays(_col(u), _col(roughness))
    a = beckmann_alpha(r)
    return 1.0 / np.sqrt(1.0 - a * a * np.log(np.maximum(1.0 - u, 1e-30)))


def beckmann_pdf_h(cos_h, sin2_h, roughness):
    """p_h = D(m) n·m."""
    return beckmann_d(_col(cos_h), _col(sin2_h), beckmann_alpha(_col(roughness))) * _col(cos_h)


def beckmann_sample_weight(nl, ne, eh, cos_h, roughness):
    """f N·L / p_L without Fresnel, up to the constant 4: G E·h / (4 N·E n·h)."""
    nl, ne, eh, c = (_col(v) for v in (nl, ne, eh, cos_h))
    a = beckmann_alpha(_col(roughness))
    return beckmann_g1(nl, a) * beckmann_g1(ne, a) * eh / (4.0 * ne * np.maximum(c, 1e-30))
