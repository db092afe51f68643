"""The renderer: draws a scene into a framebuffer it is given. It knows nothing of windows; the headless job
(`lookdev.headless`) and the viewer (`lookdev.viewer`) are its two front doors.

Passes, deferred: geometry (the G-buffer: depth, normal, position; reused while mesh and camera are still) ->
surface (the material once per covered pixel: direct lights + IBL, linear HDR) -> background (the environment,
optionally blurred, only where no surface is) -> display (exposure, tone mapping, sRGB). Work a scene does not
need is not done: without an environment there is no SH projection, no prefiltering and no IBL code; the
prefiltered chain is built the first time a program or the background samples it.
"""

from __future__ import annotations

import contextlib
import importlib
import time
from dataclasses import dataclass, field

import moderngl
import numpy as np

from .camera import gl_matrix
from .config import ShaderConfig, tables, used_param_decls
from .gl import headless_context
from .prefilter import PrefilteredEnvironment
from .shaderlib import ProgramCache, ProgramSpec, material_spec, uniform_declarations
from .shading.params import BY_NAME as PARAMS
from .tonemap import tonemap_defines
from .uniforms import write_uniforms

NO_ENV_BACKGROUND = (0.18, 0.18, 0.18)   # linear grey behind the mesh when there is no environment
_ENV_PARAMS = [PARAMS[n] for n in ("env_rotation", "env_intensity", "background_blur")]
_UNIT_ENV, _UNIT_HDR, _UNIT_NORMAL, _UNIT_POSITION, _UNIT_TABLES = 0, 2, 3, 4, 5
_UNIT_IRRADIANCE = 1       # the irradiance table of diffuse_ibl = irradiance_map
TABLES = tables()          # the pre-integrated tables the models declare: sampler -> builder


class EnvironmentResources:
    """An environment's derived data, each computed on first use and kept."""

    def __init__(self, ctx, programs: ProgramCache, env):
        self.ctx, self.programs, self.env = ctx, programs, env
        self._coeffs: dict[int, np.ndarray] = {}
        self._rotated: dict[tuple[int, float], np.ndarray] = {}
        self._prefiltered: PrefilteredEnvironment | None = None
        self._irradiance = None
        self.sh_projections = 0

    def sh(self, bands: int, rotation_deg: float) -> np.ndarray:
        from . import sh

        key = (bands, float(rotation_deg))
        if key not in self._rotated:
            if bands not in self._coeffs:
                self._coeffs[bands] = self.env.sh_coefficients(bands)   # full resolution if reduced
                self.sh_projections += 1
            self._rotated = {k: v for k, v in self._rotated.items() if k[0] != bands}  # keep one rotation
            self._rotated[key] = sh.rotate_y(self._coeffs[bands], rotation_deg)
        return self._rotated[key]

    @property
    def prefiltered(self) -> PrefilteredEnvironment:
        if self._prefiltered is None:
            self._prefiltered = PrefilteredEnvironment(self.ctx, self.programs, self.env.radiance)
        return self._prefiltered

    @property
    def irradiance_map(self):
        """The exact irradiance table (lookdev/irradiance.py), built on first use."""
        if self._irradiance is None:
            from .irradiance import IrradianceMap

            self._irradiance = IrradianceMap(self.ctx, self.programs, self.env.radiance)
        return self._irradiance

    @property
    def is_prefiltered(self) -> bool:
        return self._prefiltered is not None

    def release(self) -> None:
        if self._prefiltered is not None:
            self._prefiltered.release()
        if self._irradiance is not None:
            self._irradiance.release()


