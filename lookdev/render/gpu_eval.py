"""Evaluate GLSL on the GPU for arrays of inputs: the harness behind `lookdev eval`, the GPU-vs-numpy tests and
the BRDF plots. Each element is one fragment of a float32 render target; nothing is rasterised but a
full-screen triangle.
"""

from __future__ import annotations

from dataclasses import replace

import moderngl
import numpy as np

from ..registry.config import ShaderConfig, tables, used_param_decls
from ..errors import LookdevError
from .context import headless_context
from .shaderlib import ProgramSpec, material_spec, shared_cache, uniform_declarations
from .uniforms import write_uniforms

_WIDTH = 1024
_FIRST_TABLE_UNIT = 4   # the declared tables eval_glsl(tables=True) binds: units 4 .. 4 + len(tables()) - 1
# the inputs' units: above the caller's own samplers (below 16) and above every declared table, however many the
# registry declares
_FIRST_INPUT_UNIT = max(16, _FIRST_TABLE_UNIT + len(tables()))


def _grid(n: int) -> tuple[int, int]:
    width = min(_WIDTH, max(1, n))
    return width, -(-n // width)


def _pad(array: np.ndarray, width: int, rows: int) -> np.ndarray:
    flat = np.zeros((width * rows,) + array.shape[1:], np.float32)
    flat[: len(array)] = array
    return flat


def _bind_tables(ctx, program) -> list:
    """Upload and bind every pre-integrated table a model declares (lookdev/registry/models.py `tables`) that `program`
    samples, from its builder, at the units from _FIRST_TABLE_UNIT; returns the textures to release."""
    import importlib

    from ..registry.config import tables

    out = []
    for unit, (sampler, builder) in enumerate(tables().items(), start=_FIRST_TABLE_UNIT):
        if sampler not in program:
            continue
        module, _, function = builder.partition(":")
        t = np.ascontiguousarray(getattr(importlib.import_module(module), function)(), np.float32)
        tex = ctx.texture((t.shape[1], t.shape[0]), t.shape[2], t.tobytes(), dtype="f4")
        tex.use(unit)
        program[sampler].value = unit
        out.append(tex)
    return out


def _run(ctx, program, textures: dict[str, tuple[np.ndarray, tuple[int, int]]], size: tuple[int, int],
         tables: bool = False) -> np.ndarray:
    target = ctx.texture(size, 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[target])
    uploaded = []
    try:
        if tables:
            uploaded += _bind_tables(ctx, program)
        for unit, (name, (data, tex_size)) in enumerate(textures.items(), start=_FIRST_INPUT_UNIT):
            comps = data.shape[-1] if data.ndim > 1 else 1
            tex = ctx.texture(tex_size, comps, np.ascontiguousarray(data, np.float32).tobytes(), dtype="f4")
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            tex.use(unit)
            uploaded.append(tex)
            if name in program:
                program[name].value = unit
        fbo.use()
        ctx.viewport = (0, 0) + size
        vao = ctx.vertex_array(program, [])
        vao.render(mode=ctx.TRIANGLES, vertices=3)
        out = np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32).reshape(size[1], size[0], 4)
        vao.release()
        return out.reshape(-1, 4).copy()
    finally:
        for tex in uploaded:
            tex.release()
        fbo.release()
        target.release()


def check_dirs(dirs: np.ndarray) -> np.ndarray:
    dirs = np.asarray(dirs, dtype=np.float64)
    if dirs.ndim != 3 or dirs.shape[1:] != (2, 3):
        raise LookdevError(f"direction pairs must have shape (n, 2, 3) (L and E per row), got {dirs.shape}")
    if len(dirs) == 0:
        raise LookdevError("direction pairs are empty")
    if not np.all(np.isfinite(dirs)):
        raise LookdevError("direction pairs contain NaN or Inf")
    return dirs


