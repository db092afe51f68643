"""Image comparison for screenshot tests: NVIDIA FLIP (through the flip-evaluator package) plus RMSE, PSNR,
the largest absolute difference and the share of pixels over a FLIP threshold.

LDR images (PNG and other 8/16-bit formats) are compared as sRGB-encoded values in [0, 1] with LDR-FLIP; HDR
images (EXR, HDR) as linear radiance with HDR-FLIP, exactly as flip-evaluator defines the two (Andersson et al.
2020, "FLIP: A Difference Evaluator for Alternating Images"; Andersson et al. 2021, "Visualizing Errors in
Rendered High Dynamic Range Images"). The pixel metrics are computed on the same values FLIP sees (RGB; alpha
is ignored). PSNR uses a peak of 1 for LDR and the reference's largest value for HDR.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import LookdevError

HDR_EXTS = (".exr", ".hdr")
DEFAULT_FLIP_THRESHOLD = 0.1

# metric -> (description, True when larger is better). Every tolerance and --threshold key comes from here.
METRICS = {
    "flip_mean": ("mean FLIP error", False),
    "flip_max": ("largest FLIP error", False),
    "fraction": ("share of pixels whose FLIP error exceeds the FLIP threshold", False),
    "rmse": ("root mean square error over RGB", False),
    "psnr": ("peak signal-to-noise ratio in dB (a lower bound)", True),
    "max_abs": ("largest absolute difference of one channel", False),
}


@dataclass
class Comparison:
    """The metrics of one reference/test pair and the raw FLIP error map (h, w) in [0, 1]."""

    metrics: dict[str, float]
    flip_map: np.ndarray = field(repr=False)
    dynamic_range: str = "LDR"
    flip_threshold: float = DEFAULT_FLIP_THRESHOLD

    def failures(self, tolerance: dict[str, float]) -> list[str]:
        """The tolerance bounds this comparison breaks, each as 'metric value > bound' text."""
        out = []
        for key, bound in tolerance.items():
            value = self.metrics[key]
            higher_is_better = METRICS[key][1]
            ok = value >= bound if higher_is_better else value <= bound
            if not ok:
                out.append(f"{key} {format_value(value)} {'<' if higher_is_better else '>'} {format_value(bound)}")
        return out


def format_value(value: float) -> str:
    return "inf" if math.isinf(value) else f"{value:.6g}"


def is_hdr_path(path: Path) -> bool:
    return Path(path).suffix.lower() in HDR_EXTS


def check_tolerance(table, where: str) -> dict[str, float]:
    """A tolerance table {metric: bound}: every key a known metric, every bound a finite number >= 0."""
    if not isinstance(table, dict):
        raise LookdevError(f"{where} must be a table of metric = bound (metrics: {', '.join(METRICS)})")
    out = {}
    for key, value in table.items():
        if key not in METRICS:
            raise LookdevError(f"{where}: unknown metric '{key}'; known: {', '.join(METRICS)}")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
            raise LookdevError(f"{where}.{key} must be a finite number >= 0, got {value!r}")
        out[key] = float(value)
    return out


def parse_threshold(text: str) -> tuple[str, float]:
    """`METRIC=VALUE` (the --threshold flag) -> (metric, bound), validated like a tolerance table."""
    key, eq, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = None
    if not eq or number is None:
        raise LookdevError(f"--threshold expects METRIC=VALUE (metrics: {', '.join(METRICS)}), got '{text}'")
    ((key, bound),) = check_tolerance({key.strip(): number}, "--threshold").items()
    return key, bound


def check_flip_threshold(value, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value <= 1:
        raise LookdevError(f"{where} must be a number in [0, 1], got {value!r}")
    return float(value)


def load_rgb(path) -> np.ndarray:
    """An image file as float32 RGB (h, w, 3): grey is repeated, alpha dropped; an unreadable file is an error."""
    from .imageio import read_pixels

    pixels, _ = read_pixels(path)
    return as_rgb(pixels, str(path))


def as_rgb(pixels: np.ndarray, what: str) -> np.ndarray:
    pixels = np.asarray(pixels, np.float32)
    if pixels.ndim == 2:
        pixels = pixels[..., None]
    if pixels.ndim != 3 or pixels.shape[2] < 1:
        raise LookdevError(f"{what}: not an image (shape {pixels.shape})")
    if pixels.shape[2] < 3:
        pixels = np.repeat(pixels[..., :1], 3, axis=2)
    rgb = np.ascontiguousarray(pixels[..., :3])
    if not np.isfinite(rgb).all():
        raise LookdevError(f"{what}: has non-finite (NaN or Inf) pixels")
    return rgb


def compare_arrays(reference: np.ndarray, test: np.ndarray, hdr: bool,
                   flip_threshold: float = DEFAULT_FLIP_THRESHOLD) -> Comparison:
    """FLIP and pixel metrics of two RGB float images of one size (LDR: sRGB values in [0, 1]; HDR: linear)."""
    import flip_evaluator

    reference = as_rgb(reference, "reference")
    test = as_rgb(test, "test")
    if reference.shape != test.shape:
        raise LookdevError(f"the images differ in size: reference {reference.shape[1]}x{reference.shape[0]}, "
                           f"test {test.shape[1]}x{test.shape[0]}")
    if hdr:
        reference, test = np.maximum(reference, 0.0), np.maximum(test, 0.0)
    else:
        reference, test = np.clip(reference, 0.0, 1.0), np.clip(test, 0.0, 1.0)
    if np.array_equal(reference, test):      # FLIP of identical images is 0 everywhere: skip its cost
        flip_map, flip_mean = np.zeros(reference.shape[:2], np.float32), 0.0
    else:
        flip_map, flip_mean, _ = flip_evaluator.evaluate(reference, test, "HDR" if hdr else "LDR",
                                                         applyMagma=False)
    flip_map = np.asarray(flip_map, np.float32).reshape(reference.shape[:2])
    diff = test.astype(np.float64) - reference.astype(np.float64)
    mse = float(np.mean(diff * diff))
    peak = 1.0 if not hdr else float(reference.max())
    psnr = math.inf if mse == 0.0 else (10.0 * math.log10(peak * peak / mse) if peak > 0 else -math.inf)
    metrics = {
        "flip_mean": float(flip_mean),
        "flip_max": float(flip_map.max()),
        "fraction": float((flip_map > flip_threshold).mean()),
        "rmse": math.sqrt(mse),
        "psnr": psnr,
        "max_abs": float(np.abs(diff).max()),
    }
    return Comparison(metrics, flip_map, "HDR" if hdr else "LDR", flip_threshold)


def compare_files(reference, test, flip_threshold: float = DEFAULT_FLIP_THRESHOLD) -> tuple[Comparison, np.ndarray,
                                                                                            np.ndarray]:
    """Compare two image files (both LDR or both HDR); returns the comparison and the two RGB images."""
    reference, test = Path(reference), Path(test)
    if is_hdr_path(reference) != is_hdr_path(test):
        raise LookdevError(f"cannot compare an HDR and an LDR image ('{reference.name}', '{test.name}'): "
                           "give two PNGs or two EXRs")
    ref_rgb, test_rgb = load_rgb(reference), load_rgb(test)
    return compare_arrays(ref_rgb, test_rgb, is_hdr_path(reference), flip_threshold), ref_rgb, test_rgb


# -- pictures -------------------------------------------------------------------------------------------------
def magma(flip_map: np.ndarray) -> np.ndarray:
    """The FLIP error map coloured with the 256-entry magma map FLIP itself applies, as 8-bit RGB."""
    from matplotlib import colormaps

    lut = np.round(colormaps["magma"].resampled(256)(np.arange(256))[:, :3] * 255).astype(np.uint8)
    index = np.clip(np.round(np.asarray(flip_map, np.float64) * 255.0), 0, 255).astype(np.intp)
    return lut[index]


def display_uint8(rgb: np.ndarray, hdr: bool, exposure_ev: float = 0.0, tonemap: str = "aces") -> np.ndarray:
    """An image for a report: LDR values as they are, HDR through one of the renderer's tone mappers and sRGB."""
    from .tonemap import display

    values = display(rgb, exposure_ev, tonemap) if hdr else np.clip(rgb, 0.0, 1.0)
    return np.round(np.asarray(values) * 255.0).astype(np.uint8)


def strip(reference_u8: np.ndarray, test_u8: np.ndarray, flip_map: np.ndarray) -> np.ndarray:
    """reference | test | FLIP error, side by side, with a 2-pixel grey gap."""
    h = reference_u8.shape[0]
    gap = np.full((h, 2, 3), 128, np.uint8)
    return np.ascontiguousarray(np.hstack([reference_u8, gap, test_u8, gap, magma(flip_map)]))
