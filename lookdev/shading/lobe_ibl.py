"""The numpy twin of shaders/material/specular_ibl.glsl's one ladder, `specular_ibl(N, E, f0)`: every
`specular_ibl` technique over the configuration's lobe, read through the lobe's declared operations
(lookdev/registry/models.py SPECULAR: ambient, env, power, table, tap_a, tap_b, fit, and for importance radiance,
sample_h, pdf_h) by the registry's twin calls, so no line here names a lobe. The techniques' lobe-free parts are
lookdev/shading/specular_ibl.py's (the chain sampling, the tapped and fitted reads, the dominant direction, the
Hammersley points, the texel read and the tangent frame) and lookdev/environment/sampling.py's (the environment's
samples); every declared lobe is held to a quadrature and the brute force of its own BRDF
(tests/shading/test_lobe_ibl.py).
"""

from __future__ import annotations

import numpy as np

from ..environment.sampling import LUMINANCE, env_samples
from ..registry.config import twin_call, uniform_scope
from .specular import EPS
from .specular_ibl import (
    _tangent_frame,
    chain_sample,
    hammersley,
    lod_for_phong,
    nearest_texel,
    specular_ibl_dominant,
    specular_ibl_fitted,
    specular_ibl_taps,
)


def lobe_ibl(cfg, params: dict, N, E, f0, chain, p0: float, env=None) -> np.ndarray:
    """specular_ibl(N, E, f0) of `cfg` (its specular_ibl and specular choices) on the prefiltered `chain` (a list of
    (h_k, w_k, 3) levels, p0 its level-0 Phong power). params: the parameter values (name -> value; the lobe's,
    ibl_samples; missing ones at their declared defaults). N, E unit (n, 3); f0 (3,) -> (n, 3). env: importance's
    environment samples (an EnvSamples of at least ibl_samples; default: those of the chain's level 0)."""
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
            return _importance(cfg, lobe, N, E, f0, ne, R, chain, p0, int(uniforms(cfg, params)["u_ibl_samples"]),
                               env)
        if mode == "split_sum":
            return specular_ibl_taps(N, E, lobe("tap_a", NE=ne), lobe("tap_b", NE=ne), lobe("table", NE=ne), f0,
                                     chain, p0)
        if mode == "split_sum_fitted":
            return specular_ibl_fitted(N, E, lobe("fit", NE=ne), lobe("table", NE=ne), f0, chain, p0)
        if mode == "split_sum_dominant":
            s = float(lobe("power", NE=ne)[0])
            return lobe("ambient", NE=ne, f0=f0) * env_specular(specular_ibl_dominant(N, R, s), s)
        return lobe("ambient", NE=ne, f0=f0) * lobe("env", R=R)          # split_sum_classic


def importance_env_samples(chain, samples: int):
    """The environment samples specular_ibl_importance reads: the first `samples` luminance samples of the chain's
    level 0 (lookdev/environment/sampling.py), as the renderer's t_env_samples table holds them."""
    return env_samples(chain[0], samples)


def mis_weight(a, b):
    """The power heuristic (Veach 1997, Eq 9.13, beta = 2) of a technique of n_a p_a against one of n_b p_b."""
    a2, b2 = np.square(a), np.square(b)
    return a2 / np.maximum(a2 + b2, 1e-300)


def _importance(cfg, lobe, N, E, f0, ne, R, chain, p0: float, samples: int, env=None) -> np.ndarray:
    """specular_ibl_importance: the lobe's samples (sample_h, pdf_h) and the environment's by luminance
    (lookdev/environment/sampling.py), combined by multiple importance sampling (Veach 1997; PBRT 4 sec. 13.4,
    the power heuristic), each sample the texel of the sharp environment (level 0, read as texels), each weighted
    by the lobe's radiance operation f N.L (Fresnel in it). The same samples estimate the lobe's own integral
    under L = 1, whose exact value the `ambient` operation gives: ambient x sum(w f L / p) / sum(w f / p), so a
    constant environment is exact at any sample count (GLSL header)."""
    T, B = _tangent_frame(N)
    n = len(N)
    env = importance_env_samples(chain, samples) if env is None else env.first(samples)
    nb, ne_count = float(samples), float(env.count if env.scale > 0.0 else 0)
    num = np.zeros((n, 3))
    den = np.zeros((n, 3))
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
        p_b = np.maximum(lobe("pdf_h", cos_h=cos_h, sin2_h=sin2_h) / (4.0 * np.where(ok, eh, 1.0)), 1e-30)
        radiance = nearest_texel(chain[0], L)
        p_e = (radiance @ LUMINANCE) * env.scale
        c = lobe("radiance", N=N, L=L, E=E, f0=f0) * (mis_weight(nb * p_b, ne_count * p_e) / (nb * p_b))[:, None]
        c = np.where(ok[:, None], c, 0.0)
        num += c * radiance
        den += c
    if ne_count > 0:
        for d, p_e, radiance in zip(env.directions, env.pdf, env.radiance):
            L = np.broadcast_to(d, N.shape)
            nl = N @ d
            h = E + L
            h = h / np.maximum(np.linalg.norm(h, axis=1, keepdims=True), 1e-30)
            eh = np.sum(E * h, axis=1)
            ok = (nl > 0.0) & (eh > 0.0)
            cos_h = np.clip(np.sum(N * h, axis=1), 0.0, 1.0)
            p_b = lobe("pdf_h", cos_h=cos_h, sin2_h=np.maximum(0.0, 1.0 - cos_h * cos_h)) / (
                4.0 * np.where(ok, eh, 1.0))
            c = lobe("radiance", N=N, L=L, E=E, f0=f0) * (mis_weight(ne_count * p_e, nb * p_b)
                                                             / (ne_count * p_e))[:, None]
            c = np.where(ok[:, None], c, 0.0)
            num += c * radiance
            den += c
    # below 1e-30 the GPU's float32 weights underflow: the split sum's lookup stands in, as in the GLSL
    mean = np.where(den[:, 1:2] > 1e-30, num / np.maximum(den, 1e-30), lobe("env", R=R))
    return lobe("ambient", NE=ne, f0=f0) * mean
