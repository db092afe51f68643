"""The split sum's stretched lobe as a few isotropic taps (specular_ibl = split_sum): per Fresnel term, TAPS reads
of the prefiltered chain along the plane of incidence, each at the level of the lobe's width across that plane,
for the Eq 1 Blinn-Phong lobe (Gotanda 2010) and for GGX (Walter et al. 2007).

At grazing the lobe weighted by the BRDF (f N.L in L-space) is an ellipse: across the plane of incidence it is
squashed by E.h (the reflected lobe is about N.E times narrower there), along it the horizon and N.L cut it and
Schlick's Fresnel tilts it. One isotropic read at the lobe's mean direction and mean spread (lookdev/shading/
lobe_fit.py, split_sum_fitted) blurs across the plane what is sharp and cannot reach along it what is wide. An
anisotropic footprint from isotropic mip reads (the idea of the footprint assembly of Schilling et al. 1996,
"Texram", and of McCormack et al. 1999, "Feline", here on the BRDF lobe rather than the texel footprint):

  * the lobe's L samples are split by their angle alpha along the plane of incidence (about the axis across it)
    into TAPS parts of equal weight; tap k reads along the plane of incidence at the mean angle of its part;
  * every tap reads the level of the normalised Phong lobe whose variance across the plane is the lobe's,
    var_v = E[(L.v)^2] = 1 / (p + 3) for a Phong lobe of power p, v the axis across the plane;
  * the taps' offsets about the mean are scaled so that taps + their own spread have the lobe's variance along
    the plane: var_u = var_v + sum_k sin^2(alpha_k - mean) / TAPS (second moments matched on both axes), never
    beyond the parts' own mean angles (scale <= 1).

Per (N.E, lobe parameter) and Fresnel term (A: 1 - (1 - E.h)^5, B: (1 - E.h)^5) the table holds

    (delta_1 .. delta_TAPS, q),   delta_k = acos(N.E) - theta_k, theta_k the tap's angle from N towards R,
                                  q = 0.5 log2(p) of the across-the-plane width

and the specular is F0 A mean_k chain(d_A,k, lod_A) + B mean_k chain(d_B,k, lod_B), lod = 0.5 log2(p0) - q (the
chain's level <-> power mapping, lookdev/environment/prefilter.py) and (A, B) the lobe's pre-integrated table: exact under a
constant environment. Head-on the lobe is round: the taps coincide on R at about the level of the Phong power s/4
of env_specular. GGX's long tail would make the moment-matched level too wide for its peak: its level is the peak's
(the Phong power of the same curvature) head-on, narrowing with N.E as its across-the-plane moment does (ggx_taps).

Quadrature, weights and table layout as lookdev/shading/lobe_fit.py (half vectors from the lobe's own
distribution on a Gauss-Legendre grid, weights f N.L / pdf); one RGBA table per Fresnel term and lobe.
"""

from __future__ import annotations

import functools

import numpy as np

from .ambient_brdf import t_to_s
from .ggx import ggx_alpha, ggx_bp_power, ggx_visibility
from .lobe_fit import P_MIN, _grid, lobe_samples
from .specular import EPS

TAPS = 3          # reads per Fresnel term (SPECULAR_IBL_TAPS in specular_ibl.glsl); one RGBA table per term
TILE = 4.0        # the widest gap between neighbouring taps, in the taps' own width 1/sqrt(p + 3)


def _taps(mu: float, cos_h: np.ndarray, phi: np.ndarray, weight_fn, quad_w: np.ndarray, taps: int) -> np.ndarray:
    """(2, taps + 1): per Fresnel term (A, B) the taps' delta_k and q (module docstring) at N.E = mu."""
    L, w, fc = lobe_samples(mu, cos_h, phi, weight_fn, quad_w)
    theta_r = float(np.arccos(mu))
    # each L as its angle from N towards R in the plane of incidence (R = (-sin, 0, mu) lies at -x) and its
    # component across the plane (y)
    theta = np.arctan2(-L[:, 0], L[:, 2])
    out = np.zeros((2, taps + 1))
    for row, part in enumerate((w * (1.0 - fc), w * fc)):
        total = part.sum()
        if total <= 0.0:
            out[row] = [0.0] * taps + [0.5 * np.log2(P_MIN)]      # no weight: on R, widest
            continue
        pw = part / total
        m = pw @ L
        mean = float(np.arctan2(-m[0], m[2]))                 # the mean direction's angle
        u = np.array([-np.cos(mean), 0.0, -np.sin(mean)])     # along the plane, perpendicular to the mean
        var_u = float(pw @ (L @ u) ** 2)                      # second moments about the mean, as sines: a Phong
        var_v = float(pw @ L[:, 1] ** 2)                      # lobe of power p has 1 / (p + 3) on either axis
        p = max(1.0 / max(var_v, 1e-12) - 3.0, P_MIN)
        # the taps must tile the lobe along the plane: past TAPS : 1 anisotropy each tap widens to its part's own
        # spread, var_u / taps^2 (as a GPU's anisotropic filter raises the level past its maximum ratio)
        p = min(p, max(taps * taps / max(var_u, 1e-12) - 3.0, P_MIN))
        # equal-weight parts along the plane, in angle order; each part's mean direction's angle
        order = np.argsort(theta)
        pws = pw[order]
        which = np.minimum(((np.cumsum(pws) - 0.5 * pws) * taps).astype(int), taps - 1)
        means = np.empty(taps)
        for k in range(taps):
            mk = (pws * (which == k)) @ L[order]
            means[k] = np.arctan2(-mk[0], mk[2]) if np.any(which == k) else mean
        spread = float(np.mean(np.sin(means - mean) ** 2))
        want = max(var_u - 1.0 / (p + 3.0), 0.0)              # what the offsets carry beyond the taps' own width
        scale = min(np.sqrt(want / spread), 1.0) if spread > 1e-20 else 0.0
        out[row, :taps] = theta_r - (mean + scale * (means - mean))
        out[row, taps] = 0.5 * np.log2(p)
    return out


