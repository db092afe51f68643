"""SH image-based lighting of the diffuse models (Eq 26-29): the directional albedo a configuration uses, the
Eq 28 DC scale, the Eq 29 linear-band scale, and `diffuse_ibl`, the numpy twin of diffuse_ibl() in
shaders/material/diffuse.glsl. The choices made for the open doubts are listed in lookdev/shading/diffuse.py.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..errors import LookdevError
from ..registry.config import ShaderConfig, twin_call
from .albedo import on_full_k_fit
from .bent_ibl import band2_correction, bent_normal
from .diffuse import C1_FON, C2_FON, INV_PI, ON_FULL_K0, Array, _dot, _g_fujii, _g_plus, _normalize, _rgb


# -- per-model IBL terms: the `albedo` and `eq28` operations of lookdev/registry/models.py (GLSL names and arguments;
# mu, x (n,); s = sin θr (n,), unused here: numpy derives it from μ in float64; rho (n, 3); ab a coefficient pair)
def _column(v, n: int) -> Array:
    return np.broadcast_to(np.asarray(v, dtype=np.float64), (n,))[:, None]


def unit_albedo(mu, rho) -> Array:
    """Lambert: Eq 26 albedo and Eq 28 scale are 1; also the neutral SH DC scale."""
    return np.ones((len(np.atleast_1d(mu)), 3))


def unit_scale(x) -> Array:
    """The neutral SH linear-band scale."""
    return np.ones(len(np.atleast_1d(x)))


def on_full_albedo(mu, rho, sigma) -> Array:
    """Full ON Eq 26 (K fit, EQ.md §4): C1 + σ²/(σ²+0.09)·K_fit(μ) + ρ·0.17σ²/(σ²+0.13)."""
    mu = np.clip(mu, 0.0, 1.0)
    s2 = np.square(_column(sigma, len(mu)))
    single = 1.0 - 0.5 * s2 / (s2 + 0.33) + s2 / (s2 + 0.09) * on_full_k_fit(mu)[:, None]
    return single + _rgb(rho, len(mu)) * (0.17 * s2 / (s2 + 0.13))


def on_full_eq28(x, rho, sigma) -> Array:
    """Full ON Eq 28 (DERIVED, endpoint-exact): f = C1 + ρ·0.17σ²/(σ²+0.13), g = σ²/(σ²+0.09)·K(0)."""
    x = np.clip(x, 0.0, 1.0)[:, None]
    s2 = np.square(_column(sigma, len(x)))
    f = (1.0 - 0.5 * s2 / (s2 + 0.33)) + _rgb(rho, len(x)) * (0.17 * s2 / (s2 + 0.13))
    return f + s2 / (s2 + 0.09) * ON_FULL_K0 * (1.0 - x)


def qon_albedo(mu, s, ab) -> Array:
    """QON Eq 26 closed form (EQ.md §4): A + (B/π)G₊(μ)."""
    n = len(mu)
    return np.repeat(_column(ab[0], n) + _column(ab[1], n) * INV_PI * _g_plus(mu)[:, None], 3, axis=1)


def qon_eq28(x, ab) -> Array:
    """QON Eq 28 (DERIVED): f = A, g = B/2 (G₊(0) = π/2)."""
    n = len(x)
    return np.repeat(_column(ab[0], n) + 0.5 * _column(ab[1], n) * (1.0 - np.clip(x, 0.0, 1.0))[:, None], 3, axis=1)


def eq24_albedo(mu, ab) -> Array:
    """Printed (unclamped) Eq 24: Eq 26 albedo and Eq 28 scale are both C1' (EQ.md §4)."""
    return np.repeat(_column(ab[0], len(mu)), 3, axis=1)


def fujii_albedo(mu, s, ab) -> Array:
    """Eq 25 / FON Eq 26 closed form (EQ.md §4/§5): C1 + (C2/π)·G_F(μ)."""
    n = len(mu)
    return np.repeat(_column(ab[0], n) + _column(ab[1], n) * INV_PI * _g_fujii(mu)[:, None], 3, axis=1)


