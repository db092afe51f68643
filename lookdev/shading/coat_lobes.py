"""The specular IBL tiers at a layered material's lobes: the numpy twin of shaders/material/coat_lobes.glsl and
shaders/material/coat_lights.glsl.

A layered material (Gotanda 2012 section 2, lookdev/shading/layered.py) has two Blinn-Phong lobes under the
environment, the coat's (shininess coat_shininess, Schlick on F0(n1)) and the bottom's (shininess, its Fresnel
factored out: f0 = 1, the bottom Fresnel F_b,mirror, the top interface's transmission and the coat's absorption
applied by `layered.layered_ibl_terms` as for the paper's split sum). Each goes through the one specular IBL ladder
(`lobe_ibl.lobe_ibl`, the `specular_ibl` choice): `coat_lobe` gives I(s, f0), the ladder at the Blinn-Phong lobe of
shininess s, which layered_ibl_terms calls for both lobes (split_sum_classic: exactly the paper's
R(N.E, s, f0) Env_s(R)).

env_lights (lookdev/environment/lights.py): each split texel w_t of irradiance (L_t - R_t) Omega_t is a directional
light shaded through the coat by the section 2 direct assembly (`layered.layered_direct_terms`): the coat's lobe
f_top(N, w_t, E) N.w_t, and the bottom's lobe with T(N.w_t) T(N.E) and the absorption Ab(w_t, E) along both
refracted paths; the chain the ladder reads holds the remainder R, so remainder + lights is the environment for
every lobe. The bottom diffuse sees the lights the same way (diffuse_radiance N.w_t, T(N.w_t) T(N.E), Ab(w_t, E)),
its diffuse IBL then reads the remainder too (the renderer binds the remainder's SH and irradiance table): a sun
reaches the bottom along its own refracted path, which no average over directions (<T a>, the bent normal) follows.
"""

from __future__ import annotations

import numpy as np

from ..environment import latlong
from ..errors import LookdevError
from .layered import layered_direct_terms
from .lobe_ibl import lobe_ibl
from .specular import dot


def coat_lobe(cfg, p: dict, N, E, chain, p0: float):
    """lobe(f0, s) -> (n, 3): the ladder (cfg's specular_ibl) at the Blinn-Phong lobe of shininess s on the
    prefiltered `chain` (levels (h_k, w_k, 3), p0 its level-0 Phong power); p the parameter values (ibl_samples,
    ...). In GLSL the ladder's lobe operations read that shininess (coat_lobes.glsl); here the lobe's parameter."""
    def lobe(f0, s):
        f0, s = np.asarray(f0, np.float64), np.asarray(s, np.float64)
        if f0.size not in (1, 3) or s.size != 1:
            raise LookdevError("the layered specular IBL ladder takes one shininess and one F0 per call, "
                               f"got shapes {s.shape} and {f0.shape}")
        return lobe_ibl(cfg, {**p, "shininess": float(s.reshape(-1)[0])}, N, E,
                        np.broadcast_to(f0.reshape(-1), (3,)), chain, p0)
    return lobe


def _take(x, sel, colour: bool = False):
    """x restricted to the points `sel` where it is per point ((n,), or (n, 3) for a colour), else x itself."""
    x = np.asarray(x, np.float64)
    return x[sel] if x.ndim == (2 if colour else 1) else x


def coat_env_lights(cfg, p: dict, N, E, lights, rho, rough, shininess, k, n1, n2, coat_shininess, alpha):
    """(top, bottom diffuse, bottom specular) (n, 3) each of the split texels of `lights` (an EnvLights) through
    the coat (module docstring): sum_t terms(N, w_t, E) (L_t - R_t) Omega_t x env_intensity, w_t taken to the world
    by env_rotation, the bottom diffuse the configuration's diffuse_radiance(N, w_t, E, rho, sigma, s_d) with
    rough = (sigma, s_d); a light below the horizon (N.w_t <= 0) gives nothing. N, E unit (n, 3)."""
    from . import diffuse as diffuse_models
    from .model import param

    N = np.atleast_2d(np.asarray(N, np.float64))
    E = np.atleast_2d(np.asarray(E, np.float64))
    n = len(N)
    to_world = latlong.rotation_y(float(param(cfg, p, "env_rotation")))
    out = [np.zeros((n, 3)) for _ in range(3)]
    for w, irradiance in zip(lights.directions, lights.irradiance):
        L = np.broadcast_to(to_world @ w, N.shape)
        sel = dot(N, L) > 0.0
        if not sel.any():
            continue
        Ns, Ls, Es = N[sel], L[sel], E[sel]
        diffuse = diffuse_models.diffuse_radiance(cfg, Ns, Ls, Es, _take(rho, sel, colour=True),
                                                  *(_take(r, sel) for r in rough))
        terms = layered_direct_terms(cfg, Ns, Ls, Es, diffuse,
                                     *(_take(v, sel) for v in (shininess, k, n1, n2, coat_shininess)),
                                     _take(alpha, sel, colour=True))
        for acc, term in zip(out, terms):
            if term is not None:
                acc[sel] += term * irradiance
    intensity = param(cfg, p, "env_intensity")
    return tuple(acc * intensity for acc in out)
