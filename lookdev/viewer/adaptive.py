"""Interaction that adapts: the render scale of the lanes while the user interacts, chosen each frame from the
measured cost of the frames before, to hold a frame budget.

The model: a frame costs `fixed + k * scale^2` milliseconds (the lanes' pixels scale with the square of the
render scale; the interface, the blits to the window and the swap do not). `fixed` is learnt from frames that
drew no lane, `k` from frames that did; both are exponential moving averages, so the scale follows a change of
load (a second lane, a heavier configuration, a busy machine) within a few frames. The scale is quantised
(`STEP`) and moves only when the prediction says so by more than a step, so the lane targets are not
reallocated every frame. Where the budget holds at full resolution (a real GPU) the scale stays at 1.

When the interaction stops the viewer draws the next frame at scale 1 (the refinement); nothing here decides
that. No GL and no window here: the governor sees milliseconds only.
"""

from __future__ import annotations

import math

FRAME_BUDGET_MS = 1000.0 / 30.0 * 0.9   # 30 fps with a 10% margin for the frame-to-frame jitter
MIN_SCALE = 0.25
STEP = 1.0 / 16.0
SMOOTHING = 0.35                        # weight of the newest measurement in the moving averages


class ResolutionGovernor:
    def __init__(self, budget_ms: float = FRAME_BUDGET_MS, min_scale: float = MIN_SCALE,
                 max_scale: float = 1.0):
        self.budget_ms = float(budget_ms)
        self.min_scale, self.max_scale = float(min_scale), float(max_scale)
        self.fixed_ms: float | None = None     # cost of a frame that draws no lane
        self.k_ms: float | None = None         # cost of the lanes at scale 1
        self.scale = self.max_scale

    @staticmethod
    def _ema(old: float | None, new: float) -> float:
        return new if old is None else old + SMOOTHING * (new - old)

    def observe(self, frame_ms: float, scale: float | None, drew: bool) -> None:
        """One measured frame: its wall time, the scale its lanes were drawn at, and whether it drew any."""
        if not math.isfinite(frame_ms) or frame_ms <= 0.0:
            return
        if not drew:
            self.fixed_ms = self._ema(self.fixed_ms, frame_ms)
            return
        fixed = min(self.fixed_ms or 0.0, frame_ms * 0.9)
        s2 = max(float(scale or 1.0), 1e-3) ** 2
        self.k_ms = self._ema(self.k_ms, (frame_ms - fixed) / s2)

    def predict_ms(self, scale: float) -> float | None:
        if self.k_ms is None:
            return None
        return (self.fixed_ms or 0.0) + self.k_ms * scale * scale

    def choose(self) -> float:
        """The scale for the next interactive frame."""
        if self.k_ms is None:
            return self.scale
        room = self.budget_ms - min(self.fixed_ms or 0.0, self.budget_ms * 0.8)
        ideal = math.sqrt(max(room, 0.0) / max(self.k_ms, 1e-6))
        ideal = min(max(ideal, self.min_scale), self.max_scale)
        quantised = min(max(math.floor(ideal / STEP + 1e-9) * STEP, self.min_scale), self.max_scale)
        # down at once (the budget is missed), up only with a step of room to spare (no flicker between two)
        if quantised < self.scale or ideal >= min(self.scale + 1.5 * STEP, self.max_scale):
            self.scale = quantised
        return self.scale
