"""Directional albedo of the diffuse models (Eq 26): the exact closed forms of equations.md section 4 and 5, the
full model's fitted single-scatter term, and a Gauss-Legendre quadrature of any model (the tests' and the report's
ground truth). numpy float64; the GLSL twins of the albedos used by SH lighting are in shaders/material/diffuse.glsl.
"""

from __future__ import annotations

import functools
from typing import Callable

import numpy as np

from .diffuse import (
    _g_fujii,
    _g_plus,
    Array,
    C2_FON,
    INV_PI,
    ON_FULL_K_FIT,
    eq25_coefficients,
    eq25_coefficients_shininess,
    fon_coefficients,
    qon_coefficients,
    qon_coefficients_shininess,
)

def albedo_qon(mu, sigma) -> Array:
    """Eq 26 closed form for QON (Eq 10/11/20): E(μ) = A + (B/π)G₊(μ) (EQ.md §4)."""
    a, b = qon_coefficients(sigma)
    return a + b * INV_PI * _g_plus(mu)


def albedo_qon_shininess(mu, shininess) -> Array:
    """Eq 26 closed form for Eq 23: A, B from the shininess constants (EQ.md §4)."""
    a, b = qon_coefficients_shininess(shininess)
    return a + b * INV_PI * _g_plus(mu)


def albedo_eq24(mu, sigma) -> Array:
    """Eq 26 for the printed (unclamped) Eq 24: exactly C1' (EQ.md §4). The §7 clamp adds energy at grazing view."""
    c1, _ = eq25_coefficients(sigma)
    return c1 + 0.0 * np.asarray(mu, dtype=np.float64)


def albedo_eq24_shininess(mu, shininess) -> Array:
    """Eq 26 for the printed Eq 24, shininess constants: C1' = 1 − 1/(2 + 0.65 s)."""
    c1, _ = eq25_coefficients_shininess(shininess)
    return c1 + 0.0 * np.asarray(mu, dtype=np.float64)


def albedo_eq25(mu, sigma) -> Array:
    """Eq 26 closed form for Eq 25: E(μ) = C1' + (C2/π)G_F(μ) (EQ.md §4)."""
    c1, c2 = eq25_coefficients(sigma)
    return c1 + c2 * INV_PI * _g_fujii(mu)


def albedo_eq25_shininess(mu, shininess) -> Array:
    """Eq 26 closed form for Eq 25 with the printed shininess constants."""
    c1, c2 = eq25_coefficients_shininess(shininess)
    return c1 + c2 * INV_PI * _g_fujii(mu)


def albedo_fon(mu, r) -> Array:
    """FON directional albedo (EQ.md §5, EON paper E_FON_exact): E_F = A_F + (B_F/π)G_F(μ)."""
    a, b = fon_coefficients(r)
    return a + b * INV_PI * _g_fujii(mu)


def albedo_eon(mu, r, rho=1.0) -> Array:
    """EON directional albedo (EQ.md §5): ρE_F(μ) + ρ_ms(1 − E_F(μ)); 1 for ρ = 1 (white furnace).
    Shape: broadcast of mu and r, with a trailing RGB axis when rho has one."""
    a, b = fon_coefficients(r)
    rho = np.asarray(rho, dtype=np.float64)
    e_f, e_avg = np.asarray(a + b * INV_PI * _g_fujii(mu)), np.asarray(a + C2_FON * b)
    if rho.ndim:
        e_f, e_avg = e_f[..., None], e_avg[..., None]
    rho_ms = rho * rho * e_avg / (1.0 - rho * (1.0 - e_avg))
    return rho * e_f + rho_ms * (1.0 - e_f)


@functools.lru_cache(maxsize=16)
def _legendre(n: int) -> tuple[Array, Array]:
    return np.polynomial.legendre.leggauss(n)


def _gauss(a, b, n: int) -> tuple[Array, Array]:
    """Gauss–Legendre nodes and weights on [a, b] (arrays broadcast; nodes on the last axis)."""
    x, w = _legendre(n)
    a, b = np.asarray(a, dtype=np.float64)[..., None], np.asarray(b, dtype=np.float64)[..., None]
    return 0.5 * (b - a) * x + 0.5 * (a + b), 0.5 * (b - a) * w


