"""Layered Blinn-Phong (Gotanda 2012 section 2, equations.md section 2): absorption (Eq 2, Eq 3), the bottom-layer
Fresnel (Eq 4, Eq 5), the direct-light assembly and the layered IBL (Eq 6-9 and their exact-exponential forms).
The float64 numpy twin of shaders/material/layered.glsl: same names, same clamps.

Shapes: cosines (n,); IORs and shininess scalars or (n,); colours (3,) or (n, 3); results (n,) or (n, 3).
n1 = coat_ior (top), n2 = base_ior (bottom), alpha = coat_absorption (alpha*d of Eq 2 = alpha' of Eq 3).

Assembly (direct light; equations.md "Assembly used by the paper's model", choices documented here):

    Lr = top + Ab(L,E) [ bottom_diffuse + bottom_specular ]
    top             = Eq 1 specular with F0 = F0(n1) = ((n1-1)/(n1+1))^2 (Schlick) and s = coat_shininess
    bottom_diffuse  = (1 - k F0b) T_d(L,E) diffuse_radiance(N, L, E, rho, sigma, s_d)
    bottom_specular = k F_b(L,E) K(s) (n.h)^s N.L / max(N.L, N.E)

* k = specular_scale. F0b = ((n1-n2)/(n1+n2))^2 is the bottom interface's normal-incidence reflectance inside the
  coat; (1 - k F0b) is the Eq 1 single-layer diffuse weight of the bottom layer, scaled with its specular so that
  compiling the bottom specular out (HAS_SPECULAR = 0) gives the same response as k = 0.
* The coat's own lobe keeps Eq 1's Schlick term on F0(n1); the transmissions through it use the exact dielectric
  Fresnel (exact mode) or its normal-incidence value (constant mode).
* F_b replaces the bottom specular's Schlick term (it *is* the bottom-layer Fresnel; keeping Schlick as well would
  count the interface twice).
* Exact mode (Eq 4), non-mirror: the two crossings of the top interface are evaluated at theta_L and theta_E
  separately, T(mu) = 1 - F(mu; 1 -> n1), and the bottom reflection at the microfacet angle:
  F_b = T(N.L) T(N.E) F(cos theta_t(L.h); n1 -> n2), sin theta_t = sin theta/n1. In the mirror configuration
  (N.L = N.E = L.h) this is Eq 4's [1 - F(theta)]^2 F(theta_t). T_d = T(N.L) T(N.E).
* Constant mode (Eq 5): F_b = (1 - F0(n1))^2 F0b and T_d = (1 - F0(n1))^2.
* The Weidlich-Wilkie t factor is dropped; at grazing (1 - F_top) -> 0 suppresses the bottom, as it should.
* Layer solo (LAYER_MODE): `top` alone, or the bottom's contribution Ab [...] alone, so top + bottom = both.
* Every term is reciprocal in (L, E) when the bottom diffuse is (Lambert is), for front-facing pairs.

IBL (layered_ibl_terms): ABSORPTION_MODE none gives Ab = 1 under IBL too; otherwise LAYERED_IBL_MODE picks the
linear forms (Eq 6-9, with the same clamped reciprocals as the direct Eq 3, their hemispherical average done in
closed form: 2 - 1/R + r(N.E)) or the exact-exponential forms of the unrefracted exponential (exp(-2 alpha'/N.E),
2 E3(alpha') exp(-alpha'/N.E)), which stay in [0, 1] by themselves. T_d under IBL is T(N.E) times the
cosine-weighted hemispherical mean of T (exact mode) or (1 - F0(n1))^2 (constant mode); the product of the
averages of T and Ab stands for the average of their product.
"""

from __future__ import annotations

import numpy as np

from ..registry.config import twin_call
from .ambient_brdf import ambient_specular
from .specular import EPS, TINY, bp_lobe, dot, half_vector, specular_radiance

EULER_GAMMA = 0.5772156649015329
E3_SERIES_TERMS = 16     # power series of E3 for x < 1: terms k = 3 .. 16 (relative error < 1e-14)
E3_CF_DEPTH = 24         # continued fraction of E3 for x >= 1 (relative error < 1e-7)
# 8-point Gauss-Legendre rule on [0, 1] (nodes and weights), used for the cosine-weighted mean transmittance
GL8_X = (0.019855071751231912, 0.10166676129318664, 0.2372337950418355, 0.4082826787521751,
         0.5917173212478248, 0.7627662049581645, 0.8983332387068134, 0.9801449282487681)
