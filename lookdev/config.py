"""Shader configurations: the structural choices that select a compiled program.

A `ShaderConfig` is frozen and hashable; it is the key of the program cache. It is made of two parts:

* the *model* choices a user picks (diffuse model, layered or not, absorption law, ...), named in `CONFIGS`;
* the *scene* features derived from what the scene holds (`specialise`): no environment means no SH or IBL code,
  no direct light means no light loop, and a term whose parameters make it a no-op is compiled out.

Every choice becomes a `#define` through `defines()`; the enumerated values are emitted as named constants
(`DIFFUSE_LAMBERT`, ...) from the same table, so GLSL and Python never disagree on a number.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
from typing import Any

from .errors import LookdevError
from .shading.params import BY_NAME as PARAMS

# choice name -> allowed values, in the order that gives each its GLSL constant
CHOICES: dict[str, tuple[str, ...]] = {
    "diffuse": ("lambert", "on_full", "on_qualitative", "on_eq24", "on_eq25", "fon", "eon"),
    "roughness_source": ("sigma", "shininess"),
    "normalization": ("exact", "linear"),
    "absorption": ("none", "exact", "linear"),
    "bottom_fresnel": ("exact", "constant"),
    "layer_solo": ("both", "top", "bottom"),
    "sh_diffuse": ("none", "eq28", "eq28_29", "eq28_29_half", "exact"),
    "layered_ibl": ("linear", "exponential"),
    "debug_view": ("none", "normal", "n_dot_e", "diffuse", "specular", "uv", "tangent", "mapped_value"),
}
# GLSL constant prefix for each choice
_PREFIX = {
    "diffuse": "DIFFUSE",
    "roughness_source": "ROUGHNESS_FROM",
    "normalization": "NORMALIZATION",
    "absorption": "ABSORPTION",
    "bottom_fresnel": "BOTTOM_FRESNEL",
    "layer_solo": "LAYER",
    "sh_diffuse": "SH_DIFFUSE",
    "layered_ibl": "LAYERED_IBL",
    "debug_view": "DEBUG",
}
MAX_LIGHTS = 8


@dataclass(frozen=True)
class ShaderConfig:
    """Structural choices. Field order is the cache key order; all fields are hashable."""

    diffuse: str = "lambert"
    roughness_source: str = "sigma"
    normalization: str = "exact"
    layered: bool = False
    absorption: str = "exact"
    bottom_fresnel: str = "exact"
    layer_solo: str = "both"
    sh_bands: int = 3
    sh_diffuse: str = "none"
    layered_ibl: str = "exponential"
    debug_view: str = "none"
    # scene features: derived by `specialise`, not chosen
    has_env: bool = True
    light_count: int = 1
    has_specular: bool = True
    maps: tuple[str, ...] = ()   # parameters read from texture maps (lookdev/maps.py), from the scene's maps

    def __post_init__(self) -> None:
        for name, allowed in CHOICES.items():
            value = getattr(self, name)
            if value not in allowed:
                raise LookdevError(f"configuration choice {name}={value!r} is not one of {', '.join(allowed)}")
        if not 2 <= self.sh_bands <= 5:
            raise LookdevError(f"configuration choice sh_bands={self.sh_bands} is not in [2, 5]")
        if not 0 <= self.light_count <= MAX_LIGHTS:
            raise LookdevError(f"light count {self.light_count} is not in [0, {MAX_LIGHTS}]")

    # -- derived views ------------------------------------------------------------------------------------
    @property
    def is_oren_nayar(self) -> bool:
        return self.diffuse != "lambert"

    def used_params(self) -> tuple[str, ...]:
        """Names of the parameters this configuration's program reads (uniforms it declares)."""
        names = ["base_color", "exposure"]
        if self.has_specular:
            names += ["shininess", "specular_scale"]
            if not self.layered:
                names.append("f0")
        if self.is_oren_nayar:
            names.append("shininess" if self.roughness_source == "shininess" else "sigma")
        if self.layered:
            names += ["coat_ior", "base_ior", "coat_shininess"]
            if self.absorption != "none":
                names.append("coat_absorption")
        if "normal" in self.maps:
            names.append("normal_strength")
        if self.light_count:
            names += ["light_intensity", "light_color"]
        if self.has_env:
            names += ["env_rotation", "env_intensity", "background_blur"]
        return tuple(dict.fromkeys(names))

    def defines(self) -> dict[str, str]:
        """All preprocessor defines of this configuration, named constants included."""
        out: dict[str, str] = {}
        for name, allowed in CHOICES.items():
            prefix = _PREFIX[name]
            for index, value in enumerate(allowed):
                out[f"{prefix}_{value.upper()}"] = str(index)
            out[f"{prefix}_MODE"] = str(allowed.index(getattr(self, name)))
        out["LAYERED"] = str(int(self.layered))
        out["HAS_ENV"] = str(int(self.has_env))
        out["SH_BANDS"] = str(self.sh_bands)
        out["SH_COEFFS"] = str(self.sh_bands * self.sh_bands)
        out["LIGHT_COUNT"] = str(self.light_count)
        out["HAS_SPECULAR"] = str(int(self.has_specular))
        return out

    def key(self) -> tuple:
        return tuple(getattr(self, f.name) for f in fields(self))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def label(self) -> str:
        """A short human-readable description, for titles and metadata."""
        parts = [("layered " if self.layered else "") + f"blinn-phong + {self.diffuse}"]
        if self.layered:
            parts.append(f"absorption {self.absorption}, bottom fresnel {self.bottom_fresnel}")
        if self.is_oren_nayar:
            parts.append(f"roughness from {self.roughness_source}")
        return "; ".join(parts)

    def specialise(self, *, has_env: bool, light_count: int, params: dict[str, Any]) -> "ShaderConfig":
        """Derive the scene part of the configuration and compile out the terms the values make no-ops."""
        cfg = replace(self, has_env=bool(has_env), light_count=int(light_count))
        # specular_scale = 0 is the only exact no-op: with Schlick, F0 = 0 still reflects at grazing angles
        spec_off = params.get("specular_scale", 1.0) == 0.0
        if spec_off and not cfg.layered:
            cfg = replace(cfg, has_specular=False)
        if cfg.is_oren_nayar and cfg.roughness_source == "sigma" and params.get("sigma", 1.0) == 0.0:
            cfg = replace(cfg, diffuse="lambert")  # every Oren-Nayar variant is exactly Lambert at sigma = 0
        if cfg.layered and tuple(params.get("coat_absorption", (1, 1, 1))) == (0.0, 0.0, 0.0):
            cfg = replace(cfg, absorption="none")
        if not cfg.is_oren_nayar:
            cfg = replace(cfg, sh_diffuse="none")
        return cfg


