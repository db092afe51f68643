"""The renderer's side of texture maps: which maps a frame's configuration reads, and their GPU textures.

`frame_maps` decides, from the scene's maps and a configuration, the mapped parameters of the program
(`ShaderConfig.maps`); `check_scene_maps` is the strict check run when a scene is loaded (a map for a parameter
the configuration does not read, or a mesh without UVs, is an error naming the parameter and the file).
`MapTextures` loads each file once (OpenImageIO, lookdev.maps.textures), keeps its texel range for the remap check
and binds samplers and remap uniforms to a program.
"""

from __future__ import annotations

from pathlib import Path

import moderngl
import numpy as np

from ..errors import LookdevError
from ..maps.spec import NORMAL, MapSpec, check_range
from ..maps.textures import _GPU_DTYPE, MAX_ANISOTROPY, Texture, load_texture, reduce_to_limit
from .context import is_software


def frame_maps(maps: dict[str, MapSpec], used_params) -> tuple[str, ...]:
    """The mapped parameters a program with `used_params` reads, in a stable order (the cache key)."""
    return tuple(sorted(name for name in maps if name in used_params or name == NORMAL))


def check_scene_maps(maps: dict[str, MapSpec], cfg, mesh=None) -> None:
    """Every map drives a parameter `cfg` reads, and the mesh (if given) has texture coordinates."""
    used = cfg.used_params()
    for name, spec in sorted(maps.items()):
        if name not in used and name != NORMAL:
            raise LookdevError(f"{spec.what} ({spec.path}): configuration '{cfg.label()}' does not read "
                               f"'{name}'; it reads {', '.join(used)}")
        if mesh is not None and getattr(mesh, "uvs", None) is None:
            raise LookdevError(f"{spec.what} ({spec.path}): the mesh '{mesh.name}' has no texture coordinates")


class MapTextures:
    """GPU textures of map files, loaded once per (file, kind, channel) and kept until `release`."""

    def __init__(self, ctx):
        self.ctx = ctx
        self._cache: dict[tuple, tuple] = {}
        self._samplers = None
        self.anisotropy: float | None = None     # None: textures.default_anisotropy
        self._memory: dict[str, object] = {}     # decoded images of a mesh file (glTF), by key
        self.notes: list[str] = []               # what reading or uploading a texture corrected (Texture.notes)

    def register(self, images: dict) -> None:
        """In-memory textures (lookdev.maps.textures.Texture) served for maps whose path is their key."""
        self._memory.update(images)

    def get(self, spec: MapSpec):
        memory = self._memory.get(str(spec.path))
        key = (str(spec.path), spec.kind) if memory is not None else (Path(spec.path).resolve(), spec.kind, spec.channel)
        entry = self._cache.get(key)
        if entry is None:
            texture = memory if memory is not None else load_texture(spec.path, spec.kind, spec.what, spec.channel)
            if getattr(texture, "reduced_from", None) is not None:
                import sys

                print(f"note: {spec.what}: {texture.summary()}", file=sys.stderr)
            extremes = np.stack([texture.texels.min(axis=(0, 1)), texture.texels.max(axis=(0, 1))])
            entry = self._cache[key] = (upload(self.ctx, texture), extremes)
            self.notes.extend(n for n in texture.notes if n not in self.notes)
        tex, extremes = entry
        if spec.param != NORMAL:
            check_range(spec, extremes)  # the remap is monotonic per channel: the extremes bound every texel
        return tex

    def bind(self, program, names: tuple[str, ...], maps: dict[str, MapSpec], first_unit: int) -> None:
        """Bind the textures (two units each: the minifying and the magnifying sampler) and write the remap
        uniforms of the mapped parameters `names`."""
        if self._samplers is None:
            self._samplers = samplers(self.ctx, self.anisotropy)
        for index, name in enumerate(names):
            spec = maps[name]
            if f"t_map_{name}" not in program:     # read only by a term the configuration compiles out
                continue
            tex = self.get(spec)
            for unit, sampler, uniform in ((first_unit + 2 * index, self._samplers[0], f"t_map_{name}"),
                                           (first_unit + 2 * index + 1, self._samplers[1], f"t_map_{name}_mag")):
                tex.use(unit)
                sampler.use(unit)
                if uniform in program:
                    program[uniform].value = unit
            program[f"u_map_{name}"].value = spec.remap_uniform()

    def unbind(self, names: tuple[str, ...], first_unit: int) -> None:
        """Unbind the sampler objects `bind` set, so later users of those units get their textures' own state."""
        if self._samplers is not None:
            for unit in range(first_unit, first_unit + 2 * len(names)):
                self._samplers[0].clear(unit)

    def release(self) -> None:
        for tex, _ in self._cache.values():
            tex.release()
        self._cache.clear()
        for sampler in self._samplers or ():
            sampler.release()
        self._samplers = None


def upload(ctx, texture: Texture):
    """A moderngl texture of `texture` with a full mip chain (sampled through `samplers`)."""
    texels = texture.texels
    limit = int(ctx.info.get("GL_MAX_TEXTURE_SIZE", 0) or 0)
    if limit and max(texels.shape[:2]) > limit:
        texels, k = reduce_to_limit(texels, limit)
        texture.notes.append(f"{texture.path}: {texture.size[0]}x{texture.size[1]} is over the driver's texture "
                             f"limit {limit}: reduced {k}x (area average) to {texels.shape[1]}x{texels.shape[0]}")
    h, w, n = texels.shape
    data = np.ascontiguousarray(texels[::-1])          # bottom row first: v = 0 at the bottom
    dtype = _GPU_DTYPE[texture.kind]
    tex = ctx.texture((w, h), n, data.astype("f2" if dtype == "f2" else "f4").tobytes(), dtype=dtype)
    tex.build_mipmaps()
    return tex

def default_anisotropy(ctx) -> float:
    """16x on a hardware GPU; 1x (trilinear only) on a software rasteriser, where llvmpipe's anisotropic path
    made one 1024^2 colour map cost 366 ms instead of 9 ms of surface pass on the shader ball at 320x180
    (`lookdev report`, texture map rows)."""
    return 1.0 if is_software(ctx) else MAX_ANISOTROPY

def samplers(ctx, anisotropy: float | None = None):
    """(minifying, magnifying) sampler objects shared by every map: repeat wrapping; trilinear with anisotropic
    filtering up to `anisotropy` (default_anisotropy) where the driver offers it; bilinear at level 0
    (shaders/render/maps.glsl picks per pixel)."""
    wanted = default_anisotropy(ctx) if anisotropy is None else anisotropy
    anisotropy = max(1.0, min(wanted, float(ctx.max_anisotropy)))
    minify = ctx.sampler(filter=(moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR), anisotropy=anisotropy)
    magnify = ctx.sampler(filter=(moderngl.LINEAR, moderngl.LINEAR), max_lod=0.0)
    return minify, magnify