GL8_W = (0.05061426814518853, 0.11119051722668721, 0.15685332293894344, 0.18134189168918083,
         0.18134189168918083, 0.15685332293894344, 0.11119051722668721, 0.05061426814518853)


def _f(x):
    return np.asarray(x, dtype=np.float64)


# -- Fresnel --------------------------------------------------------------------------------------------------

def f0_ior(n):
    """Eq 5's F0(n): normal-incidence reflectance ((n - 1)/(n + 1))^2 of an interface air -> n."""
    n = _f(n)
    return ((n - 1.0) / (n + 1.0)) ** 2


def f0_interface(n1, n2):
    """Eq 5's F_bottom(n1, n2) = ((n1 - n2)/(n1 + n2))^2: the bottom interface seen from inside the coat."""
    n1, n2 = _f(n1), _f(n2)
    return ((n1 - n2) / (n1 + n2)) ** 2


def _fresnel_g(cos_i, eta):
    """c = cos_i clamped to [0, 1], g^2 = eta^2 - 1 + c^2 (g = eta cos theta_t) and g; g^2 < 0 is TIR."""
    c = np.clip(_f(cos_i), 0.0, 1.0)
    eta = _f(eta)
    g2 = eta * eta - 1.0 + c * c
    return c, eta, g2, np.sqrt(np.maximum(g2, 0.0))


def fresnel_dielectric(cos_i, eta):
    """Unpolarised dielectric Fresnel reflectance (Eq 4's F; Born and Wolf; Walter et al. 2007 Eq 22), eta = n_t/n_i:
    F = (Rs + Rp)/2, Rs = ((c - g)/(c + g))^2, Rp = ((eta^2 c - g)/(eta^2 c + g))^2; TIR gives 1; exactly 0 at
    eta = 1."""
    c, eta, g2, g = _fresnel_g(cos_i, eta)
    e2c = eta * eta * c
    rs = ((c - g) / np.maximum(c + g, TINY)) ** 2
    rp = ((e2c - g) / np.maximum(e2c + g, TINY)) ** 2
    return np.where(g2 < 0.0, 1.0, np.minimum(0.5 * (rs + rp), 1.0))


def fresnel_transmittance(cos_i, eta):
    """1 - F of `fresnel_dielectric` without the cancellation of 1 - F near grazing (fp32):
    T = 2 c g [1/(c + g)^2 + eta^2/(eta^2 c + g)^2]; TIR gives 0."""
    c, eta, g2, g = _fresnel_g(cos_i, eta)
    e2 = eta * eta
    t = 2.0 * c * g * (1.0 / np.maximum((c + g) ** 2, TINY) + e2 / np.maximum((e2 * c + g) ** 2, TINY))
    return np.where(g2 < 0.0, 0.0, np.clip(t, 0.0, 1.0))


def refracted_cos(mu, n1):
    """Eq 2's refracted cosine sqrt(1 - (1 - mu^2)/n1^2) (Snell), mu clamped to [0, 1]; total internal reflection
    (n1 < 1 beyond the critical angle) clamps the argument to 0."""
    mu = np.clip(_f(mu), 0.0, 1.0)
    return np.sqrt(np.maximum(1.0 - (1.0 - mu * mu) / _f(n1) ** 2, 0.0))


def top_transmittance(mu, n1):
    """Eq 4's 1 - F(theta; 1 -> n1): one crossing of the top interface at cos theta = mu."""
    return fresnel_transmittance(mu, n1)


def bottom_fresnel_exact(n1, n2, n_dot_l, n_dot_e, l_dot_h):
    """Eq 4 (DERIVED, equations.md section 2), non-mirror form: T(N.L) T(N.E) F(cos theta_t(L.h); n1 -> n2)."""
    inner = fresnel_dielectric(refracted_cos(l_dot_h, n1), _f(n2) / _f(n1))
    return top_transmittance(n_dot_l, n1) * top_transmittance(np.maximum(n_dot_e, EPS), n1) * inner