def fujii_eq28(x, ab) -> Array:
    """Eq 25 / FON Eq 28 (DERIVED): f = C1, g = C2·c1 with c1 = G_F(0)/π = 1/2 − 2/(3π)."""
    n = len(x)
    g = C1_FON * _column(ab[1], n)
    return np.repeat(_column(ab[0], n) + g * (1.0 - np.clip(x, 0.0, 1.0))[:, None], 3, axis=1)


def _eon_ms_ratio(rho: Array, a, b) -> Array:
    """EON ρ_ms/ρ = ρ·E_avg/(1 − ρ(1 − E_avg)), finite at ρ = 0."""
    e_avg = np.asarray(a + C2_FON * b)[..., None]
    return rho * e_avg / (1.0 - rho * (1.0 - e_avg))


def eon_albedo(mu, s, rho, ab) -> Array:
    """EON Eq 26 (EQ.md §5): m + (1 − m)·E_F(μ), m = ρ_ms/ρ."""
    n = len(mu)
    m = _eon_ms_ratio(_rgb(rho, n), _column(ab[0], n)[:, 0], _column(ab[1], n)[:, 0])
    return m + (1.0 - m) * fujii_albedo(mu, s, ab)


def eon_eq28(x, rho, ab) -> Array:
    """EON Eq 28 (DERIVED): f = m + (1 − m)A_F, g = (1 − m)B_F·c1."""
    n = len(x)
    a, b = _column(ab[0], n), _column(ab[1], n)
    m = _eon_ms_ratio(_rgb(rho, n), a[:, 0], b[:, 0])
    return m + (1.0 - m) * a + (1.0 - m) * (C1_FON * b) * (1.0 - np.clip(x, 0.0, 1.0))[:, None]


def diffuse_eq29_scale(sigma, x, half=False) -> Array:
    """Eq 29 (SOURCED-PARTIAL; S DERIVED, EQ.md §4): S = 1 − 0.3σ(1 + x), σ clamped to [0, 1], x = N·E to [0, 1];
    the half-strength S_half = (1 + S)/2 of the Figure 10 caption."""
    sigma = np.clip(np.asarray(sigma, dtype=np.float64), 0.0, 1.0)
    s = 1.0 - 0.3 * sigma * (1.0 + np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0))
    return 0.5 * (1.0 + s) if half else s


eq29_scale = diffuse_eq29_scale


# -- the configuration's terms (dispatch through the registry, lookdev/registry/models.py) --------------------------------
def _angles(mu) -> tuple[Array, Array]:
    mu = np.clip(np.atleast_1d(np.asarray(mu, dtype=np.float64)), 0.0, 1.0)
    return mu, np.sqrt(np.maximum(1.0 - mu * mu, 0.0))


def directional_albedo(cfg: ShaderConfig, mu, rho, sigma, shininess) -> Array:
    """Eq 26 per unit ρ (the SH_DIFFUSE_EXACT DC scale), (n, 3): the model's `albedo` operation. mu, sigma,
    shininess: (n,) or scalars; rho: (3,) or (n, 3)."""
    mu, s = _angles(mu)
    return twin_call(cfg, "diffuse", "albedo", mu=mu, s=s, rho=_rgb(rho, len(mu)), sigma=sigma, shininess=shininess)


def eq28_coefficients(cfg: ShaderConfig, rho, sigma, shininess, n: int = 1) -> tuple[Array, Array]:
    """Eq 28 (SOURCED-PARTIAL; f, g DERIVED): endpoint-exact f = E(1), g = E(0⁺) − E(1) of the variant's Eq 26,
    per unit ρ, each (n, 3), read off the model's linear `eq28` operation at x = 1 and x = 0."""
    rho = _rgb(rho, n)

    def at(x: float) -> Array:
        return twin_call(cfg, "diffuse", "eq28", x=np.full(n, x), rho=rho, sigma=sigma, shininess=shininess)

    f = np.asarray(at(1.0), dtype=np.float64)
    return f, at(0.0) - f


def sh_dc_scale(cfg: ShaderConfig, x, rho, sigma, shininess) -> Array:
    """Multiplier of the SH DC (L00) irradiance band by the configuration's sh_diffuse, (n, 3); x = N·E."""
    x, s = _angles(x)
    return twin_call(cfg, "sh_diffuse", "dc", x=x, s=s, rho=_rgb(rho, len(x)), sigma=sigma, shininess=shininess)


