"""The GPU resources the renderer keeps per scene: a mesh's vertex buffers (and the vertex arrays built for
each program) and an environment's derived data (SH coefficients, the prefiltered chain, the irradiance table,
the env_lights split), each built on first use and kept until the mesh or environment changes.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import moderngl
import numpy as np

from .env_maps import PrefilteredEnvironment

if TYPE_CHECKING:
    from .shaderlib import ProgramCache


class EnvironmentResources:
    """An environment's derived data, each computed on first use and kept."""

    def __init__(self, ctx, programs: ProgramCache, env):
        self.ctx, self.programs, self.env = ctx, programs, env
        self._coeffs: dict[int, np.ndarray] = {}
        self._rotated: dict[tuple[int, float], np.ndarray] = {}
        self._prefiltered: PrefilteredEnvironment | None = None
        self._irradiance = None
        self._lights = None
        self._remainder = None
        self.sh_projections = 0

    def sh(self, bands: int, rotation_deg: float) -> np.ndarray:
        from ..environment import sh

        key = (bands, float(rotation_deg))
        if key not in self._rotated:
            if bands not in self._coeffs:
                self._coeffs[bands] = cached_sh(self.env, bands)   # full resolution if reduced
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
        """The exact irradiance table (lookdev/environment/irradiance.py), built on first use."""
        if self._irradiance is None:
            from .env_maps import IrradianceMap

            self._irradiance = IrradianceMap(self.ctx, self.programs, self.env.radiance)
        return self._irradiance

    @property
    def lights(self):
        """(EnvLights, the remainder's prefiltered chain, the lights' texture) of env_lights, built on first use."""
        if self._lights is None:
            lights = cached_lights(self.env.radiance)
            table = lights.table()
            texture = self.ctx.texture((table.shape[1], table.shape[0]), 4, table.tobytes(), dtype="f4")
            texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._lights = (lights, PrefilteredEnvironment(self.ctx, self.programs, lights.remainder), texture)
        return self._lights

    @property
    def remainder(self) -> "EnvironmentResources":
        """The derived data (SH, irradiance table) of env_lights' remainder: a layered material's diffuse IBL reads
        it, its split texels lighting the bottom through the coat (shaders/material/coat_lights.glsl)."""
        if self._remainder is None:
            from ..environment.image import Environment

            rest = Environment.from_array(self.lights[0].remainder, f"{self.env.name} (env_lights remainder)")
            self._remainder = EnvironmentResources(self.ctx, self.programs, rest)
        return self._remainder

    @property
    def is_prefiltered(self) -> bool:
        return self._prefiltered is not None

    def release(self) -> None:
        if self._prefiltered is not None:
            self._prefiltered.release()
        if self._irradiance is not None:
            self._irradiance.release()
        if self._lights is not None:
            self._lights[1].release()
            self._lights[2].release()
        if self._remainder is not None:
            self._remainder.release()


def cached_table(builder: str) -> np.ndarray:
    """A model's pre-integrated table (`module:function`, lookdev/registry/models.py `tables`) as float32, kept in
    the user's cache between runs (lookdev/environment/cache.py): keyed by the builder's name, numpy's version and
    the text of every module of the shading and registry wings, which compute it (an edit there is another
    entry)."""
    import importlib
    from pathlib import Path

    from ..environment.cache import cached_arrays, code_key

    module, _, function = builder.partition(":")

    def build() -> dict[str, np.ndarray]:
        return {"table": np.ascontiguousarray(getattr(importlib.import_module(module), function)(), np.float32)}

    package = Path(__file__).resolve().parents[1]
    files = sorted(str(p) for wing in ("shading", "registry") for p in (package / wing).glob("*.py"))
    return cached_arrays("table", [builder, np.__version__, code_key(files)], build)["table"]


def cached_sh(env, bands: int) -> np.ndarray:
    """env.sh_coefficients(bands), kept in the user's cache between runs (lookdev/environment/cache.py); an environment
    reduced on load has its full-resolution coefficients already."""
    from ..environment.cache import array_digest, cached_arrays, code_key

    if env.full_sh is not None:
        return env.sh_coefficients(bands)
    from ..environment import sh

    key = [array_digest(env.radiance), str(int(bands)), code_key([sh.__file__])]
    return cached_arrays("sh", key, lambda: {"coefficients": env.sh_coefficients(bands)})["coefficients"]


def cached_lights(radiance: np.ndarray):
    """env_lights.split(radiance), kept in the user's cache between runs (lookdev/environment/cache.py)."""
    from ..environment import lights as env_lights
    from ..environment.cache import array_digest, cached_arrays, code_key
    from ..environment.lights import MAX_BLOCK, MAX_LIGHTS, P_LIGHTS, SHARE, EnvLights, split

    def build() -> dict[str, np.ndarray]:
        lights = split(radiance)
        return {"directions": lights.directions, "irradiance": lights.irradiance, "power": np.array(lights.power),
                "mask": lights.mask, "remainder": lights.remainder, "origins": lights.origins,
                "block": np.array(lights.block), "excess": lights.excess}

    key = [array_digest(radiance), repr((P_LIGHTS, SHARE, MAX_LIGHTS, MAX_BLOCK)), code_key([env_lights.__file__])]
    a = cached_arrays("lights", key, build)
    return EnvLights(a["directions"], a["irradiance"], float(a["power"]), a["mask"], a["remainder"], a["origins"],
                     int(a["block"]), a["excess"])


class MeshBuffers:
    def __init__(self, ctx, mesh):
        self.mesh = mesh
        data = np.hstack([mesh.positions, mesh.normals]).astype("f4")
        self.vbo = ctx.buffer(data.tobytes())
        self.ibo = ctx.buffer(np.ascontiguousarray(mesh.indices, np.uint32).tobytes())
        uvs = getattr(mesh, "uvs", None)
        self.uv_vbo = None if uvs is None else ctx.buffer(np.ascontiguousarray(uvs, "f4").tobytes())
        self.tangent_vbo = None          # built the first time a normal map needs it (tangent_buffer)
        self.part_vbo = None             # per-vertex part index, for per-part materials (part_passes.py)
        if len(getattr(mesh, "parts", ())) > 1:
            from .part_passes import part_index_buffer

            self.part_vbo = ctx.buffer(part_index_buffer(mesh).tobytes())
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
            layout = [(self.vbo, "3f 3f", "in_position", "in_normal")]
            if "in_uv" in program:
                layout.append((self.uv_vbo, "2f", "in_uv"))
            if "in_tangent" in program:
                layout.append((self.tangent_buffer(), "4f", "in_tangent"))
            if "in_part" in program:
                layout.append((self.part_vbo, "1f", "in_part"))
            vao = self.ctx.vertex_array(program, layout, index_buffer=self.ibo, index_element_size=4)
            self.vaos[program.glo] = vao
        return vao

    def tangent_buffer(self):
        """Per-vertex tangent frames (lookdev/mesh/parts.py), computed on first use."""
        if self.tangent_vbo is None:
            from ..mesh.parts import tangents

            m = self.mesh
            self.tangent_vbo = self.ctx.buffer(tangents(m.positions, m.normals, m.uvs, m.indices).tobytes())
        return self.tangent_vbo

    def release(self) -> None:
        for vao in self.vaos.values():
            vao.release()
        self.vbo.release()
        self.ibo.release()
        for vbo in (self.uv_vbo, self.tangent_vbo, self.part_vbo):
            if vbo is not None:
                vbo.release()
