"""Display transforms (numpy twins of shaders/render/tonemap.frag): exposure, tone mapping, sRGB encoding."""

from __future__ import annotations

import numpy as np

TONEMAPPERS = ("linear", "reinhard", "aces", "neutral", "agx")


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


# AgX: Wrensch 2023, "Minimal AgX Implementation" (iolite-engine.com/blog_posts/minimal_agx_implementation; the
# formulation three.js r153-r159 shipped as AgXToneMapping), a fit of Troy Sobotka's AgX (github.com/sobotka/AgX),
# Blender 4's default view transform. The matrices are the GLSL ones, written here as numpy rows (M @ v).
AGX_INSET = np.array([[0.842479062253094, 0.0423282422610123, 0.0423756549057051],
                      [0.0784335999999992, 0.878468636469772, 0.0784336],
                      [0.0792237451477643, 0.0791661274605434, 0.879142973793104]]).T
AGX_OUTSET = np.array([[1.19687900512017, -0.0528968517574562, -0.0529716355144438],
                       [-0.0980208811401368, 1.15190312990417, -0.0980434501171241],
                       [-0.0990297440797205, -0.0989611768448433, 1.15107367264116]]).T
AGX_LOG2_MIN, AGX_LOG2_MAX, AGX_MIDDLE_GREY = -10.0, 6.5, 0.18   # the log encoding's stops around middle grey
AGX_MIN_EV, AGX_MAX_EV = -12.47393, 4.026069                     # log2(2^LOG2_MIN 0.18), log2(2^LOG2_MAX 0.18)
# the sixth-order polynomial fit of AgX's default contrast sigmoid (mean squared error 3.67e-6), x^0 first
AGX_CONTRAST = (-0.00232, 0.1191, 0.4298, -6.868, 31.96, -40.14, 15.5)


def agx_contrast(x):
    """Wrensch 2023, agxDefaultContrastApprox: the polynomial fit of AgX's default sigmoid on [0, 1]."""
    return np.polynomial.polynomial.polyval(x, AGX_CONTRAST)


def agx(color):
    """Wrensch 2023 minimal AgX, default look: inset matrix, log2 encoding over [MIN_EV, MAX_EV], the contrast
    sigmoid, the outset matrix, and the 2.2 power back to linear display light (clamped to [0, 1] as the other
    operators are; the display pass then applies the sRGB encoding)."""
    v = np.asarray(color, np.float64) @ AGX_INSET.T
    v = np.clip(np.log2(np.maximum(v, 1e-10)), AGX_MIN_EV, AGX_MAX_EV)
    v = agx_contrast((v - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV))
    v = v @ AGX_OUTSET.T
    return np.clip(np.power(np.maximum(v, 0.0), 2.2), 0.0, 1.0)


def srgb_encode(c):
    """IEC 61966-2-1."""
    c = np.clip(c, 0.0, 1.0)
    return np.where(c > 0.0031308, 1.055 * np.power(c, 1.0 / 2.4) - 0.055, 12.92 * c)


def display(hdr: np.ndarray, exposure_ev: float, name: str) -> np.ndarray:
    """Linear HDR radiance -> display-referred sRGB in [0, 1], as the GPU post pass computes it."""
    if name not in TONEMAPPERS:
        from ..errors import LookdevError

        raise LookdevError(f"unknown tone mapper '{name}'; known: {', '.join(TONEMAPPERS)}")
    x = np.maximum(np.asarray(hdr, np.float64), 0.0) * 2.0 ** exposure_ev
    ldr = {"linear": lambda v: np.clip(v, 0, 1), "reinhard": reinhard, "aces": aces, "neutral": neutral,
           "agx": agx}[name](x)
    return srgb_encode(ldr)
