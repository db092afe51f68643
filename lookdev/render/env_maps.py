"""The GPU halves of the environment's derived data: the prefiltered chain (its layout and numpy twin in
lookdev.environment.prefilter) and the irradiance table (lookdev.environment.irradiance)."""

from __future__ import annotations

import moderngl
import numpy as np

from ..environment.irradiance import TABLE_H, TABLE_W, table_source
from ..environment.prefilter import HALF_MAX, chain_layout, level_sizes
from ..io import run_cache
from .shaderlib import ProgramSpec

PREFILTER_PROGRAM = ProgramSpec.of("render/fullscreen.vert", "environment/prefilter.frag")


class PrefilteredEnvironment:
    """GPU resources of one environment: the sanitised source texture and its prefiltered chain."""

    MAX_SAMPLES = 1024
    RECURSIVE_MIN_POWER = 16.0   # levels of at least this power (level 2 on) are built from the level above
    RECURSIVE_SAMPLES = 64

    @classmethod
    def samples(cls, level: int) -> int:
        """Lobe samples of a level built from the source: 256 at level 1, doubling per level up to MAX_SAMPLES.
        Each level has a quarter of the texels of the one above, so every level costs about the same, and the wide
        lobes, which see most of the sky at once, get the samples they need. 32 at level 1 (the earlier count)
        left the chain 8-17% RMS from the brute-force lobe average (benchmarks/bench_prefilter.py)."""
        return min(cls.MAX_SAMPLES, 256 << (level - 1))

    @classmethod
    def recursive_power(cls, p_level: float, p_above: float) -> float:
        """The Phong power of the kernel that turns the level above (power p_above) into this one (p_level):
        the second moments of normalised lobes add, E[1 - cos] = 1/(p + 2) for (cos)^p, so
        1/(p + 2) = 1/(p_above + 2) + 1/(p_kernel + 2). Good where the lobes are narrow (p >= 16): a narrow
        Phong lobe is a Gaussian of variance 1/p, and Gaussians compose exactly."""
        return 1.0 / (1.0 / (p_level + 2.0) - 1.0 / (p_above + 2.0)) - 2.0

    def __init__(self, ctx, programs, radiance: np.ndarray):
        h, w, _ = radiance.shape
        self.ctx = ctx
        self.layout = chain_layout(w, h)
        # RGBA half floats: exact to 1 part in 2048 and up to 65504 (the brightest bundled sun is 3.5e4), and the
        # format a software rasteriser filters fastest (RGB float32 costs about twice as much per fetch here)
        rgba = np.concatenate([radiance, np.ones(radiance.shape[:2] + (1,), radiance.dtype)], axis=-1)
        half = np.ascontiguousarray(np.minimum(rgba, HALF_MAX), np.float16)
        self.source = None
        self._radiance = radiance            # a reference: the importance tier's samples are drawn from it on demand
        self._env_samples = None
        self.chain = ctx.texture((w, h), 4, half.tobytes(), dtype="f2")
        self.chain.build_mipmaps(0, self.layout.levels - 1)
        self.chain.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        self.chain.repeat_x, self.chain.repeat_y = True, False
        settings = repr((half.shape, self.layout, self.MAX_SAMPLES, self.RECURSIVE_MIN_POWER, self.RECURSIVE_SAMPLES))
        sizes = [w * h * 8 for w, h in level_sizes(self.layout)]        # RGBA half floats

        def build() -> list[bytes]:
            # the box-filtered source only feeds the build; the chain's level 0 holds the same radiance
            self.source = ctx.texture((w, h), 4, half.tobytes(), dtype="f2")
            self.source.repeat_x, self.source.repeat_y = True, False
            self.source.build_mipmaps()
            self.source.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
            try:
                return self._build(programs)
            finally:
                self.source.release()
                self.source = None

        # kept in the user's cache between runs (lookdev/environment/cache.py); in a batch run, built by one worker and
        # read by the others (lookdev/io/run_cache.py)
        from ..environment.cache import array_digest, cached, code_key, program_key
        from .context import renderer_string

        digest = array_digest(half)
        entry = run_cache.entry_path("chain", digest, settings)
        code = code_key([__file__]) + program_key(programs, PREFILTER_PROGRAM)
        levels = cached("chain", [digest, settings, code, renderer_string(ctx)], sizes,
                        lambda: run_cache.shared(entry, sizes, build))
        for level, data in enumerate(levels, start=1):
            self.chain.write(data, level=level)

    def _build(self, programs) -> list[bytes]:
        """Render each level k >= 1 into a scratch target and return the levels' texels (RGBA half floats) for
        mip levels 1, 2, ... of the chain.

        moderngl cannot attach a mip level to a framebuffer, so each level takes a read-back (a few hundred
        kilobytes in all); level 0 is the source radiance itself.
        """
        ctx = self.ctx
        program = programs.get(PREFILTER_PROGRAM)
        vao = ctx.vertex_array(program, [])
        levels = []
        self.source.use(0)
        program["t_source"].value = 0
        program["u_source_size"].value = (float(self.layout.width), float(self.layout.height))
        for level in range(1, self.layout.levels):
            p_k, p_above = self.layout.power(level), self.layout.power(level - 1)
            # level 1 from the sharp source (a 64-sample kernel would alias its single-texel suns); from level 2
            # on, narrow lobes are the level above convolved with a small kernel, read at that level exactly
            recursive = level >= 2 and p_k >= self.RECURSIVE_MIN_POWER
            (self.chain if recursive else self.source).use(0)
            program["u_from_level"].value = float(level - 1) if recursive else -1.0
            power = self.recursive_power(p_k, p_above) if recursive else p_k
            size = (max(1, self.layout.width >> level), max(1, self.layout.height >> level))
            target = ctx.texture(size, 4, dtype="f2")
            fbo = ctx.framebuffer(color_attachments=[target])
            fbo.use()
            ctx.viewport = (0, 0) + size
            program["u_power"].value = power
            program["u_samples"].value = self.RECURSIVE_SAMPLES if recursive else self.samples(level)
            vao.render(moderngl.TRIANGLES, vertices=3)
            levels.append(fbo.read(components=4, dtype="f2"))
            self.chain.write(levels[-1], level=level)      # the next level may read this one
            fbo.release()
            target.release()
        vao.release()
        return levels

    @property
    def env_samples(self) -> moderngl.Texture:
        """The t_env_samples table of specular_ibl = importance (lookdev/environment/sampling.py): the first
        ibl_samples-at-most luminance samples of level 0 as the chain holds it (half floats), built on first use."""
        if self._env_samples is None:
            from ..environment.sampling import env_samples
            from ..registry.parameters import BY_NAME

            level0 = np.minimum(np.asarray(self._radiance, np.float32), HALF_MAX).astype(np.float16)
            table = env_samples(level0.astype(np.float64), int(BY_NAME["ibl_samples"].hi)).table()
            self._env_samples = self.ctx.texture((table.shape[1], table.shape[0]), 4, table.tobytes(), dtype="f4")
            self._env_samples.filter = (moderngl.NEAREST, moderngl.NEAREST)
        return self._env_samples

    def release(self) -> None:
        if self._env_samples is not None:
            self._env_samples.release()
        self.chain.release()


