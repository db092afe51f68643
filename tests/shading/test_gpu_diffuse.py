"""GPU (shaders/material/diffuse.glsl, fp32) against the numpy twins (lookdev/shading/diffuse.py, float64).

Error metric: max |gpu − ref| / max(|ref|, 1e-3·max|ref|) ≤ 1e-4 per model and parameter set, ref from the
float32-rounded inputs the GPU sees. Directions: lookdev.shading.directions.direction_grid (N = +z), which holds
normal incidence, N·L and N·E at 1e-6 and 0, and the horizon pair L = −E.
"""

from __future__ import annotations

import numpy as np
import pytest

from lookdev.environment import sh
from lookdev.registry.config import CHOICES, ShaderConfig, uniform_scope
from lookdev.registry.models import DIFFUSE
from lookdev.render.gpu_eval import eval_direct, eval_glsl
from lookdev.shading import albedo, diffuse_ibl
from lookdev.shading import diffuse as d
from lookdev.shading import model
from lookdev.shading.directions import direction_grid

pytestmark = pytest.mark.gpu

TOL = 1e-4
INCLUDE = ["material/diffuse.glsl"]
SIGMAS = (0.0, 0.25, 1.0, 3.0)
SHININESSES = (0.0, 2.0, 50.0, 1e4)
MODELS = {  # GLSL function -> (numpy twin, parameter values)
    "lambert": (lambda N, L, E, rho, p: d.lambert(N, L, E, rho), (0.0,)),
    "on_full": (d.on_full, SIGMAS),
    "on_qualitative": (d.on_qualitative, SIGMAS),
    "on_qualitative_shininess": (d.on_qualitative_shininess, SHININESSES),
    "on_eq24": (d.on_eq24, SIGMAS),
    "on_eq24_shininess": (d.on_eq24_shininess, SHININESSES),
    "on_eq25": (d.on_eq25, SIGMAS),
    "on_eq25_shininess": (d.on_eq25_shininess, SHININESSES),
    "fon": (d.fon, SIGMAS),
    "eon": (d.eon, SIGMAS),
}


def _f32(x):
    return np.asarray(x, np.float32).astype(np.float64)


def _rel_error(gpu, ref):
    floor = 1e-3 * max(np.abs(ref).max(), 1e-30)
    return (np.abs(gpu - ref) / np.maximum(np.abs(ref), floor)).max()


@pytest.fixture(scope="module")
def grid():
    dirs = direction_grid(10, 12)
    rng = np.random.default_rng(7)
    rho = _f32(rng.uniform(0.0, 1.0, (len(dirs), 3)))
    return _f32(dirs[:, 0]), _f32(dirs[:, 1]), rho


@pytest.mark.parametrize("name", sorted(MODELS))
def test_models_match_numpy_on_direction_grid(name, grid, gl_ctx):
    numpy_model, values = MODELS[name]
    L, E, rho = grid
    N = np.tile([0.0, 0.0, 1.0], (len(L), 1))
    p = np.concatenate([np.full(len(L), v) for v in values])
    L, E, N, rho = (np.tile(a, (len(values), 1)) for a in (L, E, N, rho))
    gpu = eval_glsl(INCLUDE, f"{name}(N, L, E, rho, param)" if name != "lambert" else "lambert(N, L, E, rho)",
                    dict(N=N, L=L, E=E, rho=rho, param=p), ShaderConfig().defines(), ctx=gl_ctx)
    ref = numpy_model(N, L, E, rho, p)
    assert np.all(np.isfinite(gpu)) and np.all(gpu >= 0.0)
    n = len(p) // len(values)
    for k, v in enumerate(values):
        part = slice(k * n, (k + 1) * n)
        assert _rel_error(gpu[part], ref[part]) <= TOL, (name, v)


@pytest.mark.parametrize("cfg", [ShaderConfig(diffuse=m, roughness_source=r) for m in CHOICES["diffuse"]
                                 for r in ("sigma", "shininess")], ids=lambda c: f"{c.diffuse}-{c.roughness_source}")
def test_dispatcher_matches_numpy(cfg, grid, gl_ctx):
    L, E, rho = grid
    rng = np.random.default_rng(8)
    sigma, shininess = _f32(rng.uniform(0.0, 1.5, len(L))), _f32(rng.uniform(0.0, 300.0, len(L)))
    own = cfg.variant("diffuse").declares         # a model's own parameters: uniforms, at their defaults
    gpu = eval_glsl(INCLUDE, "diffuse_radiance(vec3(0.0, 0.0, 1.0), L, E, rho, sigma, shininess)",
                    dict(L=L, E=E, rho=rho, sigma=sigma, shininess=shininess), cfg.defines(), ctx=gl_ctx,
                    params=(own, {}))
    with uniform_scope({p.uniform: _f32(p.default) for p in own}):
        ref = d.diffuse_radiance(cfg, [0.0, 0.0, 1.0], L, E, rho, sigma, shininess)
    assert _rel_error(gpu, ref) <= TOL


