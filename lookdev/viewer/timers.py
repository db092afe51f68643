"""Frame timers: GL timestamp queries read frames late (never stalling), finish-fenced wall clock, rolling stats.

Two methods, always named next to their figures:

* ``gpu-query``: a `glQueryCounter(GL_TIMESTAMP)` pair around each section. The results are read one or more
  frames later, only once `GL_QUERY_RESULT_AVAILABLE` says so; a frame whose results are still pending when the
  ring is full is dropped (counted in `dropped`), never waited for. On a hardware GPU this is the GPU time of the
  section.
* ``fenced``: `glFinish` + `perf_counter` at both ends of each section: the wall-clock time the section really
  took, including rasterisation, at the price of stalling the pipeline for that frame. The viewer fences one
  frame in `fence_every`.

On a software renderer (llvmpipe, `lookdev.render.context.is_software`) the query is untrustworthy: llvmpipe rasterises at
flush, outside the query, so a 1280x720 pass that takes milliseconds reads as ~0.01 ms. There the timers say so
(`query_trusted` is False, `query_warning` explains why) and the figures shown are the fenced ones.

Sections nest: `section("lane0")` around a lane and the renderer's own `section("surface")` inside it record as
``lane0/surface``.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import functools
import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from ..render.context import is_software, renderer_string

GL_TIMESTAMP = 0x8E28
GL_QUERY_RESULT = 0x8866
GL_QUERY_RESULT_AVAILABLE = 0x8867

QUERY_WARNING = ("GL timer queries are untrustworthy on this software renderer: llvmpipe rasterises at flush, "
                 "outside the query, so a query reads ~0.01 ms for a pass that takes milliseconds. "
                 "Figures shown are finish-fenced wall clock (glFinish around each section).")
METHODS = {
    "gpu-query": "GL timestamp queries (glQueryCounter) around each section, read >= 1 frame late without waiting",
    "fenced": "finish-fenced wall clock: glFinish + perf_counter at both ends of each section",
    "interval": "wall clock between consecutive presented frames (swap to swap), no fence",
}


@functools.lru_cache(maxsize=1)
def _gl():
    """The GL entry points for queries, through the vendor-neutral libOpenGL (GLX and EGL contexts alike)."""
    name = ctypes.util.find_library("OpenGL") or "libOpenGL.so.0"
    lib = ctypes.CDLL(name)
    lib.glGenQueries.argtypes = [ctypes.c_int, ctypes.POINTER(ctypes.c_uint)]
    lib.glDeleteQueries.argtypes = [ctypes.c_int, ctypes.POINTER(ctypes.c_uint)]
    lib.glQueryCounter.argtypes = [ctypes.c_uint, ctypes.c_uint]
    lib.glGetQueryObjectiv.argtypes = [ctypes.c_uint, ctypes.c_uint, ctypes.POINTER(ctypes.c_int)]
    lib.glGetQueryObjectui64v.argtypes = [ctypes.c_uint, ctypes.c_uint, ctypes.POINTER(ctypes.c_uint64)]
    return lib


class RollingStats:
    """The last `capacity` samples of one figure (milliseconds): mean, min, max and the history for a plot."""

    def __init__(self, capacity: int = 240):
        self.samples: deque[float] = deque(maxlen=capacity)
        self.count = 0

    def add(self, value: float) -> None:
        self.samples.append(float(value))
        self.count += 1

    @property
    def last(self) -> float | None:
        return self.samples[-1] if self.samples else None

    @property
    def mean(self) -> float | None:
        return float(np.mean(self.samples)) if self.samples else None

    @property
    def min(self) -> float | None:
        return min(self.samples) if self.samples else None

    @property
    def max(self) -> float | None:
        return max(self.samples) if self.samples else None

    def history(self) -> np.ndarray:
        return np.fromiter(self.samples, np.float64, len(self.samples))

    def summary(self) -> dict:
        return {"mean": self.mean, "min": self.min, "max": self.max, "last": self.last, "n": len(self.samples)}


class DrawnFrameRate:
    """The frame rate the header shows: frames that drew a lane, each timed from its start (after the loop's wait
    for events) to its present. The sleeps of an idle loop and the interval between frames are no part of it (the
    present interval, `FrameTimers.interval`, includes them: 0.2 fps for 40 ms frames drawn now and then)."""

    def __init__(self, capacity: int = 30):
        self.frames = RollingStats(capacity)

    def add(self, frame_ms: float) -> None:
        """One frame that drew, `frame_ms` from its start to its present."""
        if np.isfinite(frame_ms) and frame_ms > 0.0:
            self.frames.add(frame_ms)

    @property
    def frame_ms(self) -> float | None:
        return self.frames.mean

    @property
    def fps(self) -> float | None:
        ms = self.frames.mean
        return 1000.0 / ms if ms else None

    def text(self) -> str:
        ms = self.frame_ms
        return f"{1000.0 / ms:.1f} fps ({ms:.1f} ms a frame that drew)" if ms else "- fps (no frame drew yet)"


class QueryPool:
    """Recycled GL query names (no glGenQueries per frame)."""

    def __init__(self):
        self.free: list[int] = []
        self.all: list[int] = []

    def take(self) -> int:
        if not self.free:
            ids = (ctypes.c_uint * 64)()
            _gl().glGenQueries(64, ids)
            self.free.extend(ids)
            self.all.extend(ids)
        return self.free.pop()

    def give(self, ids) -> None:
        self.free.extend(ids)

    def release(self) -> None:
        if self.all:
            ids = (ctypes.c_uint * len(self.all))(*self.all)
            _gl().glDeleteQueries(len(self.all), ids)
        self.free, self.all = [], []


@dataclass
class _PendingFrame:
    index: int
    marks: list[tuple[str, int, int]] = field(default_factory=list)   # (section, begin query, end query)


class FrameTimers:
    """Per-section timers for a frame loop (the viewer) or a single frame (headless `--timings`).

    `begin_frame()` collects the query results that are ready and opens a new frame; `section(name)` is the
    context manager the viewer and the renderer's pass hook wrap their work in; `end_frame()` closes the frame.
    """

    def __init__(self, ctx, *, queries: bool = True, fence_every: int = 4, depth: int = 4,
                 capacity: int = 240):
        self.ctx = ctx
        self.software = is_software(ctx)
        self.renderer = renderer_string(ctx)
        self.queries_enabled = queries
        self.fence_every = max(0, int(fence_every))   # 0: never fence; 1: every frame
        self.depth = max(2, depth)
        self.capacity = capacity
        self.gpu: dict[str, RollingStats] = {}
        self.fenced: dict[str, RollingStats] = {}
        self.interval = RollingStats(capacity)
        self.pool = QueryPool() if queries else None
        self.pending: deque[_PendingFrame] = deque()
        self.frame_index = 0
        self.dropped = 0
        self.read_late: RollingStats = RollingStats(capacity)   # how many frames late results were read
        self._stack: list[str] = []
        self._frame: _PendingFrame | None = None
        self._fencing = False
        self._last_present: float | None = None
        self.force_fence = False

    # -- trust ------------------------------------------------------------------------------------------
    @property
    def query_trusted(self) -> bool:
        return self.queries_enabled and not self.software

    @property
    def query_warning(self) -> str | None:
        return QUERY_WARNING if self.software else None

    @property
    def primary(self) -> str:
        """The method whose figures the interface shows: the query where it can be trusted, else fenced."""
        return "gpu-query" if self.query_trusted else "fenced"

    def stats(self, method: str | None = None) -> dict[str, RollingStats]:
        method = method or self.primary
        return self.gpu if method == "gpu-query" else self.fenced

    # -- frame loop -------------------------------------------------------------------------------------
    def begin_frame(self) -> None:
        self.frame_index += 1
        self.collect()
        self._fencing = self.force_fence or (self.fence_every > 0 and self.frame_index % self.fence_every == 0)
        self._frame = _PendingFrame(self.frame_index) if self.queries_enabled else None

    def end_frame(self) -> None:
        if self._frame is not None and self._frame.marks:
            self.pending.append(self._frame)
            while len(self.pending) > self.depth:      # never wait: drop the oldest unread frame
                old = self.pending.popleft()
                self.pool.give([q for _, a, b in old.marks for q in (a, b)])
                self.dropped += 1
        self._frame = None

    def presented(self) -> None:
        """Call right after a swap: records the present-to-present interval."""
        now = time.perf_counter()
        if self._last_present is not None:
            self.interval.add((now - self._last_present) * 1e3)
        self._last_present = now

    @property
    def fencing(self) -> bool:
        return self._fencing

    @contextlib.contextmanager
    def section(self, name: str):
        full = "/".join(self._stack + [name])
        self._stack.append(name)
        # fence outside the queries: the queries time the same commands whether or not the frame is fenced
        t0 = self._fence() if self._fencing else 0.0
        q0 = self._mark() if self._frame is not None else None
        try:
            yield
        finally:
            if q0 is not None:
                self._frame.marks.append((full, q0, self._mark()))
            if self._fencing:
                self._stats(self.fenced, full).add((self._fence() - t0) * 1e3)
            self._stack.pop()

    def _mark(self) -> int:
        q = self.pool.take()
        _gl().glQueryCounter(q, GL_TIMESTAMP)
        return q

    def _fence(self) -> float:
        self.ctx.finish()
        return time.perf_counter()

    def _stats(self, table: dict, name: str) -> RollingStats:
        s = table.get(name)
        if s is None:
            s = table[name] = RollingStats(self.capacity)
        return s

    def collect(self) -> int:
        """Read every pending frame whose last query is available, oldest first; never blocks."""
        gl = _gl()
        done = 0
        avail = ctypes.c_int(0)
        value = ctypes.c_uint64(0)
        while self.pending:
            frame = self.pending[0]
            gl.glGetQueryObjectiv(frame.marks[-1][2], GL_QUERY_RESULT_AVAILABLE, ctypes.byref(avail))
            if not avail.value:
                break
            for name, a, b in frame.marks:
                gl.glGetQueryObjectui64v(a, GL_QUERY_RESULT, ctypes.byref(value))
                t0 = value.value
                gl.glGetQueryObjectui64v(b, GL_QUERY_RESULT, ctypes.byref(value))
                self._stats(self.gpu, name).add((value.value - t0) / 1e6)
            self.read_late.add(self.frame_index - frame.index)
            self.pool.give([q for _, a, b in frame.marks for q in (a, b)])
            self.pending.popleft()
            done += 1
        return done

    def flush_blocking(self) -> None:
        """Headless only (one frame, then exit): wait for every pending result. Never called by the viewer."""
        self.ctx.finish()
        self.collect()

    # -- reports ----------------------------------------------------------------------------------------
    def relative(self, names: list[str], baseline: str, method: str | None = None) -> dict[str, float | None]:
        """Each section's mean cost divided by the baseline section's mean cost."""
        table = self.stats(method)
        base = table.get(baseline)
        base_mean = base.mean if base else None
        out = {}
        for n in names:
            s = table.get(n)
            out[n] = (s.mean / base_mean) if (s and s.mean is not None and base_mean) else None
        return out

    def report(self) -> dict:
        sections = sorted(set(self.gpu) | set(self.fenced))
        return {
            "renderer": self.renderer,
            "software_renderer": self.software,
            "gpu_query_trusted": self.query_trusted,
            "warning": self.query_warning,
            "methods": {k: METHODS[k] for k in ("gpu-query", "fenced", "interval")},
            "shown_method": self.primary,
            "sections_ms": {
                name: {
                    "fenced": self.fenced[name].summary() if name in self.fenced else None,
                    "gpu-query": (self.gpu[name].summary() if self.query_trusted else
                                  "untrusted on this renderer, not reported (see warning)")
                    if name in self.gpu else None,
                }
                for name in sections
            },
            "present_interval_ms": self.interval.summary(),
            "query_frames_dropped": self.dropped,
        }

    def release(self) -> None:
        if self.pool is not None:
            self.pool.release()
        self.pending.clear()