def eval_direct(cfg: ShaderConfig, params: dict, dirs: np.ndarray, ctx=None) -> np.ndarray:
    """GPU: outgoing radiance per unit irradiance (f_r * N.L) of `cfg` for each (L, E) pair, N = +z."""
    dirs = check_dirs(dirs)
    ctx = ctx or headless_context()
    cfg = replace(cfg, has_env=False, light_count=1)
    program = shared_cache(ctx).get(material_spec("eval/direct.frag", cfg))
    write_uniforms(program, used_param_decls(cfg), params)
    width, rows = _grid(len(dirs))
    packed = _pad(dirs.astype(np.float32), width, rows).reshape(rows, width, 2, 3)
    packed = packed.transpose(0, 2, 1, 3).reshape(rows * 2, width, 3)
    out = _run(ctx, program, {"t_dirs": (packed, (width, rows * 2))}, (width, rows))
    return out[: len(dirs), :3].astype(np.float64)


_GLSL_VEC = {1: "float", 2: "vec2", 3: "vec3", 4: "vec4"}
_SWIZZLE = {1: ".x", 2: ".xy", 3: ".xyz", 4: ""}


def eval_glsl(includes: list[str], expr: str, inputs: dict[str, np.ndarray], defines: dict | None = None,
              out_components: int = 3, prelude: list[str] | None = None, uniforms: dict | None = None,
              ctx=None, tables: bool = False, params: tuple | None = None) -> np.ndarray:
    """GPU: evaluate the GLSL expression `expr` once per element of `inputs`.

    inputs: name -> array of shape (n,) or (n, k), k <= 4; each is visible in `expr` as a local variable of type
    float/vec2/vec3/vec4. includes: files under shaders/ to include first. tables: bind the declared pre-integrated
    tables the program samples (else the caller binds its own; units below 4 are the caller's). params: (decls,
    values), declared parameters, declared as uniforms before the includes and written from values (their
    defaults where absent) as the renderer writes them. Returns (n, out_components) float64.
    """
    ctx = ctx or headless_context()
    arrays = {k: np.asarray(v, np.float32) for k, v in inputs.items()}
    n = {len(a) for a in arrays.values()}
    if len(n) != 1:
        raise LookdevError(f"eval_glsl inputs must share their length, got {sorted(n)}")
    n = n.pop()
    width, rows = _grid(n)
    lines = ["#version 450 core"] + [f'#include "{inc}"' for inc in includes]
    fetch = []
    textures = {}
    for name, array in arrays.items():
        comps = 1 if array.ndim == 1 else array.shape[1]
        lines.append(f"uniform sampler2D t_in_{name};")
        fetch.append(f"    {_GLSL_VEC[comps]} {name} = texelFetch(t_in_{name}, p, 0){_SWIZZLE[comps]};")
        textures[f"t_in_{name}"] = (_pad(array.reshape(n, comps), width, rows), (width, rows))
    out_type = _GLSL_VEC[out_components]
    pad = {1: "vec4({}, 0.0, 0.0, 0.0)", 2: "vec4({}, 0.0, 0.0)", 3: "vec4({}, 0.0)", 4: "{}"}[out_components]
    lines += ["out vec4 o_color;", "void main() {", "    ivec2 p = ivec2(gl_FragCoord.xy);", *fetch,
              f"    {out_type} r = {expr};", f"    o_color = {pad.format('r')};", "}"]
    decls, values = params if params is not None else ((), {})
    spec = ProgramSpec.of("render/fullscreen.vert", "<eval>", defines, (*uniform_declarations(decls), *(prelude or ())),
                          generated={"<eval>": "\n".join(lines)})
    program = shared_cache(ctx).get(spec)
    write_uniforms(program, decls, values)
    for name, value in (uniforms or {}).items():
        if name in program:
            program[name].value = value
    out = _run(ctx, program, textures, (width, rows), tables)
    return out[:n, :out_components].astype(np.float64)
