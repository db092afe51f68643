"""The one offscreen colour target: what the headless job (`lookdev render`, `sheet`, the goldens) renders into and
what each of the viewer's lanes keeps between frames."""

from __future__ import annotations

import moderngl
import numpy as np


class Offscreen:
    """An RGBA8 display target of one size for the shared renderer: `frame()` draws the whole frame (the same
    `Renderer.draw` the window calls) and returns the display-referred pixels, top row first."""

    def __init__(self, ctx, size: tuple[int, int]):
        self.size = tuple(size)
        self.texture = ctx.texture(self.size, 4)
        self.texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.fbo = ctx.framebuffer(color_attachments=[self.texture])
        self.fbo.clear(0.0, 0.0, 0.0, 1.0)

    def frame(self, renderer, scene, cfg=None, measure: bool = False) -> np.ndarray:
        renderer.draw(scene, self.fbo, self.size, cfg, measure=measure)
        return self.read_rgb()

    def read_rgb(self) -> np.ndarray:
        """(h, w, 3) uint8, top row first."""
        data = np.frombuffer(self.fbo.read(components=3), np.uint8)
        return np.ascontiguousarray(data.reshape(self.size[1], self.size[0], 3)[::-1])

    def release(self) -> None:
        self.fbo.release()
        self.texture.release()
