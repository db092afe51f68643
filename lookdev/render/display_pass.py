"""The display passes after the HDR image: exposure, tone mapping and sRGB (shaders/render/tonemap.frag), and FXAA
3.11 (Lottes 2009; shaders/render/fxaa.frag) through an encoded intermediate image, with the targets they own.
A mixin of Renderer (lookdev/render/renderer.py), whose full-screen programs and far-plane draw they use."""

from __future__ import annotations

import moderngl

from ..shading.tonemap import tonemap_defines

UNIT_HDR = 2       # the texture unit the display passes read from (the Renderer's units around it)


class DisplayPasses:
    """display() and fxaa() of a Renderer; the Renderer sets `self._ldr = self._fxaa = None` and provides
    `ctx`, `mark_nonfinite`, `_fullscreen_program`, `_fullscreen_vao` and `_draw_far_plane`."""

    def display(self, hdr_texture, fbo, size, exposure: float, tonemap: str,
                scissor: tuple[int, int, int, int] | None = None, fxaa: bool = False) -> None:
        """Exposure + tone mapping + sRGB from `hdr_texture` into `fbo` (a window's or an offscreen one),
        limited to `scissor` (x, y, w, h in pixels, bottom-left origin) when given. With `fxaa`, through an
        encoded intermediate image and FXAA 3.11 (shaders/render/fxaa.frag) into `fbo`."""
        program = self._fullscreen_program("render/tonemap.frag", {**tonemap_defines(tonemap), "LUMA_ALPHA": int(fxaa)}, [])
        out = self._ldr_target(size)[1] if fxaa else fbo
        out.use()
        self.ctx.viewport = (0, 0) + tuple(size)
        if scissor is not None:
            self.ctx.scissor = scissor
        hdr_texture.use(UNIT_HDR)
        program["t_hdr"].value = UNIT_HDR
        program["u_exposure"].value = float(exposure)
        if "u_mark_nonfinite" in program:
            program["u_mark_nonfinite"].value = int(self.mark_nonfinite)
        self._fullscreen_vao(program).render(moderngl.TRIANGLES, vertices=3)
        if fxaa:
            self.fxaa(*self._ldr_target(size), fbo, size)
        if scissor is not None:
            self.ctx.scissor = None

    def fxaa(self, ldr_texture, ldr_fbo, fbo, size) -> None:
        """FXAA 3.11 (shaders/render/fxaa.frag) of an encoded image (luma in alpha) into `fbo` (the scissor of
        `ldr_fbo`, where display() drew it, applies), through a target of its own with a depth buffer: the edge pass
        copies each pixel and writes its depth, 0 on an edge (render/fxaa_edges.frag); FXAA on the far plane,
        depth-tested `>`, shades the edge pixels only (a software rasteriser skips the others by blocks before
        shading; a discarding shader runs to its end there); the result is copied out."""
        scissor = ldr_fbo.scissor
        own = self._fxaa_target(size)
        own.use()
        self.ctx.viewport = (0, 0) + tuple(size)
        self.ctx.scissor = scissor
        ldr_texture.use(UNIT_HDR)
        edges = self._fullscreen_program("render/fxaa_edges.frag", {}, [])
        edges["t_ldr"].value = UNIT_HDR
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.depth_func = "1"                 # always: every pixel writes its mark
        self._fullscreen_vao(edges).render(moderngl.TRIANGLES, vertices=3)
        program = self._fullscreen_program("render/fxaa.frag", {}, [])
        program["t_ldr"].value = UNIT_HDR
        program["u_rcp_frame"].value = (1.0 / size[0], 1.0 / size[1])
        self._draw_far_plane(program, ">")       # only where the edge pass wrote 0
        fbo.use()
        self.ctx.scissor = scissor
        self.ctx.copy_framebuffer(fbo, own)

    def _fxaa_target(self, size):
        """FXAA's own framebuffer: an RGBA8 colour and a depth buffer of `size` (one size, made on first use)."""
        size = tuple(size)
        if self._fxaa is None or self._fxaa[0].size != size:
            if self._fxaa is not None:
                for item in self._fxaa[::-1]:
                    item.release()
            color, depth = self.ctx.texture(size, 4), self.ctx.depth_renderbuffer(size)
            self._fxaa = (color, depth, self.ctx.framebuffer(color_attachments=[color], depth_attachment=depth))
        return self._fxaa[2]

    def _ldr_target(self, size):
        """(texture, framebuffer): the encoded intermediate image FXAA reads, bilinear, clamped; one size."""
        size = tuple(size)
        if self._ldr is None or self._ldr[0].size != size:
            if self._ldr is not None:
                for item in self._ldr[::-1]:
                    item.release()
            tex = self.ctx.texture(size, 4)
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = False
            self._ldr = (tex, self.ctx.framebuffer(color_attachments=[tex]))
        return self._ldr
