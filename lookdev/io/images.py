"""Image files through OpenImageIO: atomic EXR/PNG writers with string metadata, and a plain float reader.

A writer renders into a temporary file in the destination's directory and then `os.replace`s it onto the
destination, so a reader never sees a half-written image and a failed write leaves any existing file untouched
and no temporary file behind. Every failure is an AssetError naming the file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np
import OpenImageIO as oiio

from .atomic import atomic_target
from ..errors import AssetError


def _check_pixels(path: Path, pixels, dtype, kind: str) -> np.ndarray:
    pixels = np.asarray(pixels)
    if pixels.ndim != 3 or pixels.shape[2] not in (1, 3, 4) or pixels.shape[0] < 1 or pixels.shape[1] < 1:
        raise AssetError(f"{path}: cannot write {kind}: pixels must have shape (h, w, 1|3|4), got {pixels.shape}")
    if pixels.dtype != dtype:
        raise AssetError(f"{path}: cannot write {kind}: pixels must be {np.dtype(dtype).name}, got {pixels.dtype}")
    return np.ascontiguousarray(pixels)


def _write_atomic(path, pixels: np.ndarray, metadata: dict | None, oiio_format: str, suffix: str) -> Path:
    path = Path(path)
    if path.suffix.lower() != suffix:
        raise AssetError(f"{path}: expected a {suffix} file name")
    if not path.parent.is_dir():
        raise AssetError(f"{path}: cannot write: directory {path.parent} does not exist")
    h, w, channels = pixels.shape
    spec = oiio.ImageSpec(w, h, channels, oiio_format)
    spec.attribute("oiio:UnassociatedAlpha", 1)     # pixels are written as given (a PNG's alpha is not divided out)
    for key, value in (metadata or {}).items():
        spec.attribute(str(key), str(value))
    with atomic_target(path, suffix) as tmp_path:
        tmp = str(tmp_path)
        out = oiio.ImageOutput.create(tmp)
        if out is None:
            raise AssetError(f"{path}: cannot write: {oiio.geterror()}")
        ok = out.open(tmp, spec) and out.write_image(pixels)
        error = out.geterror()
        ok = out.close() and ok
        if not ok:
            raise AssetError(f"{path}: cannot write: {error or out.geterror() or 'OpenImageIO write failed'}")
    return path


def write_exr_atomic(path, rgb_float32: np.ndarray, metadata: dict | None = None) -> Path:
    """Write linear float32 pixels (h, w, 1|3|4) to an .exr; metadata values are stored as string attributes."""
    pixels = _check_pixels(Path(path), rgb_float32, np.float32, "EXR")
    return _write_atomic(path, pixels, metadata, "float", ".exr")


def write_png_atomic(path, rgb_uint8: np.ndarray, metadata: dict | None = None) -> Path:
    """Write 8-bit (already encoded) pixels (h, w, 1|3|4) to a .png; metadata becomes PNG text chunks."""
    pixels = _check_pixels(Path(path), rgb_uint8, np.uint8, "PNG")
    return _write_atomic(path, pixels, metadata, "uint8", ".png")


_UNASSOCIATED = oiio.ImageSpec()
_UNASSOCIATED.attribute("oiio:UnassociatedAlpha", 1)


def read_pixels(path, check_spec: Callable[[oiio.ImageSpec], None] | None = None) -> tuple[np.ndarray, oiio.ImageSpec]:
    """Open and fully read an image: float32 pixels (h, w, channels) as stored and its ImageSpec.

    `check_spec(spec)` runs after the header is read and before the pixels are, so a caller can reject a file by
    its size or layout cheaply. A missing, unknown, truncated or corrupt file raises AssetError naming it.
    Pixels are read unassociated (`oiio:UnassociatedAlpha`): a PNG or TIFF with alpha keeps its colour channels
    as stored, never multiplied by alpha (EXR, which stores associated colour, is read as stored too).
    """
    from .paths import check_input_file

    path = check_input_file(path, "an image file")
    inp = oiio.ImageInput.open(str(path), _UNASSOCIATED)
    if inp is None:
        raise AssetError(f"{path}: cannot open image: {oiio.geterror() or 'unknown format'}")
    try:
        spec = inp.spec()
        if check_spec is not None:
            check_spec(spec)
        pixels = inp.read_image(format="float")
        if pixels is None:
            raise AssetError(f"{path}: cannot read pixels (truncated or corrupt file?): "
                             f"{inp.geterror() or oiio.geterror()}")
    finally:
        inp.close()
    pixels = np.asarray(pixels, dtype=np.float32).reshape(spec.height, spec.width, spec.nchannels)
    return np.ascontiguousarray(pixels), spec


def read_image(path) -> tuple[np.ndarray, dict[str, str]]:
    """Read any image OpenImageIO knows: float32 pixels (h, w, channels) as stored (integer formats scaled to
    [0, 1], no colour conversion) and the file's string attributes as a dict."""
    pixels, spec = read_pixels(path)
    return pixels, {a.name: a.value for a in spec.extra_attribs if str(a.type) == "string"}