def _table(params, cos_h_of, weight_of, n_mu: int, n_quad: int, taps: int) -> np.ndarray:
    u1, phi, qw = _grid(n_quad)
    mus = np.maximum(np.linspace(0.0, 1.0, n_mu), EPS)
    out = np.zeros((2, len(params), n_mu, taps + 1))
    for i, x in enumerate(params):
        cos_h = cos_h_of(x, u1)
        for j, mu in enumerate(mus):
            out[:, i, j] = _taps(mu, cos_h, phi, weight_of(x, mu), qw, taps)
    table = out.astype(np.float32)
    table.setflags(write=False)
    return table


def _bp_cos_h(s, u1):
    with np.errstate(under="ignore"):
        return np.clip(np.exp(np.log(np.maximum(u1, 1e-300)) / (s + 1.0)), 0.0, 1.0)


def _ggx_cos_h(r, u1):
    a = float(ggx_alpha(r))
    return np.sqrt((1.0 - u1) / (1.0 + (a * a - 1.0) * u1))


@functools.lru_cache(maxsize=4)
def bp_taps(n_mu: int = 32, n_s: int = 32, n_quad: int = 96, taps: int = TAPS) -> np.ndarray:
    """float32 (2, n_s, n_mu, taps + 1) of the Eq 1 Blinn-Phong lobe: [0] the A term's, [1] the B term's.
    Rows t = log2(1+s)/log2(1+S_MAX) as the AmbientBRDF table. Read-only, cached."""
    return _table(t_to_s(np.linspace(0.0, 1.0, n_s)), _bp_cos_h,
                  lambda s, mu: (lambda nl, eh, c: 4.0 * eh * nl / np.maximum(nl, mu)), n_mu, n_quad, taps)


@functools.lru_cache(maxsize=4)
def ggx_taps(n_mu: int = 32, n_r: int = 32, n_quad: int = 96, taps: int = TAPS) -> np.ndarray:
    """float32 (2, n_r, n_mu, taps + 1) of the GGX lobe, rows roughness = i/(n_r - 1). Read-only, cached."""
    def weight(r, mu):
        a = float(ggx_alpha(r))
        return lambda nl, eh, c: 4.0 * ggx_visibility(nl, mu, a) * nl * eh / np.maximum(c, 1e-30)
    rs = np.linspace(0.0, 1.0, n_r)
    table = np.array(_table(rs, _ggx_cos_h, weight, n_mu, n_quad, taps))
    # GGX's long tail dominates its second moments, so the moment-matched level is too wide for the peak that
    # carries the highlight: the level is the Phong power of the peak's curvature (s = 2/a^2 - 2, Walter et al.
    # 2007 sec. 5.2, p = s/4 as env_specular) head-on, and the moments only say how it narrows with N.E (the shift
    # of q from its head-on value). On forest and courtyard with env_lights, r = 0.3 and 0.5: 12-31% -> 6-22%
    # relative RMS.
    for i, r in enumerate(rs):
        core = 0.5 * np.log2(max(float(ggx_bp_power(r)) / 4.0, P_MIN))
        table[:, i, :, taps] += core - table[0, i, -1, taps]
    # the sharper head-on level must still tile the taps along the plane (_taps): no tap narrower than a
    # TILE-th of the widest gap between neighbours, the bound the Blinn-Phong tables reach through var_u / taps^2
    gap = np.abs(np.diff(table[..., :taps], axis=-1)).max(-1)
    widest = 0.5 * np.log2(np.maximum((TILE / np.maximum(gap, 1e-9)) ** 2 - 3.0, P_MIN))
    table[..., taps] = np.minimum(table[..., taps], widest)
    table = table.astype(np.float32)
    table.setflags(write=False)
    return table


# the four tables the models declare (lookdev/registry/models.py): one per lobe and Fresnel term
def bp_taps_a() -> np.ndarray:
    return bp_taps()[0]


def bp_taps_b() -> np.ndarray:
    return bp_taps()[1]


def ggx_taps_a() -> np.ndarray:
    return ggx_taps()[0]


def ggx_taps_b() -> np.ndarray:
    return ggx_taps()[1]