def on_full_k(mu, n: int = 64) -> Array:
    """Full-ON single-scatter albedo shape K(μ) (DERIVED here from ON 1994 Eq 27, Mitsuba's form): the φ integral
    is analytic (C2: ∫cos Δφ·C2 dφ = 0.9 (2β/π)³ per unit σ²/(σ²+0.09); C3: ∫(1 − |cos Δφ|) dφ = 2π − 4), so
    K(μ) = (1/π)∫₀^{π/2} [0.9 (2β/π)³ tan β + 0.125 (2π − 4)(4αβ/π²)² tan((α+β)/2)] cos θi sin θi dθi,
    by Gauss–Legendre on the two smooth panels split at θi = θr."""
    theta_r = np.arccos(np.clip(np.asarray(mu, dtype=np.float64), 0.0, 1.0))
    total = np.zeros_like(theta_r)
    for lo, hi in ((np.zeros_like(theta_r), theta_r), (theta_r, np.full_like(theta_r, np.pi / 2))):
        th, w = _gauss(lo, hi, n)
        tr = theta_r[..., None]
        alpha, beta = np.maximum(th, tr), np.minimum(th, tr)
        tan_half = (np.sin(alpha) + np.sin(beta)) / (np.cos(alpha) + np.cos(beta))
        ab = 4.0 * alpha * beta / np.pi**2
        f = 0.9 * (2.0 * beta / np.pi) ** 3 * np.tan(beta) + 0.125 * (2.0 * np.pi - 4.0) * ab * ab * tan_half
        total = total + np.sum(w * f * np.cos(th) * np.sin(th), axis=-1)
    return total * INV_PI


def on_full_k_fit(mu) -> Array:
    """The fitted K(μ) used by the shader (constants ON_FULL_K_FIT; |error| ≤ ON_FULL_K_FIT_ERROR)."""
    mu = np.clip(np.asarray(mu, dtype=np.float64), 0.0, 1.0)
    k2, k3, k4, k5, kl = ON_FULL_K_FIT
    t = np.arccos(mu) * (2.0 / np.pi)
    return t * t * (k2 + t * (k3 + t * (k4 + t * k5))) + kl * mu * np.log(np.maximum(mu, 1.0e-30))


def _on_full_albedo(k, sigma, rho):
    s2 = np.square(np.asarray(sigma, dtype=np.float64))
    single = 1.0 - 0.5 * s2 / (s2 + 0.33) + s2 / (s2 + 0.09) * k
    inter = 0.17 * s2 / (s2 + 0.13)
    rho = np.asarray(rho, dtype=np.float64)
    if rho.ndim:
        single, inter = np.asarray(single)[..., None], np.asarray(inter)[..., None]
    return rho * single + rho * rho * inter


def albedo_on_full(mu, sigma, rho=1.0) -> Array:
    """Eq 26 for the full model (no closed form): ρ[C1 + σ²/(σ²+0.09)·K(μ)] + ρ²·0.17σ²/(σ²+0.13). The L2 term's
    cos Δφ part integrates to 0 over φ, so the inter-reflection albedo is exactly 0.17σ²/(σ²+0.13) for every μ."""
    return _on_full_albedo(on_full_k(mu), sigma, rho)


def albedo_on_full_fit(mu, sigma, rho=1.0) -> Array:
    """`albedo_on_full` with the fitted K (what the shader evaluates); error ≤ 2e-5."""
    return _on_full_albedo(on_full_k_fit(mu), sigma, rho)


def albedo_quadrature(model_fn: Callable, mu, *args, rho=1.0, n_theta: int = 64, n_phi: int = 32) -> Array:
    """Eq 26 by quadrature: ∫_Ω Lr(L, E) dω_L with N = +z, E in the xz-plane at N·E = μ, E0 = 1.

    `model_fn(N, L, E, rho, *args)` is any model above. Gauss–Legendre in θi on [0, θr] and [θr, π/2] (the kink of
    min/max) and in φ on the four quadrants (the kinks at cos Δφ = 0), vectorised over μ. Returns (m,) for a
    scalar rho, (m, 3) for an RGB rho."""
    mu = np.atleast_1d(np.asarray(mu, dtype=np.float64))
    rgb = np.ndim(rho) > 0
    out = []
    for chunk in np.array_split(mu, max(1, len(mu) // 8)):
        theta_r = np.arccos(np.clip(chunk, 0.0, 1.0))
        th0, w0 = _gauss(np.zeros_like(theta_r), theta_r, n_theta)
        th1, w1 = _gauss(theta_r, np.full_like(theta_r, np.pi / 2), n_theta)
        th, wt = np.concatenate([th0, th1], -1), np.concatenate([w0, w1], -1)  # (m, 2 n_theta)
        ph, wp = _gauss(np.arange(4) * np.pi / 2, np.arange(1, 5) * np.pi / 2, n_phi)
        ph, wp = ph.ravel(), wp.ravel()
        st = np.sin(th)[..., None]
        L = np.stack(np.broadcast_arrays(st * np.cos(ph), st * np.sin(ph), np.cos(th)[..., None]), -1)
        m, k = len(chunk), L.shape[1] * L.shape[2]
        E = np.stack([np.sin(theta_r), np.zeros_like(theta_r), np.cos(theta_r)], -1)
        E = np.repeat(E, k, axis=0)
        N = np.broadcast_to([0.0, 0.0, 1.0], (m * k, 3))
        lr = model_fn(N, L.reshape(m * k, 3), E, np.broadcast_to(np.asarray(rho, float), (3,)), *args)
        weight = (wt * np.sin(th))[..., None] * wp
        out.append(np.sum(lr.reshape(m, k, 3) * weight.reshape(m, k, 1), axis=1))
    result = np.concatenate(out)
    return result if rgb else result[:, 0]