def bottom_fresnel_mirror(n1, n2, mu):
    """Eq 4 in the mirror configuration: [1 - F(theta; 1 -> n1)]^2 F(theta_t; n1 -> n2), cos theta = mu."""
    return bottom_fresnel_exact(n1, n2, mu, mu, mu)


def bottom_fresnel_constant(n1, n2):
    """Eq 5 (DERIVED): F_transmittance(n1)^2 F_bottom(n1, n2) = (1 - F0(n1))^2 ((n1 - n2)/(n1 + n2))^2."""
    return (1.0 - f0_ior(n1)) ** 2 * f0_interface(n1, n2)


def bottom_fresnel(cfg, n1, n2, n_dot_l, n_dot_e, l_dot_h):
    """Eq 4 or Eq 5 by the bottom_fresnel choice (lookdev/registry/models.py) -> (n,)."""
    f = twin_call(cfg, "bottom_fresnel", "direct", n1=n1, n2=n2, n_dot_l=n_dot_l, n_dot_e=n_dot_e, l_dot_h=l_dot_h)
    return np.broadcast_to(f, np.shape(n_dot_l)).astype(np.float64)


def top_transmission_exact(n1, n_dot_l, n_dot_e):
    """T_d exact (Eq 4 factors): T(N.L) T(N.E), the two top crossings of the light reaching the bottom diffuse."""
    return top_transmittance(n_dot_l, n1) * top_transmittance(np.maximum(n_dot_e, EPS), n1)


def top_transmission_constant(n1):
    """T_d constant (Eq 5 factors): (1 - F0(n1))^2."""
    return (1.0 - f0_ior(n1)) ** 2


def top_transmission(cfg, n1, n_dot_l, n_dot_e):
    """T_d of the assembly by the bottom_fresnel choice -> (n,)."""
    t = twin_call(cfg, "bottom_fresnel", "transmission", n1=n1, n_dot_l=n_dot_l, n_dot_e=n_dot_e)
    return np.broadcast_to(t, np.shape(n_dot_l)).astype(np.float64)


def mean_top_transmittance(n1):
    """Cosine-weighted hemispherical mean of T (Eq 4's transmittance), int_0^1 T(mu) 2 mu dmu, by the fixed
    8-point Gauss-Legendre rule GL8 (the GLSL twin uses the same nodes). n1 >= 1: in mu, where the integrand is
    smooth. n1 < 1: T = 0 below the critical angle and has a square-root edge there, so the rule runs in
    g = n1 cos theta_t in [0, n1] (mu dmu = g dg, mu = sqrt(g^2 + 1 - n1^2)), where it is smooth again.
    Error <= 2e-5 against adaptive quadrature for n1 in [0.5, 3] (tests/shading/test_layered.py)."""
    n1 = _f(n1)
    below = n1 < 1.0
    total = np.zeros(n1.shape)
    for x, w in zip(GL8_X, GL8_W):
        g = np.minimum(n1, 1.0) * x
        mu = np.where(below, np.sqrt(np.maximum(g * g + 1.0 - n1 * n1, 0.0)), x)
        jacobian = np.where(below, 2.0 * g * np.minimum(n1, 1.0), 2.0 * x)
        total = total + w * jacobian * top_transmittance(mu, n1)
    return total


# -- absorption -----------------------------------------------------------------------------------------------

def absorption_exact(alpha, n_dot_l, n_dot_e, n1):
    """Eq 2 (Bouguer-Lambert-Beer through the coat, refracted paths; WW 2007):
    exp(-alpha (1/cos theta_i' + 1/cos theta_r')), cos theta' = refracted_cos(mu, n1), N.E >= EPS. Each refracted
    cosine is floored at EPS: with n1 = 1 (no refraction) or total internal reflection (n1 < 1) the path is then
    1/EPS long and the factor underflows to 0 for alpha > 0; alpha = 0 gives exactly 1. -> (n, 3)"""
    cl = np.maximum(refracted_cos(n_dot_l, n1), EPS)
    ce = np.maximum(refracted_cos(np.maximum(n_dot_e, EPS), n1), EPS)
    with np.errstate(under="ignore"):
        return np.exp(-_f(alpha) * (1.0 / cl + 1.0 / ce)[..., None])