@pytest.mark.parametrize("diffuse", CHOICES["diffuse"])
def test_material_direct_diffuse_only_matches_numpy(diffuse, gl_ctx):
    """The integrated path: material_direct with the specular compiled out is the diffuse model."""
    cfg = ShaderConfig(diffuse=diffuse, has_specular=False, has_env=False)
    params = {"base_color": (0.9, 0.5, 0.2), "sigma": 0.8}
    dirs = _f32(direction_grid(8, 8))
    gpu = eval_direct(cfg, params, dirs, ctx=gl_ctx)
    ref = model.direct(cfg, params, [0.0, 0.0, 1.0], dirs[:, 0], dirs[:, 1])
    assert _rel_error(gpu, ref) <= TOL


GRACE = np.array([  # equations.md §4, Grace Cathedral radiance coefficients L_lm
    [0.78908, 0.43710, 0.54161], [0.39499, 0.34989, 0.60488], [-0.33974, -0.18236, -0.26940],
    [-0.29213, -0.05562, 0.00944], [-0.11141, -0.05090, -0.12231], [-0.26240, -0.22401, -0.47479],
    [-0.15570, -0.09471, -0.14733], [0.56014, 0.21444, 0.13915], [0.21205, -0.05432, -0.30374],
])


def _ibl_inputs(bands):
    rng = np.random.default_rng(9)
    n = 2048
    N = _f32(rng.normal(size=(n, 3)))
    E = rng.normal(size=(n, 3))
    E[: n // 4] = N[: n // 4] + 0.02 * rng.normal(size=(n // 4, 3))  # near N·E = 1
    half = slice(n // 4, n // 2)  # grazing: E in the tangent plane of N
    E[half] -= (np.sum(E[half] * N[half], -1) / np.sum(N[half] * N[half], -1))[:, None] * N[half]
    coeffs = np.zeros((bands * bands, 3))
    coeffs[: min(9, bands * bands)] = GRACE[: bands * bands]
    coeffs[9:] = 0.05 * rng.normal(size=(max(bands * bands - 9, 0), 3))
    rho = _f32(rng.uniform(0.0, 1.0, (n, 3)))
    return N, _f32(E), rho, _f32(rng.uniform(0.0, 1.5, n)), _f32(rng.uniform(0.0, 300.0, n)), coeffs


SIGMA_MODELS = [v.name for v in DIFFUSE.values if v.reads_sigma]   # the models sh_diffuse adapts (declared)
IBL_CONFIGS = [ShaderConfig(diffuse="lambert")] + [
    ShaderConfig(diffuse=m, sh_diffuse=mode) for m in SIGMA_MODELS for mode in CHOICES["sh_diffuse"]
] + [ShaderConfig(diffuse=m, sh_diffuse=mode, roughness_source="shininess")
     for m in SIGMA_MODELS for mode in ("eq28_29", "exact")] + [
    ShaderConfig(diffuse="on_eq25", sh_diffuse="eq28_29", sh_bands=2),
    ShaderConfig(diffuse="on_full", sh_diffuse="eq28_29_half", sh_bands=5),
]


@pytest.mark.parametrize("cfg", IBL_CONFIGS,
                         ids=lambda c: f"{c.diffuse}-{c.sh_diffuse}-{c.roughness_source}-{c.sh_bands}")
def test_diffuse_ibl_matches_numpy(cfg, gl_ctx):
    N, E, rho, sigma, shininess, coeffs = _ibl_inputs(cfg.sh_bands)
    u_sh = [tuple(float(c) for c in row) for row in sh.prescaled(coeffs)]
    gpu = eval_glsl(INCLUDE, "diffuse_ibl(N, E, rho, sigma, shininess)",
                    dict(N=N, E=E, rho=rho, sigma=sigma, shininess=shininess), cfg.defines(),
                    uniforms={"u_sh": u_sh}, ctx=gl_ctx, tables=True)
    ref = diffuse_ibl.diffuse_ibl(cfg, N, E, rho, sigma, shininess, lambda n: sh.irradiance_bands(coeffs, n))
    assert np.all(np.isfinite(gpu)) and np.all(gpu >= 0.0)
    assert _rel_error(gpu, ref) <= TOL


def test_albedo_and_scale_functions_match_numpy(gl_ctx):
    mu = _f32(np.concatenate([np.linspace(0.0, 1.0, 513), [1e-6, 1e-4, 0.999999]]))
    rng = np.random.default_rng(11)
    sigma = _f32(rng.uniform(0.0, 2.0, len(mu)))
    defines = ShaderConfig().defines()
    cases = {
        "on_albedo_g_plus(mu, diffuse_sine(mu))": d._g_plus(mu), "on_albedo_g_fujii(mu, diffuse_sine(mu))":
        d._g_fujii(mu),
        "on_full_k_fit(mu)": albedo.on_full_k_fit(mu), "diffuse_acos(2.0 * mu - 1.0)": np.arccos(2.0 * mu - 1.0),
        "diffuse_eq29_scale(sigma, mu, false)": diffuse_ibl.eq29_scale(sigma, mu),
        "diffuse_eq29_scale(sigma, mu, true)": diffuse_ibl.eq29_scale(sigma, mu, half=True),
        "diffuse_sigma_from_shininess(100.0 * sigma)": d.sigma_from_shininess(100.0 * sigma),
    }
    for expr, ref in cases.items():
        gpu = eval_glsl(INCLUDE, expr, dict(mu=mu, sigma=sigma), defines, out_components=1, ctx=gl_ctx)[:, 0]
        assert _rel_error(gpu, ref) <= TOL, expr