def sh_linear_scale(cfg: ShaderConfig, x, sigma, shininess) -> Array:
    """Multiplier of the SH linear (l = 1) band: Eq 29's S in EQ28_29 / EQ28_29_HALF, else 1; (n,)."""
    x = np.atleast_1d(np.asarray(x, dtype=np.float64))
    out = twin_call(cfg, "sh_diffuse", "linear", x=x, sigma=sigma, shininess=shininess)
    return np.broadcast_to(out, x.shape) * 1.0


def sh_bend(cfg: ShaderConfig, x, sigma, shininess) -> Array:
    """The bend beta of the irradiance lookup from N towards E (sh_diffuse = bent: the model's table,
    lookdev/shading/bent_ibl.py; else 0), (n,)."""
    x = np.atleast_1d(np.asarray(x, dtype=np.float64))
    out = twin_call(cfg, "sh_diffuse", "bend", x=x, sigma=sigma, shininess=shininess)
    return np.broadcast_to(out, x.shape) * 1.0


def sh_band2(cfg: ShaderConfig, x, sigma, shininess) -> Array:
    """The band-2 correction coefficients (k_N, k_t, k_c) of sh_diffuse = bent (the model's table,
    lookdev/shading/bent_ibl.py, "Band 2"; else 0), (n, 3)."""
    x = np.atleast_1d(np.asarray(x, dtype=np.float64))
    out = twin_call(cfg, "sh_diffuse", "band2", x=x, sigma=sigma, shininess=shininess)
    return np.broadcast_to(out, x.shape + (3,)) * 1.0


def diffuse_ibl(cfg: ShaderConfig, N, E, rho, sigma, shininess,
                irradiance_bands: Callable[[Array], Array], sh_bands: Callable[[Array], Array] | None = None) -> Array:
    """Diffuse SH image-based lighting (Gotanda 2012 §3, Eq 26–29): (ρ/π)·max(0, Σ_l w_l·E_l(D)), (n, 3), D = N or
    the view-bent normal of sh_diffuse = bent (`bent_ibl.bent_normal`).

    `irradiance_bands(N)` returns the Ramamoorthi–Hanrahan per-band irradiance Σ_m Â_l L_lm Y_lm(N), shape
    (bands, n, 3). Weights: w_0 = `sh_dc_scale` (Eq 28 or the exact Eq 26 albedo), w_1 = `sh_linear_scale`
    (Eq 29), w_l = 1 for l ≥ 2. "DC" is the L00 band only (the constant part of −c5·L20 is left as is).
    sh_diffuse = bent with 3 or more SH bands adds the band-2 correction of the transfer's shape
    (`bent_ibl.band2_correction`), reading SH band 2 from `sh_bands` (the SH irradiance bands, needed where
    irradiance_bands is the exact table of diffuse_ibl = irradiance_map), default irradiance_bands."""
    N, E = np.broadcast_arrays(_normalize(N), _normalize(E))
    n = len(N)
    x = np.clip(_dot(N, E), 0.0, 1.0)
    bands = np.asarray(irradiance_bands(bent_normal(N, E, sh_bend(cfg, x, sigma, shininess))), dtype=np.float64)
    weights = np.ones((len(bands), n, 3))
    weights[0] = sh_dc_scale(cfg, x, _rgb(rho, n), sigma, shininess)
    if len(bands) > 1:
        weights[1] = sh_linear_scale(cfg, x, sigma, shininess)[:, None]
    irradiance = np.sum(weights * bands, axis=0)
    k = sh_band2(cfg, x, sigma, shininess)
    if cfg.canonical().sh_bands > 2 and np.any(k != 0.0):
        source = sh_bands or irradiance_bands

        def band2(d):
            b = np.asarray(source(d), dtype=np.float64)
            if len(b) < 3:
                raise LookdevError("sh_diffuse = bent reads SH band 2: with the exact irradiance table as "
                                   "irradiance_bands, pass the SH bands as sh_bands")
            return b[2]

        irradiance = irradiance + band2_correction(N, E, k, band2)
    return _rgb(rho, n) * (INV_PI * np.maximum(irradiance, 0.0))
