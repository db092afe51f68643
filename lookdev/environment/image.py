"""Equirectangular HDR environments: loading through OpenImageIO, validation, bad-texel policy, synthetic kits.

Accepted files: anything OpenImageIO reads as an image with a 2:1 aspect ratio (within 1%) and at least 8x4
texels; the latlong convention is the one of docs/conventions.md (lookdev/environment/latlong.py).

* Float formats (.exr, .hdr, float TIFF, ...) are taken as linear Rec.709 radiance.
* Integer formats (8/16-bit .png, .jpg, ...) are display-referred: they are decoded from sRGB to linear with the
  IEC 61966-2-1 transfer function, so an LDR environment lights as what it shows.
* Channels: the first three are kept (alpha and extra channels are dropped); grey (1 channel, or grey + alpha)
  is replicated to RGB.

Bad-texel policy (one policy, every value counted per channel component in `Environment.fixed`):
NaN -> 0 ("nan"), -Inf -> 0 ("neg_inf"), +Inf -> the largest finite value of the image ("pos_inf"), finite
negatives -> 0 ("negative"; lossy DWAB compression produces them in real files), and values above HALF_MAX, the
largest half float (the renderer's RGBA16F chain holds no more), -> HALF_MAX ("over_half"; +Inf then lands there
too). Without the last clamp a texel of 3e38 overflowed the SH sums and the render was refused as non-finite.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import OpenImageIO as oiio

from . import latlong
from ..errors import AssetError
from .reduce import BAND_ROWS, WORKING_WIDTH, StreamReducer, reduced_size
from ..io.images import read_pixels

# ITU-R BT.709 luminance weights for linear Rec.709 RGB
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
MIN_WIDTH, MIN_HEIGHT = 8, 4
ASPECT_TOLERANCE = 0.01
HALF_MAX = 65504.0          # the largest finite IEEE 754 half float
_FLOAT_TYPES = (oiio.BASETYPE.HALF, oiio.BASETYPE.FLOAT, oiio.BASETYPE.DOUBLE)

# synthetic_axes: the colour of the texels nearest each axis direction (largest |component| picks the face)
AXIS_COLOURS = {
    "+x": (1.0, 0.0, 0.0),     # red
    "-x": (0.0, 0.25, 0.25),   # dim cyan
    "+y": (0.0, 1.0, 0.0),     # green
    "-y": (0.25, 0.0, 0.25),   # dim magenta
    "+z": (0.0, 0.0, 1.0),     # blue
    "-z": (0.25, 0.25, 0.0),   # dim yellow
}


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """Decode sRGB-encoded values in [0, 1] to linear."""
    # IEC 61966-2-1:1999 sRGB transfer function (inverse): c/12.92 below 0.04045, ((c+0.055)/1.055)^2.4 above
    c = np.asarray(c, dtype=np.float32)
    return np.where(c <= 0.04045, c / np.float32(12.92),
                    ((np.maximum(c, 0.04045) + np.float32(0.055)) / np.float32(1.055)) ** np.float32(2.4))


def sanitise(rgb: np.ndarray) -> tuple[np.ndarray, dict[str, int]]:
    """Apply the bad-texel policy of the module docstring; returns the clean float32 copy and the counts."""
    rgb = np.array(rgb, dtype=np.float32, order="C")
    nan = np.isnan(rgb)
    pos_inf = np.isposinf(rgb)
    neg_inf = np.isneginf(rgb)
    finite = ~(nan | pos_inf | neg_inf)
    negative = finite & (rgb < 0.0)
    over = finite & (rgb > HALF_MAX)
    fixed = {"nan": int(nan.sum()), "neg_inf": int(neg_inf.sum()), "pos_inf": int(pos_inf.sum()),
             "negative": int(negative.sum()), "over_half": int(over.sum())}
    if fixed["pos_inf"]:
        largest = float(rgb[finite].max()) if finite.any() else 0.0
        rgb[pos_inf] = min(max(largest, 0.0), HALF_MAX)
    rgb[nan | neg_inf | negative] = 0.0
    rgb[over] = HALF_MAX
    return rgb, fixed


@dataclass(eq=False)
class Environment:
    """A sanitised latlong environment: radiance float32 (h, w, 3), C-contiguous, finite and >= 0."""

    radiance: np.ndarray
    name: str
    path: Path | None = None
    fixed: dict[str, int] = field(default_factory=dict)
    max: float = 0.0    # largest texel luminance
    mean: float = 0.0   # solid-angle-weighted mean luminance over the sphere
    reduced_from: tuple[int, int] | None = None    # the file's (width, height) when reduced on load (envreduce)
    full_sh: np.ndarray | None = None   # then: SH (MAX_BANDS^2, 3) projected from the full-resolution file

    def sh_coefficients(self, bands: int) -> np.ndarray:
        """Radiance SH coefficients (bands^2, 3): of the full-resolution file when it was reduced on load."""
        from . import sh

        if self.full_sh is not None:
            return self.full_sh[:bands * bands].copy()
        return sh.project(self.radiance, bands)

    @property
    def height(self) -> int:
        return self.radiance.shape[0]

    @property
    def width(self) -> int:
        return self.radiance.shape[1]

    @classmethod
    def from_array(cls, rgb: np.ndarray, name: str, path: Path | None = None) -> "Environment":
        """Sanitise an (h, w, 3) latlong array and compute its statistics."""
        rgb = np.asarray(rgb)
        if rgb.ndim != 3 or rgb.shape[2] != 3:
            raise ValueError(f"an environment must have shape (h, w, 3), got {rgb.shape}")
        radiance, fixed = sanitise(rgb)
        h, w, _ = radiance.shape
        lum = radiance.astype(np.float64) @ LUMINANCE
        # mean radiance over the sphere: sum of texel values times exact solid angles / 4 pi (docs/conventions.md)
        mean = float((lum.sum(axis=1) @ latlong.texel_solid_angles(h, w)) / (4.0 * np.pi))
        return cls(radiance=radiance, name=name, path=path, fixed=fixed, max=float(lum.max()), mean=mean)

    @classmethod
    def constant(cls, value, h: int = 64, w: int = 128) -> "Environment":
        """A uniform environment of radiance `value` (a scalar or an RGB triple)."""
        rgb = np.broadcast_to(np.asarray(value, dtype=np.float32), (3,))
        if not np.all(np.isfinite(rgb)) or np.any(rgb < 0.0):
            raise ValueError(f"a constant environment needs finite non-negative radiance, got {value!r}")
        values = ", ".join(f"{c:g}" for c in rgb)
        return cls.from_array(np.broadcast_to(rgb, (h, w, 3)), name=f"constant({values})")

    @classmethod
    def synthetic_axes(cls, h: int = 64, w: int = 128) -> "Environment":
        """Axis-coloured environment: each texel takes the AXIS_COLOURS entry of its dominant axis direction."""
        d = latlong.texel_directions(h, w)
        axis = np.argmax(np.abs(d), axis=-1)
        sign = np.take_along_axis(d, axis[..., None], axis=-1)[..., 0] >= 0.0
        table = np.array([[AXIS_COLOURS[f"{s}{a}"] for s in "-+"] for a in "xyz"], dtype=np.float32)
        return cls.from_array(table[axis, sign.astype(int)], name="synthetic_axes")

    def reduction_note(self) -> str | None:
        """The one line saying that the environment was reduced on load, or None."""
        if self.reduced_from is None:
            return None
        w, h = self.reduced_from
        return (f"{self.path or self.name}: {w}x{h} reduced to {self.width}x{self.height} on load (area-weighted, "
                f"above the working width of {self.width} texels)")

    def summary(self) -> str:
        """One line: name, size, luminance statistics and the bad texels that were fixed."""
        bad = ", ".join(f"{n} {kind}" for kind, n in self.fixed.items() if n) or "none"
        return (f"{self.name}: {self.width}x{self.height}, max luminance {self.max:.4g}, "
                f"mean luminance {self.mean:.4g}, fixed texel values: {bad}")


synthetic_axes = Environment.synthetic_axes


def _check_environment_spec(path: Path):
    def check(spec: oiio.ImageSpec) -> None:
        w, h = spec.width, spec.height
        if w < MIN_WIDTH or h < MIN_HEIGHT:
            raise AssetError(f"{path}: {w}x{h} is too small for an environment "
                             f"(at least {MIN_WIDTH}x{MIN_HEIGHT})")
        if abs(w / (2.0 * h) - 1.0) > ASPECT_TOLERANCE:
            raise AssetError(f"{path}: not an equirectangular environment: {w}x{h} is not 2:1 "
                             f"(within {ASPECT_TOLERANCE:.0%})")
        if spec.depth > 1:
            raise AssetError(f"{path}: a volume image ({w}x{h}x{spec.depth}) is not an environment")
    return check


def load_environment(path, working_width: int = WORKING_WIDTH) -> Environment:
    """Load, validate and sanitise an equirectangular environment (see the module docstring for the policies).
    Wider than `working_width`, it is read in bands and reduced on the way (lookdev/environment/reduce.py)."""
    path = Path(path)
    spec = _header(path)
    _check_environment_spec(path)(spec)
    target = reduced_size(spec.width, spec.height, working_width)
    if target is not None:
        return _load_reduced(path, spec, target)
    pixels, spec = read_pixels(path, _check_environment_spec(path))
    return Environment.from_array(_to_linear_rgb(pixels, spec), name=path.stem, path=path)


def _to_linear_rgb(pixels: np.ndarray, spec: oiio.ImageSpec) -> np.ndarray:
    """The first three channels (grey replicated), decoded from sRGB for integer formats."""
    if spec.format.basetype not in _FLOAT_TYPES:
        pixels = srgb_to_linear(pixels)
    channels = pixels.shape[2]
    return pixels[..., :3] if channels >= 3 else np.repeat(pixels[..., :1], 3, axis=2)


def _header(path: Path) -> oiio.ImageSpec:
    from ..io.paths import check_input_file

    path = check_input_file(path, "an environment image")
    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise AssetError(f"{path}: cannot open image: {oiio.geterror() or 'unknown format'}")
    try:
        return oiio.ImageSpec(inp.spec())
    finally:
        inp.close()


def _load_reduced(path: Path, spec: oiio.ImageSpec, target: tuple[int, int]) -> Environment:
    """Stream the file in bands of scanlines through the area-weighted reduction (lookdev/environment/reduce.py)."""
    out_w, out_h = target
    from . import sh

    reducer = StreamReducer(spec.height, spec.width, out_h, out_w)
    full_sh = np.zeros((sh.MAX_BANDS ** 2, 3))
    fixed = {key: 0 for key in ("nan", "neg_inf", "pos_inf", "negative", "over_half")}
    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise AssetError(f"{path}: cannot open image: {oiio.geterror()}")
    try:
        for y in range(spec.y, spec.y + spec.height, BAND_ROWS):
            end = min(y + BAND_ROWS, spec.y + spec.height)
            channels = min(spec.nchannels, 3)         # alpha and extra channels are not read
            band = inp.read_scanlines(0, 0, y, end, 0, 0, channels, "float")
            if band is None:
                raise AssetError(f"{path}: cannot read pixels (truncated or corrupt file?): "
                                 f"{inp.geterror() or oiio.geterror()}")
            band = np.asarray(band, np.float32).reshape(end - y, spec.width, channels)
            rgb = _to_linear_rgb(band, spec)
            low, high = rgb.min(), rgb.max()           # NaN makes both NaN: the comparisons fail
            if low >= 0.0 and high <= HALF_MAX:
                clean, counts = rgb, {}
            else:
                clean, counts = sanitise(rgb)
                if counts["pos_inf"]:
                    clean[np.isposinf(rgb)] = HALF_MAX     # the image's largest value is not known yet
            for key, n in counts.items():
                fixed[key] = fixed.get(key, 0) + n
            reducer.add(clean)
            full_sh += sh.project_rows(clean, y - spec.y, spec.height, sh.MAX_BANDS)
    finally:
        inp.close()
    env = Environment.from_array(reducer.result(), name=path.stem, path=path)
    env.fixed = fixed
    env.reduced_from = (spec.width, spec.height)
    env.full_sh = full_sh
    return env