class MeshBuffers:
    def __init__(self, ctx, mesh):
        self.mesh = mesh
        data = np.hstack([mesh.positions, mesh.normals]).astype("f4")
        self.vbo = ctx.buffer(data.tobytes())
        self.ibo = ctx.buffer(np.ascontiguousarray(mesh.indices, np.uint32).tobytes())
        self.vaos: dict[int, moderngl.VertexArray] = {}
        self.ctx = ctx
        scale = 1.0 / mesh.local_radius      # loaded meshes are framed already (mesh.frame64): about identity
        model = np.eye(4)
        model[:3, :3] *= scale
        model[:3, 3] = -np.asarray(mesh.local_center) * scale
        self.model = model

    def vao(self, program) -> moderngl.VertexArray:
        vao = self.vaos.get(program.glo)
        if vao is None:
            vao = self.ctx.vertex_array(program, [(self.vbo, "3f 3f", "in_position", "in_normal")],
                                        index_buffer=self.ibo, index_element_size=4)
            self.vaos[program.glo] = vao
        return vao

    def release(self) -> None:
        for vao in self.vaos.values():
            vao.release()
        self.vbo.release()
        self.ibo.release()


@dataclass
class PassTimes:
    """Finish-fenced wall-clock milliseconds of each pass of the last measured frame."""

    ms: dict[str, float] = field(default_factory=dict)


