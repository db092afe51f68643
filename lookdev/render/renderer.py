"""The renderer: draws a scene into a framebuffer it is given. It knows nothing of windows; the headless job
(`lookdev.render.headless`) and the viewer (`lookdev.viewer`) are its two front doors.

Passes, deferred: geometry (the G-buffer: depth, normal, position; reused while mesh and camera are still) ->
surface (the material once per covered pixel: direct lights + IBL, linear HDR) -> background (the environment,
optionally blurred, only where no surface is) -> display (exposure, tone mapping, sRGB). Work a scene does not
need is not done: without an environment there is no SH projection, no prefiltering and no IBL code; the
prefiltered chain is built the first time a program or the background samples it.
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass, field, replace

import moderngl
import numpy as np

from ..scene.camera import gl_matrix
from ..registry.config import ShaderConfig, tables, used_param_decls
from ..errors import LookdevError
from .context import headless_context
from .map_textures import MapTextures, check_scene_maps, frame_maps
from ..maps.spec import glsl_declarations
from .accumulation import AccumulationPasses
from .display_pass import DisplayPasses
from .resources import EnvironmentResources, MeshBuffers, cached_table
from .specular_aa import glsl_declarations as specular_aa_declarations
from .shaderlib import ProgramCache, ProgramSpec, material_spec, uniform_declarations
from ..registry.parameters import BY_NAME as PARAMS
from ..scene.supersample import jitter_matrix
from .uniforms import write_uniforms

NO_ENV_BACKGROUND = (0.18, 0.18, 0.18)   # linear grey behind the mesh when there is no environment
_ENV_PARAMS = [PARAMS[n] for n in ("env_rotation", "env_intensity", "background_blur")]
_UNIT_ENV, _UNIT_NORMAL, _UNIT_POSITION, _UNIT_TABLES = 0, 3, 4, 5   # _UNIT_HDR = 2 (display_pass.py)
_UNIT_IRRADIANCE = 1       # the irradiance table of diffuse_ibl = irradiance_map
TABLES = tables()          # the pre-integrated tables the models declare: sampler -> builder
# the texture-map targets of the G-buffer, then the mapped parameters' textures (two units each: maps.glsl)
_UNIT_UV, _UNIT_UV_DY, _UNIT_TANGENT = (_UNIT_TABLES + len(TABLES) + i for i in range(3))
_UNIT_ENV_LIGHTS = _UNIT_TANGENT + 1   # the split texels of env_lights (lookdev/environment/lights.py)
_UNIT_ENV_SAMPLES = _UNIT_TANGENT + 2  # importance's environment samples (lookdev/environment/sampling.py)
_UNIT_MAPS = _UNIT_TANGENT + 3


@dataclass
class PassTimes:
    """Finish-fenced wall-clock milliseconds of each pass of the last measured frame."""

    ms: dict[str, float] = field(default_factory=dict)


class Renderer(AccumulationPasses, DisplayPasses):
    def __init__(self, ctx=None, programs: ProgramCache | None = None, timer=None):
        """`programs`: the program cache to build from: the viewer's reloading one, or the context's shared cache
        (lookdev.render.shaderlib.shared_cache) that `lookdev eval` and the Monte Carlo integrator use, as the report
        does; by default a cache of its own (a headless job run while a window's context is current, as the
        viewer's tests do, must not draw with programs of another context).
        `timer`: an optional pass timer (the viewer's GPU-query / fenced timers): `timer.section(name)` is a
        context manager wrapped around each pass; None costs nothing."""
        self.ctx = ctx or headless_context()
        self.programs = programs if programs is not None else ProgramCache(self.ctx)
        self.mesh: MeshBuffers | None = None
        # a decimated copy of the mesh (lookdev/mesh/lod.py) drawn instead of it while `use_proxy` is set: the viewer
        # sets it while the camera moves; None: no proxy (the mesh is light enough)
        self.proxy: MeshBuffers | None = None
        self.use_proxy = False
        self.env: EnvironmentResources | None = None
        self._tables: dict[str, moderngl.Texture] = {}
        self._targets: dict[tuple[int, int], tuple] = {}
        self._uv_targets: dict[tuple[int, int], tuple] = {}
        self.maps = MapTextures(self.ctx)
        self._gbuffer_key = None
        self._fullscreen = {}
        self.last_times = PassTimes()
        # linear HDR target: RGBA half floats (relative precision 4.9e-4, range 65504); measured 2-3 ms a frame
        # cheaper than float32 at 1280x720 on llvmpipe
        self.hdr_dtype = "f2"
        self.timer = timer
        # debug view: the display pass paints non-finite (NaN, Inf) HDR pixels magenta (a uniform: no recompile)
        self.mark_nonfinite = False
        self._accumulation = None     # the headless sum of jittered samples (lookdev/render/accumulation.py)
        self._ldr = None              # the encoded image FXAA reads (display(fxaa=True))
        self._fxaa = None             # FXAA's own colour and depth target (fxaa)

    # -- resources ---------------------------------------------------------------------------------------
    def set_mesh(self, mesh) -> None:
        self._gbuffer_key = None
        self.set_proxy(None)
        if self.mesh is not None:
            self.mesh.release()
        self.mesh = MeshBuffers(self.ctx, mesh)
        for part in getattr(mesh, "parts", ()):
            if part.material is not None:
                self.maps.register(part.material.images)

    def set_proxy(self, proxy) -> None:
        """A decimated copy of the current mesh, framed as the mesh itself (its model matrix), or None."""
        self._gbuffer_key = None
        if self.proxy is not None:
            self.proxy.release()
        self.proxy = None
        if proxy is not None and self.mesh is not None:
            self.proxy = MeshBuffers(self.ctx, proxy)
            self.proxy.model = self.mesh.model

    def geometry(self) -> MeshBuffers | None:
        """The mesh the geometry pass draws this frame: the proxy while `use_proxy` is set and one exists."""
        return self.proxy if self.use_proxy and self.proxy is not None else self.mesh

    def set_environment(self, env) -> None:
        if self.env is not None:
            self.env.release()
        self.env = EnvironmentResources(self.ctx, self.programs, env) if env is not None else None

    def table_texture(self, sampler: str):
        """The texture of a pre-integrated table a model declares (lookdev/registry/models.py `tables`), built on first
        use: float32, one channel per table component."""
        if sampler not in self._tables:
            t = cached_table(TABLES[sampler])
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

    def gbuffer_uv(self, size: tuple[int, int], tangent: bool = False):
        """(uv texture, uv_dy texture, tangent texture, framebuffer) of a geometry pass that also writes texture
        coordinates and their derivatives (for maps) and, with `tangent`, the tangent frame (normal maps); the
        normal, position and depth are those of `gbuffer`."""
        target = self._uv_targets.get(size)
        if target is None:
            normal, position, _ = self.gbuffer(size)
            depth = self._frame_targets(size)[2]
            uv, uv_dy, frame = (self.ctx.texture(size, 4, dtype="f4") for _ in range(3))
            fbos = [self.ctx.framebuffer(color_attachments=[normal, position, uv, uv_dy] + extra,
                                         depth_attachment=depth) for extra in ([], [frame])]
            self._uv_targets[size] = (uv, uv_dy, frame, *fbos)   # released with the size's frame targets
            target = self._uv_targets[size]
        return target[:3] + (target[4] if tangent else target[3],)

    def _frame_targets(self, size: tuple[int, int]):
        target = self._targets.pop(size, None)
        if target is not None:
            self._targets[size] = target        # the most recently used last
        else:
            ctx = self.ctx
            color = ctx.texture(size, 4, dtype=self.hdr_dtype)
            depth = ctx.depth_renderbuffer(size)
            normal = ctx.texture(size, 4, dtype="f4")
            position = ctx.texture(size, 4, dtype="f4")
            target = (color, ctx.framebuffer(color_attachments=[color], depth_attachment=depth), depth,
                      normal, position, ctx.framebuffer(color_attachments=[normal, position], depth_attachment=depth))
            # two sizes at most: the viewer's interaction scale and its full frame (no reallocation of the
            # G-buffer each time an interaction starts or stops); headless jobs use one
            while len(self._targets) >= 2:
                old_size = next(iter(self._targets))
                for item in self._targets.pop(old_size) + self._uv_targets.pop(old_size, ()):
                    item.release()
            self._targets[size] = target
            self._gbuffer_key = None
        return target

    # -- configuration ----------------------------------------------------------------------------------
    def frame_config(self, cfg: ShaderConfig, scene) -> ShaderConfig:
        """The configuration specialised to the scene; a mapped parameter's slider value is not the value the
        surface shows, so it never compiles a term out (lookdev/maps/spec.py)."""
        maps = getattr(scene, "maps", {})
        values = {k: v for k, v in scene.params.values.items() if k not in maps}
        cfg = cfg.specialise(has_env=self.env is not None, light_count=len(scene.lights), params=values)
        return replace(cfg, maps=frame_maps(maps, cfg.used_params())) if maps else cfg

    @classmethod
    def surface_spec(cls, cfg: ShaderConfig, part_select: bool = False) -> ProgramSpec:
        """The program spec of a configuration's surface program (built once per specialised configuration):
        the material's, with the mapped parameters read from their maps (lookdev/maps/spec.py) instead of uniforms,
        the G-buffer targets the maps need and, with `part_select`, only the pixels of one part (u_part)."""
        spec = material_spec("render/surface.frag", cfg)
        decls = [p for p in used_param_decls(cfg) if p.name not in cfg.maps]
        defines = {**dict(spec.defines), "GBUFFER_UV": int(cls.reads_uv(cfg)),
                   "GBUFFER_TANGENT": int(cls.reads_tangent(cfg)), "PART_SELECT": int(part_select)}
        return ProgramSpec.of(spec.vertex, spec.fragment, defines, uniform_declarations(decls)
                              + glsl_declarations(cfg.maps) + specular_aa_declarations(cfg))

    def surface_program(self, cfg: ShaderConfig, part_select: bool = False):
        return self.programs.get(self.surface_spec(cfg, part_select))

    @staticmethod
    def reads_uv(cfg: ShaderConfig) -> bool:
        """Whether the surface program reads texture coordinates (maps, the UV debug view): only then does the
        geometry pass write them."""
        return bool(cfg.maps) or cfg.debug_view in ("uv", "tangent")

    @staticmethod
    def reads_tangent(cfg: ShaderConfig) -> bool:
        """Whether the surface program reads the tangent frame (a normal map, the tangent debug view)."""
        return "normal" in cfg.maps or cfg.debug_view == "tangent"

    def _fullscreen_program(self, fragment: str, defines: dict, decls):
        return self.programs.get(ProgramSpec.of("render/fullscreen.vert", fragment, defines, uniform_declarations(decls)))

    # -- drawing -----------------------------------------------------------------------------------------
    def render_hdr(self, scene, size: tuple[int, int], cfg: ShaderConfig | None = None,
                   measure: bool = False, scissor: tuple[int, int, int, int] | None = None, jitter=None):
        """Draw background and surface into the linear HDR target of `size`; return the colour texture.

        `scissor` (x, y, w, h), in pixels of the image, limits the pixels drawn (and cleared); the rest of the
        target is left as it was (the viewer's wipe draws each lane on its side of the line only). `jitter`: a
        sub-pixel offset (x, y) of the image (lookdev/scene/supersample.py), None for the pixel centres."""
        base_cfg = cfg or scene.shader_config()
        cfg = self.frame_config(base_cfg, scene)
        passes = self.surface_passes(base_cfg, scene)
        if self.env is not None and (scene.background or any(c.has_env and self.reads_prefiltered(c)
                                                             for c, _, _ in passes)):
            self.env.prefiltered  # built (once) before any target is bound: building it binds its own targets
        if self.env is not None and cfg.has_env and cfg.diffuse_ibl == "irradiance_map":
            self.env.irradiance_map  # the same: its build binds its own target
        if self.env is not None and any(c.has_env and c.env_lights for c, _, _ in passes):
            self.env.lights  # the same: the remainder's chain
        if self.env is not None and any(c.has_env and c.env_lights and c.layered and c.diffuse_ibl == "irradiance_map"
                                        for c, _, _ in passes):
            self.env.remainder.irradiance_map  # the same: a layered material's diffuse reads the remainder's
        color, fbo, _ = self.hdr_target(size)
        fbo.use()
        self.ctx.viewport = (0, 0) + size
        self.ctx.scissor = scissor
        times = {}
        t0 = self._fence(measure)
        aspect = size[0] / size[1]
        view_proj = scene.camera.view_proj(aspect)
        if jitter is not None and (jitter[0] or jitter[1]):
            view_proj = jitter_matrix(jitter, size) @ view_proj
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
                self._draw_gbuffer(scene, view_proj, size, uv=any(self.reads_uv(c) for c, _, _ in passes),
                                   tangent=any(self.reads_tangent(c) for c, _, _ in passes),
                                   parts=passes[0][2] is not None)
        tg = self._fence(measure)
        times["geometry"] = (tg - t0) * 1e3
        with self._section("surface"):
            if self.mesh is not None:
                self.ctx.scissor = scissor
                fbo.use()
                for pass_cfg, pass_scene, part in passes:
                    self._draw_surface(pass_cfg, pass_scene, pass_scene.params.values, size, part)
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
        for cache in (self._fullscreen, *(m.vaos for m in (self.mesh, self.proxy) if m is not None)):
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

    def _bind_environment(self, program, cfg_bands: int | None, values, lit_bottom: bool = False) -> None:
        """lit_bottom: a layered material with env_lights, whose split texels light every term through the coat:
        its diffuse IBL (SH, irradiance table) reads the remainder's."""
        diffuse = self.env.remainder if lit_bottom else self.env
        if "t_env_prefiltered" in program:
            # env_lights: the surface's specular reads the remainder's chain beside the split texels
            pre = self.env.lights[1] if "t_env_lights" in program else self.env.prefiltered
            pre.chain.use(_UNIT_ENV)
            for name, value in (("t_env_prefiltered", _UNIT_ENV), ("u_env_p0", pre.layout.p0),
                                ("u_env_max_lod", pre.layout.max_lod)):
                if name in program:
                    program[name].value = value
            if "t_env_samples" in program:      # drawn from the chain it reads (the remainder with env_lights)
                pre.env_samples.use(_UNIT_ENV_SAMPLES)
                program["t_env_samples"].value = _UNIT_ENV_SAMPLES
        if "t_env_lights" in program:
            lights, _, texture = self.env.lights
            texture.use(_UNIT_ENV_LIGHTS)
            program["t_env_lights"].value = _UNIT_ENV_LIGHTS
            program["u_env_light_count"].value = lights.count
        if "t_irradiance" in program:
            diffuse.irradiance_map.texture.use(_UNIT_IRRADIANCE)
            program["t_irradiance"].value = _UNIT_IRRADIANCE
        if cfg_bands and "u_sh" in program:
            from ..environment import sh

            coeffs = diffuse.sh(cfg_bands, values["env_rotation"])
            if values.get("sh_window", 0.0) > 0.0:
                from ..environment.sh_window import windowed

                coeffs = windowed(coeffs, max(float(values["sh_window"]), 1.0))
            coeffs = sh.prescaled(coeffs) * values["env_intensity"]
            _write_array(program, "u_sh", [tuple(float(c) for c in row) for row in coeffs])

    def _draw_background(self, view_proj, values) -> None:
        program = self.programs.get(ProgramSpec.of("environment/background.vert", "environment/background.frag", {},
                                                   uniform_declarations(_ENV_PARAMS)))
        write_uniforms(program, _ENV_PARAMS, values)
        program["u_inv_view_proj"].value = gl_matrix(np.linalg.inv(view_proj))
        self._bind_environment(program, None, values)
        self._draw_far_plane(program, "<=")      # only where the geometry pass left the far depth

    def surface_passes(self, base_cfg: ShaderConfig, scene) -> list:
        """[(configuration, scene, part index or None)]: one pass, or one per part with its own material
        (lookdev/render/part_passes.py); each checked for maps it cannot use."""
        from .part_passes import part_scenes

        per_part = part_scenes(scene, self.mesh.mesh if self.mesh is not None else None)
        passes = [(self.frame_config(base_cfg, s), s, i) for i, s in per_part] if per_part else \
            [(self.frame_config(base_cfg, scene), scene, None)]
        for cfg, s, _ in passes:
            if self.reads_uv(cfg) and self.mesh is not None:
                check_scene_maps({name: s.maps[name] for name in cfg.maps}, cfg, self.mesh.mesh)
                if self.mesh.uv_vbo is None:
                    raise LookdevError(f"the mesh '{self.mesh.mesh.name}' has no texture coordinates to show")
        return passes

    def _draw_gbuffer(self, scene, view_proj, size, uv: bool = False, tangent: bool = False,
                      parts: bool = False) -> None:
        """Geometry pass: depth, normal and position of the visible surface. Back faces are culled unless the
        scene is two-sided (culling saves about 40% of the shader ball's geometry cost on llvmpipe).

        It always covers the whole image, whatever the frame's scissor, and is skipped when nothing it depends on
        changed since the last frame (same mesh, camera, size and culling): comparison lanes, the two sides of a
        wipe and value edits reuse it and pay for shading only. With `uv` (a configuration reads maps) it also
        writes the texture coordinates and their screen derivatives, with `tangent` the tangent frame too
        (gbuffer_uv); a pass that wrote more serves a frame that needs less."""
        # the proxy has positions and normals only: maps, normal maps and parts draw the mesh itself
        mesh = self.mesh if (uv or tangent or parts) else self.geometry()
        base = (id(mesh), np.asarray(view_proj).tobytes(), size, scene.two_sided)
        last = self._gbuffer_key
        if last is not None and last[:4] == base and last[4] >= uv and last[5] >= tangent and last[6] >= parts:
            return
        self._gbuffer_key = base + (uv, tangent, parts)
        self.ctx.scissor = None
        fbo = self.gbuffer_uv(size, tangent)[3] if uv else self.gbuffer(size)[2]
        fbo.use()
        fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)   # the depth buffer is shared with the HDR target
        program = self.programs.get(ProgramSpec.of("render/surface.vert", "render/gbuffer.frag",
                                                   {"GBUFFER_UV": int(uv), "GBUFFER_TANGENT": int(tangent),
                                                    "GBUFFER_PART": int(parts)}))
        program["u_model"].value = gl_matrix(mesh.model)
        program["u_view_proj"].value = gl_matrix(view_proj)
        self.ctx.enable(moderngl.DEPTH_TEST)
        if not scene.two_sided:
            self.ctx.enable(moderngl.CULL_FACE)
        mesh.vao(program).render(moderngl.TRIANGLES)
        self.ctx.disable(moderngl.CULL_FACE)
        self.ctx.disable(moderngl.DEPTH_TEST)

    def _draw_surface(self, cfg, scene, values, size, part: int | None = None) -> None:
        """Shading pass: the material once per covered pixel (of `part` only, when given). The full-screen
        triangle lies on the far plane, so the depth test `>` passes exactly where the geometry pass stored a
        nearer depth."""
        program = self.surface_program(cfg, part_select=part is not None)
        if part is not None:
            program["u_part"].value = float(part)
        write_uniforms(program, used_param_decls(cfg), values)
        normal, position, _ = self.gbuffer(size)
        units = [(_UNIT_NORMAL, "t_gbuffer_normal", normal), (_UNIT_POSITION, "t_gbuffer_position", position)]
        if self.reads_uv(cfg):
            uv, uv_dy, frame, _ = self.gbuffer_uv(size)
            units += [(_UNIT_UV, "t_gbuffer_uv", uv), (_UNIT_UV_DY, "t_gbuffer_uv_dy", uv_dy),
                      (_UNIT_TANGENT, "t_gbuffer_tangent", frame)]
        if cfg.maps:
            self.maps.bind(program, cfg.maps, scene.maps, _UNIT_MAPS)
        for unit, name, tex in units:
            if name in program:
                tex.use(unit)
                program[name].value = unit
        if "u_camera_pos" in program:
            program["u_camera_pos"].value = tuple(scene.camera.eye())
        if cfg.light_count:
            _write_array(program, "u_light_dir", [tuple(float(c) for c in l.unit()) for l in scene.lights])
            _write_array(program, "u_light_weight", [float(l.weight) for l in scene.lights])
        if cfg.has_env:
            self._bind_environment(program, cfg.sh_bands, values, cfg.layered and cfg.env_lights)
            for unit, sampler in enumerate(TABLES, start=_UNIT_TABLES):
                if sampler in program:
                    self.table_texture(sampler).use(unit)
                    program[sampler].value = unit
        self._draw_far_plane(program, ">")       # only where the geometry pass stored a nearer depth
        if cfg.maps:
            self.maps.unbind(cfg.maps, _UNIT_MAPS)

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

    def draw(self, scene, fbo, size, cfg: ShaderConfig | None = None, measure: bool = False,
             scissor: tuple[int, int, int, int] | None = None, samples: int | None = None) -> None:
        """The whole frame into `fbo`: the one entry point both front doors call. The viewer may pass
        `scissor` (the part of the image to draw: one side of a wipe); headless does not. `samples`: jittered
        samples per pixel (default: the scene's)."""
        samples = getattr(scene, "samples", 1) if samples is None else samples
        hdr = self.render_samples(scene, size, cfg, samples, measure, scissor)
        self.show(hdr, scene, fbo, size, measure, scissor, samples)

    def show(self, hdr, scene, fbo, size, measure: bool = False, scissor=None, samples: int = 1) -> None:
        """The display pass of a rendered (or resolved) HDR frame of `samples` per pixel, timed with the
        frame's passes; FXAA (the scene's aa_motion) applies to a one-sample frame only."""
        fxaa = samples == 1 and getattr(scene, "aa_motion", "none") == "fxaa"
        t0 = self._fence(measure)
        with self._section("display"):
            self.display(hdr, fbo, size, scene.params["exposure"], scene.tonemap, scissor, fxaa)
        t1 = self._fence(measure)
        if measure:
            self.last_times.ms["display"] = (t1 - t0) * 1e3
            self.last_times.ms["frame"] = sum(v for k, v in self.last_times.ms.items() if k != "frame")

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
