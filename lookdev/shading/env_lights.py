"""The specular of the environment's split texels (env_lights): the numpy twin of shaders/environment/env_lights.glsl.

    sum_t  integral over texel t of  f(N, w, E) N.w (L_t - R_t) dw      (lookdev/environment/lights.py; Agarwal et
                                                                         al. 2003's split)

with the configuration's own lobe (the `specular` choice's radiance operation, LOBE_RADIANCE in GLSL), each w
taken from the environment's frame to the world by the environment rotation, times env_intensity. A light is
its block of texels (lookdev.environment.lights.EnvLights), each texel a patch of constant excess radiance:

  * shaded as a point of the block's irradiance at its flux-weighted direction where the reflected lobe's narrow
    axis, 2 N.E / sqrt(s) (s the lobe's Blinn-Phong power, its `power` operation), is LIGHT_CELLS times the
    block's side b (2 pi / w) or wider (the lobe is smooth over the block), or where the block lies outside the
    cone in which the lobe is above LIGHT_NEAR of its peak: angle(R, w_t) > sqrt(2) b (2 pi / w) + 2 theta_c,
    (cos theta_c)^s = LIGHT_NEAR (reflecting E about half vectors within theta_c of N gives directions within
    2 theta_c of R = reflect(-E, N); beyond it the lobe is a smooth tail);
  * otherwise integrated texel by texel, each texel of the block as k x k sub-cells at their centres with their
    exact solid angles (2 pi / (w k)) (cos theta_top - cos theta_bottom), k the smallest power of two up to
    LIGHT_MAX_SUBCELLS with LIGHT_CELLS cells across the lobe's narrow axis: the brute force's own quadrature of a
    lobe narrower than a texel (lookdev/reference/brute_force.py, sub-cells), which a point per light misses by
    tens of percent where the lobe at grazing is a fraction of a texel wide (a lamp of one texel under s = 512).
"""

from __future__ import annotations

import math

import numpy as np

from ..environment import latlong
from ..registry.config import twin_call
from ..registry.constants import EPS, LIGHT_CELLS, LIGHT_MAX_SUBCELLS, LIGHT_NEAR


def subcells(texel: float, width) -> np.ndarray:
    """Sub-cells per texel side: the smallest power of two k <= LIGHT_MAX_SUBCELLS with texel / k <= width /
    LIGHT_CELLS (as env_lights_subcells)."""
    need = texel * LIGHT_CELLS / np.maximum(np.asarray(width, np.float64), 1e-30)
    k = np.exp2(np.ceil(np.log2(np.maximum(need, 1.0))))
    return np.minimum(k, LIGHT_MAX_SUBCELLS).astype(np.int64)


def cells(lights, index: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    """(directions (m, 3) in the environment's frame, excess radiance x solid angle (m, 3)) of the k x k sub-cells
    of every split texel of light `index`'s block."""
    h, w = lights.shape
    b = int(lights.block)
    col0, row0 = (int(x) for x in lights.origins[index])
    r, c = np.divmod(np.arange(b * b), b)
    excess = lights.excess[index]
    on = np.any(excess != 0.0, axis=1) & (row0 + r < h)
    rows, cols, excess = row0 + r[on], col0 + c[on], excess[on]
    frac = (np.arange(k) + 0.5) / k
    u = (cols[:, None, None] + frac[None, None, :]) / w                                 # (t, 1, k)
    v = (rows[:, None, None] + frac[None, :, None]) / h                                 # (t, k, 1)
    edges = np.cos(np.pi * (rows[:, None] + np.arange(k + 1)[None, :] / k) / h)         # (t, k + 1)
    omega = (2.0 * np.pi / (w * k)) * (edges[:, :-1] - edges[:, 1:])                    # (t, k) per cell row
    dirs = latlong.dir_from_uv(np.broadcast_to(u, (len(rows), k, k)), np.broadcast_to(v, (len(rows), k, k)))
    flux = excess[:, None, None, :] * omega[:, :, None, None] * np.ones((1, 1, k, 1))
    return dirs.reshape(-1, 3), flux.reshape(-1, 3)


def env_lights_specular(cfg, p: dict, N, E, lights) -> np.ndarray:
    """env_lights_specular(N, E) for unit N, E (n, 3) and an `EnvLights` -> (n, 3); p the parameter values (f0,
    the lobe's parameters, env_rotation, env_intensity)."""
    from .model import _lobe_scope, param

    N = np.atleast_2d(np.asarray(N, np.float64))
    E = np.atleast_2d(np.asarray(E, np.float64))
    n = len(N)
    to_world = latlong.rotation_y(float(param(cfg, p, "env_rotation")))
    scope = _lobe_scope(cfg, p, (n,))
    f0 = param(cfg, p, "f0")
    total = np.zeros((n, 3))
    if lights.count == 0:
        return total
    n_dot_e = np.sum(N * E, axis=1)
    ne = np.maximum(n_dot_e, EPS)
    s = np.maximum(np.broadcast_to(np.asarray(twin_call(cfg, "specular", "power", scope, NE=ne), np.float64),
                                   (n,)), 1e-6)
    width = 2.0 * ne / np.sqrt(s)                            # the reflected lobe's narrow axis (radians)
    theta_c = np.arccos(np.minimum(1.0, np.exp(math.log(LIGHT_NEAR) / s)))
    R = 2.0 * n_dot_e[:, None] * N - E
    h, w = lights.shape
    texel = 2.0 * np.pi / w
    side = int(lights.block) * texel
    narrow = side * LIGHT_CELLS > width
    k_of = subcells(texel, width)
    cone = np.minimum(np.pi, math.sqrt(2.0) * side + 2.0 * theta_c)
    for t, (d, irradiance) in enumerate(zip(lights.directions, lights.irradiance)):
        wt = to_world @ d
        over = narrow & (R @ wt > np.cos(cone))               # integrated over the block's texels
        point = ~over
        if np.any(point):
            L = np.broadcast_to(wt, (int(point.sum()), 3))
            sc = {key: v[point] for key, v in scope.items()}
            total[point] += twin_call(cfg, "specular", "radiance", sc, N=N[point], L=L, E=E[point],
                                      f0=f0) * irradiance
        for k in np.unique(k_of[over]):
            sel = np.nonzero(over & (k_of == k))[0]
            cd, cf = cells(lights, t, int(k))
            Lw = cd @ to_world.T                                                      # (m, 3)
            m = len(Lw)
            Nr = np.repeat(N[sel], m, axis=0)
            Er = np.repeat(E[sel], m, axis=0)
            Lr = np.tile(Lw, (len(sel), 1))
            sc = {key: np.repeat(v[sel], m, axis=0) for key, v in scope.items()}
            rad = twin_call(cfg, "specular", "radiance", sc, N=Nr, L=Lr, E=Er, f0=f0)
            rad = np.asarray(rad, np.float64).reshape(len(sel), m, 3)
            total[sel] += np.einsum("pmc,mc->pc", rad, cf)
    return total * param(cfg, p, "env_intensity")
