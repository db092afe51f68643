"""Supersampling by jittered accumulation: the one sample count declaration, the sub-pixel sequence, the jitter.

Each sample renders the whole frame (geometry, surface, background) with the projection shifted by a sub-pixel
offset, and the linear HDR results are averaged before exposure and tone mapping (`Accumulation`, driven by
`lookdev.render.renderer.Renderer`). The offsets are the R2 sequence (Roberts 2018, "The Unreasonable Effectiveness of
Quasirandom Sequences": x_n = frac(1/2 + n a), a = (1/g, 1/g^2), g the plastic number, g^3 = g + 1), centred
on the pixel: sample 0 is the pixel centre itself, so one sample is exactly the unjittered frame. Every sample
has the same weight and the offsets cover the pixel's square, so the reconstruction is a box filter of width one
pixel (docs/antialiasing.md). `lookdev render --samples N`, the scene's `[view] samples`, a suite case's
`samples` and the viewer's accumulation all go through this module.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import LookdevError

FILTER = "box"
FILTER_WIDTH_PX = 1.0       # the reconstruction filter's full width, in pixels
PLASTIC = 1.32471795724474602596   # the real root of g^3 = g + 1 (Roberts 2018)


@dataclass(frozen=True)
class CountSetting:
    """A whole-number setting with its range: every front door (command line, scene TOML, suite case, pytest
    fixture, viewer panel) checks a value through `check`, so the message and the range are declared once."""

    name: str
    default: int
    lo: int
    hi: int
    doc: str

    def check(self, value, where: str | None = None) -> int:
        key = where or self.name
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise LookdevError(f"'{key}' must be a whole number in [{self.lo}, {self.hi}] ({self.doc}), "
                               f"got {value!r}")
        if not self.lo <= value <= self.hi:
            raise LookdevError(f"'{key}' = {value} is out of its range [{self.lo}, {self.hi}] ({self.doc})")
        return int(value)

    def parse(self, text: str, where: str | None = None) -> int:
        """A command-line value: the text of a whole number."""
        try:
            value = int(text.strip())
        except (ValueError, AttributeError):
            raise LookdevError(f"'{where or self.name}' must be a whole number in [{self.lo}, {self.hi}] "
                               f"({self.doc}), got '{text}'") from None
        return self.check(value, where)


# the display pass's filter while the view moves or the image has one sample (shaders/render/fxaa.frag)
AA_MOTION = ("none", "fxaa")

SAMPLES = CountSetting("samples", 1, 1, 1024, "jittered samples per pixel, averaged in linear HDR")
VIEWER_SAMPLES = 16          # the viewer's default accumulation target when the view is still


def r2_offsets(count: int) -> np.ndarray:
    """(count, 2) sub-pixel offsets in [-1/2, 1/2): the R2 sequence (Roberts 2018) from n = 0, centred on the
    pixel (offset 0 first)."""
    n = np.arange(count, dtype=np.float64)[:, None]
    alpha = np.array([1.0 / PLASTIC, 1.0 / PLASTIC ** 2])
    return np.mod(0.5 + n * alpha, 1.0) - 0.5


def grid_offsets(side: int) -> np.ndarray:
    """(side^2, 2) offsets of a regular side x side grid of sub-pixel cells' centres: an independent reference
    for the R2 sequence's box filter (benchmarks/bench_aa.py)."""
    c = (np.arange(side) + 0.5) / side - 0.5
    return np.stack(np.meshgrid(c, c, indexing="ij"), axis=-1).reshape(-1, 2)


def jitter_matrix(offset, size: tuple[int, int]) -> np.ndarray:
    """The clip-space translation that moves the image by `offset` pixels (x right, y up): applied after the
    projection, it shifts normalised device coordinates by 2 offset / size."""
    m = np.eye(4)
    m[0, 3] = 2.0 * float(offset[0]) / size[0]
    m[1, 3] = 2.0 * float(offset[1]) / size[1]
    return m