class Renderer:
    def __init__(self, ctx=None, programs: ProgramCache | None = None, timer=None):
        """`programs`: the program cache to build from: the viewer's reloading one, or the context's shared cache
        (lookdev.shaderlib.shared_cache) that `lookdev eval` and the Monte Carlo integrator use, as the report
        does; by default a cache of its own (a headless job run while a window's context is current, as the
        viewer's tests do, must not draw with programs of another context).
        `timer`: an optional pass timer (the viewer's GPU-query / fenced timers): `timer.section(name)` is a
        context manager wrapped around each pass; None costs nothing."""
        self.ctx = ctx or headless_context()
        self.programs = programs if programs is not None else ProgramCache(self.ctx)
        self.mesh: MeshBuffers | None = None
        self.env: EnvironmentResources | None = None
        self._tables: dict[str, moderngl.Texture] = {}
        self._targets: dict[tuple[int, int], tuple] = {}
        self._gbuffer_key = None
        self._fullscreen = {}
        self.last_times = PassTimes()
        # linear HDR target: RGBA half floats (relative precision 4.9e-4, range 65504); measured 2-3 ms a frame
        # cheaper than float32 at 1280x720 on llvmpipe
        self.hdr_dtype = "f2"
        self.timer = timer

    # -- resources ---------------------------------------------------------------------------------------
    def set_mesh(self, mesh) -> None:
        self._gbuffer_key = None
        if self.mesh is not None:
            self.mesh.release()
        self.mesh = MeshBuffers(self.ctx, mesh)

    def set_environment(self, env) -> None:
        if self.env is not None:
            self.env.release()
        self.env = EnvironmentResources(self.ctx, self.programs, env) if env is not None else None

    def table_texture(self, sampler: str):
        """The texture of a pre-integrated table a model declares (lookdev/models.py `tables`), built on first
        use: float32, one channel per table component."""
        if sampler not in self._tables:
            module, _, function = TABLES[sampler].partition(":")
            t = np.ascontiguousarray(getattr(importlib.import_module(module), function)(), np.float32)
            tex = self.ctx.texture((t.shape[1], t.shape[0]), t.shape[2], t.tobytes(), dtype="f4")
            tex.repeat_x = tex.repeat_y = False
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            self._tables[sampler] = tex
        return self._tables[sampler]

    def hdr_target(self, size: tuple[int, int]):
        """(colour, HDR framebuffer, depth) of `size`; the G-buffer shares the depth buffer (`gbuffer`)."""
        return self._frame_targets(size)[:3]

    def gbuffer(self, size: tuple[int, int]):
        """(normal texture, position texture, framebuffer) of the geometry pass, float32 world space."""
        return self._frame_targets(size)[3:]

    def _frame_targets(self, size: tuple[int, int]):
        target = self._targets.get(size)
        if target is None:
            ctx = self.ctx
            color = ctx.texture(size, 4, dtype=self.hdr_dtype)
            depth = ctx.depth_renderbuffer(size)
            normal = ctx.texture(size, 4, dtype="f4")
            position = ctx.texture(size, 4, dtype="f4")
            target = (color, ctx.framebuffer(color_attachments=[color], depth_attachment=depth), depth,
                      normal, position, ctx.framebuffer(color_attachments=[normal, position], depth_attachment=depth))
            for old in self._targets.values():
                for item in old:
                    item.release()
            self._targets = {size: target}  # one size at a time
            self._gbuffer_key = None
        return target

    # -- configuration ----------------------------------------------------------------------------------
    def frame_config(self, cfg: ShaderConfig, scene) -> ShaderConfig:
        return cfg.specialise(has_env=self.env is not None, light_count=len(scene.lights),
                              params=scene.params.values)

    @staticmethod
    def surface_spec(cfg: ShaderConfig) -> ProgramSpec:
        """The program spec of a configuration's surface program (built once per specialised configuration)."""
        return material_spec("surface.frag", cfg)

    def surface_program(self, cfg: ShaderConfig):
        return self.programs.get(self.surface_spec(cfg))

    def _fullscreen_program(self, fragment: str, defines: dict, decls):
        return self.programs.get(ProgramSpec.of("fullscreen.vert", fragment, defines, uniform_declarations(decls)))

    # -- drawing -----------------------------------------------------------------------------------------
    def render_hdr(self, scene, size: tuple[int, int], cfg: ShaderConfig | None = None,
                   measure: bool = False, scissor: tuple[int, int, int, int] | None = None):
        """Draw background and surface into the linear HDR target of `size`; return the colour texture.

        `scissor` (x, y, w, h), in pixels of the image, limits the pixels drawn (and cleared); the rest of the
        target is left as it was (the viewer's wipe draws each lane on its side of the line only)."""
        cfg = self.frame_config(cfg or scene.shader_config(), scene)
        if self.env is not None and (scene.background or (cfg.has_env and self.reads_prefiltered(cfg))):
            self.env.prefiltered  # built (once) before any target is bound: building it binds its own targets
        if self.env is not None and cfg.has_env and cfg.diffuse_ibl == "irradiance_map":
            self.env.irradiance_map  # the same: its build binds its own target
        color, fbo, _ = self.hdr_target(size)
        fbo.use()
        self.ctx.viewport = (0, 0) + size
        self.ctx.scissor = scissor
        times = {}
        t0 = self._fence(measure)
        aspect = size[0] / size[1]
        view_proj = scene.camera.view_proj(aspect)
        values = scene.params.values
        # the surface goes first and the background after it, depth-tested at the far plane, so the environment
        # lookup runs only for the pixels the mesh leaves uncovered
        show_env = self.env is not None and scene.background
        clear = (0.0, 0.0, 0.0) if show_env else NO_ENV_BACKGROUND
        if self.mesh is None:
            fbo.clear(*clear, 1.0, depth=1.0)
            self._gbuffer_key = None
        else:
            fbo.depth_mask = False            # the depth buffer belongs to the G-buffer: clear colour only
            fbo.clear(*clear, 1.0)
            fbo.depth_mask = True
        with self._section("geometry"):
            if self.mesh is not None:
                self._draw_gbuffer(scene, view_proj, size)
        tg = self._fence(measure)
        times["geometry"] = (tg - t0) * 1e3
        with self._section("surface"):
            if self.mesh is not None:
                self.ctx.scissor = scissor
                fbo.use()
                self._draw_surface(cfg, scene, values, size)
        t1 = self._fence(measure)
        times["surface"] = (t1 - tg) * 1e3
        with self._section("background"):
            if show_env:
                self._draw_background(view_proj, values)
        self.ctx.scissor = None
        t2 = self._fence(measure)
        times["background"] = (t2 - t1) * 1e3
        if measure:
            self.last_times = PassTimes(times)
        return color

    def _section(self, name: str):
        return self.timer.section(name) if self.timer is not None else contextlib.nullcontext()

    def forget_program(self, program) -> None:
        """Drop the vertex arrays built for `program` (hot reload replaced it); the caller releases it."""
        for cache in (self._fullscreen, self.mesh.vaos if self.mesh is not None else {}):
            vao = cache.pop(program.glo, None)
            if vao is not None:
                vao.release()

    def _fence(self, measure: bool) -> float:
        if measure:
            self.ctx.finish()
        return time.perf_counter()

    def reads_prefiltered(self, cfg: ShaderConfig) -> bool:
        """Whether the surface program samples the prefiltered chain (specular IBL); without it, and without a
        background, the chain is never built."""
        return "t_env_prefiltered" in self.surface_program(cfg)

    def _bind_environment(self, program, cfg_bands: int | None, values) -> None:
        if "t_env_prefiltered" in program:
            pre = self.env.prefiltered
            pre.chain.use(_UNIT_ENV)
            for name, value in (("t_env_prefiltered", _UNIT_ENV), ("u_env_p0", pre.layout.p0),
                                ("u_env_max_lod", pre.layout.max_lod)):
                if name in program:
                    program[name].value = value
        if "t_irradiance" in program:
            self.env.irradiance_map.texture.use(_UNIT_IRRADIANCE)
            program["t_irradiance"].value = _UNIT_IRRADIANCE
        if cfg_bands and "u_sh" in program:
            from . import sh

            coeffs = sh.prescaled(self.env.sh(cfg_bands, values["env_rotation"])) * values["env_intensity"]
            _write_array(program, "u_sh", [tuple(float(c) for c in row) for row in coeffs])

    def _draw_background(self, view_proj, values) -> None:
        program = self.programs.get(ProgramSpec.of("background.vert", "background.frag", {},
                                                   uniform_declarations(_ENV_PARAMS)))
        write_uniforms(program, _ENV_PARAMS, values)
        program["u_inv_view_proj"].value = gl_matrix(np.linalg.inv(view_proj))
        self._bind_environment(program, None, values)
        self._draw_far_plane(program, "<=")      # only where the geometry pass left the far depth

    def _draw_gbuffer(self, scene, view_proj, size) -> None:
        """Geometry pass: depth, normal and position of the visible surface. Back faces are culled unless the
        scene is two-sided (culling saves about 40% of the shader ball's geometry cost on llvmpipe).

        It always covers the whole image, whatever the frame's scissor, and is skipped when nothing it depends on
        changed since the last frame (same mesh, camera, size and culling): comparison lanes, the two sides of a
        wipe and value edits reuse it and pay for shading only."""
        key = (id(self.mesh), np.asarray(view_proj).tobytes(), size, scene.two_sided)
        if key == self._gbuffer_key:
            return
        self._gbuffer_key = key
        self.ctx.scissor = None
        _, _, fbo = self.gbuffer(size)
        fbo.use()
        fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)   # the depth buffer is shared with the HDR target
        program = self.programs.get(ProgramSpec.of("surface.vert", "gbuffer.frag"))
        program["u_model"].value = gl_matrix(self.mesh.model)
        program["u_view_proj"].value = gl_matrix(view_proj)
        self.ctx.enable(moderngl.DEPTH_TEST)
        if not scene.two_sided:
            self.ctx.enable(moderngl.CULL_FACE)
        self.mesh.vao(program).render(moderngl.TRIANGLES)
        self.ctx.disable(moderngl.CULL_FACE)
        self.ctx.disable(moderngl.DEPTH_TEST)

    def _draw_surface(self, cfg, scene, values, size) -> None:
        """Shading pass: the material once per covered pixel. The full-screen triangle lies on the far plane, so
        the depth test `>` passes exactly where the geometry pass stored a nearer depth."""
        program = self.surface_program(cfg)
        write_uniforms(program, used_param_decls(cfg), values)
        normal, position, _ = self.gbuffer(size)
        for unit, name, tex in ((_UNIT_NORMAL, "t_gbuffer_normal", normal),
                                (_UNIT_POSITION, "t_gbuffer_position", position)):
            if name in program:
                tex.use(unit)
                program[name].value = unit
        if "u_camera_pos" in program:
            program["u_camera_pos"].value = tuple(scene.camera.eye())
        if cfg.light_count:
            _write_array(program, "u_light_dir", [tuple(float(c) for c in l.unit()) for l in scene.lights])
            _write_array(program, "u_light_weight", [float(l.weight) for l in scene.lights])
        if cfg.has_env:
            self._bind_environment(program, cfg.sh_bands, values)
            for unit, sampler in enumerate(TABLES, start=_UNIT_TABLES):
                if sampler in program:
                    self.table_texture(sampler).use(unit)
                    program[sampler].value = unit
        self._draw_far_plane(program, ">")       # only where the geometry pass stored a nearer depth

    def _draw_far_plane(self, program, depth_func: str) -> None:
        """The full-screen triangle (on the far plane, z = 1) depth-tested against the G-buffer's depth with
        `depth_func`, depth writes off: the shading and background passes split the pixels between them."""
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.depth_func = depth_func
        self.ctx.fbo.depth_mask = False
        self._fullscreen_vao(program).render(moderngl.TRIANGLES, vertices=3)
        self.ctx.fbo.depth_mask = True
        self.ctx.depth_func = "<"
        self.ctx.disable(moderngl.DEPTH_TEST)

    def _fullscreen_vao(self, program):
        vao = self._fullscreen.get(program.glo)
        if vao is None:
            vao = self._fullscreen[program.glo] = self.ctx.vertex_array(program, [])
        return vao

    def display(self, hdr_texture, fbo, size, exposure: float, tonemap: str,
                scissor: tuple[int, int, int, int] | None = None) -> None:
        """Exposure + tone mapping + sRGB from `hdr_texture` into `fbo` (a window's or an offscreen one),
        limited to `scissor` (x, y, w, h in pixels, bottom-left origin) when given."""
        program = self._fullscreen_program("tonemap.frag", tonemap_defines(tonemap), [])
        fbo.use()
        self.ctx.viewport = (0, 0) + tuple(size)
        if scissor is not None:
            self.ctx.scissor = scissor
        hdr_texture.use(_UNIT_HDR)
        program["t_hdr"].value = _UNIT_HDR
        program["u_exposure"].value = float(exposure)
        self._fullscreen_vao(program).render(moderngl.TRIANGLES, vertices=3)
        if scissor is not None:
            self.ctx.scissor = None

    def draw(self, scene, fbo, size, cfg: ShaderConfig | None = None, measure: bool = False,
             scissor: tuple[int, int, int, int] | None = None) -> None:
        """The whole frame into `fbo`: the one entry point both front doors call. The viewer may pass
        `scissor` (the part of the image to draw: one side of a wipe); headless does not."""
        hdr = self.render_hdr(scene, size, cfg, measure, scissor)
        t0 = self._fence(measure)
        with self._section("display"):
            self.display(hdr, fbo, size, scene.params["exposure"], scene.tonemap, scissor)
        t1 = self._fence(measure)
        if measure:
            self.last_times.ms["display"] = (t1 - t0) * 1e3
            self.last_times.ms["frame"] = sum(self.last_times.ms.values())

    def read_hdr(self, size) -> np.ndarray:
        """The linear HDR image of the last frame (before exposure), float32 (h, w, 3), top row first."""
        color, fbo, _ = self.hdr_target(size)
        data = np.frombuffer(fbo.read(components=3, dtype="f4"), np.float32).reshape(size[1], size[0], 3)
        return data[::-1].copy()


def _write_array(program, name: str, values: list) -> None:
    """Write a uniform array. The driver may shorten an array to the elements the program reads, and moderngl
    takes a one-element array as a plain value; a uniform the program never reads is skipped."""
    if name not in program:
        return
    count = program[name].array_length
    program[name].value = values[0] if count == 1 else values[:count]
