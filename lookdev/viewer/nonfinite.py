"""Non-finite pixels (NaN, Inf) of a linear HDR image, counted on the GPU: a cheap two-stage reduction.

The first stage (shaders/render/nonfinite.frag) counts, per 16x16 block, the pixels with a NaN channel and those with
an Inf channel (and no NaN) into a small float target; the second adds the block counts on the CPU. The viewer
queues one count per drawn lane and reads it a frame later through a buffer object (no stall); a headless
caller uses `count_now`. Window-free: it needs a moderngl context and a program cache.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from ..render.shaderlib import ProgramSpec

BLOCK = 16
FRAGMENT = "render/nonfinite.frag"


@dataclass(frozen=True)
class NonFinite:
    nan: int
    inf: int

    @property
    def total(self) -> int:
        return self.nan + self.inf

    def text(self) -> str:
        return f"{self.total} non-finite pixel(s): {self.nan} NaN, {self.inf} Inf"


class NonFiniteCounter:
    def __init__(self, ctx, programs):
        self.ctx, self.programs = ctx, programs
        self._targets: dict[tuple[int, int], tuple] = {}
        self._vao = None
        self._vao_program = None
        self._pending: list[tuple[object, moderngl.Buffer, tuple[int, int]]] = []
        self.counts: dict[object, NonFinite] = {}

    def _program(self):
        return self.programs.get(ProgramSpec.of("render/fullscreen.vert", FRAGMENT))

    def _target(self, rsize):
        t = self._targets.get(rsize)
        if t is None:
            tex = self.ctx.texture(rsize, 4, dtype="f4")
            t = self._targets[rsize] = (tex, self.ctx.framebuffer(color_attachments=[tex]))
        return t

    def _reduce(self, texture, region) -> tuple[moderngl.Texture, tuple[int, int]]:
        x, y, w, h = (int(v) for v in region)
        rsize = (max(1, -(-w // BLOCK)), max(1, -(-h // BLOCK)))
        program = self._program()
        if self._vao_program is not program:
            if self._vao is not None:
                self._vao.release()
            self._vao, self._vao_program = self.ctx.vertex_array(program, []), program
        tex, fbo = self._target(rsize)
        fbo.use()
        self.ctx.viewport = (0, 0) + rsize
        self.ctx.scissor = None
        texture.use(0)
        program["t_hdr"].value = 0
        program["u_region"].value = (x, y, w, h)
        self._vao.render(moderngl.TRIANGLES, vertices=3)
        return tex, rsize

    @staticmethod
    def _sum(data: bytes) -> NonFinite:
        blocks = np.frombuffer(data, np.float32).reshape(-1, 4).astype(np.float64)
        return NonFinite(int(round(blocks[:, 0].sum())), int(round(blocks[:, 1].sum())))

    def count_now(self, texture, region) -> NonFinite:
        """Count the non-finite pixels of `texture` within `region` (x, y, w, h), waiting for the result."""
        tex, _ = self._reduce(texture, region)
        return self._sum(tex.read())

    def queue(self, key, texture, region) -> None:
        """Start a count for `key`; `collect` reads it once the GPU is done (a frame later)."""
        tex, rsize = self._reduce(texture, region)
        buf = self.ctx.buffer(reserve=rsize[0] * rsize[1] * 16)
        tex.read_into(buf)
        for old in [p for p in self._pending if p[0] == key]:     # superseded before it was read
            old[1].release()
            self._pending.remove(old)
        self._pending.append((key, buf, rsize))

    def collect(self) -> dict[object, NonFinite]:
        for key, buf, _ in self._pending:
            self.counts[key] = self._sum(buf.read())
            buf.release()
        self._pending = []
        return self.counts

    def forget(self, keep) -> None:
        for key in [k for k in self.counts if k not in keep]:
            del self.counts[key]

    def release(self) -> None:
        for tex, fbo in self._targets.values():
            fbo.release()
            tex.release()
        self._targets.clear()
        if self._vao is not None:
            self._vao.release()
            self._vao = None
        for _, buf, _ in self._pending:
            buf.release()
        self._pending = []
