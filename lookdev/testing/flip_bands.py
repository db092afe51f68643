"""FLIP in horizontal bands, so that its memory grows with the band, not the image; HDR-FLIP's exposure range
chosen here, so that no reference can reach flip-evaluator's own choice (which calls exit() on a dark one).

Bands. The FLIP error of a pixel depends on the images within the support of its filters only (Andersson et al.
2020, sections 4-5): the spatial (contrast sensitivity) filters of radius ceil(3 sqrt(b_max / (2 pi^2)) ppd) and
the edge/point detectors of radius ceil(3 * 0.5 w ppd), w = 0.082 (the constants of flip-evaluator's FLIP.h; 10
and 9 pixels at its default 67.02 pixels per degree). Each band is evaluated with HALO rows of the neighbouring
bands above and below it (more than both radii together) and only its own rows are kept, so the banded map equals
the map of the whole image exactly (tests/testing/test_compare_bands.py). At the image's top and bottom the band ends
where the image does, so the filters clamp to its edge as they do unbanded.

HDR-FLIP's exposures (Andersson et al. 2021, "Visualizing Errors in Rendered High Dynamic Range Images",
section 4): the map is the largest LDR-FLIP error over exposures from c_start = log2(x_max / Y_max) to
c_stop = log2(x_max / Y_median), Y the reference's luminance (Rec. 709 weights on linear RGB) and x_max the
largest input the tone mapper (ACES by default) maps to 0.85 of its output (the larger root of
(a - 0.85 d) x^2 + (b - 0.85 e) x + (c - 0.85 f) = 0 for the curve (a x^2 + b x + c) / (d x^2 + e x + f)),
ceil(c_stop - c_start) exposures, at least 2. The range is computed here on the whole reference (a band alone
would see another Y_max and Y_median) and handed to every band. flip-evaluator floors Y_median at
float32's epsilon; a reference whose Y_max is below that floor (black, or near black: every pixel under 1.2e-7)
would give c_start > c_stop, on which flip-evaluator prints a line and exits the process. Here Y_max is floored
at the same epsilon, so such a reference is seen at c_start = c_stop = log2(x_max / eps): the exposure at which
the floor itself is displayed at 0.85 of white. A test image that is not (near) black then shows its full error
against a black reference; two near-black images differ by what that exposure shows.
"""

from __future__ import annotations

import math

import numpy as np

# flip-evaluator's defaults (FLIP.h: GaussianConstants, FLIPConstants.gw, the default viewing conditions)
PPD = 67.02064514160156
SPATIAL_B_MAX = 0.04
FEATURE_WIDTH = 0.082
# ACES (with flip-evaluator's 0.6 pre-exposure cancellation): (a x^2 + b x + c) / (d x^2 + e x + f)
ACES = (0.6 * 0.6 * 2.51, 0.6 * 0.03, 0.0, 0.6 * 0.6 * 2.43, 0.6 * 0.59, 0.14)
LUMINANCE_709 = np.array([0.2126, 0.7152, 0.0722], np.float32)
Y_FLOOR = float(np.finfo(np.float32).eps)

BAND_PIXELS = 1 << 20       # pixels per band (its rows, halo excluded): about 80 MB of FLIP's working images


def filter_radii(ppd: float = PPD) -> tuple[int, int]:
    """(spatial, feature) filter radii in pixels of FLIP at `ppd` pixels per degree (module docstring)."""
    spatial = int(math.ceil(3.0 * math.sqrt(SPATIAL_B_MAX / (2.0 * math.pi ** 2)) * ppd))
    feature = int(math.ceil(3.0 * 0.5 * FEATURE_WIDTH * ppd))
    return spatial, feature


HALO = sum(filter_radii()) + 4     # rows of context on each side of a band (the 4: margin for rounding)


def x_max(tone=ACES, t: float = 0.85) -> float:
    """The tone-mapper input mapped to t of white: the larger root of the quadratic (module docstring)."""
    a, b, c = tone[0] - t * tone[3], tone[1] - t * tone[4], tone[2] - t * tone[5]
    return (-b + math.sqrt(b * b - 4.0 * a * c)) / (2.0 * a)


def luminance(rgb: np.ndarray) -> np.ndarray:
    """Y of linear RGB (h, w, 3) -> (h, w) float32."""
    return np.asarray(rgb, np.float32) @ LUMINANCE_709


def exposure_range(y_max: float, y_median: float) -> tuple[float, float]:
    """(c_start, c_stop) of HDR-FLIP from the reference's largest and median luminance, each floored at Y_FLOOR
    (module docstring: a black reference gets c_start = c_stop, never c_start > c_stop)."""
    top = x_max()
    y_max = max(float(y_max), Y_FLOOR)
    y_median = min(max(float(y_median), Y_FLOOR), y_max)
    return math.log2(top / y_max), math.log2(top / y_median)


def upper_median(values: np.ndarray) -> float:
    """The element at index n // 2 of the sorted values (flip-evaluator's nth_element median); in place."""
    flat = values.reshape(-1)
    k = len(flat) // 2
    flat.partition(k)
    return float(flat[k])


def hdr_parameters(reference: np.ndarray) -> dict:
    """The exposure parameters of HDR-FLIP for this (whole) reference image."""
    y = luminance(reference)
    start, stop = exposure_range(float(y.max()), upper_median(y))
    return {"startExposure": start, "stopExposure": stop}


def band_rows(width: int, pixels: int = BAND_PIXELS) -> int:
    """Rows per band: about `pixels` pixels, at least HALO rows (so the halo never outweighs the band)."""
    return max(HALO, pixels // max(width, 1))


def bands(height: int, rows: int):
    """(y0, y1, a0, a1) per band: its own rows [y0, y1) and the rows read with their halo [a0, a1)."""
    for y0 in range(0, height, rows):
        y1 = min(y0 + rows, height)
        yield y0, y1, max(0, y0 - HALO), min(height, y1 + HALO)


def flip_band(reference: np.ndarray, test: np.ndarray, hdr: bool, parameters: dict | None) -> np.ndarray:
    """flip-evaluator's error map (h, w) float32 of one band with its halo; `parameters` the HDR exposures."""
    import flip_evaluator

    flip_map, _, _ = flip_evaluator.evaluate(np.ascontiguousarray(reference, np.float32),
                                             np.ascontiguousarray(test, np.float32), "HDR" if hdr else "LDR",
                                             applyMagma=False, computeMeanError=False,
                                             parameters=dict(parameters or {}))
    return np.asarray(flip_map, np.float32).reshape(reference.shape[:2])


def flip_map(reference: np.ndarray, test: np.ndarray, hdr: bool, rows: int | None = None,
             parameters: dict | None = None) -> np.ndarray:
    """The FLIP error map of two whole images of one shape (LDR: sRGB in [0, 1]; HDR: linear >= 0), band by band
    (`rows` per band, default band_rows). HDR: `parameters` the exposures, default hdr_parameters(reference)."""
    h, w = reference.shape[:2]
    if hdr and parameters is None:
        parameters = hdr_parameters(reference)
    out = np.empty((h, w), np.float32)
    for y0, y1, a0, a1 in bands(h, rows or band_rows(w)):
        out[y0:y1] = flip_band(reference[a0:a1], test[a0:a1], hdr, parameters)[y0 - a0:y1 - a0]
    return out
