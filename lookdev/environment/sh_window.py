"""Deringing window for SH irradiance: band l of the projected radiance coefficients is scaled by

    w_l = (sin x / x)^4,  x = pi l / W   (l < W),   w_l = 0 (l >= W),   w_0 = 1

(Sloan 2017, "Deringing Spherical Harmonics", the sinc window raised to the fourth power; the same window as
Filament's cmgen `--sh-window`). A window is a zonal filter, so it commutes with rotation and with the cosine
convolution (the Â_l of sh.prescaled): it can be applied to the projected coefficients once. A narrower window W
rings less (a sun's negative lobe on the far side of the sphere shrinks) and blurs more; W = inf is no window.

`auto_width` finds, as cmgen's default does, the widest window (least blur) whose reconstructed irradiance is
nowhere negative, by bisection on W; `lookdev sh --window` prints the windowed minimum and its error against the
exact irradiance (lookdev/environment/sh_quality.py).
"""

from __future__ import annotations

import math

import numpy as np

from . import latlong, sh
from .image import LUMINANCE
from ..errors import LookdevError

MIN_WIDTH = 1.0          # W = 1 keeps the DC band alone (w_l = 0 for l >= 1)
MAX_WIDTH = 64.0


def band_weights(bands: int, width: float) -> np.ndarray:
    """w_l for l = 0 .. bands-1 (module docstring; Sloan 2017 sinc^4 window), (bands,)."""
    if not (math.isfinite(width) or width == math.inf) or width < MIN_WIDTH:
        raise LookdevError(f"SH window width {width} is out of range: at least {MIN_WIDTH:g} bands (inf: none)")
    out = np.ones(bands)
    for l in range(1, bands):
        if l >= width:
            out[l] = 0.0
        elif math.isfinite(width):
            x = math.pi * l / width
            out[l] = (math.sin(x) / x) ** 4
    return out


def windowed(coeffs: np.ndarray, width: float) -> np.ndarray:
    """The radiance coefficients (bands^2, 3) with band l scaled by w_l (Sloan 2017)."""
    coeffs = np.asarray(coeffs, np.float64)
    bands = sh.bands_of(coeffs)
    w = np.repeat(band_weights(bands, width), [2 * l + 1 for l in range(bands)])
    return coeffs * w[:, None]


def min_luminance(coeffs: np.ndarray) -> float:
    """Minimum luminance of the SH irradiance over a 64 x 128 grid of normals."""
    e = sh.irradiance(coeffs, latlong.texel_directions(64, 128)).reshape(-1, 3)
    return float((e @ LUMINANCE).min())


def auto_width(coeffs: np.ndarray, steps: int = 24) -> float:
    """The widest window W in [bands, MAX_WIDTH] whose irradiance luminance is nowhere negative; inf when the
    unwindowed irradiance already is; `bands` (the strongest window searched) when none is."""
    bands = sh.bands_of(coeffs)
    if min_luminance(coeffs) >= 0.0:
        return math.inf
    lo, hi = float(bands), MAX_WIDTH          # lo: strong (assumed positive), hi: weak (negative)
    if min_luminance(windowed(coeffs, lo)) < 0.0:
        return lo
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        if min_luminance(windowed(coeffs, mid)) >= 0.0:
            lo = mid
        else:
            hi = mid
    return lo


def parse_window(text: str) -> float | str:
    """`--window` value: `auto`, `none` or a width W in bands."""
    if text in ("auto", "none"):
        return text
    try:
        width = float(text)
    except ValueError:
        raise LookdevError(f"--window expects auto, none or a width in bands, got '{text}'") from None
    if not (math.isfinite(width) and MIN_WIDTH <= width <= MAX_WIDTH):
        raise LookdevError(f"--window {text} is out of range: a width from {MIN_WIDTH:g} to {MAX_WIDTH:g} bands, "
                           "auto or none")
    return width


def resolve(window: float | str, coeffs: np.ndarray) -> float:
    """The width a `--window` value stands for (inf: no window)."""
    if window == "none":
        return math.inf
    if window == "auto":
        return auto_width(coeffs)
    return float(window)


def describe_window(radiance: np.ndarray, coeffs: np.ndarray, text: str) -> tuple[dict, str]:
    """What `lookdev sh --window TEXT` adds: the width, the band weights, the windowed irradiance's minimum and its
    relative RMS against the exact irradiance (sh_quality.quality), as a JSON-ready dict and one line."""
    from .sh_quality import quality

    width = resolve(parse_window(text), coeffs)
    weights = band_weights(sh.bands_of(coeffs), width)
    q = quality(radiance, windowed(coeffs, width))
    shown = "inf (no window)" if width == math.inf else f"{width:.4g}"
    info = {"requested": text, "width": None if width == math.inf else width, "band_weights": weights.tolist(),
            "min_luminance": q.min_luminance, "min_direction": q.min_direction, "rms_rel": q.rms_rel}
    line = (f"windowed (Sloan 2017 sinc^4, width {shown} bands, band weights "
            f"{', '.join(f'{w:.4f}' for w in weights)}): minimum luminance {q.min_luminance:.4g} at normal "
            f"({q.min_direction[0]:.3f}, {q.min_direction[1]:.3f}, {q.min_direction[2]:.3f}); relative RMS against "
            f"the exact irradiance {100 * q.rms_rel:.2f}%")
    return info, line
