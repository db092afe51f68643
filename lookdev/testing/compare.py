"""Image comparison for screenshot tests: NVIDIA FLIP (through the flip-evaluator package) plus RMSE, PSNR,
the largest absolute difference and the share of pixels over a FLIP threshold.

LDR images (PNG and other 8/16-bit formats) are compared as sRGB-encoded values in [0, 1] with LDR-FLIP; HDR
images (EXR, HDR) as linear radiance with HDR-FLIP, exactly as flip-evaluator defines the two (Andersson et al.
2020, "FLIP: A Difference Evaluator for Alternating Images"; Andersson et al. 2021, "Visualizing Errors in
Rendered High Dynamic Range Images"). The pixel metrics are computed on the same values FLIP sees (RGB; alpha
is dropped: files are read unassociated, so a colour under alpha 0 is compared as the colour it is). PSNR uses a
peak of 1 for LDR and the reference's largest value for HDR.

Every comparison runs in bands (lookdev/testing/flip_bands.py: the map equals the whole image's exactly), files are
streamed band by band, and the metrics are summed in float64 (flip_mean is the mean of the FLIP map, not
flip-evaluator's float32 sum). HDR-FLIP's exposure range is computed here from the whole reference; a black or
near-black reference, on which flip-evaluator would exit the process, is seen at the exposure of its luminance
floor (flip_bands.py docstring).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import LookdevError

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
    """An image file as float32 RGB (h, w, 3): grey is repeated, alpha dropped (read unassociated: the colour as
    stored, not multiplied by alpha); an unreadable file is an error."""
    with ImageRows(path) as rows:
        return as_rgb(rows.read(0, rows.height), str(path))


class ImageRows:
    """An image file read row band by row band, in order, each row decoded once (a PNG decoder restarts from the
    top for a row behind it): `read(a0, a1)` gives rows [a0, a1) as float32 RGB, alpha dropped unassociated."""

    def __init__(self, path):
        import OpenImageIO as oiio

        from ..errors import AssetError

        self.path = Path(path)
        if self.path.is_dir():
            raise AssetError(f"{self.path}: is a folder, not an image file")
        if not self.path.is_file():
            raise AssetError(f"{self.path}: no such file")
        config = oiio.ImageSpec()
        config.attribute("oiio:UnassociatedAlpha", 1)
        self._input = oiio.ImageInput.open(str(self.path), config)
        if self._input is None:
            raise AssetError(f"{self.path}: cannot open image: {oiio.geterror() or 'unknown format'}")
        spec = self._input.spec()
        self.width, self.height, self.channels = spec.width, spec.height, spec.nchannels
        if self.width < 1 or self.height < 1 or self.channels < 1:
            self.close()
            raise LookdevError(f"{self.path}: not an image ({self.width}x{self.height}, {self.channels} channels)")
        self._y0 = spec.y
        self._buffer = np.zeros((0, self.width, 3), np.float32)
        self._start = 0            # the image row of the buffer's first row

    def read(self, a0: int, a1: int) -> np.ndarray:
        end = self._start + len(self._buffer)
        if a0 < self._start:
            raise ValueError(f"rows are read in order: {a0} is behind {self._start}")
        keep = self._buffer[max(0, a0 - self._start):]
        parts = [keep]
        if a1 > end:
            parts.append(self._rows(max(end, a0), a1))
        self._buffer = np.concatenate(parts) if len(parts) > 1 else keep
        self._start = max(a0, self._start)
        return self._buffer[:a1 - a0]

    def _rows(self, r0: int, r1: int) -> np.ndarray:
        from ..errors import AssetError

        chend = min(self.channels, 3)
        pixels = self._input.read_scanlines(0, 0, self._y0 + r0, self._y0 + r1, 0, 0, chend, "float")
        if pixels is None:
            raise AssetError(f"{self.path}: cannot read pixels (truncated or corrupt file?): {self._input.geterror()}")
        pixels = np.asarray(pixels, np.float32).reshape(r1 - r0, self.width, chend)
        if chend < 3:
            pixels = np.repeat(pixels[..., :1], 3, axis=2)
        if not np.isfinite(pixels).all():
            raise LookdevError(f"{self.path}: has non-finite (NaN or Inf) pixels")
        return pixels

    def close(self) -> None:
        if self._input is not None:
            self._input.close()
            self._input = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def as_rgb(pixels: np.ndarray, what: str) -> np.ndarray:
    pixels = np.asarray(pixels, np.float32)
    if pixels.ndim == 2:
        pixels = pixels[..., None]
    if pixels.ndim != 3 or pixels.shape[2] < 1 or pixels.shape[0] < 1 or pixels.shape[1] < 1:
        raise LookdevError(f"{what}: not an image (shape {pixels.shape})")
    if pixels.shape[2] < 3:
        pixels = np.repeat(pixels[..., :1], 3, axis=2)
    rgb = np.ascontiguousarray(pixels[..., :3])
    if not np.isfinite(rgb).all():
        raise LookdevError(f"{what}: has non-finite (NaN or Inf) pixels")
    return rgb


class _Metrics:
    """The pixel and FLIP metrics summed band by band, in float64 (flip-evaluator's own mean is a float32 sum:
    -1.7% off at 2048x2048, +20% at 4096x4096)."""

    def __init__(self, hdr: bool, flip_threshold: float):
        self.hdr, self.flip_threshold = hdr, flip_threshold
        self.pixels = 0
        self.sq = self.flip_sum = 0.0
        self.max_abs = self.flip_max = self.peak = 0.0
        self.over = 0

    def add(self, reference: np.ndarray, test: np.ndarray, flip_map: np.ndarray) -> None:
        diff = test.astype(np.float64) - reference
        self.sq += float(np.vdot(diff, diff))
        self.max_abs = max(self.max_abs, float(np.abs(diff).max()))
        self.peak = max(self.peak, float(reference.max()))
        self.pixels += flip_map.size
        self.flip_sum += float(flip_map.sum(dtype=np.float64))
        self.flip_max = max(self.flip_max, float(flip_map.max()))
        self.over += int(np.count_nonzero(flip_map > self.flip_threshold))

    def result(self) -> dict[str, float]:
        mse = self.sq / (3 * self.pixels)
        peak = 1.0 if not self.hdr else self.peak
        psnr = math.inf if mse == 0.0 else (10.0 * math.log10(peak * peak / mse) if peak > 0 else -math.inf)
        return {"flip_mean": self.flip_sum / self.pixels, "flip_max": self.flip_max,
                "fraction": self.over / self.pixels, "rmse": math.sqrt(mse), "psnr": psnr, "max_abs": self.max_abs}


def _clamp(rgb: np.ndarray, hdr: bool) -> np.ndarray:
    return np.maximum(rgb, 0.0) if hdr else np.clip(rgb, 0.0, 1.0)


def _compare_bands(size: tuple[int, int], read_reference, read_test, hdr: bool, flip_threshold: float,
                   parameters: dict | None, rows: int | None = None) -> Comparison:
    """The comparison of two images given as band readers (a0, a1) -> rows, evaluated band by band
    (lookdev/testing/flip_bands.py): its memory is that of a band, the FLIP map's and, for HDR, the reference's
    luminance."""
    from .flip_bands import band_rows, bands, flip_band

    w, h = size
    metrics = _Metrics(hdr, flip_threshold)
    out = np.empty((h, w), np.float32)
    for y0, y1, a0, a1 in bands(h, rows or band_rows(w)):
        ref, test = _clamp(read_reference(a0, a1), hdr), _clamp(read_test(a0, a1), hdr)
        if np.array_equal(ref, test):     # FLIP of identical images (band and halo) is 0 everywhere: skip its cost
            out[y0:y1] = 0.0
        else:
            out[y0:y1] = flip_band(ref, test, hdr, parameters)[y0 - a0:y1 - a0]
        metrics.add(ref[y0 - a0:y1 - a0], test[y0 - a0:y1 - a0], out[y0:y1])
    return Comparison(metrics.result(), out, "HDR" if hdr else "LDR", flip_threshold)


def compare_arrays(reference: np.ndarray, test: np.ndarray, hdr: bool,
                   flip_threshold: float = DEFAULT_FLIP_THRESHOLD, rows: int | None = None) -> Comparison:
    """FLIP and pixel metrics of two RGB float images of one size (LDR: sRGB values in [0, 1]; HDR: linear), in
    bands of `rows` rows (default: lookdev/testing/flip_bands.py band_rows)."""
    from .flip_bands import hdr_parameters

    reference = as_rgb(reference, "reference")
    test = as_rgb(test, "test")
    if reference.shape != test.shape:
        raise LookdevError(f"the images differ in size: reference {reference.shape[1]}x{reference.shape[0]}, "
                           f"test {test.shape[1]}x{test.shape[0]}")
    parameters = hdr_parameters(_clamp(reference, True)) if hdr else None
    h, w = reference.shape[:2]
    return _compare_bands((w, h), lambda a0, a1: reference[a0:a1], lambda a0, a1: test[a0:a1], hdr,
                          flip_threshold, parameters, rows)


def compare_files(reference, test, flip_threshold: float = DEFAULT_FLIP_THRESHOLD,
                  rows: int | None = None) -> Comparison:
    """Compare two image files (both LDR or both HDR), streamed band by band: neither image is held whole
    (an HDR reference's luminance is, for HDR-FLIP's exposure range)."""
    from .flip_bands import exposure_range, luminance, upper_median

    reference, test = Path(reference), Path(test)
    if is_hdr_path(reference) != is_hdr_path(test):
        raise LookdevError(f"cannot compare an HDR and an LDR image ('{reference.name}', '{test.name}'): "
                           "give two PNGs or two EXRs")
    hdr = is_hdr_path(reference)
    with ImageRows(reference) as ref_rows, ImageRows(test) as test_rows:
        size = (ref_rows.width, ref_rows.height)
        if size != (test_rows.width, test_rows.height):
            raise LookdevError(f"the images differ in size: reference {size[0]}x{size[1]}, "
                               f"test {test_rows.width}x{test_rows.height}")
        from ..io.memory_budget import check_compare

        check_compare(*size)
        parameters = None
        if hdr:
            y = np.empty(size[::-1], np.float32)
            with ImageRows(reference) as first_pass:
                step = max(1, (1 << 20) // size[0])
                for r0 in range(0, size[1], step):
                    r1 = min(r0 + step, size[1])
                    y[r0:r1] = luminance(np.maximum(first_pass.read(r0, r1), 0.0))
            parameters = dict(zip(("startExposure", "stopExposure"), exposure_range(float(y.max()), upper_median(y))))
            del y
        return _compare_bands(size, ref_rows.read, test_rows.read, hdr, flip_threshold, parameters, rows)


# -- pictures -------------------------------------------------------------------------------------------------
def magma(flip_map: np.ndarray) -> np.ndarray:
    """The FLIP error map coloured with the 256-entry magma map FLIP itself applies, as 8-bit RGB."""
    from matplotlib import colormaps

    lut = np.round(colormaps["magma"].resampled(256)(np.arange(256))[:, :3] * 255).astype(np.uint8)
    index = np.clip(np.round(np.asarray(flip_map, np.float32) * np.float32(255.0)), 0, 255).astype(np.uint8)
    return lut[index]


def display_uint8(rgb: np.ndarray, hdr: bool, exposure_ev: float = 0.0, tonemap: str = "aces") -> np.ndarray:
    """An image for a report: LDR values as they are, HDR through one of the renderer's tone mappers and sRGB."""
    from ..shading.tonemap import display

    values = display(rgb, exposure_ev, tonemap) if hdr else np.clip(rgb, 0.0, 1.0)
    return np.round(np.asarray(values) * 255.0).astype(np.uint8)


def strip(reference_u8: np.ndarray, test_u8: np.ndarray, flip_map: np.ndarray) -> np.ndarray:
    """reference | test | FLIP error, side by side, with a 2-pixel grey gap."""
    h = reference_u8.shape[0]
    gap = np.full((h, 2, 3), 128, np.uint8)
    return np.ascontiguousarray(np.hstack([reference_u8, gap, test_u8, gap, magma(flip_map)]))


def strip_files(reference, test, flip_map: np.ndarray, hdr: bool, rows: int = 512) -> np.ndarray:
    """`strip` of two image files, read and displayed band by band (never a float copy of a whole image)."""
    h, w = flip_map.shape
    out = np.full((h, 3 * w + 4, 3), 128, np.uint8)
    with ImageRows(reference) as ref_rows, ImageRows(test) as test_rows:
        for y0 in range(0, h, rows):
            y1 = min(y0 + rows, h)
            out[y0:y1, :w] = display_uint8(_clamp(ref_rows.read(y0, y1), hdr), hdr)
            out[y0:y1, w + 2:2 * w + 2] = display_uint8(_clamp(test_rows.read(y0, y1), hdr), hdr)
            out[y0:y1, 2 * w + 4:] = magma(flip_map[y0:y1])
    return out
