"""SH image-based lighting of the diffuse models (Eq 26-29): the directional albedo a configuration uses, the
Eq 28 DC scale, the Eq 29 linear-band scale, and `diffuse_ibl`, the numpy twin of diffuse_ibl() in
shaders/material/diffuse.glsl. The choices made for the open doubts are listed in lookdev/shading/diffuse.py.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..config import ShaderConfig
from .albedo import on_full_k_fit
from .diffuse import (
    C1_FON, C2_FON, INV_PI, ON_FULL_K0, Array, _coefficients, _dot, _g_fujii, _g_plus, _normalize, _rgb, _rows,
    effective_sigma,
)


def directional_albedo(cfg: ShaderConfig, mu, rho, sigma, shininess) -> Array:
    """Eq 26 per unit ρ (the SH_DIFFUSE_EXACT DC scale), (n, 3): closed forms of §4/§5; the K fit for the full
    model; printed (unclamped) Eq 24. mu, sigma, shininess: (n,) or scalars; rho: (3,) or (n, 3)."""
    mu = np.clip(np.atleast_1d(np.asarray(mu, dtype=np.float64)), 0.0, 1.0)
    rho = _rgb(rho, len(mu))
    d = cfg.diffuse
    if d == "lambert":
        return np.ones_like(rho)
    if d == "on_full":
        s2 = np.square(_rows(effective_sigma(cfg, sigma, shininess), len(mu)))
        single = 1.0 - 0.5 * s2 / (s2 + 0.33) + s2 / (s2 + 0.09) * on_full_k_fit(mu)
        return single[:, None] + rho * (0.17 * s2 / (s2 + 0.13))[:, None]
    a, b = (np.broadcast_to(c, mu.shape) for c in _coefficients(cfg, sigma, shininess))
    if d == "on_qualitative":
        e = a + b * INV_PI * _g_plus(mu)
    elif d == "on_eq24":
        e = a * 1.0
    else:
        e = a + b * INV_PI * _g_fujii(mu)
    if d == "eon":
        m = _eon_ms_ratio(rho, a, b)
        return m + (1.0 - m) * e[:, None]
    return np.repeat(e[:, None], 3, axis=1)


def _eon_ms_ratio(rho: Array, a, b) -> Array:
    """EON ρ_ms/ρ = ρ·E_avg/(1 − ρ(1 − E_avg)), finite at ρ = 0."""
    e_avg = np.asarray(a + C2_FON * b)[..., None]
    return rho * e_avg / (1.0 - rho * (1.0 - e_avg))


def eq28_coefficients(cfg: ShaderConfig, rho, sigma, shininess, n: int = 1) -> tuple[Array, Array]:
    """Eq 28 (SOURCED-PARTIAL; f, g DERIVED): endpoint-exact f = E(1), g = E(0⁺) − E(1) of the variant's Eq 26,
    per unit ρ, each (n, 3). QON: A, B/2; Eq 25: C1', C2(1/2 − 2/(3π)); Eq 24: C1', 0; FON: A_F, B_F·c1;
    EON: m + (1−m)A_F, (1−m)B_F·c1 with m = ρ_ms/ρ; full ON: C1 + ρ·0.17σ²/(σ²+0.13), σ²/(σ²+0.09)·K(0)."""
    rho = _rgb(rho, n)
    d = cfg.diffuse
    if d == "lambert":
        return np.ones_like(rho), np.zeros_like(rho)
    if d == "on_full":
        s2 = np.square(_rows(effective_sigma(cfg, sigma, shininess), n))
        f = (1.0 - 0.5 * s2 / (s2 + 0.33))[:, None] + rho * (0.17 * s2 / (s2 + 0.13))[:, None]
        return f, np.repeat((s2 / (s2 + 0.09) * ON_FULL_K0)[:, None], 3, axis=1)
    a, b = (_rows(c, n) for c in _coefficients(cfg, sigma, shininess))
    # E(0⁺) − E(1): B/2 (G₊(0) = π/2), 0 (Eq 24), or the G_F(0)/π = 1/2 − 2/(3π) = c1 share of C2 or B_F
    g = {"on_qualitative": 0.5 * b, "on_eq24": 0.0 * b}.get(d, C1_FON * b)
    f, g = np.repeat(a[:, None], 3, axis=1), np.repeat(g[:, None], 3, axis=1)
    if d == "eon":
        m = _eon_ms_ratio(rho, a, b)
        return m + (1.0 - m) * f, (1.0 - m) * g
    return f, g


def eq29_scale(sigma, x, half: bool = False) -> Array:
    """Eq 29 (SOURCED-PARTIAL; S DERIVED, EQ.md §4): S = 1 − 0.3σ(1 + x), σ clamped to [0, 1], x = N·E to [0, 1];
    `half` gives the half-strength S_half = (1 + S)/2 of the Figure 10 caption."""
    sigma = np.clip(np.asarray(sigma, dtype=np.float64), 0.0, 1.0)
    s = 1.0 - 0.3 * sigma * (1.0 + np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0))
    return 0.5 * (1.0 + s) if half else s


def sh_dc_scale(cfg: ShaderConfig, x, rho, sigma, shininess) -> Array:
    """Multiplier of the SH DC (L00) irradiance band by SH_DIFFUSE_MODE, (n, 3); x = N·E (clamped to [0, 1])."""
    x = np.clip(np.atleast_1d(np.asarray(x, dtype=np.float64)), 0.0, 1.0)
    if cfg.diffuse == "lambert" or cfg.sh_diffuse == "none":
        return np.ones((len(x), 3))
    if cfg.sh_diffuse == "exact":
        return directional_albedo(cfg, x, rho, sigma, shininess)
    f, g = eq28_coefficients(cfg, rho, sigma, shininess, len(x))
    return f + g * (1.0 - x)[:, None]


def sh_linear_scale(cfg: ShaderConfig, x, sigma, shininess) -> Array:
    """Multiplier of the SH linear (l = 1) band: Eq 29's S in EQ28_29 / EQ28_29_HALF, else 1; (n,)."""
    x = np.atleast_1d(np.asarray(x, dtype=np.float64))
    if cfg.diffuse == "lambert" or cfg.sh_diffuse not in ("eq28_29", "eq28_29_half"):
        return np.ones(len(x))
    s = eq29_scale(_rows(effective_sigma(cfg, sigma, shininess), len(x)), x, cfg.sh_diffuse == "eq28_29_half")
    return np.broadcast_to(s, x.shape) * 1.0


