"""Side-by-side comparison: where each lane goes, drawing the lanes through `Renderer.draw`, the wipe, the
difference heat map and the RMSE / PSNR metrics.

Layouts (over the 3D view: the window less the docked panel and timers, lookdev/viewer/dock.py):

* ``grid``: 1 lane full size, 2 side by side, 3-4 in a 2x2 grid; each lane renders at its cell's size.
* ``wipe``: two lanes at full size; each draws only its side of the line (`Renderer.draw(..., scissor=)`), so
  a wipe costs one frame of pixels, not two.
* ``difference``: the grid, every lane but the reference shown as a heat map of its difference to the
  reference (shaders/viewer/heatmap.frag).

When the view is still (no interaction, no turntable), each real-time lane goes on adding jittered samples, one
a frame, to its own float32 sum (lookdev/render/accumulation.py, the headless supersampling's code path) up to the
panel's count (`ViewerState.still_samples`), then stops drawing and the loop sleeps. A change of any lane's
render key restarts the sums of every lane when lanes are compared (grid, difference), so a heat map and a metric
always compare images of the same sample count; reference lanes integrate their own Monte Carlo samples.

Each lane draws into its own persistent RGBA8 target exactly as the headless job draws into its framebuffer
(same call, same size, offset 0), so a lane's pixels are the headless render's pixels wherever the lane sits;
the targets are then blitted to the window. A lane is redrawn only when what it shows changed (its render
key), so an idle frame costs the blits and the interface.

A lane in `reference` mode (lookdev/viewer/reference_lane.py) is drawn after the real-time lanes: on a change of
its render key it restarts, and while it has not converged it integrates one slice of Monte Carlo samples per
frame within the time the frame has left. Its key for the heat maps and metrics moves on at most a few times a
second (`SNAPSHOT_S`), and a lane is compared against it only once every pixel has an estimate.

Metrics (grid and difference layouts, every lane against the reference) are computed on the display-referred
sRGB values in [0, 1] over the three channels: RMSE = sqrt(mean (a - b)^2), PSNR = 20 log10(1 / RMSE) dB. The
first reduction stage runs on the GPU (shaders/viewer/sqdiff.frag, 16x16 blocks); the few thousand block sums
are read back through a buffer object a frame later (asynchronously) and added in float64.
"""

from __future__ import annotations

import ctypes
import math
import time
from dataclasses import dataclass, replace

import moderngl
import numpy as np

from ..registry.config import environment_choices_text
from ..errors import LookdevError
from .nonfinite import NonFiniteCounter
from ..render.offscreen import Offscreen as Target  # the one offscreen target type (lanes call it Target)
from ..render.shaderlib import ProgramSpec
from .reference_lane import ReferenceLanes
from .state import ViewerState
from .timers import _gl

GL_COLOR_BUFFER_BIT = 0x4000
GL_NEAREST, GL_LINEAR = 0x2600, 0x2601
BLOCK = 16


@dataclass(frozen=True)
class Placement:
    lane: int
    size: tuple[int, int]                         # the lane image's size
    offset: tuple[int, int]                       # its bottom-left corner in the window (GL pixels)
    scissor: tuple[int, int, int, int] | None     # the part of the image drawn (wipe), image pixels

    @property
    def region(self) -> tuple[int, int, int, int]:
        """The part of the image shown, image pixels."""
        return self.scissor or (0, 0) + self.size

    def rect(self) -> tuple[int, int, int, int]:
        """The window pixels the lane covers (x, y, w, h), bottom-left origin."""
        x, y, w, h = self.region
        return (self.offset[0] + x, self.offset[1] + y, w, h)

    def scaled(self, s: float) -> "Placement":
        """The same placement at render scale `s` (offsets are not scaled: they stay window pixels)."""
        if s == 1.0:
            return self
        size = (max(1, round(self.size[0] * s)), max(1, round(self.size[1] * s)))
        scissor = None
        if self.scissor is not None:
            x, y, w, h = self.scissor
            x0, y0 = round(x * s), round(y * s)
            scissor = (x0, y0, max(1, round((x + w) * s) - x0), max(1, round((y + h) * s) - y0))
        return Placement(self.lane, size, self.offset, scissor)


