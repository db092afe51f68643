"""Display transforms (numpy twins of shaders/tonemap.frag): exposure, tone mapping, sRGB encoding."""

from __future__ import annotations

import numpy as np

TONEMAPPERS = ("linear", "reinhard", "aces", "neutral")


def tonemap_defines(name: str) -> dict[str, str]:
    out = {f"TONEMAP_{t.upper()}": str(i) for i, t in enumerate(TONEMAPPERS)}
    out["TONEMAP_MODE"] = str(TONEMAPPERS.index(name))
    return out


def reinhard(x):
    """Reinhard et al. 2002, Eq 3."""
    return x / (1.0 + x)


def aces(x):
    """Narkowicz 2015 fit of the ACES RRT+ODT."""
    x = x * 0.6
    return np.clip((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0)


def neutral(color):
    """Khronos PBR Neutral tone mapper (2024 reference implementation)."""
    color = np.array(color, dtype=np.float64)
    start, desat = 0.8 - 0.04, 0.15
    x = color.min(axis=-1, keepdims=True)
    offset = np.where(x < 0.08, x - 6.25 * x * x, 0.04)
    color = color - offset
    peak = color.max(axis=-1, keepdims=True)
    d = 1.0 - start
    new_peak = 1.0 - d * d / (peak + d - start)
    safe_peak = np.maximum(peak, 1e-30)
    compressed = color * (new_peak / safe_peak)
    g = 1.0 - 1.0 / (desat * (peak - new_peak) + 1.0)
    compressed = compressed * (1.0 - g) + new_peak * g
    return np.where(peak < start, color, compressed)


def srgb_encode(c):
    """IEC 61966-2-1."""
    c = np.clip(c, 0.0, 1.0)
    return np.where(c > 0.0031308, 1.055 * np.power(c, 1.0 / 2.4) - 0.055, 12.92 * c)


def display(hdr: np.ndarray, exposure_ev: float, name: str) -> np.ndarray:
    """Linear HDR radiance -> display-referred sRGB in [0, 1], as the GPU post pass computes it."""
    if name not in TONEMAPPERS:
        from .errors import LookdevError

        raise LookdevError(f"unknown tone mapper '{name}'; known: {', '.join(TONEMAPPERS)}")
    x = np.maximum(np.asarray(hdr, np.float64), 0.0) * 2.0 ** exposure_ev
    ldr = {"linear": lambda v: np.clip(v, 0, 1), "reinhard": reinhard, "aces": aces, "neutral": neutral}[name](x)
    return srgb_encode(ldr)
