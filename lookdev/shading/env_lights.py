"""The specular of the environment's split texels (env_lights): the numpy twin of shaders/environment/env_lights.glsl.

    sum_t f(N, w_t, E) N.w_t (L_t - R_t) Omega_t      (lookdev/environment/lights.py; Agarwal et al. 2003's split)

with the configuration's own lobe (the `specular` choice's radiance operation, LOBE_RADIANCE in GLSL), each w_t
taken from the environment's frame to the world by the environment rotation, times env_intensity.
"""

from __future__ import annotations

import numpy as np

from ..environment import latlong
from ..registry.config import twin_call


def env_lights_specular(cfg, p: dict, N, E, lights) -> np.ndarray:
    """env_lights_specular(N, E) for unit N, E (n, 3) and an `EnvLights` -> (n, 3); p the parameter values (f0,
    the lobe's parameters, env_rotation, env_intensity)."""
    from .model import _lobe_scope, param

    N = np.atleast_2d(np.asarray(N, np.float64))
    E = np.atleast_2d(np.asarray(E, np.float64))
    to_world = latlong.rotation_y(float(param(cfg, p, "env_rotation")))
    scope = _lobe_scope(cfg, p, (len(N),))
    f0 = param(cfg, p, "f0")
    total = np.zeros((len(N), 3))
    for w, irradiance in zip(lights.directions, lights.irradiance):
        L = np.broadcast_to(to_world @ w, N.shape)
        total += twin_call(cfg, "specular", "radiance", scope, N=N, L=L, E=E, f0=f0) * irradiance
    return total * param(cfg, p, "env_intensity")
