"""The numpy twin of shaders/material/specular_ibl.glsl's one ladder, `specular_ibl(N, E, f0)`: every
`specular_ibl` technique over the configuration's lobe, read through the lobe's declared operations (lookdev/registry/models.py
SPECULAR: ambient, env, power, table, tap_a, tap_b, fit, sample_h, pdf_h, weight) by the registry's twin calls, so
no line here names a lobe. The techniques' lobe-free parts are lookdev/shading/specular_ibl.py's (the chain
sampling, the tapped and fitted reads, the dominant direction, the Hammersley points and the tangent frame); every
declared lobe is held to a quadrature and the brute force of its own BRDF (tests/shading/test_lobe_ibl.py).
"""

from __future__ import annotations

import numpy as np

from ..registry.config import twin_call, uniform_scope
from .specular import EPS, schlick
from .specular_ibl import (
    _tangent_frame,
    chain_sample,
    hammersley,
    importance_lod,
    importance_read,
    lod_for_phong,
    specular_ibl_dominant,
    specular_ibl_fitted,
    specular_ibl_taps,
)


def lobe_ibl(cfg, params: dict, N, E, f0, chain, p0: float) -> np.ndarray:
    """specular_ibl(N, E, f0) of `cfg` (its specular_ibl and specular choices) on the prefiltered `chain` (a list of
    (h_k, w_k, 3) levels, p0 its level-0 Phong power). params: the parameter values (name -> value; the lobe's,
    ibl_samples; missing ones at their declared defaults). N, E unit (n, 3); f0 (3,) -> (n, 3)."""
    from .model import uniforms

    cfg = cfg.canonical()
    N = np.asarray(N, np.float64)
    E = np.asarray(E, np.float64)
    f0 = np.asarray(f0, np.float64)
    max_lod = float(len(chain) - 1)

    def env_specular(R, s):
        s = np.broadcast_to(np.asarray(s, np.float64), (len(R),))
        return chain_sample(chain, R, lod_for_phong(0.25 * s, p0, max_lod))

    with uniform_scope(uniforms(cfg, params)):
        def lobe(op, **args):
            return np.asarray(twin_call(cfg, "specular", op, {"env_specular": env_specular}, **args), np.float64)

        n_dot_e = np.sum(N * E, axis=1)
        ne = np.maximum(n_dot_e, EPS)
        R = 2.0 * n_dot_e[:, None] * N - E
        mode = cfg.specular_ibl
        if mode == "importance":
            return _importance(cfg, lobe, N, E, f0, ne, R, chain, p0, int(uniforms(cfg, params)["u_ibl_samples"]))
        if mode == "split_sum":
            return specular_ibl_taps(N, E, lobe("tap_a", NE=ne), lobe("tap_b", NE=ne), lobe("table", NE=ne), f0,
                                     chain, p0)
        if mode == "split_sum_fitted":
            return specular_ibl_fitted(N, E, lobe("fit", NE=ne), lobe("table", NE=ne), f0, chain, p0)
        if mode == "split_sum_dominant":
            s = float(lobe("power", NE=ne)[0])
            return lobe("ambient", NE=ne, f0=f0) * env_specular(specular_ibl_dominant(N, R, s), s)
        return lobe("ambient", NE=ne, f0=f0) * lobe("env", R=R)          # split_sum_classic


def _importance(cfg, lobe, N, E, f0, ne, R, chain, p0: float, samples: int) -> np.ndarray:
    """specular_ibl_importance: Colbert and Krivanek 2007 over the lobe's sample_h, pdf_h and weight operations."""
    T, B = _tangent_frame(N)
    max_lod = float(len(chain) - 1)
    n = len(N)
    total = np.zeros((n, 3))
    weight = np.zeros((n, 3))
    for xi in hammersley(samples):
        cos_h = lobe("sample_h", u=np.full(n, xi[1]))
        sin2_h = np.maximum(0.0, 1.0 - cos_h * cos_h)
        phi = 2.0 * np.pi * xi[0]
        h = (np.cos(phi) * np.sqrt(sin2_h))[:, None] * T + (np.sin(phi) * np.sqrt(sin2_h))[:, None] * B \
            + cos_h[:, None] * N
        eh = np.sum(E * h, axis=1)
        L = 2.0 * eh[:, None] * h - E
        nl = np.sum(N * L, axis=1)
        ok = (nl > 0.0) & (eh > 0.0)
        p_l = lobe("pdf_h", cos_h=cos_h, sin2_h=sin2_h) / (4.0 * np.where(ok, eh, 1.0))
        omega = 1.0 / (samples * np.maximum(p_l, 1e-30))
        lod = importance_lod(omega, p0, max_lod)
        w = schlick(f0, eh) * lobe("weight", nl=np.where(ok, nl, 1.0), ne=ne, eh=np.where(ok, eh, 1.0),
                                   cos_h=cos_h)[:, None]
        w = np.where(ok[:, None], w, 0.0)
        total += w * importance_read(chain, L, lod)
        weight += w
    mean = np.where(weight[:, 1:2] > 0.0, total / np.maximum(weight, 1e-30), lobe("env", R=R))
    return lobe("ambient", NE=ne, f0=f0) * mean