def absorption_linear_unclamped(alpha, n_dot_l, n_dot_e):
    """Eq 3 as printed (DERIVED): 1 - alpha' (1/N.L + 1/N.E); negative and divergent at grazing. -> (n, 3)"""
    return 1.0 - _f(alpha) * (1.0 / _f(n_dot_l) + 1.0 / _f(n_dot_e))[..., None]


def reciprocal_bound(n1):
    """Bound of each reciprocal in the clamped Eq 3 (equations.md section 7): the refracted path limit
    1/sqrt(1 - 1/n1^2) for n1 > 1; its denominator is floored at EPS, so n1 <= 1 (no bound from refraction)
    gives 1/EPS, continuously. Always >= 1."""
    return 1.0 / np.maximum(np.sqrt(np.maximum(1.0 - 1.0 / _f(n1) ** 2, 0.0)), EPS)


def clamped_reciprocal(mu, n1):
    """min(1/max(mu, EPS), reciprocal_bound(n1)): the reciprocal term of Eq 3, clamped."""
    return np.minimum(1.0 / np.maximum(_f(mu), EPS), reciprocal_bound(n1))


def absorption_linear(alpha, n_dot_l, n_dot_e, n1):
    """Eq 3 clamped (equations.md section 7): clamp(1 - alpha' (r(N.L) + r(N.E)), 0, 1), r = clamped_reciprocal.
    alpha' = 0 gives exactly 1. -> (n, 3)"""
    recip = clamped_reciprocal(n_dot_l, n1) + clamped_reciprocal(n_dot_e, n1)
    return np.clip(1.0 - _f(alpha) * recip[..., None], 0.0, 1.0)


def no_absorption(mu):
    """No absorption: Ab = 1, shaped like mu -> (n, 3)."""
    return np.ones(np.shape(mu) + (3,))


def absorption(cfg, alpha, n_dot_l, n_dot_e, n1):
    """The coat's absorption of the bottom layer's light by the absorption choice (none / Eq 2 / clamped Eq 3)."""
    return twin_call(cfg, "absorption", "direct", alpha=alpha, n_dot_l=n_dot_l, n_dot_e=n_dot_e, n1=n1)


# -- E3 and the IBL absorption factors ------------------------------------------------------------------------

def expint_e3(x):
    """Exponential integral E3(x) = int_1^inf exp(-x t)/t^3 dt, x >= 0 (for the exact Lambert average, equations.md
    section 2). x < 1: power series (Abramowitz-Stegun 5.1.12 with psi(3) = 3/2 - gamma)
        E3 = 1/2 - x + x^2/2 (3/2 - gamma - ln x) - sum_{k>=3} (-x)^k / ((k-2) k!),   E3(0) = 1/2 exactly;
    x >= 1: the continued fraction (A-S 5.1.22) e^-x / (x+3 - 1*3/(x+5 - 2*4/(x+7 - ...))), evaluated backwards
    from a fixed depth."""
    x = np.maximum(_f(x), 0.0)
    xs = np.minimum(x, 1.0)
    term = xs * xs / 2.0
    series = 0.5 - xs + 0.5 * xs * xs * (1.5 - EULER_GAMMA - np.log(np.maximum(xs, TINY)))
    for k in range(3, E3_SERIES_TERMS + 1):
        term = term * (-xs) / k
        series = series - term / (k - 2)
    xc = np.maximum(x, 1.0)
    t = xc + 3.0 + 2.0 * E3_CF_DEPTH
    for k in range(E3_CF_DEPTH, 0, -1):
        t = xc + 3.0 + 2.0 * (k - 1) - k * (k + 2.0) / t
    with np.errstate(under="ignore"):
        fraction = np.exp(-xc) / t
    return np.where(x < 1.0, series, fraction)


def ibl_absorption_mirror_linear(alpha, ne, n1):
    """Absorption of the bottom specular under IBL, mirror assumption N.L = N.E (Eq 6), linear (Eq 6 in Eq 3,
    the factor of Eq 7): clamp(1 - 2 alpha' r(N.E), 0, 1), with the same clamped reciprocal as the direct Eq 3.
    ne = max(N.E, EPS). -> (n, 3)"""
    return np.clip(1.0 - _f(alpha) * (2.0 * clamped_reciprocal(ne, n1))[..., None], 0.0, 1.0)


