"""The environment size budget: an environment wider than WORKING_WIDTH texels is reduced while it is read.

A 16384x8192 EXR read whole costs 1.6 GB as float32 (and several copies of that in sanitising, statistics and SH
projection); the renderer's prefiltered chain and SH need far less. Above the working resolution the file is read
in bands of scanlines and each band is filtered down at once, so the peak memory stays near the size of the
reduced image (float64 accumulators of it) instead of the file's.

The filter is the exact area average of the piecewise-constant latlong image (each texel constant over its cell):
an output texel is the solid-angle-weighted mean of the input texel pieces it covers. Columns split at fractional
boundaries by length (the azimuth is uniform); rows by the exact solid angle of the covered latitude band,
cos(pi y0/h) - cos(pi y1/h). The integral of the radiance over the sphere, and so the SH band 0 and the mean
luminance, is kept exactly; the higher SH bands change by less than 1e-3 of L00 (tests/environment/test_envreduce.py).

The bad-texel policy of lookdev.environment.image applies per band before filtering (so a NaN cannot spread), with one
difference: +Inf takes HALF_MAX, since the image's largest finite value is not known until the end.
"""

from __future__ import annotations

import numpy as np

WORKING_WIDTH = 2048      # environments wider than this are reduced on load (the height follows: 2:1)
BAND_ROWS = 128           # scanlines read per band


def reduced_size(w: int, h: int, working_width: int = WORKING_WIDTH) -> tuple[int, int] | None:
    """(width, height) of the reduced image, or None when the image fits the working resolution."""
    if w <= working_width:
        return None
    out_w = working_width
    return out_w, max(1, round(h * out_w / w))


def column_filter(rows: np.ndarray, out_w: int) -> np.ndarray:
    """Area average along x of rows (r, w, c) to (r, out_w, c), float64, boundaries at fractional columns."""
    r, w, c = rows.shape
    if w % out_w == 0:          # whole cells: a sum of w/out_w values per output, exact enough in the input's type
        k = w // out_w
        cells = rows.reshape(r, out_w, k, c)
        total = cells[:, :, 0].astype(np.float64)
        for i in range(1, k):                   # k strided adds beat a reduction over a short axis
            total += cells[:, :, i]
        return total / k
    data = rows.astype(np.float64)
    cum = np.zeros((r, w + 1, c))
    np.cumsum(data, axis=1, out=cum[:, 1:])
    edges = np.arange(out_w + 1) * (w / out_w)
    i = np.minimum(np.floor(edges).astype(np.int64), w - 1)
    frac = (edges - i)[None, :, None]
    at = cum[:, i] + frac * data[:, i]           # integral from 0 to each edge
    return np.diff(at, axis=1) / (w / out_w)


def row_weights(y0: int, y1: int, h: int, out_h: int) -> tuple[np.ndarray, int]:
    """Solid-angle overlap (up to the 2 pi / w factor) of input rows [y0, y1) with the output rows they touch:
    (y1 - y0, k) and the first output row touched."""
    scale = out_h / h
    first = int(np.floor(y0 * scale))
    last = min(out_h - 1, int(np.ceil(y1 * scale)) - 1)
    rows = np.arange(y0, y1, dtype=np.float64)[:, None]
    outs = np.arange(first, last + 1, dtype=np.float64)[None, :]
    lo = np.maximum(rows, outs / scale)
    hi = np.minimum(rows + 1.0, (outs + 1.0) / scale)
    weight = np.where(hi > lo, np.cos(np.pi * lo / h) - np.cos(np.pi * hi / h), 0.0)
    return weight, first


class StreamReducer:
    """Accumulates bands of rows (in order) of an (h, w, 3) latlong image into its (out_h, out_w, 3) reduction."""

    def __init__(self, h: int, w: int, out_h: int, out_w: int):
        self.h, self.w, self.out_h, self.out_w = h, w, out_h, out_w
        self.acc = np.zeros((out_h, out_w, 3))
        self.y = 0

    def add(self, band: np.ndarray) -> None:
        rows = band.shape[0]
        weight, first = row_weights(self.y, self.y + rows, self.h, self.out_h)
        cols = column_filter(band, self.out_w)
        k = weight.shape[1]
        self.acc[first:first + k] += (weight.T @ cols.reshape(rows, -1)).reshape(k, self.out_w, 3)
        self.y += rows

    def result(self) -> np.ndarray:
        if self.y != self.h:
            raise ValueError(f"reduction got {self.y} of {self.h} rows")
        j = np.arange(self.out_h + 1) * (self.h / self.out_h)
        band_solid = np.cos(np.pi * j[:-1] / self.h) - np.cos(np.pi * j[1:] / self.h)
        return (self.acc / band_solid[:, None, None]).astype(np.float32)


def reduce_array(rgb: np.ndarray, out_h: int, out_w: int, band_rows: int = BAND_ROWS) -> np.ndarray:
    """The reduction of an in-memory (h, w, 3) image (the same bands as a streamed file)."""
    h, w, _ = rgb.shape
    reducer = StreamReducer(h, w, out_h, out_w)
    for y in range(0, h, band_rows):
        reducer.add(rgb[y:y + band_rows])
    return reducer.result()
