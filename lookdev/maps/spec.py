"""Texture maps as sources of declared parameters: `--map NAME=FILE`, a `[maps]` table, the viewer's picker.

A map does not declare anything new: it is another source for a `float` or `color` parameter that
`lookdev.registry.parameters` already declares (the material and coat groups; lights, environment and view are not
surface properties). The parameter keeps its name, range and doc; its value at a pixel becomes

    t      = texture(t_map_NAME, uv)                     linear texel (colour maps: sRGB decoded, lookdev.maps.textures)
    v      = scale * t + bias                            affine remap, per channel
    v      = exp(scale * t + bias)   if log              log remap: range = [lo, hi] sets scale = ln(hi/lo), bias = ln lo
    value  = clamp(gain * v, param.lo, param.hi)

    v      = 2 / clamp(scale t + bias, R_MIN, 1)^4 - 2   if roughness (shininess only: glTF roughness r, GGX
                                                         alpha = r^2, Blinn-Phong s = 2/alpha^2 - 2)

so a 0-1 gloss map drives shininess 1-10^4 on a log scale with `range = [1, 1e4], log = true`, and a linear
`range = [lo, hi]` is scale = hi - lo, bias = lo. `gain` is the value slider that still scales the map (1 by
default). The remap (scale, bias, log, gain) is a uniform: editing it never recompiles. Which parameters are
mapped is structural (`ShaderConfig.maps`): a configuration without maps compiles without texture sampling and
each mapped parameter adds exactly its own lookup (`lookdev report`, leave-out rows). A remap that takes the
map's texels outside the parameter's declared range is an error naming the parameter, the file and the range;
the clamp only guards the values filtering produces between texels.

Scene and preset files:

    [maps]
    base_color = "albedo.png"                                  # a file, relative to the TOML file
    shininess = { file = "gloss.exr", range = [1.0, 1e4], log = true }
    f0 = { file = "spec.png", scale = 0.08, bias = 0.0, channel = 0 }

on the command line `--map base_color=albedo.png` or `--map "shininess=gloss.exr;range=1,1e4;log=true"`.

`normal` is the tangent-space normal map (`normal = "n.png"`, `normal = { file = "n.png", directx = true }`):
not a parameter but the shading normal, OpenGL +Y green by default; its strength is the parameter
`normal_strength` (shaders/render/normal_map.glsl).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import LookdevError
from ..registry.parameters import BY_NAME as PARAMS

MAPPABLE_GROUPS = ("material", "coat")
NORMAL = "normal"        # the tangent-space normal map: not a parameter, the shading normal (normal_map.glsl)
_OPTION_KEYS = ("file", "scale", "bias", "range", "log", "gain", "channel", "directx", "roughness")
_REMAP_KEYS = ("scale", "bias", "range", "log", "gain", "channel", "roughness")
ROUGHNESS_PARAMS = ("shininess", "coat_shininess")
# the roughness curve: perceptual roughness r (glTF), GGX alpha = r^2, Blinn-Phong s = 2 / alpha^2 - 2 (Walter et
# al. 2007, section 5.2 "Beckmann ... Phong" equivalence as used by Karis 2013); r is kept in [R_MIN, 1] so that
# s stays in the declared shininess range [0, 1e5]
R_MIN = (2.0 / (1.0e5 + 2.0)) ** 0.25


@dataclass(frozen=True)
class MapSpec:
    """One map: which parameter it drives, the file and the remap (module docstring)."""

    param: str
    path: Path
    scale: float = 1.0
    bias: float = 0.0
    log: bool = False
    gain: float = 1.0
    channel: int | None = None
    directx: bool = False        # normal maps: green is -Y (DirectX) instead of +Y (OpenGL)
    roughness: bool = False      # the map holds glTF / GGX perceptual roughness: converted to shininess

    @property
    def what(self) -> str:
        return f"map for '{self.param}'"

    @property
    def kind(self) -> str:
        if self.param == NORMAL:
            return "normal"
        return "color" if PARAMS[self.param].kind == "color" else "scalar"

    def remap_uniform(self) -> tuple[float, float, float, float]:
        if self.param == NORMAL:
            return (-1.0 if self.directx else 1.0, 0.0, 0.0, 0.0)
        curve = 2.0 if self.roughness else 1.0 if self.log else 0.0
        return (float(self.scale), float(self.bias), curve, float(self.gain))

    def with_gain(self, gain: float) -> "MapSpec":
        return replace(self, gain=_finite(gain, f"{self.what}: gain"))

    def settings(self, base_dir: Path | None = None) -> dict[str, Any]:
        """The `[maps]` table entry (scale/bias form) that reads back to this spec; the file relative to
        `base_dir` when given (presets store paths relative to the preset file)."""
        path = Path(self.path).resolve()
        if base_dir is not None:
            path = Path(os.path.relpath(path, Path(base_dir).resolve()))
        out: dict[str, Any] = {"file": path.as_posix(), "scale": self.scale, "bias": self.bias}
        if self.log:
            out["log"] = True
        if self.roughness:
            out["roughness"] = True
        if self.gain != 1.0:
            out["gain"] = self.gain
        if self.channel is not None:
            out["channel"] = self.channel
        if self.param == NORMAL:
            out = {"file": out["file"], "directx": self.directx}
        return out


def check_mappable(name: str) -> None:
    """A map may drive a declared float or colour parameter of the material or coat groups, or the normal."""
    if name == NORMAL:
        return
    param = PARAMS.get(name)
    if param is None:
        known = ", ".join(sorted(mappable_names()))
        raise LookdevError(f"map for '{name}': no such parameter; maps drive {known}")
    if param.kind not in ("float", "color") or param.group not in MAPPABLE_GROUPS:
        raise LookdevError(f"map for '{name}': a {param.group} parameter is not a surface property; "
                           f"maps drive {', '.join(sorted(mappable_names()))}")


def mappable_names() -> list[str]:
    return [p.name for p in PARAMS.values() if p.kind in ("float", "color") and p.group in MAPPABLE_GROUPS] + [NORMAL]


def _finite(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise LookdevError(f"{where} must be a finite number, got {value!r}")
    return float(value)


def maps_from_table(table: Any, base_dir: Path) -> dict[str, MapSpec]:
    """The `[maps]` table of a scene or preset: parameter name -> MapSpec (paths relative to `base_dir`)."""
    if not isinstance(table, dict):
        raise LookdevError("[maps] must be a table of NAME = FILE or NAME = { file = FILE, ... }")
    return {name: map_from_table(name, entry, base_dir) for name, entry in table.items()}


def map_from_table(name: str, entry: Any, base_dir: Path) -> MapSpec:
    """A MapSpec from a `[maps]` entry: a file name, or a table with `file` and remap options."""
    check_mappable(name)
    what = f"map for '{name}'"
    if isinstance(entry, str):
        entry = {"file": entry}
    if not isinstance(entry, dict):
        raise LookdevError(f"{what} must be a file name or a table with 'file'")
    unknown = set(entry) - set(_OPTION_KEYS)
    if unknown:
        raise LookdevError(f"{what}: unknown key(s) {', '.join(sorted(unknown))}; allowed: {', '.join(_OPTION_KEYS)}")
    file = entry.get("file")
    if not isinstance(file, str) or not file:
        raise LookdevError(f"{what}: 'file' must be a non-empty string")
    from ..io.paths import check_path_text, expand_user

    path = expand_user(check_path_text(file, what))
    if not path.is_absolute():
        path = base_dir / path
    log, directx, rough = (entry.get(k, False) for k in ("log", "directx", "roughness"))
    if not all(isinstance(v, bool) for v in (log, directx, rough)):
        raise LookdevError(f"{what}: 'log', 'directx' and 'roughness' must be true or false")
    if rough and (name not in ROUGHNESS_PARAMS or log):
        raise LookdevError(f"{what}: 'roughness' converts to a shininess ({', '.join(ROUGHNESS_PARAMS)}) and "
                           "excludes 'log'")
    if name == NORMAL:
        extra = sorted(set(entry) & set(_REMAP_KEYS))
        if extra:
            raise LookdevError(f"{what}: {', '.join(extra)} do not apply to a normal map (its strength is the "
                               "parameter normal_strength)")
        return MapSpec(name, path, directx=directx)
    if directx:
        raise LookdevError(f"{what}: 'directx' applies to the normal map only")
    if "range" in entry and ("scale" in entry or "bias" in entry):
        raise LookdevError(f"{what}: give either 'range' or 'scale'/'bias', not both")
    if "range" in entry:
        scale, bias = _range_remap(entry["range"], log, what)
    else:
        scale = _finite(entry.get("scale", 1.0), f"{what}: scale")
        bias = _finite(entry.get("bias", 0.0), f"{what}: bias")
    channel = entry.get("channel")
    if channel is not None and (isinstance(channel, bool) or not isinstance(channel, int) or not 0 <= channel <= 3):
        raise LookdevError(f"{what}: 'channel' must be an integer 0-3, got {channel!r}")
    return MapSpec(name, path, scale, bias, log, _finite(entry.get("gain", 1.0), f"{what}: gain"), channel,
                   roughness=rough)


def _range_remap(value: Any, log: bool, what: str) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise LookdevError(f"{what}: 'range' must be two numbers [lo, hi]")
    lo, hi = (_finite(v, f"{what}: range") for v in value)
    if not log:
        return hi - lo, lo
    if lo <= 0.0 or hi <= 0.0:
        raise LookdevError(f"{what}: a log range needs lo > 0 and hi > 0, got [{lo:g}, {hi:g}]")
    return math.log(hi / lo), math.log(lo)


def parse_map_arg(text: str, base_dir: Path) -> MapSpec:
    """`NAME=FILE` or `NAME=FILE;range=LO,HI;log=true;scale=S;bias=B;gain=G;channel=C` (--map)."""
    name, eq, rest = text.partition("=")
    name = name.strip()
    if not eq or not name or not rest.strip():
        raise LookdevError(f"--map expects NAME=FILE[;option=value...], got '{text}'")
    file, *options = rest.split(";")
    entry: dict[str, Any] = {"file": file.strip()}
    for option in options:
        key, eq, value = option.partition("=")
        key, value = key.strip(), value.strip()
        if not eq or key not in _OPTION_KEYS[1:]:
            raise LookdevError(f"--map {name}: option '{option}' must be KEY=VALUE with KEY one of "
                               f"{', '.join(_OPTION_KEYS[1:])}")
        entry[key] = _option_value(key, value, name)
    return map_from_table(name, entry, base_dir)


def _option_value(key: str, value: str, name: str) -> Any:
    try:
        if key in ("log", "directx", "roughness"):
            if value.lower() not in ("true", "false", "1", "0", "yes", "no", "on", "off"):
                raise ValueError
            return value.lower() in ("true", "1", "yes", "on")
        if key == "channel":
            return int(value)
        if key == "range":
            return [float(v) for v in value.split(",")]
        return float(value)
    except ValueError:
        raise LookdevError(f"--map {name}: cannot read {key}='{value}'") from None


def shininess_from_roughness(r) -> np.ndarray:
    """Blinn-Phong s of glTF perceptual roughness r: alpha = r^2, s = 2 / alpha^2 - 2, r in [R_MIN, 1]."""
    r = np.clip(np.asarray(r, np.float64), R_MIN, 1.0)
    return 2.0 / r ** 4 - 2.0


def _curve(spec: MapSpec, texels) -> np.ndarray:
    v = spec.scale * np.asarray(texels, np.float64) + spec.bias
    with np.errstate(over="ignore"):
        if spec.roughness:
            return spec.gain * shininess_from_roughness(v)
        return spec.gain * (np.exp(v) if spec.log else v)


def remap(spec: MapSpec, texels: np.ndarray) -> np.ndarray:
    """Numpy twin of map_remap in shaders/render/maps.glsl: the parameter value of linear texels (module docstring)."""
    param = PARAMS[spec.param]
    return np.clip(_curve(spec, texels), param.lo, param.hi)


def check_range(spec: MapSpec, texels: np.ndarray) -> None:
    """The remapped texels must lie in the parameter's declared range (the error names file and range)."""
    param = PARAMS[spec.param]
    v = _curve(spec, texels)
    lo, hi = float(v.min()), float(v.max())
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo < param.lo or hi > param.hi:
        raise LookdevError(f"{spec.what}: {spec.path}: the remapped values span [{lo:g}, {hi:g}], outside the "
                           f"range {param.range_text()} of '{spec.param}' ({param.doc}); adjust scale, bias, "
                           "range or gain")