def ibl_absorption_mirror_exponential(alpha, ne):
    """Absorption of the bottom specular under IBL, mirror assumption (Eq 6), exponential: exp(-2 alpha'/N.E)."""
    with np.errstate(under="ignore"):
        return np.exp(-_f(alpha) * (2.0 / _f(ne))[..., None])


def ibl_absorption_mirror(cfg, alpha, n_dot_e, n1):
    """Absorption of the bottom specular under IBL by the absorption and layered_ibl choices. -> (n, 3)"""
    ne = np.maximum(_f(n_dot_e), EPS)
    return twin_call(cfg, "absorption", "mirror", alpha=_f(alpha), ne=ne, n1=n1)


def lambert_reciprocal_average(n_dot_e, n1):
    """Eq 8 with the clamped reciprocals of the direct Eq 3: (1/pi) int (r(N.L) + r(N.E)) N.L dL
    = 2 - 1/R + r(N.E), R = reciprocal_bound(n1) (since 2 int_0^1 min(1/mu, R) mu dmu = 2 - 1/R). As R -> inf this
    is Eq 8's 2 + 1/N.E. -> (n,)"""
    return 2.0 - 1.0 / reciprocal_bound(n1) + clamped_reciprocal(n_dot_e, n1)


def ibl_absorption_lambert_linear(alpha, ne, n1):
    """Absorption of the bottom diffuse under IBL, cosine-weighted over L (Eq 8/9), linear (Eq 9's factor):
    clamp(1 - alpha' (2 - 1/R + r(N.E)), 0, 1). ne = max(N.E, EPS). -> (n, 3)"""
    return np.clip(1.0 - _f(alpha) * lambert_reciprocal_average(ne, n1)[..., None], 0.0, 1.0)


def ibl_absorption_lambert_exponential(alpha, ne):
    """Absorption of the bottom diffuse under IBL (Eq 8/9), exponential: 2 E3(alpha') exp(-alpha'/N.E)."""
    alpha = _f(alpha)
    with np.errstate(under="ignore"):
        return 2.0 * expint_e3(alpha) * np.exp(-alpha / _f(ne)[..., None])


def ibl_absorption_lambert(cfg, alpha, n_dot_e, n1):
    """Absorption of the bottom diffuse under IBL by the absorption and layered_ibl choices. -> (n, 3)"""
    ne = np.maximum(_f(n_dot_e), EPS)
    return twin_call(cfg, "absorption", "lambert", alpha=_f(alpha), ne=ne, n1=n1)


def ibl_top_transmission_exact(n1, ne):
    """T_d under IBL, exact: T(N.E) times the cosine-weighted mean of T over the incident hemisphere
    (mean_top_transmittance). ne = max(N.E, EPS). -> (n,)"""
    return top_transmittance(ne, n1) * mean_top_transmittance(n1)


def ibl_top_transmission(cfg, n1, n_dot_e):
    """T_d under IBL by the bottom_fresnel choice (constant: (1 - F0(n1))^2). -> (n,)"""
    ne = np.maximum(_f(n_dot_e), EPS)
    t = twin_call(cfg, "bottom_fresnel", "ibl_transmission", n1=n1, ne=ne)
    return np.broadcast_to(t, ne.shape).astype(np.float64)


# -- assembly -------------------------------------------------------------------------------------------------

def layered_direct_terms(cfg, N, L, E, diffuse, shininess, specular_scale, n1, n2, coat_shininess, alpha):
    """Section 2 direct-light assembly (module docstring) of one directional light, per unit irradiance.
    diffuse: the bottom diffuse radiance diffuse_radiance(N, L, E, ...) (n, 3). Returns (top, bottom_diffuse,
    bottom_specular), each (n, 3), the bottom terms already multiplied by Ab; bottom_specular is None when
    the configuration has no specular (HAS_SPECULAR = 0)."""
    n_dot_l, n_dot_e = dot(N, L), dot(N, E)
    h = half_vector(N, L, E)
    n_dot_h, l_dot_h = dot(N, h), dot(L, h)
    top = specular_radiance(cfg, N, L, E, f0_ior(n1)[..., None], coat_shininess)
    ab = absorption(cfg, alpha, n_dot_l, n_dot_e, n1)
    k = _f(specular_scale) if cfg.has_specular else np.zeros(())
    weight = (1.0 - k * f0_interface(n1, n2)) * top_transmission(cfg, n1, n_dot_l, n_dot_e)
    bottom_diffuse = ab * weight[..., None] * diffuse
    bottom_specular = None
    if cfg.has_specular:
        with np.errstate(under="ignore"):
            lobe = k * bottom_fresnel(cfg, n1, n2, n_dot_l, n_dot_e, l_dot_h) * bp_lobe(
                cfg, n_dot_l, n_dot_e, n_dot_h, shininess)
            bottom_specular = ab * lobe[..., None]
    return top, bottom_diffuse, bottom_specular


