"""Diffuse models (Gotanda 2012 §3-4 and the anchors of §5): float64 numpy twins of `shaders/material/diffuse.glsl`.

The directional albedos (Eq 26) are in `albedo.py`, the SH lighting of these models (Eq 28-29, `diffuse_ibl`) in
`diffuse_ibl.py`; this module holds the models, their coefficients and `diffuse_radiance`.

Every model returns the outgoing radiance per unit irradiance of a directional light, `Lr = f_r · N·L` (E0 = 1),
as RGB rows (n, 3). Equation numbers refer to the project's reference, equations.md (the project's math reference, shared/docs/)
("EQ.md" below), whose numbering follows the Gotanda 2012 course notes; "ON 1994" is Oren & Nayar 1994.

Robustness (EQ.md §7), identical in GLSL:
  * N, L, E are normalised (a zero vector stays zero instead of producing NaN);
  * N·L ≤ 0 contributes 0;
  * a back-facing or grazing eye (N·E < EPS) is bent onto the horizon, `E ← normalize(E + (EPS − N·E)·N)`, so
    N·E ≥ EPS while E·L − (N·E)(N·L) keeps the meaning cos Δφ · sin θi · sin θr (Eq 18);
  * `min(1, N·L/N·E)` is computed as `N·L / max(N·L, N·E, EPS)`; Eq 24 and Eq 25 are clamped at 0.

Reciprocity f_r(L, E) = f_r(E, L) holds for every model here (Lambert, full ON, QON in all its forms, Eq 24,
Eq 25, FON, EON): all are symmetric in θi, θr and depend on Δφ through cos Δφ only. It holds exactly for
N·L, N·E ≥ EPS; the horizon bend of a back-facing eye is the one deliberate exception.

Roughness (EQ.md Eq 21, open doubt 5): with roughness from shininess, QON / Eq 24 / Eq 25 use their printed
shininess forms (Eq 23, 24, 25) and every other model uses σ = sqrt(2/s), with s floored at SHININESS_MIN.
FON and EON take Fujii's roughness r = clamp(σ, 0, 1), the parameter EON's reference code calls roughness.

Full ON (ON 1994 Eq 27, Mitsuba's form): the single-scatter bracket is clamped at 0 (it goes negative for rough
surfaces when both directions graze in opposite azimuths, e.g. σ = 1.37 at θ ≈ 81°); the clamp raises the
directional albedo by ≤ 3e-4 at σ = 1 and ≤ 4.5e-3 at σ = 10, towards grazing view.

SH image-based lighting (Eq 26–29, `diffuse_ibl`), open doubts 6 and 7:
  * "DC" is the L00 band; Eq 28 uses f = E(1), g = E(0⁺) − E(1) of each variant's exact albedo (endpoint-exact);
    EQ28_MAX_ERROR lists the resulting max error per variant.
  * SH_DIFFUSE_EXACT (the stand-in for the lost Eq 27 fit) scales L00 by the exact Eq 26 albedo: the §4 closed
    forms for QON / Eq 25, C1' for Eq 24 (its printed, unclamped form; the clamp's extra grazing energy, +0.056 at
    σ = 1, is not represented), the §5 forms for FON / EON, and for the full model C1 + σ²/(σ²+0.09)·K_fit(μ)
    + ρ·0.17σ²/(σ²+0.13), with K derived here (φ integral analytic) and fitted to 2e-5 (`on_full_k`).
  * Eq 29: S = 1 − 0.3σ(1 + N·E) (the bilinear reading through the stated corners), σ clamped to [0, 1];
    EQ28_29_HALF uses (1 + S)/2. σ in shininess mode is sqrt(2/s).
  * N·E is clamped to [0, 1] and the scaled irradiance to ≥ 0 before (ρ/π).
  The GLSL scale functions take sin θr as well as N·E (|N × E| in fp32; numpy derives it from N·E in float64).
"""

from __future__ import annotations

import numpy as np

