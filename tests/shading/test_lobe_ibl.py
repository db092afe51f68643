"""The one specular IBL ladder's numpy twin (lookdev/shading/lobe_ibl.py, every technique over the lobe's declared
operations) is the per-lobe functions of lookdev/shading/specular_ibl.py for the Blinn-Phong and GGX lobes, to
rounding; and, on the GPU, the GLSL ladder of every declared lobe against it (each lobe, each technique)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from lookdev.registry.config import CHOICES, ShaderConfig
from lookdev.shading import specular_ibl as si
from lookdev.shading.lobe_ibl import lobe_ibl

BASE = ShaderConfig(has_env=True, light_count=0)


def _chain(levels=6, h=32, w=64, seed=3):
    rng = np.random.default_rng(seed)
    return [rng.uniform(0.1, 3.0, (max(h >> k, 1), max(w >> k, 1), 3)) for k in range(levels)]


def _directions(n=200, seed=4):
    rng = np.random.default_rng(seed)
    N = rng.normal(size=(n, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    E = N + 0.9 * rng.normal(size=(n, 3))
    E /= np.linalg.norm(E, axis=1, keepdims=True)
    return N, E


def _old(cfg, N, E, f0, chain, p0, s=None, r=None, samples=16):
    mode = cfg.specular_ibl
    if cfg.specular == "blinn_phong":
        return {"split_sum_classic": lambda: si.specular_ibl_split_sum(cfg, N, E, s, f0, chain, p0),
                "split_sum_dominant": lambda: si.specular_ibl_split_sum(cfg, N, E, s, f0, chain, p0, dominant=True),
                "split_sum_fitted": lambda: si.specular_ibl_split_sum_fitted(cfg, N, E, s, f0, chain, p0),
                "split_sum": lambda: si.specular_ibl_split_sum_taps(cfg, N, E, s, f0, chain, p0),
                "importance": lambda: si.specular_ibl_importance(cfg, N, E, s, f0, chain, p0, samples)}[mode]()
    return {"split_sum_classic": lambda: si.specular_ibl_split_sum_ggx(N, E, r, f0, chain, p0),
            "split_sum_dominant": lambda: si.specular_ibl_split_sum_ggx(N, E, r, f0, chain, p0, dominant=True),
            "split_sum_fitted": lambda: si.specular_ibl_split_sum_fitted_ggx(N, E, r, f0, chain, p0),
            "split_sum": lambda: si.specular_ibl_split_sum_taps_ggx(N, E, r, f0, chain, p0),
            "importance": lambda: si.specular_ibl_importance_ggx(N, E, r, f0, chain, p0, samples)}[mode]()


@pytest.mark.parametrize("mode", CHOICES["specular_ibl"])
@pytest.mark.parametrize("lobe, value", [("blinn_phong", 40.0), ("ggx", 0.35)])
def test_the_ladder_is_the_per_lobe_functions(lobe, value, mode):
    cfg = replace(BASE, specular=lobe, specular_ibl=mode)
    N, E = _directions()
    chain, p0, f0 = _chain(), 2000.0, np.array([0.04, 0.5, 1.0])
    params = {"shininess": value, "roughness": value, "ibl_samples": 16}
    got = lobe_ibl(cfg, params, N, E, f0, chain, p0)
    want = _old(cfg, N, E, f0, chain, p0, s=value, r=value)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)


LOBES = [(v, {"roughness": 0.35, "shininess": 40.0}) for v in CHOICES["specular"]]


@pytest.mark.gpu
@pytest.mark.parametrize("mode", CHOICES["specular_ibl"])
@pytest.mark.parametrize("lobe", CHOICES["specular"])
def test_gpu_ladder_matches_numpy_for_every_lobe(lobe, mode, gl_ctx):
    from lookdev.registry.param import ParamValues
    from lookdev.registry.parameters import ALL as ALL_PARAMS

    from test_specular_ibl import directions, environment, gpu_specular_ibl

    cfg = replace(BASE, specular=lobe, specular_ibl=mode)
    values = ParamValues.defaults(ALL_PARAMS)
    values.update({"roughness": 0.35, "shininess": 40.0, "ibl_samples": 16, "f0": (0.04, 0.5, 1.0)})
    N, E = directions(200)
    gpu, chain, p0 = gpu_specular_ibl(gl_ctx, cfg, environment(), N, E, values.values)
    ref = lobe_ibl(cfg, values.values, N, E, np.array([0.04, 0.5, 1.0]), chain, p0)
    assert np.all(np.isfinite(gpu)) and np.all(gpu >= 0.0)
    err = np.sqrt(np.mean((gpu - ref) ** 2) / np.mean(ref ** 2))
    assert err < 3e-3, err