def layered_ibl_terms(cfg, N, E, diffuse_ibl, env_specular, shininess, specular_scale,
                      n1, n2, coat_shininess, alpha, shape=None, lobe=None):
    """Section 2 layered IBL (Eq 6-9, the exact-exponential or the refracted forms by LAYERED_IBL_MODE):
        top             = I(s_c, F0(n1))                         = R(N.E, s_c, F0(n1)) Env_{s_c}(R)   (section 1)
        bottom_specular = k Ab_mirror(N.E) F_b,mirror(N.E) I(s, 1) = ... R(N.E, s, 1) Env_s(R)       (Eq 7)
        bottom_diffuse  = (1 - k F0b) Ab_lambert(N.E) T_d,IBL(N.E) diffuse_ibl                        (Eq 9)
    R = reflect(-E, N). F_b,mirror is Eq 4's mirror form (exact) or Eq 5 (constant); R(mu, s, 1) = A + B is the
    lobe integral with the bottom Fresnel factored out. diffuse_ibl: (n, 3) diffuse IBL radiance of the bottom;
    env_specular(R, s) -> (n, 3), the prefiltered radiance along R for the lobe of power s. shape: (n, 3), the
    refracted form's correction of the bottom diffuse for its narrower lobe (coat_ibl.shape_factor, which
    model.ibl computes from the SH bands), or None. lobe(f0, s) -> (n, 3): the specular IBL ladder I at the
    Blinn-Phong lobe of shininess s (coat_lobes.coat_lobe, the specular_ibl choice); None: the paper's split sum
    R(N.E, s, f0) Env_s(R) (split_sum_classic). Returns (top, bottom_diffuse, bottom_specular) like layered_direct_terms."""
    n_dot_e = dot(N, E)
    ne = np.maximum(n_dot_e, EPS)
    R = 2.0 * n_dot_e[..., None] * N - E
    if lobe is None:
        def lobe(f0, s):
            s = np.broadcast_to(_f(s), ne.shape)
            return ambient_specular(cfg, ne, s, f0) * env_specular(R, s)
    top = lobe(f0_ior(n1)[..., None], coat_shininess)
    k = _f(specular_scale) if cfg.has_specular else np.zeros(())
    weight = (1.0 - k * f0_interface(n1, n2)) * ibl_top_transmission(cfg, n1, ne)
    bottom_diffuse = ibl_absorption_lambert(cfg, alpha, ne, n1) * weight[..., None] * diffuse_ibl
    if shape is not None:
        bottom_diffuse = bottom_diffuse * shape
    bottom_specular = None
    if cfg.has_specular:
        fb = np.broadcast_to(twin_call(cfg, "bottom_fresnel", "mirror", n1=n1, n2=n2, ne=ne), ne.shape)
        bottom_specular = ibl_absorption_mirror(cfg, alpha, ne, n1) * (k * fb)[..., None] * lobe(np.ones(3), shininess)
    return top, bottom_diffuse, bottom_specular


def layer_term(x):
    """A layered term itself (the layer_solo choice's pieces, lookdev/registry/models.py)."""
    return x


def layer_sum(a, b):
    """The sum of two layered terms."""
    return a + b


def layer_zero(x):
    """No contribution, shaped like x."""
    return np.zeros_like(x)


def combine_layers(cfg, top, bottom_diffuse, bottom_specular):
    """layer_solo: both, top alone, or the bottom's contribution alone. -> (diffuse part, specular part)."""
    bottom_specular = np.zeros_like(top) if bottom_specular is None else bottom_specular
    terms = dict(top=top, bottom_diffuse=bottom_diffuse, bottom_specular=bottom_specular)
    return (twin_call(cfg, "layer_solo", "diffuse", **terms), twin_call(cfg, "layer_solo", "specular", **terms))
