"""The map size budget: a texture map with a side longer than MAP_WORKING_SIZE texels is reduced while it is read,
as an environment is (lookdev/environment/reduce.py).

A 16384x16384 map read whole is 4 GB of float32 RGBA, and its decoding, sRGB conversion, flip for the upload and
half-float copy cost several times that (9 GB measured); a map wider than GL_MAX_TEXTURE_SIZE cannot be uploaded
at all. Above the working size the file is read in bands of scanlines; each band has its texels checked
(non-finite ones are an error, as in a map read whole), its channel chosen and its colour decoded to linear
(sRGB for integer colour files), and is then filtered down at once, so the peak memory stays near the size of the
reduced map (float64 accumulators of it) instead of the file's.

The filter is the exact area average of the piecewise-constant image (each texel constant over its square): an
output texel is the mean of the input texel pieces it covers, columns and rows split at fractional boundaries by
length (texture space is uniform; no solid-angle weight as in a latlong environment). The mean of the map, and
so its average colour at any distance, is kept exactly; detail finer than MAP_WORKING_SIZE texels across the map
is averaged away (as the GPU's own mip chain would at that distance). The aspect ratio is kept (rounded).
"""

from __future__ import annotations

import numpy as np

from ..environment.reduce import column_filter

MAP_WORKING_SIZE = 4096   # the longest side a map keeps; longer ones are reduced on load
BAND_ROWS = 128           # scanlines read per band


def reduced_map_size(w: int, h: int, most: int | None = None) -> tuple[int, int] | None:
    """(width, height) of the reduced map (longest side `most`, default MAP_WORKING_SIZE), or None when it fits."""
    most = MAP_WORKING_SIZE if most is None else most
    if max(w, h) <= most:
        return None
    scale = most / max(w, h)
    return max(1, min(most, round(w * scale))), max(1, min(most, round(h * scale)))


class PlanarRowReducer:
    """Area average along y of bands of rows, fed top to bottom, into (out_h, out_w, c) float64."""

    def __init__(self, h: int, out_h: int, out_w: int, c: int):
        self.h, self.out_h = h, out_h
        self.sum = np.zeros((out_h, out_w, c))
        self.y = 0

    def add(self, band: np.ndarray) -> None:
        """band: (r, out_w, c) rows y .. y + r of the input, already filtered along x."""
        r = len(band)
        y0, y1 = self.y, self.y + r
        scale = self.out_h / self.h
        first = int(np.floor(y0 * scale))
        last = min(self.out_h - 1, int(np.ceil(y1 * scale)) - 1)
        rows = np.arange(y0, y1, dtype=np.float64)[:, None]
        outs = np.arange(first, last + 1, dtype=np.float64)[None, :]
        # overlap in input rows of [y, y + 1) with output row j's [j / scale, (j + 1) / scale)
        weights = np.clip(np.minimum(rows + 1, (outs + 1) / scale) - np.maximum(rows, outs / scale), 0.0, None)
        self.sum[first:last + 1] += np.einsum("rk,rwc->kwc", weights, band)
        self.y = y1

    def result(self) -> np.ndarray:
        return self.sum * (self.out_h / self.h)


def reduce_rows(read_rows, w: int, h: int, out_w: int, out_h: int, c: int, band_rows: int = BAND_ROWS) -> np.ndarray:
    """The area-averaged (out_h, out_w, c) float32 image of an input read by read_rows(y0, y1) -> (r, w, c)."""
    reducer = PlanarRowReducer(h, out_h, out_w, c)
    for y0 in range(0, h, band_rows):
        band = read_rows(y0, min(y0 + band_rows, h))
        reducer.add(column_filter(band, out_w))
    return reducer.result().astype(np.float32)
