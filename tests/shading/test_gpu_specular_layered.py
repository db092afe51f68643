"""GPU (GLSL, fp32, EGL / Mesa llvmpipe) against the float64 numpy twins: Eq 1 specular, the layered model, the
AmbientBRDF lookup, E3 and the layered IBL.

Error measure, for each configuration over its whole direction grid: with scale = max |ref| over the grid,
    rel = max over samples and channels of |gpu - ref| / max(|ref|, 1e-3 scale)
i.e. relative where the response matters and absolute (relative to a thousandth of the peak) where it is ~0.
The bound is 1e-4 everywhere. fp32 limits it: the lobe (n.h)^s amplifies the rounding of n.h by s, so the coat at
s = 1000 measures ~6e-5 on this grid (the Lambert/single-layer programs ~3e-6, the IBL ones < 2e-6).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from lookdev import SHADER_DIR
from lookdev.environment import sh
from lookdev.registry.config import CONFIGS, used_param_decls
from lookdev.render.gpu_eval import eval_direct, eval_glsl
from lookdev.render.shaderlib import preprocess, uniform_declarations
from lookdev.shading import ambient_brdf as ab
from lookdev.shading import layered as ly
from lookdev.shading import model
from lookdev.shading.directions import direction_grid
from lookdev.registry.parameters import BY_NAME as PARAMS
from lookdev.render.uniforms import write_uniforms

pytestmark = pytest.mark.gpu

Z = np.array([0.0, 0.0, 1.0])
DIRS = direction_grid(8, 8)
SINGLE = CONFIGS["bp-lambert"][0]
LAYERED = CONFIGS["layered-bp-lambert"][0]
VARIANTS = {
    "bp-exact": SINGLE,
    "bp-linear": replace(SINGLE, normalization="linear"),
    "bp-no-specular": replace(SINGLE, has_specular=False),
    "bp-oren-nayar": CONFIGS["bp-oren-nayar"][0],
    "layered-exact-exact": LAYERED,
    "layered-linear-norm": replace(LAYERED, normalization="linear"),
    "layered-abs-none": replace(LAYERED, absorption="none"),
    "layered-abs-linear": replace(LAYERED, absorption="linear"),
    "layered-fresnel-constant": replace(LAYERED, bottom_fresnel="constant"),
    "layered-abs-linear-constant": replace(LAYERED, absorption="linear", bottom_fresnel="constant"),
    "layered-solo-top": replace(LAYERED, layer_solo="top"),
    "layered-solo-bottom": replace(LAYERED, layer_solo="bottom"),
    "layered-oren-nayar": CONFIGS["layered-bp-oren-nayar"][0],
    "layered-debug-specular": replace(LAYERED, debug_view="specular"),
}


def _params(cfg, **values):
    """Declared defaults, except base_ior = 1.9: a bottom index well away from the coat's, so the bottom
    specular is large (an index-matched bottom, n1 = n2, reflects nothing) and its errors are visible."""
    p = {name: np.asarray(PARAMS[name].default, dtype=np.float64) for name in cfg.used_params()}
    if "base_ior" in p:
        p["base_ior"] = np.asarray(1.9)
    p.update({k: np.asarray(v, dtype=np.float64) for k, v in values.items() if k in p})
    return p


def _rel_error(gpu, ref):
    scale = np.abs(ref).max()
    return float(np.max(np.abs(gpu - ref) / np.maximum(np.abs(ref), 1e-3 * scale)))


@pytest.mark.parametrize("name", sorted(VARIANTS))
def test_material_direct_matches_numpy(name, gl_ctx):
    cfg = replace(VARIANTS[name], has_env=False)
    p = _params(cfg)
    gpu = eval_direct(cfg, {k: v.tolist() for k, v in p.items()}, DIRS, ctx=gl_ctx)
    ref = model.direct(cfg, p, Z, DIRS[:, 0], DIRS[:, 1])
    assert np.abs(ref).max() > 0.0
    assert _rel_error(gpu, ref) < 1e-4


STIFF = [dict(shininess=0.0, coat_shininess=0.0), dict(shininess=1e5, coat_shininess=1e5),
         dict(coat_absorption=(10.0, 10.0, 10.0)), dict(coat_absorption=(0.0, 0.0, 0.0)),
         dict(f0=(1.0, 1.0, 1.0)), dict(f0=(0.0, 0.0, 0.0)), dict(coat_ior=1.5, base_ior=1.5),
         dict(coat_ior=0.5), dict(coat_ior=1.0, base_ior=1.0), dict(base_color=(1.0, 1.0, 1.0))]


@pytest.mark.parametrize("values", STIFF, ids=lambda v: ",".join(f"{k}={v[k]}" for k in v))
def test_stiff_parameters_match_numpy(values, gl_ctx):
    for cfg in (SINGLE, LAYERED, replace(LAYERED, absorption="linear", bottom_fresnel="constant")):
        cfg = replace(cfg, has_env=False)
        p = _params(cfg, **values)
        gpu = eval_direct(cfg, {k: v.tolist() for k, v in p.items()}, DIRS, ctx=gl_ctx)
        ref = model.direct(cfg, p, Z, DIRS[:, 0], DIRS[:, 1])
        assert np.all(np.isfinite(gpu)) and np.all(gpu >= 0.0)
        assert _rel_error(gpu, ref) < 1e-4, cfg.label()


def test_unnormalised_and_back_facing_inputs(gl_ctx):
    cfg = replace(LAYERED, has_env=False)
    p = _params(cfg)
    dirs = np.concatenate([2.0 * DIRS, DIRS * np.array([1.0, 1.0, -1.0])])   # long vectors, mirrored below N
    gpu = eval_direct(cfg, {k: v.tolist() for k, v in p.items()}, dirs, ctx=gl_ctx)
    ref = model.direct(cfg, p, Z, dirs[:, 0], dirs[:, 1])
    assert np.all(np.isfinite(gpu)) and np.all(gpu >= 0.0)
    assert _rel_error(gpu, ref) < 1e-4


# -- building blocks through eval_glsl -----------------------------------------------------------------------------
def test_e3_and_fresnel_helpers(gl_ctx):
    defines = replace(LAYERED, has_env=False).defines()
    x = np.concatenate([np.linspace(0.0, 10.0, 401), [0.999999, 1.0]])
    gpu = eval_glsl(["material/layered.glsl"], "expint_e3(x)", {"x": x}, defines, 1, ctx=gl_ctx)[:, 0]
    np.testing.assert_allclose(gpu, ly.expint_e3(x), rtol=2e-5, atol=0)
    c = np.linspace(0.0, 1.0, 201)
    for eta in (0.5, 1.0, 1.33333, 1.5, 3.0):
        e = np.full_like(c, eta)
        f = eval_glsl(["material/layered.glsl"], "vec2(fresnel_dielectric(c, e), fresnel_transmittance(c, e))",
                      {"c": c, "e": e}, defines, 2, ctx=gl_ctx)
        np.testing.assert_allclose(f[:, 0], ly.fresnel_dielectric(c, eta), rtol=1e-5, atol=1e-7)
        np.testing.assert_allclose(f[:, 1], ly.fresnel_transmittance(c, eta), rtol=1e-5, atol=1e-7)
    n1 = np.array([0.5, 0.9, 1.0, 1.2, 1.5, 3.0])
    gpu = eval_glsl(["material/layered.glsl"], "mean_top_transmittance(n)", {"n": n1}, defines, 1, ctx=gl_ctx)
    np.testing.assert_allclose(gpu[:, 0], ly.mean_top_transmittance(n1), rtol=1e-5)


# -- programs with textures: AmbientBRDF and material_ibl -------------------------------------------------------------
ENV_STANDIN = """// test stand-in for the renderer's env_specular: an analytic function of R and s
vec3 env_specular(vec3 R, float s) {
    return vec3(1.0 + 0.5 * R.x, 1.0 + 0.3 * R.y + 0.05 * log2(1.0 + s), 1.2 - 0.4 * R.z);
}
"""


def env_standin(R, s):
    s = np.broadcast_to(np.asarray(s, dtype=np.float64), R.shape[:1])
    return np.stack([1.0 + 0.5 * R[:, 0], 1.0 + 0.3 * R[:, 1] + 0.05 * np.log2(1.0 + s), 1.2 - 0.4 * R[:, 2]], -1)


def _program(ctx, body: str, inputs: dict, defines: dict, prelude: list[str]):
    lines = ["#version 450 core", '#include "material/material.glsl"']
    lines += [f"uniform sampler2D t_in_{name};" for name in inputs]
    lines += ["out vec4 o_color;", "void main() {", "    ivec2 p = ivec2(gl_FragCoord.xy);"]
    lines += [f"    vec4 {name} = texelFetch(t_in_{name}, p, 0);" for name in inputs]
    lines += [f"    o_color = {body};", "}"]
    entry = "\n".join(lines)
    virtual = (SHADER_DIR / "<test>").resolve()
    env = (SHADER_DIR / "environment/env_specular.glsl").resolve()

    def reader(path):
        if path == virtual:
            return entry
        if path == env:
            return ENV_STANDIN
        return path.read_text(encoding="utf-8")

    fs = preprocess("<test>", defines, prelude, reader=reader)
    vs = preprocess("render/fullscreen.vert")
    return ctx.program(vertex_shader=vs.text, fragment_shader=fs.text)


def _render(ctx, program, inputs: dict, extra_textures: dict) -> np.ndarray:
    import moderngl

    n = len(next(iter(inputs.values())))
    textures = []
    try:
        for unit, (name, data) in enumerate(list(inputs.items()) + list(extra_textures.items())):
            data = np.asarray(data, np.float32)
            if name in inputs:
                padded = np.zeros((n, 4), np.float32)
                padded[:, : data.shape[1]] = data
                data, size = padded, (n, 1)
            else:
                size = (data.shape[1], data.shape[0])
            tex = ctx.texture(size, data.shape[-1], np.ascontiguousarray(data).tobytes(), dtype="f4")
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            tex.use(unit)
            textures.append(tex)
            uniform = f"t_in_{name}" if name in inputs else name
            if uniform in program:
                program[uniform].value = unit
        target = ctx.texture((n, 1), 4, dtype="f4")
        fbo = ctx.framebuffer(color_attachments=[target])
        fbo.use()
        ctx.viewport = (0, 0, n, 1)
        vao = ctx.vertex_array(program, [])
        vao.render(mode=ctx.TRIANGLES, vertices=3)
        out = np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32).reshape(n, 4).astype(np.float64)
        vao.release()
        fbo.release()
        target.release()
        return out
    finally:
        for tex in textures:
            tex.release()


def test_ambient_brdf_lookup_matches_numpy(gl_ctx):
    rng = np.random.default_rng(11)
    mu = np.concatenate([rng.uniform(0.0, 1.0, 400), [0.0, 1.0, 1e-6, -0.2]])
    s = np.concatenate([np.exp(rng.uniform(0.0, np.log(1e5), 400)), [0.0, 1e5, 3.0, 64.0]])
    for cfg in (SINGLE, replace(SINGLE, normalization="linear")):
        program = _program(gl_ctx, "vec4(ambient_brdf(q.x, q.y), ambient_specular(q.x, q.y, vec3(0.04)).x, 0.0)",
                           {"q": np.stack([mu, s], -1)}, cfg.defines(),
                           uniform_declarations(used_param_decls(cfg)))
        out = _render(gl_ctx, program, {"q": np.stack([mu, s], -1)}, {"t_ambient_brdf": ab.table()})
        np.testing.assert_allclose(out[:, :2], ab.ambient_brdf_lookup(mu, s), rtol=1e-4, atol=1e-6)
        np.testing.assert_allclose(out[:, 2], ab.ambient_specular(cfg, mu, s, np.full(3, 0.04))[:, 0],
                                   rtol=1e-4, atol=1e-6)


IBL_VARIANTS = {
    "bp": SINGLE,
    "bp-linear": replace(SINGLE, normalization="linear"),
    "bp-oren-nayar": CONFIGS["bp-oren-nayar"][0],
    "layered-exp": LAYERED,
    "layered-linear-ibl": replace(LAYERED, layered_ibl="linear"),
    "layered-linear-constant": replace(LAYERED, absorption="linear", layered_ibl="linear",
                                       bottom_fresnel="constant"),
    "layered-abs-none": replace(LAYERED, absorption="none"),
    "layered-solo-bottom": replace(LAYERED, layer_solo="bottom"),
    "layered-refracted": replace(LAYERED, layered_ibl="refracted"),
    "layered-refracted-constant": replace(LAYERED, layered_ibl="refracted", bottom_fresnel="constant"),
}


@pytest.mark.parametrize("name", sorted(IBL_VARIANTS))
def test_material_ibl_matches_numpy(name, gl_ctx):
    cfg = replace(IBL_VARIANTS[name], has_env=True)
    rng = np.random.default_rng(5)
    coeffs = rng.normal(0.0, 0.3, (cfg.sh_bands ** 2, 3))
    coeffs[0] = 2.0                                     # a positive environment
    E = DIRS[:, 1]
    N = np.broadcast_to(Z, E.shape)
    p = _params(cfg, coat_absorption=(0.05, 0.3, 1.0))
    decls = used_param_decls(cfg)
    program = _program(gl_ctx, "vec4(material_ibl(N.xyz, E.xyz), 1.0)", {"N": N, "E": E}, cfg.defines(),
                       uniform_declarations(decls))
    write_uniforms(program, decls, {k: v.tolist() for k, v in p.items()})
    program["u_sh"].value = [tuple(float(c) for c in row) for row in sh.prescaled(coeffs)]
    gpu = _render(gl_ctx, program, {"N": N, "E": E}, {"t_ambient_brdf": ab.table()})[:, :3]
    ref = model.ibl(cfg, p, N, E, lambda n: sh.irradiance_bands(coeffs, n), env_standin)
    assert np.all(np.isfinite(gpu)) and np.all(gpu >= 0.0)
    assert _rel_error(gpu, ref) < 1e-4
