"""Parameter declarations: one declaration per parameter drives the shader uniforms, the command line
(`--set KEY=VALUE`), scene and preset files, the viewer's sliders and the tests.

A parameter is a *value*: changing it writes a uniform and never recompiles a program. Structural choices
(which model, which absorption law) live in `lookdev.registry.config.ShaderConfig` instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterable

import numpy as np

from ..errors import ParamError
from .choice import parse_bool

KINDS = ("float", "color", "int", "bool")
_GLSL_TYPES = {"float": "float", "color": "vec3", "int": "int", "bool": "bool"}


@dataclass(frozen=True)
class Param:
    """One declared parameter.

    name:    identifier, used as `u_<name>` in GLSL, as `--set name=...` and as the key in TOML files.
    kind:    "float", "color" (linear RGB triple), "int" or "bool".
    default: the value used when nothing sets it.
    lo, hi:  the inclusive valid range (per channel for colours); a value outside is an error, never a clamp.
    doc:     one line for `lookdev params`, tooltips and the README.
    log:     the slider is logarithmic (ranges spanning decades, such as shininess).
    group:   "material", "coat", "light", "environment" or "view": where the interface shows it.
    stress:  values inside the range that are stiff cases besides its ends (`lookdev stress` sweeps them).
    """

    name: str
    kind: str
    default: Any
    lo: float
    hi: float
    doc: str
    log: bool = False
    group: str = "material"
    unit: str = ""
    stress: tuple = ()

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"parameter {self.name}: unknown kind {self.kind!r}")
        if not self.lo <= self.hi:
            raise ValueError(f"parameter {self.name}: empty range [{self.lo}, {self.hi}]")
        object.__setattr__(self, "default", self.validate(self.default))

    @property
    def glsl_type(self) -> str:
        return _GLSL_TYPES[self.kind]

    @property
    def uniform(self) -> str:
        return f"u_{self.name}"

    def range_text(self) -> str:
        return f"[{_fmt(self.lo)}, {_fmt(self.hi)}]"

    def validate(self, value: Any) -> Any:
        """Return the value in canonical form (float, int, bool or a tuple of 3 floats), or raise ParamError."""
        if self.kind == "bool":
            if isinstance(value, (bool, np.bool_)):
                return bool(value)
            raise ParamError(f"parameter '{self.name}' must be true or false, got {value!r}")
        if self.kind == "color":
            values = _as_triple(self.name, value)
        else:
            values = (_as_number(self.name, value),)
        for v in values:
            if not math.isfinite(v):
                raise ParamError(f"parameter '{self.name}' must be finite, got {_fmt(v)}")
            if not self.lo <= v <= self.hi:
                raise ParamError(
                    f"parameter '{self.name}' = {_fmt(v)} is out of its range {self.range_text()}: {self.doc}"
                )
        if self.kind == "int":
            if values[0] != int(values[0]):
                raise ParamError(f"parameter '{self.name}' must be an integer, got {_fmt(values[0])}")
            return int(values[0])
        if self.kind == "float":
            return float(values[0])
        return tuple(float(v) for v in values)

    def parse(self, text: str) -> Any:
        """Parse a command-line value: `0.5`, `true`, or a colour as `0.8,0.2,0.1` (one number means grey)."""
        text = text.strip()
        if self.kind == "bool":
            return parse_bool(text, f"parameter '{self.name}'", ParamError)
        parts = [p for p in text.replace(" ", ",").split(",") if p]
        try:
            numbers = [float(p) for p in parts]
        except ValueError:
            raise ParamError(f"parameter '{self.name}': cannot read '{text}' as a number") from None
        if self.kind == "color":
            if len(numbers) == 1:
                numbers = numbers * 3
            return self.validate(numbers)
        if len(numbers) != 1:
            raise ParamError(f"parameter '{self.name}' takes one number, got '{text}'")
        return self.validate(numbers[0])

    def to_json(self) -> dict:
        return {
            "name": self.name,
            "kind": self.kind,
            "default": list(self.default) if self.kind == "color" else self.default,
            "range": [self.lo, self.hi],
            "log": self.log,
            "group": self.group,
            "unit": self.unit,
            "doc": self.doc,
        }


def _fmt(v: float) -> str:
    return f"{v:g}"


def _as_number(name: str, value: Any) -> float:
    # strict: a string is not a number and a bool is not a number (a TOML "64" or true is an error, not a cast)
    if isinstance(value, (bool, np.bool_, str, bytes)):
        raise ParamError(f"parameter '{name}' must be a number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ParamError(f"parameter '{name}' must be a number, got {value!r}") from None


def _as_triple(name: str, value: Any) -> tuple[float, float, float]:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return (float(value),) * 3
    if isinstance(value, (str, bytes, bool, np.bool_, dict)) or any(
            isinstance(v, (str, bytes, bool, np.bool_)) for v in _items(value)):
        raise ParamError(f"parameter '{name}' must be an RGB triple of numbers, got {value!r}")
    try:
        values = [float(v) for v in value]
    except (TypeError, ValueError):
        raise ParamError(f"parameter '{name}' must be an RGB triple, got {value!r}") from None
    if len(values) != 3:
        raise ParamError(f"parameter '{name}' must be an RGB triple, got {len(values)} values")
    return tuple(values)  # type: ignore[return-value]


def _items(value: Any) -> list:
    """The elements of a list-like value (nothing for a scalar or an object that is not iterable)."""
    try:
        return list(value)
    except TypeError:
        return []


@dataclass
class ParamValues:
    """Current values for a set of declarations; setting a value validates it against its declaration."""

    decls: dict[str, Param]
    values: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def defaults(cls, decls: Iterable[Param]) -> "ParamValues":
        table = {p.name: p for p in decls}
        return cls(table, {name: p.default for name, p in table.items()})

    def set(self, name: str, value: Any) -> None:
        self.values[name] = self.decl(name).validate(value)

    def set_text(self, assignment: str) -> None:
        """Apply one `KEY=VALUE` assignment from the command line."""
        if "=" not in assignment:
            raise ParamError(f"--set expects KEY=VALUE, got '{assignment}'")
        key, text = assignment.split("=", 1)
        key = key.strip()
        self.values[key] = self.decl(key).parse(text)

    def update(self, mapping: dict[str, Any]) -> None:
        for key, value in mapping.items():
            self.set(key, value)

    def decl(self, name: str) -> Param:
        try:
            return self.decls[name]
        except KeyError:
            known = ", ".join(sorted(self.decls))
            raise ParamError(f"unknown parameter '{name}'; known parameters: {known}") from None

    def __getitem__(self, name: str) -> Any:
        return self.values[name]

    def copy(self) -> "ParamValues":
        return ParamValues(self.decls, dict(self.values))

    def as_arrays(self) -> dict[str, np.ndarray]:
        """Values as float64 numpy arrays, the form the numpy reference models take."""
        return {k: np.asarray(v, dtype=np.float64) for k, v in self.values.items()}
