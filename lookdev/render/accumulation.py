"""The running sum of jittered samples (lookdev/scene/supersample.py) of one image size: a float32 target the
renderer adds each sample's linear HDR frame into and reads the mean back from. The headless job owns one
through its renderer; each of the viewer's lanes owns its own, so a lane keeps its accumulation while another
lane draws."""

from __future__ import annotations

import moderngl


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