def grid_shape(n: int) -> tuple[int, int]:
    """(columns, rows) of the grid for n lanes."""
    return {1: (1, 1), 2: (2, 1)}.get(n, (2, 2))


def placements(layout: str, n: int, size: tuple[int, int], wipe: float = 0.5,
               wipe_lanes: tuple[int, int] = (0, 1), origin: tuple[int, int] = (0, 0)) -> list[Placement]:
    """The lanes tiling a view of `size` whose bottom-left corner sits at `origin` (window GL pixels)."""
    if origin != (0, 0):
        ox, oy = origin
        return [replace(p, offset=(p.offset[0] + ox, p.offset[1] + oy))
                for p in placements(layout, n, size, wipe, wipe_lanes)]
    w, h = int(size[0]), int(size[1])
    if w < 1 or h < 1 or n < 1:
        return []
    if layout == "wipe" and n >= 2:
        a, b = wipe_lanes
        x = int(round(min(max(wipe, 0.0), 1.0) * w))
        out = []
        if x > 0:
            out.append(Placement(a, (w, h), (0, 0), (0, 0, x, h)))
        if x < w:
            out.append(Placement(b, (w, h), (0, 0), (x, 0, w - x, h)))
        return out
    cols, rows = grid_shape(n)
    cw, ch = max(1, w // cols), max(1, h // rows)
    return [Placement(i, (cw, ch), ((i % cols) * cw, h - (i // cols + 1) * ch), None) for i in range(n)]


def psnr(rmse: float) -> float:
    return math.inf if rmse <= 0.0 else 20.0 * math.log10(1.0 / rmse)


def blit(src_glo: int, dst_glo: int, src_rect, dst_rect, linear: bool = False) -> None:
    """glBlitNamedFramebuffer (GL 4.5), colour only; rects are (x, y, w, h)."""
    sx, sy, sw, sh = src_rect
    dx, dy, dw, dh = dst_rect
    _blit_fn()(src_glo, dst_glo, sx, sy, sx + sw, sy + sh, dx, dy, dx + dw, dy + dh, GL_COLOR_BUFFER_BIT,
               GL_LINEAR if linear else GL_NEAREST)


def _blit_fn():
    fn = _gl().glBlitNamedFramebuffer
    fn.argtypes = [ctypes.c_uint, ctypes.c_uint] + [ctypes.c_int] * 8 + [ctypes.c_uint, ctypes.c_uint]
    return fn


class _TargetSet:
    """Persistent targets by lane, recreated when a lane's size changes."""

    def __init__(self, ctx):
        self.ctx = ctx
        self.targets: dict[int, Target] = {}

    def get(self, lane: int, size) -> tuple[Target, bool]:
        t = self.targets.get(lane)
        if t is not None and t.size == tuple(size):
            return t, False
        if t is not None:
            t.release()
        t = self.targets[lane] = Target(self.ctx, size)
        return t, True

    def keep_only(self, lanes) -> None:
        for lane in list(self.targets):
            if lane not in lanes:
                self.targets.pop(lane).release()

    def release(self) -> None:
        self.keep_only(())


class LaneCompositor:
    def __init__(self, ctx, renderer):
        self.ctx, self.renderer = ctx, renderer
        self.lanes = _TargetSet(ctx)
        self.heat = _TargetSet(ctx)
        self.keys: dict[int, tuple] = {}          # lane -> render key of what its target shows
        self.heat_keys: dict[int, tuple] = {}
        self.metrics: dict[int, tuple[float, float]] = {}   # lane -> (rmse, psnr) against the reference
        self._metric_keys: dict[int, tuple] = {}
        self._pending: list[tuple[int, moderngl.Buffer, int, tuple]] = []
        self._reduce: tuple | None = None
        self._vaos: dict[int, moderngl.VertexArray] = {}
        self.frame = 0
        self.last_drawn: list[int] = []
        self.placements: list[Placement] = []     # window placements of the last frame
        self.scale = 1.0
        self.nonfinite = NonFiniteCounter(ctx, renderer.programs)   # lane -> NaN / Inf pixels of its last draw
        self.references = ReferenceLanes(ctx, renderer)   # lane -> its Monte Carlo state (reference mode)
        self.sums: dict = {}                      # lane -> its Accumulation of jittered samples (still view)
        self.shown: dict[int, int] = {}           # lane -> the samples per pixel its target shows

    def invalidate(self) -> None:
        self.keys.clear()
        self.heat_keys.clear()
        self._metric_keys.clear()

    # -- drawing ----------------------------------------------------------------------------------------
    def render_key(self, state: ViewerState, p: Placement, scene) -> tuple:
        lane = state.lanes[p.lane]
        cam = scene.camera
        programs = self.renderer.programs
        return (p.size, p.scissor, lane.cfg, tuple(sorted(scene.params.values.items())),
                (cam.yaw, cam.pitch, cam.distance, cam.fov_y),
                tuple((l.direction, l.weight) for l in scene.lights), scene.tonemap, scene.background,
                scene.aa_motion,
                id(self.renderer.env), id(self.renderer.geometry()),
                getattr(programs, "generation", 0), getattr(programs, "reloads", 0), self.renderer.mark_nonfinite)

    def draw_lane(self, state: ViewerState, p: Placement, target: Target, timers=None, samples: int = 1,
                  accumulate: bool = False):
        """One lane into `target` through `Renderer.draw`: the headless call (`samples` per pixel). With
        `accumulate`, one more jittered sample into the lane's sum and its mean shown instead. Returns the lane's
        scene."""
        scene = state.lane_scene(p.lane, p.size)
        lane = state.lanes[p.lane]
        section = timers.section(f"lane{p.lane}") if timers is not None else _null()
        try:
            with section:
                if accumulate:
                    self._add_sample(p, scene, lane.cfg, target)
                else:
                    self.renderer.draw(scene, target.fbo, p.size, lane.cfg, scissor=p.scissor, samples=samples)
                    self.shown[p.lane] = samples
            lane.error = None
            unmet = lane.cfg.environment_choices() if self.renderer.env is None else ()
            if unmet:         # drawn without them (as `specialise` drops them); `lookdev render` refuses them
                lane.error = environment_choices_text(unmet, "environment: none") + "; drawn without them"
            self._count_nonfinite(p)
        except LookdevError as exc:        # a shader that does not compile: the lane keeps its last image
            lane.error = str(exc)
            self.shown[p.lane] = -1        # not drawn again until its render key changes
            self.ctx.scissor = None
        return scene

    def _add_sample(self, p: Placement, scene, cfg, target: Target) -> None:
        """The next jittered sample of the lane into its sum (restarted when the lane's key moved on), the mean
        shown in its target."""
        from ..render.accumulation import Accumulation

        acc = self.sums.get(p.lane)
        if acc is None or acc.size != tuple(p.size):
            if acc is not None:
                acc.release()
            acc = self.sums[p.lane] = Accumulation(self.ctx, p.size)
        key = self.keys.get(p.lane)
        if acc.key != key or acc.count == 0:
            acc.reset(self.ctx, p.scissor, key)
        self.renderer.add_sample(scene, p.size, cfg, acc, scissor=p.scissor)
        hdr = self.renderer.resolve(acc, p.size, p.scissor)
        self.renderer.show(hdr, scene, target.fbo, p.size, scissor=p.scissor, samples=acc.count)
        self.shown[p.lane] = acc.count

    def _count_nonfinite(self, p: Placement) -> None:
        """Queue the count of the lane's NaN / Inf pixels (read a frame later); a lane whose count cannot be
        taken (the reduction shader does not compile) shows no count rather than a wrong one."""
        hdr = self.renderer.hdr_target(p.size)[0]
        try:
            self.nonfinite.queue(p.lane, hdr, p.region)
        except LookdevError:
            self.nonfinite.counts.pop(p.lane, None)

    def render(self, state: ViewerState, view_size: tuple[int, int], scale: float = 1.0, timers=None,
               force: bool = False, origin: tuple[int, int] = (0, 0), budget_ms: float = 25.0,
               interacting: bool = False) -> list[int]:
        """Bring every shown lane (and heat map) up to date for a view of `view_size` whose bottom-left corner
        is at `origin` in the window; returns the lanes drawn this frame. Reference lanes integrate for what is
        left of `budget_ms` after the real-time lanes, and while `interacting` draw only a placeholder."""
        self.frame += 1
        t_start = time.perf_counter()
        places = placements(state.layout, len(state.lanes), view_size, state.wipe, state.wipe_lanes, origin)
        if places != self.placements or scale != self.scale:
            self.placements, self.scale = places, scale
            self.invalidate()
        if force:
            self.keys.clear()
        self.lanes.keep_only({p.lane for p in places})
        self.nonfinite.collect()
        self.nonfinite.forget({p.lane for p in places})
        drawn, references, still = [], [], []
        restart = False
        for p in places:
            rp = p.scaled(scale)
            target, fresh = self.lanes.get(p.lane, rp.size)
            if state.lanes[p.lane].mode == "reference":
                references.append((p.lane, replace(rp, scissor=None), target, fresh))   # integrates it all
                continue
            scene = state.lane_scene(p.lane, rp.size)
            key = self.render_key(state, rp, scene)
            if fresh or self.keys.get(p.lane) != key:
                self.keys[p.lane] = key
                self.shown[p.lane] = 0               # to draw afresh
                restart = True
            still.append((rp, target))
        target_samples = 1 if interacting else state.still_samples
        if restart and len(still) > 1 and state.layout in ("grid", "difference"):
            # compared lanes accumulate in step (like with like): every sum starts again, and a lane showing
            # more than one sample is drawn again once (then, while a drag lasts, all show one sample)
            for acc in self.sums.values():
                acc.count = 0
            for rp, _ in still:
                if self.shown.get(rp.lane, 0) > 1:
                    self.shown[rp.lane] = 0
        for rp, target in still:
            shown = self.shown.get(rp.lane, 0)
            acc = self.sums.get(rp.lane)
            summed = acc.count if acc is not None and acc.key == self.keys[rp.lane] else 0
            if shown < 0 or (target_samples == 1 and shown >= 1) or \
                    (target_samples > 1 and summed >= target_samples and shown == summed):
                continue                             # up to date, converged, or failed until its key changes
            self.draw_lane(state, rp, target, timers, accumulate=target_samples > 1)
            drawn.append(rp.lane)
        for lane in [lane for lane in self.sums if lane not in self.lanes.targets]:
            self.sums.pop(lane).release()
        self.references.keep_only({r[0] for r in references})
        if references:
            self.ctx.finish()               # the real-time lanes' cost is spent: what is left is the budget
            left = budget_ms - (time.perf_counter() - t_start) * 1e3
            for lane, rp, target, fresh in references:
                scene = state.lane_scene(lane, rp.size)
                section = timers.section(f"lane{lane}") if timers is not None else _null()
                with section:
                    changed, key = self.references.update(state, lane, scene, self.render_key(state, rp, scene),
                                                          target, fresh, left / len(references), interacting)
                self.nonfinite.counts.pop(lane, None)   # its estimates are checked finite as they arrive
                self.keys[lane] = key
                if changed:
                    drawn.append(lane)
        self.last_drawn = drawn
        compare = state.layout in ("grid", "difference") and len(state.lanes) > 1
        if compare and state.layout == "difference":
            self._heat_maps(state, timers)
        else:
            self.heat.release()
            self.heat_keys.clear()
        self._collect_metrics()
        if compare:
            self._queue_metrics(state, timers)
        else:
            self.metrics.clear()
            self._metric_keys.clear()
        return drawn

    def comparable(self, state: ViewerState, lane: int) -> bool:
        """A lane shows something to compare: a real-time lane always, a reference lane once every pixel has
        an estimate and nothing refused it."""
        return self.references.comparable(state, lane)

    def same_samples(self, state: ViewerState, lane: int) -> bool:
        """Like with like: two real-time lanes compare only at the same number of accumulated samples (a
        reference lane's Monte Carlo estimate compares whenever it is comparable)."""
        pair = (lane, state.reference)
        if any(state.lanes[i].mode == "reference" for i in pair if i < len(state.lanes)):
            return True
        return self.shown.get(lane) == self.shown.get(state.reference)

    def shown_target(self, state: ViewerState, lane: int) -> Target:
        if state.layout == "difference" and lane != state.reference and lane in self.heat.targets:
            return self.heat.targets[lane]
        return self.lanes.targets[lane]

    def present(self, state: ViewerState, screen_glo: int = 0) -> None:
        """Blit what each lane shows to its part of the window (scaled up while rendering at reduced scale)."""
        for p in self.placements:
            if p.lane not in self.lanes.targets:
                continue
            src = self.shown_target(state, p.lane)
            region = p.scaled(self.scale).region
            blit(src.fbo.glo, screen_glo, region, p.rect(), linear=self.scale != 1.0)

    # -- difference -------------------------------------------------------------------------------------
    def _program(self, fragment: str):
        return self.renderer.programs.get(ProgramSpec.of("render/fullscreen.vert", fragment))

    def _vao(self, program):
        vao = self._vaos.get(program.glo)
        if vao is None:
            vao = self._vaos[program.glo] = self.ctx.vertex_array(program, [])
        return vao

    def forget_program(self, program) -> None:
        vao = self._vaos.pop(program.glo, None)
        if vao is not None:
            vao.release()

    def _pair_key(self, state, lane: int) -> tuple:
        return (self.keys.get(lane), self.shown.get(lane), self.keys.get(state.reference),
                self.shown.get(state.reference))

    def _heat_maps(self, state: ViewerState, timers=None) -> None:
        ref = self.lanes.targets.get(state.reference)
        if ref is None:
            return
        wanted = [p.lane for p in self.placements if p.lane != state.reference and self.comparable(state, p.lane)
                  and self.comparable(state, state.reference) and self.same_samples(state, p.lane)]
        self.heat.keep_only(set(wanted))
        section = timers.section("difference") if timers is not None else _null()
        with section:
            for lane in wanted:
                src = self.lanes.targets[lane]
                dst, fresh = self.heat.get(lane, src.size)
                key = self._pair_key(state, lane) + (state.diff_gain,)
                if not fresh and self.heat_keys.get(lane) == key:
                    continue
                self.heat_keys[lane] = key
                if not self.heat_map(state, src, ref, dst):
                    return

    def heat_map(self, state: ViewerState, src: Target, ref: Target, dst: Target) -> bool:
        try:
            program = self._program("viewer/heatmap.frag")
        except LookdevError as exc:
            state.lanes[state.reference].error = f"difference view: {exc}"
            return False
        dst.fbo.use()
        self.ctx.viewport = (0, 0) + dst.size
        src.texture.use(0)
        ref.texture.use(1)
        program["t_lane"].value = 0
        program["t_ref"].value = 1
        program["u_gain"].value = float(state.diff_gain)
        self._vao(program).render(moderngl.TRIANGLES, vertices=3)
        return True

    # -- metrics ----------------------------------------------------------------------------------------
    def _reduce_target(self, size):
        rsize = (-(-size[0] // BLOCK), -(-size[1] // BLOCK))
        if self._reduce is None or self._reduce[0] != rsize:
            if self._reduce is not None:
                self._reduce[2].release()
                self._reduce[1].release()
            tex = self.ctx.texture(rsize, 4, dtype="f4")
            self._reduce = (rsize, tex, self.ctx.framebuffer(color_attachments=[tex]))
        return self._reduce

    def _queue_metrics(self, state: ViewerState, timers=None) -> None:
        ref = self.lanes.targets.get(state.reference)
        if ref is None:
            return
        for lane in list(self.metrics):
            if lane == state.reference or lane >= len(state.lanes) or not self.comparable(state, lane) \
                    or not self.comparable(state, state.reference):
                self.metrics.pop(lane)
        if not self.comparable(state, state.reference):
            return                          # a reference lane still on its first pass, or refused
        todo = []
        for p in self.placements:
            key = self._pair_key(state, p.lane)
            if p.lane != state.reference and self.comparable(state, p.lane) and self.same_samples(state, p.lane) \
                    and self._metric_keys.get(p.lane) != key:
                todo.append((p.lane, key))
        if not todo:
            return
        try:
            program = self._program("viewer/sqdiff.frag")
        except LookdevError as exc:
            state.notify(f"difference metrics unavailable: {exc}", "error")
            self._metric_keys.update(todo)
            return
        section = timers.section("metrics") if timers is not None else _null()
        with section:
            for lane, key in todo:
                self._metric_keys[lane] = key
                src = self.lanes.targets[lane]
                if src.size != ref.size:
                    continue
                rsize, tex, fbo = self._reduce_target(src.size)
                fbo.use()
                self.ctx.viewport = (0, 0) + rsize
                src.texture.use(0)
                ref.texture.use(1)
                program["t_lane"].value = 0
                program["t_ref"].value = 1
                program["u_size"].value = src.size
                self._vao(program).render(moderngl.TRIANGLES, vertices=3)
                buf = self.ctx.buffer(reserve=rsize[0] * rsize[1] * 16)
                tex.read_into(buf)          # into a buffer object: no wait here, mapped a frame later
                self._pending.append((lane, buf, self.frame, key))

    def _collect_metrics(self, wait: bool = False) -> None:
        keep = []
        for lane, buf, frame, key in self._pending:
            if not wait and frame >= self.frame:
                keep.append((lane, buf, frame, key))
                continue
            sums = np.frombuffer(buf.read(), np.float32).reshape(-1, 4).astype(np.float64)
            buf.release()
            if self._metric_keys.get(lane) != key:
                continue                   # superseded by a newer measurement
            count = sums[:, 3].sum()
            rmse = math.sqrt(float(sums[:, :3].sum() / max(count * 3.0, 1.0)))
            self.metrics[lane] = (rmse, psnr(rmse))
        self._pending = keep

    def wait_metrics(self) -> dict[int, tuple[float, float]]:
        """Tests and screenshots: read the pending metrics now."""
        self._collect_metrics(wait=True)
        return dict(self.metrics)

    # -- screenshots ------------------------------------------------------------------------------------
    def capture(self, state: ViewerState, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """Draw the current layout at `size` afresh, interface excluded: (sRGB uint8 as shown, linear float32
        with each lane's exposure applied, as the headless EXR holds), both (h, w, 3) top row first. In the
        difference layout the PNG holds the heat maps and the EXR the lanes themselves."""
        w, h = size
        places = placements(state.layout, len(state.lanes), size, state.wipe, state.wipe_lanes)
        ldr = np.zeros((h, w, 3), np.uint8)
        hdr = np.zeros((h, w, 3), np.float32)
        images: dict[int, Target] = {}
        try:
            for p in places:
                target = images[p.lane] = Target(self.ctx, p.size)
                image = self.references.captured(state, p.lane, p.size, target, self.lanes.targets.get(p.lane))
                if image is None:
                    # the samples per pixel the lane shows (its accumulation so far), drawn headlessly at once
                    scene = self.draw_lane(state, p, target, samples=max(1, self.shown.get(p.lane, 1)))
                    image = self.renderer.read_hdr(p.size) * np.float32(2.0 ** scene.params["exposure"])
                _paste(hdr, image, p, h)
                _paste(ldr, target.read_rgb(), p, h)
            if state.layout == "difference" and len(state.lanes) > 1 and state.reference in images:
                for p in places:
                    if p.lane == state.reference:
                        continue
                    heat = Target(self.ctx, p.size)
                    try:
                        if self.heat_map(state, images[p.lane], images[state.reference], heat):
                            _paste(ldr, heat.read_rgb(), p, h)
                    finally:
                        heat.release()
        finally:
            for t in images.values():
                t.release()
        return ldr, hdr

    def release(self) -> None:
        for acc in self.sums.values():
            acc.release()
        self.sums.clear()
        self.references.release()
        self.nonfinite.release()
        for vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
        self.lanes.release()
        self.heat.release()
        if self._reduce is not None:
            self._reduce[2].release()
            self._reduce[1].release()
            self._reduce = None
        for _, buf, _, _ in self._pending:
            buf.release()
        self._pending.clear()


def _paste(dst: np.ndarray, image: np.ndarray, p: Placement, height: int) -> None:
    """Copy the shown region of a lane image (top row first) into the window-sized array (top row first)."""
    lw, lh = p.size
    x, y, w, h = p.region
    top = height - p.offset[1] - lh            # the lane image's top row in the window array
    dst[top + lh - y - h: top + lh - y, p.offset[0] + x: p.offset[0] + x + w] = \
        image[lh - y - h: lh - y, x: x + w]


class _null:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False