from ..registry import constants
from ..registry.config import ShaderConfig, twin_call
from ..registry.models import DIFFUSE

INV_PI = 1.0 / np.pi
EPS = constants.EPS  # EQ.md §7: N·E floor and denominator guard (the fp32 value; numpy uses it too so both agree)
SHININESS_MIN = 1.0e-6  # Eq 21 guard: s = 0 maps to σ = sqrt(2e6), where every σ²/(σ²+k) is 1 to 1e-7
C1_FON = 0.5 - 2.0 / (3.0 * np.pi)  # Fujii / EON constant1_FON = G_F(0)/π
C2_FON = 2.0 / 3.0 - 28.0 / (15.0 * np.pi)  # EON constant2_FON (cosine-weighted mean of G_F/π)

# Full-ON single-scatter albedo E1 = C1 + σ²/(σ²+0.09)·K(N·E) (see `on_full_k`). K is fitted as
# K ≈ t²(k2 + t(k3 + t(k4 + t k5))) + kl·μ ln μ,  t = arccos(μ)/(π/2); the μ ln μ term is K's log singularity at
# grazing view. Minimax (Lawson) fit to a 2×512-node Gauss-Legendre K on 3001 angles; max error 1.93e-5.
ON_FULL_K_FIT = (0.23015964, 0.00988233, 0.11347206, -0.17629855, 0.18094596)  # k2, k3, k4, k5, kl
ON_FULL_K0 = 0.17719655636374  # K(0), exact to 1e-13; the Eq 28 endpoint for the full model
ON_FULL_K_FIT_ERROR = 2.0e-5  # documented bound of |K_fit − K| over μ ∈ [0, 1]
# Max |Eq 28 − Eq 26| per unit ρ over N·E ∈ [0, 1], σ ∈ [0, 10], ρ ∈ [0, 1] (either roughness form), measured
# against the closed forms (the K fit for the full model): each model declares it (lookdev/registry/models.py, bounds).
EQ28_MAX_ERROR = {v.name: v.bounds["eq28"] for v in DIFFUSE.values if "eq28" in v.bounds}

Array = np.ndarray


# -- shared geometry --------------------------------------------------------------------------------------------
def _normalize(v) -> Array:
    v = np.atleast_2d(np.asarray(v, dtype=np.float64))
    length = np.sqrt(np.sum(v * v, axis=-1, keepdims=True))
    return v / np.maximum(length, 1.0e-30)


def _dot(a: Array, b: Array) -> Array:
    return np.sum(a * b, axis=-1)


def _frame(N, L, E) -> tuple[Array, Array, Array]:
    """EQ.md §7 input rules: returns (max(N·L, 0), N·E ≥ EPS, s_q = E·L − (N·E)(N·L)) for each row (Eq 18)."""
    N, L, E = np.broadcast_arrays(_normalize(N), _normalize(L), _normalize(E))
    bend = np.maximum(EPS - _dot(N, E), 0.0)
    E = _normalize(E + bend[:, None] * N)
    nl = _dot(N, L)
    ne = _dot(N, E)
    return np.maximum(nl, 0.0), ne, _dot(E, L) - ne * nl


def _rgb(rho, n: int) -> Array:
    return np.broadcast_to(np.asarray(rho, dtype=np.float64), (n, 3))


def _rows(x, n: int) -> Array:
    return np.broadcast_to(np.asarray(x, dtype=np.float64), (n,))


def _radiance(rho: Array, x: Array) -> Array:
    """(ρ/π)·x with x the bracket already multiplied by N·L; every model ends here, so σ = 0 is bit-exact Lambert."""
    return rho * (INV_PI * x)[:, None]


# -- roughness and coefficients ----------------------------------------------------------------------------------
def sigma_from_shininess(shininess) -> Array:
    """Eq 21 (EQ.md §3, DERIVED): σ² = 2/s, with s floored at SHININESS_MIN (s = 0 is the roughest surface)."""
    return np.sqrt(2.0 / np.maximum(np.asarray(shininess, dtype=np.float64), SHININESS_MIN))