def diffuse_ibl(cfg: ShaderConfig, N, E, rho, sigma, shininess,
                irradiance_bands: Callable[[Array], Array]) -> Array:
    """Diffuse SH image-based lighting (Gotanda 2012 §3, Eq 26–29): (ρ/π)·max(0, Σ_l w_l·E_l(N)), (n, 3).

    `irradiance_bands(N)` returns the Ramamoorthi–Hanrahan per-band irradiance Σ_m Â_l L_lm Y_lm(N), shape
    (bands, n, 3). Weights: w_0 = `sh_dc_scale` (Eq 28 or the exact Eq 26 albedo), w_1 = `sh_linear_scale`
    (Eq 29), w_l = 1 for l ≥ 2. "DC" is the L00 band only (the constant part of −c5·L20 is left as is)."""
    N, E = np.broadcast_arrays(_normalize(N), _normalize(E))
    n = len(N)
    x = np.clip(_dot(N, E), 0.0, 1.0)
    bands = np.asarray(irradiance_bands(N), dtype=np.float64)
    weights = np.ones((len(bands), n, 3))
    weights[0] = sh_dc_scale(cfg, x, _rgb(rho, n), sigma, shininess)
    if len(bands) > 1:
        weights[1] = sh_linear_scale(cfg, x, sigma, shininess)[:, None]
    irradiance = np.maximum(np.sum(weights * bands, axis=0), 0.0)
    return _rgb(rho, n) * (INV_PI * irradiance)
