"""The brute force of any declared lobe (lookdev/reference/brute_force.py `lobe`, over the lobe's `radiance`, `env`
and `pdf_h` operations) against independent oracles: the hand-written Blinn-Phong and GGX sums of the same module,
and for Beckmann a scipy quadrature of Walter et al. 2007's BRDF written out here (Eq 20, 25, 27) under a linear
sky."""

from dataclasses import replace

import numpy as np
import pytest
from scipy import integrate

from lookdev.environment import generate as envgen
from lookdev.environment import latlong
from lookdev.reference import brute_force as ibl_reference
from lookdev.registry.config import ShaderConfig

BASE = ShaderConfig(has_env=True, light_count=0)


def unit(v):
    v = np.asarray(v, np.float64)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def front_points(n, seed):
    rng = np.random.default_rng(seed)
    N = unit(rng.normal(size=(6 * n, 3)))
    E = unit(N + rng.normal(size=(6 * n, 3)) * 0.9)
    keep = np.sum(N * E, axis=1) > 0.1
    return N[keep][:n], E[keep][:n]


def rel(got, want):
    return float(np.sqrt(np.sum((got - want) ** 2) / np.sum(want ** 2)))


@pytest.mark.parametrize("lobe, value, hand", [("blinn_phong", 64.0, ibl_reference.blinn_phong),
                                               ("ggx", 0.3, ibl_reference.ggx)])
def test_the_declared_lobe_sum_is_the_hand_written_one(lobe, value, hand):
    """Through the registry (the lobe by name, its own twin) the sum is the hand-vectorised float32 one, sub-cells
    and downsampling included, on a sky with lamps."""
    rad = envgen.generate("lamps", 3, (64, 32))
    N, E = front_points(24, 8)
    a, b = ibl_reference.lobe(replace(BASE, specular=lobe), {"shininess": value, "roughness": value}, rad, N, E)
    want_a, want_b = hand(rad, N, E, value)
    assert rel(a, want_a) < 1e-4 and rel(b, want_b) < 1e-4, (rel(a, want_a), rel(b, want_b))


def _beckmann(cos_i, cos_o, cos_h, cos_d, alpha, f0):
    """Walter et al. 2007 Eq 20 times N.L: F D G1(i) G1(o) / (4 N.E), D of Eq 25, G1 of Eq 27, Schlick's F."""
    tan2 = (1.0 - cos_h ** 2) / cos_h ** 2
    d = np.exp(-tan2 / alpha ** 2) / (np.pi * alpha ** 2 * cos_h ** 4)

    def g1(c):
        b = c / (alpha * np.sqrt(max(1.0 - c * c, 1e-300)))
        return 1.0 if b >= 1.6 else (3.535 * b + 2.181 * b * b) / (1.0 + 2.276 * b + 2.577 * b * b)

    fresnel = f0 + (1.0 - f0) * (1.0 - cos_d) ** 5
    return fresnel * d * g1(cos_i) * g1(cos_o) / (4.0 * cos_o)


def _sky(w):
    return 1.0 + 0.6 * w[0] + 0.3 * w[1]


def beckmann_quadrature(N, E, roughness, f0):
    """int L(w) f N.w dw over the hemisphere of N under the linear sky, by scipy's adaptive quadrature in the
    half vector's spherical angles about N (dw = 4 (E.h) dh, so the peak is at the origin of the domain)."""
    alpha = roughness ** 2
    t = unit(np.cross(N, [0.3, 0.1, 0.9]))
    b = np.cross(N, t)

    def integrand(phi, theta):
        h = np.cos(theta) * N + np.sin(theta) * (np.cos(phi) * t + np.sin(phi) * b)
        eh = float(E @ h)
        L = 2.0 * eh * h - E
        nl = float(N @ L)
        if eh <= 0.0 or nl <= 0.0:
            return 0.0
        jacobian = 4.0 * eh * np.sin(theta)
        return _sky(L) * _beckmann(nl, float(N @ E), np.cos(theta), eh, alpha, f0) * jacobian

    cut = min(0.5 * np.pi, 8.0 * alpha)       # where D has fallen by exp(-64): the rest is below the tolerance
    value, _ = integrate.dblquad(integrand, 0.0, cut, 0.0, 2.0 * np.pi, epsabs=1e-6, epsrel=1e-4)
    tail, _ = integrate.dblquad(integrand, cut, 0.5 * np.pi, 0.0, 2.0 * np.pi, epsabs=1e-6, epsrel=1e-3)
    return value + tail


def test_beckmann_sum_meets_a_quadrature_of_walter_2007():
    """Beckmann (roughness 0.5: alpha 0.25) under L(w) = 1 + 0.6 w.x + 0.3 w.y on a 128 x 256 latlong (the sky
    piecewise constant per texel, at its centre): the declared lobe's sum of F0 A + B at F0 = 0.04 and 1 is within
    0.1% of the quadrature at head-on, middle and grazing eyes (N.E = 0.98, 0.72, 0.08)."""
    h, w = 64, 128
    d = latlong.texel_directions(h, w)
    rad = np.repeat(_sky(np.moveaxis(d, -1, 0))[..., None], 3, axis=-1)
    N = unit([[0.0, 0.3, 1.0], [0.2, 1.0, 0.1], [1.0, -0.2, 0.3]])
    E = unit(N + np.array([[0.2, 0.0, 0.1], [1.2, 0.0, 0.4], [0.1, 3.0, -1.0]]))
    a, b = ibl_reference.lobe(replace(BASE, specular="beckmann"), {"roughness": 0.5}, rad, N, E)
    for f0 in (0.04, 1.0):
        want = np.array([beckmann_quadrature(n, e, 0.5, f0) for n, e in zip(N, E)])
        np.testing.assert_allclose((f0 * a + b)[:, 0], want, rtol=1e-3)


def test_the_near_angle_follows_the_declared_pdf():
    """lobe_near_angle: where the lobe's pdf_h falls to NEAR_RATIO of its peak, to one step of its grid: for
    Blinn-Phong (cos theta)^s = ratio; for GGX the root of D(theta) cos(theta) / D(0) = ratio (Walter et al. 2007
    Eq 33); a sharper Beckmann lobe has the narrower cone."""
    from scipy.optimize import brentq

    step = np.pi / 2 / 4096
    bp = ibl_reference.lobe_near_angle(replace(BASE, specular="blinn_phong"), {"shininess": 64.0})
    assert abs(bp - np.arccos(ibl_reference.NEAR_RATIO ** (1 / 64.0))) <= 1.01 * step
    a2 = 0.3 ** 4
    root = brentq(lambda t: a2 * a2 * np.cos(t) / (np.cos(t) ** 2 * (a2 - 1.0) + 1.0) ** 2 - ibl_reference.NEAR_RATIO,
                  0.0, np.pi / 2)
    ggx = ibl_reference.lobe_near_angle(replace(BASE, specular="ggx"), {"roughness": 0.3})
    assert abs(ggx - root) <= 1.01 * step
    beck = replace(BASE, specular="beckmann")
    assert ibl_reference.lobe_near_angle(beck, {"roughness": 0.2}) < ibl_reference.lobe_near_angle(
        beck, {"roughness": 0.5})
