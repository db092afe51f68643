"""Texture maps through OpenImageIO: reading, validation, colour decoding, the GPU upload and a numpy sampler.

A map file is read by `load_texture(path, kind, what)`; `kind` says how its texels are interpreted:

* "color":  3 or 4 channels (alpha dropped) or 1 (grey, replicated to RGB). Integer files (8/16-bit PNG, JPEG,
            TIFF, ...) are display-referred and decoded from sRGB to linear (IEC 61966-2-1); float files (EXR,
            HDR, float TIFF) are taken as linear.
* "scalar": linear whatever the file type (a gloss or roughness map holds data, not colour). One channel, or one
            chosen channel of a multi-channel file (`channel`, 0-3; glTF packs roughness in G and metallic in B).
* "normal": 3 or 4 channels, linear; the tangent-space vector is 2 t - 1 (decoded in the shader). A file with any
            negative texel is a signed encoding (the vector itself, a -1..1 float EXR) and is read as one; a texel
            whose vector is shorter than NORMAL_MIN_LENGTH (no direction: a 0.5 grey, a zero float) is the
            unperturbed normal (0, 0, 1). Each correction is a note (`Texture.notes`).

Alpha is dropped, never multiplied in: files are read unassociated (`oiio:UnassociatedAlpha`, lookdev.io.images),
so an RGBA texel keeps its colour whatever its alpha.

Every problem is an AssetError that names what the map is for (`what`, for example "map for 'shininess'") and
the file: a missing or unreadable file, a 0x0 or volume image, a channel count that does not fit the kind, and a
non-finite texel (a map is data; no texel is silently replaced).

On the GPU (`upload`) the texels go bottom row first (texture coordinate v = 0 is the bottom of the image, the
OpenGL and OBJ convention, which trimesh also gives glTF UVs), with a full mip chain built by glGenerateMipmap
on the *linear* texels (so filtering never averages sRGB-encoded values), trilinear filtering, anisotropic
filtering up to 16x where the driver offers it (1x on a software rasteriser: `default_anisotropy`), and repeat
wrapping (UVs outside [0, 1] tile). A map wider or taller than the driver's GL_MAX_TEXTURE_SIZE is reduced to it by
an area average (`reduce_to_limit`) with a note, never uploaded black.

`sample_bilinear` is the numpy twin of one texture() lookup at mip level 0, for tests at 1:1 texel-to-pixel
scale where the GPU reads level 0 exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import OpenImageIO as oiio

from ..environment.image import srgb_to_linear
from ..errors import AssetError
from ..io.images import read_pixels

KINDS = ("color", "scalar", "normal")
MAX_ANISOTROPY = 16.0
_FLOAT_TYPES = (oiio.BASETYPE.HALF, oiio.BASETYPE.FLOAT, oiio.BASETYPE.DOUBLE)
# the GPU texel type of each kind: half floats for colours and normals (relative precision 4.9e-4), float32 for
# scalar data, which a log remap amplifies (shininess 1-10^4: 9.2 x the map's relative error)
_GPU_DTYPE = {"color": "f2", "scalar": "f4", "normal": "f2"}
NORMAL_MIN_LENGTH = 0.05     # a decoded normal-map vector shorter than this has no direction


@dataclass(eq=False)
class Texture:
    """Decoded linear texels, top row first: (h, w, 3) for colour and normal maps, (h, w, 1) for scalar maps."""

    texels: np.ndarray
    kind: str
    path: Path
    srgb_decoded: bool
    notes: list[str] = field(default_factory=list)   # what was corrected on reading or upload (module docstring)
    reduced_from: tuple[int, int] | None = None     # the file's size, where it was reduced on load (mapreduce.py)

    @property
    def size(self) -> tuple[int, int]:
        return self.texels.shape[1], self.texels.shape[0]

    def summary(self) -> str:
        w, h = self.size
        decode = "sRGB decoded" if self.srgb_decoded else "linear"
        reduced = "" if self.reduced_from is None else \
            f", reduced on load from {self.reduced_from[0]}x{self.reduced_from[1]} (area average, lookdev/maps/reduce.py)"
        return f"{self.path.name}: {w}x{h} {self.kind} map, {decode}{reduced}"


def _check_spec(path: Path, what: str):
    def check(spec: oiio.ImageSpec) -> None:
        if spec.width < 1 or spec.height < 1:
            raise AssetError(f"{what}: {path}: the image is {spec.width}x{spec.height} (empty)")
        if spec.depth > 1:
            raise AssetError(f"{what}: {path}: a volume image ({spec.width}x{spec.height}x{spec.depth}) "
                             "is not a texture map")
    return check


def _channels(pixels: np.ndarray, kind: str, channel: int | None, path: Path, what: str) -> np.ndarray:
    n = pixels.shape[2]
    if kind == "scalar":
        if channel is not None:
            if not 0 <= channel < n:
                raise AssetError(f"{what}: {path}: channel {channel} asked for, the file has {n} channel(s)")
            return pixels[..., channel:channel + 1]
        if n == 1 or (n == 2):          # grey, or grey + alpha
            return pixels[..., :1]
        raise AssetError(f"{what}: {path}: a scalar map needs one channel, the file has {n}; "
                         "pick one with channel = 0-3 (glTF: roughness is 1, metallic 2)")
    if channel is not None:
        raise AssetError(f"{what}: {path}: 'channel' applies to scalar maps only")
    if n in (3, 4):
        return pixels[..., :3]
    if kind == "color" and n in (1, 2):
        return np.repeat(pixels[..., :1], 3, axis=2)
    need = "3 or 4" if kind == "normal" else "1, 3 or 4"
    raise AssetError(f"{what}: {path}: a {kind} map needs {need} channels, the file has {n}")


def load_texture(path, kind: str, what: str = "map", channel: int | None = None) -> Texture:
    """Read and validate a map file (module docstring); `what` names its use in every error message."""
    if kind not in KINDS:
        raise ValueError(f"unknown texture kind {kind!r}")
    path = Path(path)
    reduced = _load_reduced(path, kind, what, channel)
    if reduced is not None:
        return reduced
    try:
        pixels, spec = read_pixels(path, _check_spec(path, what))
    except AssetError as exc:
        text = str(exc)
        raise AssetError(text if text.startswith(what) else f"{what}: {text}") from None
    pixels = _channels(pixels, kind, channel, path, what)
    bad = ~np.isfinite(pixels)
    if bad.any():
        raise AssetError(f"{what}: {path}: {int(bad.any(axis=2).sum())} texels are NaN or Inf")
    decode = kind == "color" and spec.format.basetype not in _FLOAT_TYPES
    if decode:
        pixels = srgb_to_linear(pixels)
    notes: list[str] = []
    if kind == "normal":
        pixels = normal_encoding(pixels, f"{what}: {path}", notes)
    return Texture(np.ascontiguousarray(pixels, np.float32), kind, path, decode, notes)


def normal_encoding(texels: np.ndarray, where: str, notes: list[str]) -> np.ndarray:
    """Normal-map texels in the 0-1 encoding the shader decodes (n = 2 t - 1): a signed file (any negative
    texel) is re-encoded as t = (n + 1) / 2, and a texel without direction becomes (0, 0, 1); each is a note."""
    signed = bool((texels < 0.0).any())
    n = texels.astype(np.float64) if signed else 2.0 * texels.astype(np.float64) - 1.0
    if signed:
        notes.append(f"{where}: negative texels: read as a signed normal map (-1..1), not the 0-1 encoding")
    short = np.sqrt((n * n).sum(axis=2)) < NORMAL_MIN_LENGTH
    if short.any():
        notes.append(f"{where}: {int(short.sum())} texels encode no direction (length < {NORMAL_MIN_LENGTH:g}): "
                     "the unperturbed normal (0, 0, 1) is used there")
        n[short] = (0.0, 0.0, 1.0)
    if not (signed or short.any()):
        return texels
    return ((n + 1.0) / 2.0).astype(np.float32)


def reduce_to_limit(texels: np.ndarray, limit: int) -> tuple[np.ndarray, int]:
    """Texels reduced by the smallest integer factor k that fits `limit` in both sizes, each output texel the
    mean of a k x k block (an edge block of a size not divisible by k averages the texels it holds)."""
    h, w, _ = texels.shape
    k = max(1, math.ceil(max(w, h) / limit))
    if k == 1:
        return texels, 1
    col_starts = np.arange(0, w, k)
    widths = np.diff(np.append(col_starts, w)).astype(np.float64)
    step = k * max(1, 4096 // k)                            # whole blocks of rows at a time: bounded temporaries
    bands = []
    for start in range(0, h, step):
        block = texels[start:start + step].astype(np.float64)
        row_starts = np.arange(0, len(block), k)
        heights = np.diff(np.append(row_starts, len(block))).astype(np.float64)
        sums = np.add.reduceat(np.add.reduceat(block, col_starts, axis=1), row_starts, axis=0)
        bands.append(sums / (heights[:, None, None] * widths[None, :, None]))
    return np.concatenate(bands).astype(np.float32), k


def _load_reduced(path: Path, kind: str, what: str, channel: int | None) -> Texture | None:
    """A map longer than the working size read in bands and reduced (lookdev/maps/reduce.py); None when it fits
    (or cannot be opened: the whole-file read then says why)."""
    from .reduce import reduce_rows, reduced_map_size

    if not path.is_file():
        return None
    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)      # alpha is dropped, never multiplied in
    inp = oiio.ImageInput.open(str(path), config)
    if inp is None:
        return None
    try:
        spec = inp.spec()
        _check_spec(path, what)(spec)
        size = reduced_map_size(spec.width, spec.height)
        if size is None:
            return None
        decode = kind == "color" and spec.format.basetype not in _FLOAT_TYPES
        bad = 0

        def rows(y0: int, y1: int) -> np.ndarray:
            nonlocal bad
            data = inp.read_scanlines(0, 0, spec.y + y0, spec.y + y1, 0, 0, spec.nchannels, "float")
            if data is None:
                raise AssetError(f"{what}: {path}: cannot read pixels (truncated or corrupt file?): {inp.geterror()}")
            band = _channels(np.asarray(data, np.float32).reshape(y1 - y0, spec.width, spec.nchannels), kind,
                             channel, path, what)
            finite = np.isfinite(band).all(axis=2)
            if not finite.all():
                bad += int((~finite).sum())
                band = np.where(finite[..., None], band, 0.0)
            return srgb_to_linear(band) if decode else band

        out_w, out_h = size
        texels = reduce_rows(rows, spec.width, spec.height, out_w, out_h, 1 if kind == "scalar" else 3)
        if bad:
            raise AssetError(f"{what}: {path}: {bad} texels are NaN or Inf")
    finally:
        inp.close()
    notes: list[str] = []
    if kind == "normal":
        texels = normal_encoding(texels, f"{what}: {path}", notes)
    return Texture(np.ascontiguousarray(texels, np.float32), kind, path, decode, notes,
                   reduced_from=(spec.width, spec.height))


def sample_bilinear(texels: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Numpy twin of texture() at mip level 0 with LINEAR filtering and REPEAT wrapping.

    texels: (h, w, c) top row first (as `Texture.texels`); uv: (..., 2) with v = 0 at the bottom row.
    Texel centres sit at ((i + 0.5) / w, (j + 0.5) / h) (OpenGL 4.5 core profile, section 8.14.2)."""
    h, w, _ = texels.shape
    gl_rows = texels[::-1]
    uv = np.asarray(uv, dtype=np.float64)
    x = uv[..., 0] * w - 0.5
    y = uv[..., 1] * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    i0, j0 = x0.astype(np.int64) % w, y0.astype(np.int64) % h
    i1, j1 = (i0 + 1) % w, (j0 + 1) % h
    t = gl_rows.astype(np.float64)
    top = t[j0, i0] * (1 - fx) + t[j0, i1] * fx
    bottom = t[j1, i0] * (1 - fx) + t[j1, i1] * fx
    return top * (1 - fy) + bottom * fy
