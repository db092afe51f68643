"""The refracted-path layered IBL (`layered_ibl = refracted`): the numpy twin of shaders/material/coat_ibl.glsl.

What the bottom layer receives from an environment through the coat (Gotanda 2012 section 2; equations.md
section 2) is, per incident direction w, the radiance times T(N.w) (the top interface, Eq 4's 1 - F) times the
absorption along the refracted path, exp(-alpha / cos theta_t(w)) (Eq 2's half path); on the way out, T(N.E) and
exp(-alpha / cos theta_t(E)). The bottom diffuse under IBL is then exactly

    (1 - k F0b) (rho/pi) T(N.E) a(E) integral of L(w) T(N.w) a(w) (N.w)+ dw,   a(mu) = exp(-alpha / cos theta_t(mu)),

which the forms of Eq 6-9 approximate with unrefracted paths (1/N.E instead of 1/cos theta_t: far too much
absorption towards grazing view) and the product of the averages of T and Ab. This variant keeps the refracted
paths on both sides and the average of the product: the integral is taken as E(N) <T a>, <.> the cosine-weighted
hemispherical mean, so with the bottom Fresnel's T_d,IBL = T(N.E) <T> (Eq 4 exact) the Lambert factor is

    Ab_lambert = a(N.E) <T a> / <T>        (the T-weighted mean absorption of the incident light),

and the mirror factor (bottom specular, N.L = N.E) is Eq 2 itself at the mirror configuration, a(N.E)^2. The
means use the 8-point Gauss-Legendre rule of `layered.mean_top_transmittance` (in g = n1 cos theta_t below n1 = 1).

The lobe T(mu) a(mu) mu the bottom integrates is narrower than the clamped cosine (T and a fall towards grazing
incidence), so it passes relatively more of the environment's SH bands 1 and 2: `shape_factor` adds
(r_l/r0 - 1) E_l(N) for l = 1, 2 (the SH irradiance bands at N) to the irradiance E(N) the diffuse IBL read, which
halves the remaining error under a sun (tests/shading/test_coat_ibl.py). It multiplies the bottom's diffuse IBL whatever
its model (exact for Lambert; for an Oren-Nayar bottom the same lobe narrowing applied to its radiance).
"""

from __future__ import annotations

import numpy as np

from .layered import GL8_W, GL8_X, _f, mean_top_transmittance, refracted_cos, top_transmittance
from .specular import EPS, TINY


def refracted_absorption(alpha, mu, n1):
    """a(mu) = exp(-alpha / cos theta_t(mu)), Eq 2's half path through the coat, cos theta_t floored at EPS.
    alpha (3,) or (n, 3); mu (n,) -> (n, 3)"""
    ct = np.maximum(refracted_cos(mu, n1), EPS)
    with np.errstate(under="ignore"):
        return np.exp(-_f(alpha) / ct[..., None])


def transmitted_moments(alpha, n1):
    """(<T a>, <T a mu>, <T a P2(mu)>), P2 = (3 mu^2 - 1)/2, <f> = integral_0^1 f(mu) 2 mu dmu, by GL8 (nodes as
    `mean_top_transmittance`, in g = n1 cos theta_t below n1 = 1). -> three (3,) / (n, 3)"""
    n1 = _f(n1)
    below = n1 < 1.0
    m0 = m1 = m2 = 0.0
    for x, w in zip(GL8_X, GL8_W):
        g = np.minimum(n1, 1.0) * x
        mu = np.where(below, np.sqrt(np.maximum(g * g + 1.0 - n1 * n1, 0.0)), x)
        jacobian = np.where(below, 2.0 * g * np.minimum(n1, 1.0), 2.0 * x)
        t = (w * jacobian * top_transmittance(mu, n1))[..., None] * refracted_absorption(alpha, mu, n1)
        m0 = m0 + t
        m1 = m1 + t * _f(mu)[..., None]
        m2 = m2 + t * (1.5 * _f(mu) ** 2 - 0.5)[..., None]
    return m0, m1, m2


def mean_transmitted_absorption(alpha, n1):
    """<T a> = integral_0^1 T(mu) a(mu) 2 mu dmu (`transmitted_moments`). -> (3,) / (n, 3)"""
    return transmitted_moments(alpha, n1)[0]


def band_ratios(alpha, n1):
    """(r1/r0 - 1, r2/r0 - 1): how much more of SH bands 1 and 2 the lobe g(mu) = T a mu passes than a clamped
    cosine of the same DC, r_l = g_l / A_l its zonal coefficients over the clamped cosine's (Ramamoorthi and
    Hanrahan 2001, Eq 8-9): r0 = <T a>, r1 = (3/2) <T a mu>, r2 = 4 <T a P2>. Both are 0 for T a = 1."""
    m0, m1, m2 = transmitted_moments(alpha, n1)
    r0 = np.maximum(m0, TINY)
    return 1.5 * m1 / r0 - 1.0, 4.0 * m2 / r0 - 1.0


def shape_factor(alpha, n1, irradiance, band1, band2):
    """The bottom diffuse's correction for the narrower lobe T a mu: max(1 + sum_l (r_l/r0 - 1) E_l(N) / E(N), 0),
    with E(N) the irradiance the diffuse IBL read (SH or the exact table) and E_1, E_2 the SH irradiance bands at N;
    1 where E(N) <= 0. irradiance, band1, band2 (n, 3) -> (n, 3)"""
    d1, d2 = band_ratios(alpha, n1)
    e = np.asarray(irradiance, np.float64)
    ok = e > TINY
    ratio = 1.0 + (d1 * band1 + d2 * band2) / np.where(ok, e, 1.0)
    return np.where(ok, np.maximum(ratio, 0.0), 1.0)


def ibl_absorption_lambert_refracted(alpha, ne, n1):
    """Bottom diffuse under IBL, refracted paths: a(N.E) <T a> / <T> (module docstring). ne >= EPS. -> (n, 3)"""
    ratio = mean_transmitted_absorption(alpha, n1) / np.maximum(mean_top_transmittance(n1), TINY)[..., None]
    return refracted_absorption(alpha, ne, n1) * ratio


def ibl_absorption_mirror_refracted(alpha, ne, n1):
    """Bottom specular under IBL, mirror configuration N.L = N.E: Eq 2 exactly, a(N.E)^2. -> (n, 3)"""
    return refracted_absorption(alpha, ne, n1) ** 2