def qon_coefficients(sigma) -> tuple[Array, Array]:
    """Eq 10 (ON 1994 Eq 30): A = 1 − 0.5σ²/(σ²+0.33), B = 0.45σ²/(σ²+0.09)."""
    s2 = np.square(np.asarray(sigma, dtype=np.float64))
    return 1.0 - 0.5 * s2 / (s2 + 0.33), 0.45 * s2 / (s2 + 0.09)


def qon_coefficients_shininess(shininess) -> tuple[Array, Array]:
    """Eq 23 (rend2 USE_OREN_NAYAR): A = 1 − 1/(2 + 0.33 s), B = 1/(2.22222 + 0.1 s)."""
    s = np.asarray(shininess, dtype=np.float64)
    return 1.0 - 1.0 / (2.0 + 0.33 * s), 1.0 / (2.22222 + 0.1 * s)


def eq25_coefficients(sigma) -> tuple[Array, Array]:
    """Eq 24/25 σ form (EQ.md §3, DERIVED): C1' = 1 − 0.5σ²/(σ²+0.65), C2 = 0.45σ²/(σ²+0.09)."""
    s2 = np.square(np.asarray(sigma, dtype=np.float64))
    return 1.0 - 0.5 * s2 / (s2 + 0.65), 0.45 * s2 / (s2 + 0.09)


def eq25_coefficients_shininess(shininess) -> tuple[Array, Array]:
    """Eq 24/25 as printed (rend2 USE_TRIACE_OREN_NAYAR): C1' = 1 − 1/(2 + 0.65 s), C2 = 1/(2.22222 + 0.1 s)."""
    s = np.asarray(shininess, dtype=np.float64)
    return 1.0 - 1.0 / (2.0 + 0.65 * s), 1.0 / (2.22222 + 0.1 * s)


def fon_coefficients(r) -> tuple[Array, Array]:
    """FON (Fujii; EQ.md §5): A_F = 1/(1 + c1 r), B_F = r·A_F, with r clamped to [0, 1]."""
    r = np.clip(np.asarray(r, dtype=np.float64), 0.0, 1.0)
    a = 1.0 / (1.0 + C1_FON * r)
    return a, r * a


# -- models ------------------------------------------------------------------------------------------------------
def lambert(N, L, E, rho) -> Array:
    """Lambert (EQ.md §1, Eq 8 integrand): Lr = (ρ/π) N·L."""
    nl, _, _ = _frame(N, L, E)
    return _radiance(_rgb(rho, len(nl)), nl)


def on_full(N, L, E, rho, sigma) -> Array:
    """Full Oren–Nayar, ON 1994 Eq 27 with C1, C2, C3 plus the inter-reflection term L2 ∝ ρ² (EQ.md §3;
    Mitsuba roughdiffuse.cpp, useFastApprox = false). cos Δφ = 0 when sin θi or sin θr < EPS (§7);
    tan((α+β)/2) = (sin α + sin β)/(cos α + cos β), denominators floored at EPS."""
    nl, ne, sq = _frame(N, L, E)
    n = len(nl)
    s2 = np.square(_rows(sigma, n))
    sin_i = np.sqrt(np.maximum(1.0 - nl * nl, 0.0))
    sin_r = np.sqrt(np.maximum(1.0 - ne * ne, 0.0))
    defined = (sin_i > EPS) & (sin_r > EPS)
    cos_dphi = np.where(defined, sq / np.where(defined, sin_i * sin_r, 1.0), 0.0).clip(-1.0, 1.0)
    theta_i, theta_r = np.arccos(np.clip(nl, -1.0, 1.0)), np.arccos(np.clip(ne, -1.0, 1.0))
    alpha, beta = np.maximum(theta_i, theta_r), np.minimum(theta_i, theta_r)
    light_higher = nl > ne
    sin_a, sin_b = np.where(light_higher, sin_r, sin_i), np.where(light_higher, sin_i, sin_r)
    cos_a, cos_b = np.minimum(nl, ne), np.maximum(nl, ne)
    tan_b = sin_b / np.maximum(cos_b, EPS)
    tan_half = (sin_a + sin_b) / np.maximum(cos_a + cos_b, EPS)
    t09 = s2 / (s2 + 0.09)
    b2 = 2.0 * beta / np.pi
    ab = 4.0 * alpha * beta / (np.pi * np.pi)
    c1 = 1.0 - 0.5 * s2 / (s2 + 0.33)
    c2 = 0.45 * t09 * np.where(cos_dphi >= 0.0, sin_a, sin_a - b2 * b2 * b2)
    c3 = 0.125 * t09 * ab * ab
    single = nl * np.maximum(c1 + cos_dphi * c2 * tan_b + (1.0 - np.abs(cos_dphi)) * c3 * tan_half, 0.0)
    inter = nl * (0.17 * s2 / (s2 + 0.13) * (1.0 - cos_dphi * b2 * b2))
    rho = _rgb(rho, n)
    return _radiance(rho, single) + _radiance(rho * rho, inter)