# -- GLSL ---------------------------------------------------------------------------------------------------
def glsl_declarations(names: tuple[str, ...]) -> list[str]:
    """Prelude lines of the mapped parameters: a sampler, a remap uniform and the per-pixel value each, the
    fetch statement maps_fetch() runs, and the macro that makes the material read the mapped value instead of
    the uniform (the material code is unchanged: `u_NAME` is the value at this pixel)."""
    names = tuple(n for n in names if n != NORMAL)
    lines = [f"#define MAP_COUNT {len(names)}", f"#define MAP_R_MIN {R_MIN!r}"]
    fetch = []
    for name in names:
        p = PARAMS[name]
        fn = "map_color" if p.kind == "color" else "map_scalar"
        lines += [f"uniform sampler2D t_map_{name};",
                  f"uniform sampler2D t_map_{name}_mag;   // the same texture, bilinear at level 0",
                  f"uniform vec4 u_map_{name};   // remap: scale, bias, log (0/1), gain",
                  f"{p.glsl_type} map_{name};",
                  f"#define u_{name} map_{name}"]
        fetch.append(f"map_{name} = {fn}(t_map_{name}, t_map_{name}_mag, u_map_{name}, uv, dx, dy, {float(p.lo)!r}, {float(p.hi)!r});")
    lines.append("#define MAP_FETCH_ALL " + " ".join(fetch))
    # debug_view=mapped_value shows the first mapped parameter's value at each pixel (lookdev/registry/config.py)
    lines.append(f"#define MAP_DEBUG_VALUE vec3(map_{names[0]})" if names else "#define MAP_DEBUG_VALUE vec3(0.0)")
    return lines
