"""The running sum of jittered samples (lookdev/scene/supersample.py) of one image size: a float32 target the
renderer adds each sample's linear HDR frame into and reads the mean back from. The headless job owns one
through its renderer; each of the viewer's lanes owns its own, so a lane keeps its accumulation while another
lane draws."""

from __future__ import annotations

from typing import TYPE_CHECKING

import moderngl

from .display_pass import UNIT_HDR as _UNIT_HDR
from ..scene.supersample import r2_offsets

if TYPE_CHECKING:
    from ..registry.config import ShaderConfig


class Accumulation:
    def __init__(self, ctx, size: tuple[int, int]):
        self.size = tuple(size)
        self.texture = ctx.texture(self.size, 4, dtype="f4")
        self.texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.fbo = ctx.framebuffer(color_attachments=[self.texture])
        self.count = 0          # samples summed so far
        self.key = None         # what the sum is of (the viewer's lanes: the frame key it was started for)

    def reset(self, ctx, scissor=None, key=None) -> None:
        """Start an empty sum (of the `scissor` part only, when given)."""
        self.fbo.use()
        ctx.scissor = scissor
        self.fbo.clear(0.0, 0.0, 0.0, 0.0)
        ctx.scissor = None
        self.count = 0
        self.key = key

    def release(self) -> None:
        self.fbo.release()
        self.texture.release()


class AccumulationPasses:
    """render_samples(), add_sample() and resolve() of a Renderer (a mixin: it provides `ctx`, `render_hdr`,
    `hdr_target`, `last_times`, `_fence`, `_fullscreen_program`, `_fullscreen_vao` and `_accumulation`): jittered
    frames summed into an Accumulation and their mean written back into the HDR target."""

    def render_samples(self, scene, size: tuple[int, int], cfg: ShaderConfig | None = None, samples: int = 1,
                       measure: bool = False, scissor: tuple[int, int, int, int] | None = None, offsets=None):
        """`samples` jittered frames (lookdev/scene/supersample.py) averaged in linear HDR into the HDR target of
        `size`; return its colour texture. One sample is `render_hdr` itself (the pixel centres, no sum).
        `offsets`: other sub-pixel offsets than the R2 sequence's (a benchmark's independent reference grid)."""
        if offsets is None and samples == 1:
            return self.render_hdr(scene, size, cfg, measure, scissor)
        acc = self._accumulation
        if acc is None or acc.size != tuple(size):
            from .accumulation import Accumulation

            if acc is not None:
                acc.release()
            acc = self._accumulation = Accumulation(self.ctx, size)
        acc.reset(self.ctx, scissor)
        times: dict[str, float] = {}
        for offset in r2_offsets(samples) if offsets is None else offsets:
            self.add_sample(scene, size, cfg, acc, measure, scissor, offset)
            for name, ms in (self.last_times.ms.items() if measure else ()):
                times[name] = times.get(name, 0.0) + ms
        if measure:
            self.last_times.ms = times          # the sum over the samples, pass by pass
        return self.resolve(acc, size, scissor)

    def add_sample(self, scene, size, cfg, acc, measure: bool = False, scissor=None, offset=None) -> None:
        """Render one jittered frame (the offset of sample `acc.count` of the sequence unless `offset` is given)
        and add it into the sum `acc` (lookdev/render/accumulation.py); the viewer's lanes call it once a frame."""
        if offset is None:
            offset = r2_offsets(acc.count + 1)[-1]
        hdr = self.render_hdr(scene, size, cfg, measure, scissor, jitter=offset)
        t0 = self._fence(measure)
        program = self._fullscreen_program("render/accumulate.frag", {}, [])
        acc.fbo.use()
        self.ctx.viewport = (0, 0) + tuple(size)
        self.ctx.scissor = scissor
        hdr.use(_UNIT_HDR)
        program["t_hdr"].value = _UNIT_HDR
        program["u_weight"].value = 1.0
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.ONE, moderngl.ONE
        self._fullscreen_vao(program).render(moderngl.TRIANGLES, vertices=3)
        self.ctx.disable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.DEFAULT_BLENDING
        self.ctx.scissor = None
        acc.count += 1
        if measure:
            self.last_times.ms["accumulate"] = (self._fence(measure) - t0) * 1e3

    def resolve(self, acc, size, scissor=None):
        """The mean of the sum `acc` written into the HDR target of `size` (what `display` and `read_hdr`
        read); return its colour texture."""
        color, fbo, _ = self.hdr_target(size)
        program = self._fullscreen_program("render/accumulate.frag", {}, [])
        fbo.use()
        self.ctx.viewport = (0, 0) + tuple(size)
        self.ctx.scissor = scissor
        acc.texture.use(_UNIT_HDR)
        program["t_hdr"].value = _UNIT_HDR
        program["u_weight"].value = 1.0 / max(acc.count, 1)
        self._fullscreen_vao(program).render(moderngl.TRIANGLES, vertices=3)
        self.ctx.scissor = None
        return color