def _qon(nl, ne, sq, rho, a, b) -> Array:
    """Eq 20 bracket: (N·L)·A + B·max(0, s_q)·min(1, N·L/N·E)."""
    t = nl / np.maximum(np.maximum(nl, ne), EPS)
    return _radiance(_rgb(rho, len(nl)), a * nl + b * np.maximum(sq, 0.0) * t)


def on_qualitative(N, L, E, rho, sigma) -> Array:
    """Qualitative Oren–Nayar, Eq 10 (ON 1994 Eq 30) in its shader form Eq 20 (Gotanda 2012; exact identity)."""
    nl, ne, sq = _frame(N, L, E)
    a, b = qon_coefficients(_rows(sigma, len(nl)))
    return _qon(nl, ne, sq, rho, a, b)


def on_qualitative_shininess(N, L, E, rho, shininess) -> Array:
    """Eq 23 (Gotanda 2012; rend2 USE_OREN_NAYAR): Eq 20 with σ² = 2/s folded into the constants."""
    nl, ne, sq = _frame(N, L, E)
    a, b = qon_coefficients_shininess(_rows(shininess, len(nl)))
    return _qon(nl, ne, sq, rho, a, b)


def _eq24(nl, ne, sq, rho, c1, c2, clamp: bool) -> Array:
    """Eq 24 bracket: C1'(N·L) + C2·s_q·min(1, N·L/N·E), clamped at 0 (§7: it can go negative)."""
    x = c1 * nl + c2 * sq * (nl / np.maximum(np.maximum(nl, ne), EPS))
    return _radiance(_rgb(rho, len(nl)), np.maximum(x, 0.0) if clamp else x)


def on_eq24(N, L, E, rho, sigma, clamp: bool = True) -> Array:
    """Eq 24 (Gotanda 2012, σ form): the first max removed, 0.33 → 0.65. `clamp=False` gives the printed,
    unclamped formula (whose directional albedo is exactly C1', EQ.md §4)."""
    nl, ne, sq = _frame(N, L, E)
    c1, c2 = eq25_coefficients(_rows(sigma, len(nl)))
    return _eq24(nl, ne, sq, rho, c1, c2, clamp)


def on_eq24_shininess(N, L, E, rho, shininess, clamp: bool = True) -> Array:
    """Eq 24 as printed (Gotanda 2012): C1' = 1 − 1/(2 + 0.65 s), C2 = 1/(2.22222 + 0.1 s), clamped at 0."""
    nl, ne, sq = _frame(N, L, E)
    c1, c2 = eq25_coefficients_shininess(_rows(shininess, len(nl)))
    return _eq24(nl, ne, sq, rho, c1, c2, clamp)