class IrradianceMap:
    """The GPU table of one environment."""

    def __init__(self, ctx, programs, radiance: np.ndarray):
        from ..environment.cache import array_digest, cached, code_key, program_key
        from .context import renderer_string
        source = table_source(radiance)
        sh_, sw, _ = source.shape
        self.texture = ctx.texture((TABLE_W, TABLE_H), 4, dtype="f4")
        self.texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self.texture.repeat_x, self.texture.repeat_y = True, False
        spec = ProgramSpec.of("render/fullscreen.vert", "environment/irradiance.frag", {}, [])

        def build() -> list[bytes]:
            src = ctx.texture((sw, sh_), 3, np.ascontiguousarray(source).tobytes(), dtype="f4")
            src.filter = (moderngl.NEAREST, moderngl.NEAREST)
            fbo = ctx.framebuffer(color_attachments=[self.texture])
            program = programs.get(spec)
            vao = ctx.vertex_array(program, [])
            try:
                fbo.use()
                ctx.viewport = (0, 0, TABLE_W, TABLE_H)
                src.use(0)
                program["t_source"].value = 0
                vao.render(moderngl.TRIANGLES, vertices=3)
                return [self.texture.read()]
            finally:
                vao.release()
                fbo.release()
                src.release()

        # kept in the user's cache between runs (lookdev/environment/cache.py)
        key = [array_digest(source), repr((TABLE_W, TABLE_H)), code_key([__file__]) + program_key(programs, spec),
               renderer_string(ctx)]
        self.texture.write(cached("irradiance", key, [TABLE_W * TABLE_H * 16], build)[0])

    def read(self) -> np.ndarray:
        """The table, (TABLE_H, TABLE_W, 3) float32, top row first (row 0 = +Y)."""
        return np.frombuffer(self.texture.read(), np.float32).reshape(TABLE_H, TABLE_W, 4)[..., :3].copy()

    def release(self) -> None:
        self.texture.release()