_PAPER = dict(roughness_source="shininess", sh_diffuse="eq28_29")
CONFIGS: dict[str, tuple[ShaderConfig, str]] = {
    "bp-lambert": (ShaderConfig(diffuse="lambert"),
                   "Blinn-Phong (Gotanda 2010, Eq 1) with Lambert diffuse"),
    "bp-oren-nayar": (ShaderConfig(diffuse="on_eq25", **_PAPER),
                      "Blinn-Phong with the paper's improved Oren-Nayar (Eq 25, roughness from shininess, Eq 21)"),
    "layered-bp-lambert": (ShaderConfig(diffuse="lambert", layered=True),
                           "dual-layer Blinn-Phong coat over a Blinn-Phong + Lambert bottom (Section 2)"),
    "layered-bp-oren-nayar": (ShaderConfig(diffuse="on_eq25", layered=True, **_PAPER),
                              "dual-layer Blinn-Phong coat over a Blinn-Phong + Oren-Nayar Eq 25 bottom"),
    # the comparison models light their diffuse IBL with their exact Eq 26 albedo (sh_diffuse=exact): without it
    # SH lighting treats them as Lambert (+8 to +14% in the white furnace, `lookdev stress`)
    "bp-on-full": (ShaderConfig(diffuse="on_full", sh_diffuse="exact"),
                   "Blinn-Phong with the full Oren-Nayar model (reference)"),
    "bp-on-qualitative": (ShaderConfig(diffuse="on_qualitative", sh_diffuse="exact"),
                          "Blinn-Phong with the qualitative Oren-Nayar model (Eq 10 / Eq 20)"),
    "bp-fon": (ShaderConfig(diffuse="fon", sh_diffuse="exact"), "Blinn-Phong with Fujii's improved Oren-Nayar (FON)"),
    "bp-eon": (ShaderConfig(diffuse="eon", sh_diffuse="exact"),
               "Blinn-Phong with the energy-preserving Oren-Nayar (EON, OpenPBR)"),
}
DEFAULT_CONFIG = "bp-lambert"


def parse_config(text: str) -> ShaderConfig:
    """`NAME` or `NAME:choice=value,choice=value`, for example `layered-bp-lambert:absorption=linear`."""
    name, _, rest = text.partition(":")
    if name not in CONFIGS:
        raise LookdevError(f"unknown configuration '{name}'; known: {', '.join(CONFIGS)}")
    cfg = CONFIGS[name][0]
    if not rest:
        return cfg
    changes: dict[str, Any] = {}
    allowed_keys = set(CHOICES) | {"layered", "sh_bands"}
    for item in rest.split(","):
        key, eq, value = item.partition("=")
        key = key.strip()
        if not eq or key not in allowed_keys:
            raise LookdevError(
                f"configuration override '{item}' must be CHOICE=VALUE with CHOICE one of {', '.join(sorted(allowed_keys))}"
            )
        if key == "layered":
            changes[key] = value.strip().lower() in ("1", "true", "yes", "on")
        elif key == "sh_bands":
            try:
                changes[key] = int(value)
            except ValueError:
                raise LookdevError(f"sh_bands must be an integer in [2, 5], got '{value}'") from None
        else:
            changes[key] = value.strip()
    return replace(cfg, **changes)


def used_param_decls(cfg: ShaderConfig):
    return [PARAMS[name] for name in cfg.used_params()]