def _eq25(nl, ne, sq, rho, c1, c2) -> Array:
    """Eq 25 bracket: C1'(N·L) + C2·s_q·T, T = min(1, N·L/N·E) if s_q ≥ 0 else N·L; clamped at 0 for safety."""
    t = np.where(sq >= 0.0, nl / np.maximum(np.maximum(nl, ne), EPS), nl)
    return _radiance(_rgb(rho, len(nl)), np.maximum(c1 * nl + c2 * sq * t, 0.0))


def on_eq25(N, L, E, rho, sigma) -> Array:
    """Eq 25 (Gotanda 2012, σ form, EQ.md §3): the sign switch of ON 1994 Eq 27's C2 applied to Eq 24."""
    nl, ne, sq = _frame(N, L, E)
    c1, c2 = eq25_coefficients(_rows(sigma, len(nl)))
    return _eq25(nl, ne, sq, rho, c1, c2)


def on_eq25_shininess(N, L, E, rho, shininess) -> Array:
    """Eq 25 as printed (Gotanda 2012; rend2 USE_TRIACE_OREN_NAYAR, L-Spiro LSDOrenNayar)."""
    nl, ne, sq = _frame(N, L, E)
    c1, c2 = eq25_coefficients_shininess(_rows(shininess, len(nl)))
    return _eq25(nl, ne, sq, rho, c1, c2)


def _fon_bracket(nl, ne, sq, a, b) -> Array:
    """FON (EQ.md §5): (N·L)·A_F·(1 + r·s_q/t) = (N·L)(A_F + B_F s_q/t), t = max(N·L, N·E) if s_q > 0 else 1."""
    t = np.where(sq > 0.0, np.maximum(np.maximum(nl, ne), EPS), 1.0)
    return nl * (a + b * sq / t)


def fon(N, L, E, rho, r) -> Array:
    """FON, Fujii's improved Oren–Nayar (EQ.md §5; portsmouth/EON-diffuse main.glsl), r clamped to [0, 1]."""
    nl, ne, sq = _frame(N, L, E)
    a, b = fon_coefficients(_rows(r, len(nl)))
    return _radiance(_rgb(rho, len(nl)), _fon_bracket(nl, ne, sq, a, b))


def eon(N, L, E, rho, r) -> Array:
    """EON (Portsmouth, Kutz, Hill 2025; EQ.md §5): FON plus the multiple-scattering lobe
    f_ms = (ρ_ms/π)(1 − E_F(μo))(1 − E_F(μi))/(1 − E_F,avg). Written with the exact identities
    1 − E_F(μ) = B_F(c1 − G_F(μ)/π) and 1 − E_F,avg = B_F(c1 − c2), so B_F cancels once and no ε guard is
    needed (r = 0 gives f_ms = 0 exactly)."""
    nl, ne, sq = _frame(N, L, E)
    n = len(nl)
    a, b = fon_coefficients(_rows(r, n))
    rho = _rgb(rho, n)
    lobe = b * (C1_FON - _g_fujii(nl) * INV_PI) * (C1_FON - _g_fujii(ne) * INV_PI) / (C1_FON - C2_FON)
    return _radiance(rho, _fon_bracket(nl, ne, sq, a, b)) + _radiance(_eon_rho_ms(rho, a, b), nl * lobe)


def _eon_rho_ms(rho: Array, a, b) -> Array:
    """EON: ρ_ms = ρ²·E_avg/(1 − ρ(1 − E_avg)), E_avg = A_F(1 + c2 r) (EQ.md §5)."""
    e_avg = np.asarray(a + C2_FON * b)[..., None]
    return rho * rho * e_avg / (1.0 - rho * (1.0 - e_avg))


# -- numpy-only reference forms of the qualitative model (used to verify Eq 20) ----------------------------------
def _front_unit(N, L, E):
    N, L, E = np.broadcast_arrays(_normalize(N), _normalize(L), _normalize(E))
    return N, L, E, _dot(N, L), _dot(N, E)


