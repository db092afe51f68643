"""The prefiltered environment for specular image-based lighting and background blur.

A latlong mip chain: level 0 is the sharp environment, level k (k >= 1) the environment convolved with the
normalised Phong lobe (R.w)^p_k of power p_k = p0 / 4^k, at half the previous resolution. p0 is the power whose
lobe is two level-0 texels wide (sigma = 1/sqrt(p) radians). A Blinn-Phong power s is looked up at p = s/4
(shaders/env_specular.glsl); powers between levels interpolate trilinearly. The GPU builds it by filtered
importance sampling: level 1 from the source, the narrow levels after it from the level above (lobes compose); `reference_lobe_average` is the brute-force numpy twin the tests compare it with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import moderngl
import numpy as np

from . import latlong, run_cache
from .shaderlib import ProgramSpec

HALF_MAX = 65504.0
PREFILTER_PROGRAM = ProgramSpec.of("fullscreen.vert", "prefilter.frag")


@dataclass(frozen=True)
class ChainLayout:
    width: int
    height: int
    levels: int          # number of mip levels, level 0 included
    p0: float            # Phong power of level 0

    def power(self, level: int) -> float:
        return self.p0 / 4.0 ** level

    @property
    def max_lod(self) -> float:
        return float(self.levels - 1)


def chain_layout(width: int, height: int, min_width: int = 8) -> ChainLayout:
    texel_angle = 2.0 * math.pi / width
    p0 = 1.0 / (2.0 * texel_angle) ** 2
    levels = 1
    while width >> levels >= min_width:
        levels += 1
    return ChainLayout(width, height, levels, p0)


def reference_lobe_average(radiance: np.ndarray, directions: np.ndarray, power: float) -> np.ndarray:
    """Brute force: int L(w) max(0, R.w)^p dw / int max(0, R.w)^p dw over every texel, exact solid angles."""
    h, w, _ = radiance.shape
    dirs = latlong.texel_directions(h, w).reshape(-1, 3)
    omega = np.repeat(latlong.texel_solid_angles(h, w), w)
    rad = radiance.reshape(-1, 3).astype(np.float64)
    cos = np.clip(np.asarray(directions, np.float64) @ dirs.T, 0.0, None)
    weights = np.where(cos > 0, np.exp(power * np.log(np.maximum(cos, 1e-300))), 0.0) * omega
    return (weights @ rad) / weights.sum(axis=1, keepdims=True)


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

        # kept in the user's cache between runs (lookdev/env_cache.py); in a batch run, built by one worker and
        # read by the others (lookdev/run_cache.py)
        from .env_cache import array_digest, cached, code_key, program_key
        from .gl import renderer_string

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

    def release(self) -> None:
        self.chain.release()


def level_sizes(layout: ChainLayout) -> list[tuple[int, int]]:
    """(width, height) of levels 1, 2, ... of the chain."""
    return [(max(1, layout.width >> k), max(1, layout.height >> k)) for k in range(1, layout.levels)]