def on_eq10(N, L, E, rho, sigma) -> Array:
    """Eq 10 (ON 1994 Eq 30) in angles: φ from atan2 in a tangent frame. Front-facing unit inputs only."""
    N, L, E, nl, ne = _front_unit(N, L, E)
    helper = np.where(np.abs(N[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t = _normalize(np.cross(N, helper))
    bt = np.cross(N, t)
    dphi = np.arctan2(_dot(E, bt), _dot(E, t)) - np.arctan2(_dot(L, bt), _dot(L, t))
    ti, tr = np.arccos(np.clip(nl, -1, 1)), np.arccos(np.clip(ne, -1, 1))
    a, b = qon_coefficients(_rows(sigma, len(nl)))
    x = nl * (a + b * np.maximum(0.0, np.cos(dphi)) * np.sin(np.maximum(ti, tr)) * np.tan(np.minimum(ti, tr)))
    return _radiance(_rgb(rho, len(nl)), x)


def on_eq11(N, L, E, rho, sigma) -> Array:
    """Eq 11 (EQ.md §3): Eq 10 in dot products, cos Δφ by the tangent projections of Eq 16."""
    N, L, E, nl, ne = _front_unit(N, L, E)
    et, lt = E - ne[:, None] * N, L - nl[:, None] * N
    cos_dphi = _dot(et, lt) / (np.linalg.norm(et, axis=-1) * np.linalg.norm(lt, axis=-1))
    hi, lo = np.maximum(nl, ne), np.minimum(nl, ne)
    root = np.sqrt((1.0 - hi * hi) * (1.0 - lo * lo))
    a, b = qon_coefficients(_rows(sigma, len(nl)))
    return _radiance(_rgb(rho, len(nl)), nl * (a + b * np.maximum(0.0, cos_dphi) * root / hi))


# -- the geometric terms of the albedo closed forms (EQ.md section 4), shared with EON ------------------------
def _g_plus(mu) -> Array:
    """EQ.md §4 (DERIVED): G₊(μ) = S(θr − μS) + (2/3)(S/μ)(1 − S³), in the stable form S·μ(1+S+S²)/(1+S)."""
    mu = np.clip(np.asarray(mu, dtype=np.float64), 0.0, 1.0)
    s = np.sqrt(np.maximum(1.0 - mu * mu, 0.0))
    return s * (np.arccos(mu) - mu * s) + (2.0 / 3.0) * s * mu * (1.0 + s + s * s) / (1.0 + s)


def _g_fujii(mu) -> Array:
    """EQ.md §4/§5: G_F(μ) = G₊(μ) − (2/3)S, Fujii's G."""
    mu = np.clip(np.asarray(mu, dtype=np.float64), 0.0, 1.0)
    return _g_plus(mu) - (2.0 / 3.0) * np.sqrt(np.maximum(1.0 - mu * mu, 0.0))


# -- GLSL names of the shared helpers (the registry's call templates use one name in both languages) -----------
diffuse_sigma_from_shininess = sigma_from_shininess
on_qon_coefficients = qon_coefficients
on_qon_coefficients_shininess = qon_coefficients_shininess
on_eq25_coefficients = eq25_coefficients
on_eq25_coefficients_shininess = eq25_coefficients_shininess


# -- dispatch --------------------------------------------------------------------------------------------------
def effective_sigma(cfg: ShaderConfig, sigma, shininess) -> Array:
    """σ the configuration uses (its roughness_source's `sigma` operation): Eq 21 from the shininess when
    ROUGHNESS_FROM_SHININESS, else σ itself."""
    return np.asarray(twin_call(cfg, "roughness_source", "sigma", sigma=sigma, shininess=shininess), np.float64)


def diffuse_radiance(cfg: ShaderConfig, N, L, E, rho, sigma, shininess) -> Array:
    """The configuration's diffuse model (its `radiance` operation, lookdev/registry/models.py): Lr = f_r·N·L per unit
    irradiance, (n, 3)."""
    return twin_call(cfg, "diffuse", "radiance", N=N, L=L, E=E, rho=rho, sigma=sigma, shininess=shininess)
