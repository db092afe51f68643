"""The model registry's machinery: structural choices declared like parameters, and the models they select.

A `Choice` is a structural decision (which diffuse model, which absorption law, layered or not, how many SH bands):
its values, its default, its doc, when it applies to a configuration, which parameters each value reads and which
value a parameter makes it compile to. An enumerated choice's values are `Variant`s; a variant that is a model
carries, per *operation* of its choice (direct radiance, directional albedo, an IBL term), one *call template*: a
GLSL expression such as `on_eq25_shininess(N, L, E, rho, shininess)`. The same text is

* emitted as a function-like macro, `#define DIFFUSE_RADIANCE(N, L, E, rho, sigma, shininess) on_eq25_shininess(...)`,
  so the GLSL dispatch is the macro and no `#if` ladder exists;
* evaluated in numpy (`evaluate`) against the choice's twin modules, where every function has the GLSL name and
  argument order, so the numpy dispatch is the same declaration read a second time.

The declarations themselves are in `lookdev.registry.models`; `lookdev.registry.config.ShaderConfig` is built from them. See
docs/registry.md for how to add a model.
"""

from __future__ import annotations

import ast
import functools
import importlib
import re
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from ..errors import LookdevError

_TRUE = ("1", "true", "yes", "on")
_FALSE = ("0", "false", "no", "off")


def parse_bool(text: Any, what: str, error: type[Exception] = LookdevError) -> bool:
    """The one boolean reader (parameters, overrides, viewer): true/false, yes/no, on/off, 1/0."""
    if isinstance(text, bool):
        return text
    lowered = str(text).strip().lower()
    if lowered in _TRUE:
        return True
    if lowered in _FALSE:
        return False
    raise error(f"{what} must be true or false (or yes/no, on/off, 1/0), got '{text}'")


def parse_int(text: Any, what: str, lo: int, hi: int) -> int:
    """The one integer reader: an integer in [lo, hi], or an error that names the range."""
    if isinstance(text, bool):
        raise LookdevError(f"{what} must be an integer in [{lo}, {hi}], got {text!r}")
    try:
        value = int(str(text).strip()) if not isinstance(text, int) else text
    except ValueError:
        raise LookdevError(f"{what} must be an integer in [{lo}, {hi}], got '{text}'") from None
    if not lo <= value <= hi:
        raise LookdevError(f"{what}={value} is not in [{lo}, {hi}]")
    return value


@dataclass(frozen=True)
class Variant:
    """One value of an enumerated choice.

    name:       the choice value; its GLSL constant is `<PREFIX>_<NAME>` (index = position in the choice).
    doc, cite:  one line for the panel and `lookdev configs`; the equation or paper it implements.
    params:     parameters the value reads (names of `lookdev.registry.parameters` declarations).
    ops:        operation -> call template (see the module docstring). `{key}` fields are filled from
                `forms[value of the choice named by form_by]`, for models whose functions depend on another choice.
    compiles_to: (cfg, params) -> the value this one is an exact no-op of at these parameter values, or None.
    tables:     sampler uniform -> "module:function" building the float32 (rows, cols, channels) table it reads
                (a pre-integrated term); the renderer binds every declared table a program samples.
    declares:   the `lookdev.registry.param.Param` declarations of parameters only this value reads, declared beside it
                (their names join `params`; lookdev.registry.parameters collects them with the shared ones).
    glsl, twin: the value's own GLSL file (under shaders/) and numpy twin module, if it has them: they join its
                choice's `glsl_sources` / `twin_modules` (material.glsl includes every model source through the
                generated `material/models.glsl`).
    family:     what kind of model it is, in words ("Oren-Nayar", "GGX"): labels and the report's families.
    roughness:  the roughness the value reads: "sigma" for the Oren-Nayar pair (sigma or the shininess, by
                `roughness_source`), a parameter name for a model with its own, "" for none.
    reference:  the value it is measured against in the report ("" where it is its family's reference).
    bounds:     operation -> the declared maximum error of that operation against its exact form (e.g. Eq 28's
                linear DC scale against the Eq 26 albedo), which the tests assert.

    A template may read the uniform `u_<param>` of a parameter the variant declares in `params`; the numpy
    evaluation is given the same names (`lookdev.shading.model` passes the parameter values).
    """

    name: str
    doc: str
    cite: str = ""
    params: tuple[str, ...] = ()
    ops: Mapping[str, str] = field(default_factory=dict)
    form_by: str | None = None
    forms: Mapping[str, Mapping[str, str]] = field(default_factory=dict)
    compiles_to: Callable[[Any, Mapping[str, Any]], str | None] | None = None
    tables: Mapping[str, str] = field(default_factory=dict)
    declares: tuple = ()
    glsl: str = ""
    twin: str = ""
    family: str = ""
    roughness: str = ""
    reference: str = ""
    bounds: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        own = tuple(p.name for p in self.declares if p.name not in self.params)
        if own:
            object.__setattr__(self, "params", tuple(self.params) + own)

    @property
    def reads_sigma(self) -> bool:
        """Whether the value reads the Oren-Nayar roughness pair (sigma, or the shininess by roughness_source)."""
        return self.roughness == "sigma"

    def templates(self, cfg) -> dict[str, str]:
        """The operation templates with their form fields filled for `cfg`."""
        subs = self.forms.get(getattr(cfg, self.form_by), {}) if self.form_by else {}
        return {op: template.format(**subs) for op, template in self.ops.items()}


def _always(cfg) -> bool:
    return True


@dataclass(frozen=True)
class Choice:
    """One structural choice.

    kind:      "enum" (values are Variants), "bool", "int" (lo..hi) or "names" (a sorted tuple of names, derived
               only: the mapped parameters).
    glsl:      the define prefix: enum `<glsl>_<VALUE>` constants and `<glsl>_MODE`; bool/int `<glsl>` itself.
    applies:   cfg -> whether the choice matters to this configuration; where it does not, the configuration's
               canonical form holds the default, overriding it is an error and the panel hides it.
    when:      the condition `applies` tests, in words (for that error).
    derived:   a scene feature set by `ShaderConfig.specialise`, never chosen (not in overrides or the panel).
    ops:       for a choice whose variants are models: operation -> the macro's parameter names; the macro is
               `<macro or glsl>_<OP>`.
    sources:   GLSL files (under shaders/) and numpy twin modules that define the variants' functions.
    supplied:  functions the templates call that the caller provides (the environment lookup in numpy; a test of
               the operations on their own skips the operations that call them).
    reads:     (value, cfg) -> parameters a bool/int choice reads (enum choices use Variant.params).
    specialise: (cfg, params) -> the value these parameter values make it (bool/int choices).
    """

    name: str
    kind: str
    default: Any
    doc: str
    glsl: str
    values: tuple[Variant, ...] = ()
    lo: int = 0
    hi: int = 0
    applies: Callable[[Any], bool] = _always
    when: str = ""
    derived: bool = False
    ops: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    glsl_sources: tuple[str, ...] = ()
    twin_modules: tuple[str, ...] = ()
    reads: Callable[[Any, Any], tuple[str, ...]] | None = None
    specialise: Callable[[Any, Mapping[str, Any]], Any] | None = None
    extra_defines: Callable[[Any], Mapping[str, str]] | None = None
    macro: str = ""
    supplied: tuple[str, ...] = ()

    @property
    def macro_prefix(self) -> str:
        """Prefix of the dispatch macros `<prefix>_<OP>(...)` (the define prefix unless declared)."""
        return self.macro or self.glsl

    def __post_init__(self) -> None:
        if self.kind not in ("enum", "bool", "int", "names"):
            raise ValueError(f"choice {self.name}: unknown kind {self.kind!r}")
        if self.kind == "enum":
            names = [v.name for v in self.values]
            if len(set(names)) != len(names) or self.default not in names:
                raise ValueError(f"choice {self.name}: duplicate values or default {self.default!r} not declared")
            clash = {op.upper() for op in self.ops} & {n.upper() for n in names}
            if clash and self.macro_prefix == self.glsl:
                raise ValueError(f"choice {self.name}: macros {clash} would shadow the value constants")
            for v in self.values:
                if set(v.ops) - set(self.ops):
                    raise ValueError(f"choice {self.name}: {v.name} declares operations {set(v.ops) - set(self.ops)}")
            # the values' own files join the choice's sources (declared once, beside the value)
            glsl = tuple(dict.fromkeys(self.glsl_sources + tuple(v.glsl for v in self.values if v.glsl)))
            twins = tuple(dict.fromkeys(self.twin_modules + tuple(v.twin for v in self.values if v.twin)))
            object.__setattr__(self, "glsl_sources", glsl)
            object.__setattr__(self, "twin_modules", twins)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.values)

    @property
    def type(self) -> type:
        return {"enum": str, "bool": bool, "int": int, "names": tuple}[self.kind]

    def variant(self, name: str) -> Variant:
        for v in self.values:
            if v.name == name:
                return v
        raise LookdevError(self.not_allowed(name))

    def allowed_text(self) -> str:
        if self.kind == "enum":
            return "one of " + ", ".join(self.names)
        if self.kind == "bool":
            return "true or false"
        if self.kind == "names":
            return "a tuple of names"
        return f"an integer in [{self.lo}, {self.hi}]"

    def not_allowed(self, value: Any) -> str:
        return f"configuration choice {self.name}={value!r} is not {self.allowed_text()}"

    def coerce(self, value: Any) -> Any:
        """A value in the type the configuration holds (text accepted), or an error naming the allowed values."""
        if self.kind == "bool":
            return parse_bool(value, f"configuration choice {self.name}")
        if self.kind == "int":
            return parse_int(value, f"configuration choice {self.name}", self.lo, self.hi)
        text = value.strip() if isinstance(value, str) else value
        if text not in self.names:
            raise LookdevError(self.not_allowed(value))
        return text

    def validate(self, value: Any) -> None:
        """Check a held value exactly (no text conversion): the dataclass's own check."""
        if self.kind == "enum":
            ok = value in self.names
        elif self.kind == "bool":
            ok = isinstance(value, bool)
        elif self.kind == "names":
            ok = isinstance(value, tuple) and all(isinstance(v, str) for v in value)
        else:
            ok = isinstance(value, int) and not isinstance(value, bool) and self.lo <= value <= self.hi
        if not ok:
            raise LookdevError(self.not_allowed(value))

    def params_read(self, cfg) -> tuple[str, ...]:
        value = getattr(cfg, self.name)
        if self.kind == "enum":
            return self.variant(value).params
        return tuple(self.reads(value, cfg)) if self.reads else ()

    def defines(self, value: Any) -> dict[str, str]:
        if self.kind == "enum":
            out = {f"{self.glsl}_{v.name.upper()}": str(i) for i, v in enumerate(self.values)}
            out[f"{self.glsl}_MODE"] = str(self.names.index(value))
        elif self.kind == "names":
            out = {}
        else:
            out = {self.glsl: str(int(value))}
        if self.extra_defines:
            out.update(self.extra_defines(value))
        return out

    def macros(self, cfg) -> dict[str, str]:
        """`<GLSL>_<OP>(params)` -> the chosen variant's template, for each operation of a model choice."""
        if not self.ops:
            return {}
        templates = self.variant(getattr(cfg, self.name)).templates(cfg)
        out = {}
        for op, params in self.ops.items():
            if op not in templates:
                raise LookdevError(f"{self.name}={getattr(cfg, self.name)} does not implement operation '{op}'")
            out[f"{self.macro_prefix}_{op.upper()}({', '.join(params)})"] = templates[op]
        return out


# -- templates in numpy -----------------------------------------------------------------------------------------
_MACRO = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\((.*)\)$")
_CONSTANTS = {"true": True, "false": False}


@functools.lru_cache(maxsize=None)
def _parse(template: str) -> ast.expr:
    try:
        return ast.parse(template, mode="eval").body
    except SyntaxError:
        raise ValueError(f"call template {template!r} is not an expression") from None


def called_names(template: str) -> set[str]:
    """Names of the functions a call template calls (for the GLSL/numpy name-parity check)."""
    return {node.func.id for node in ast.walk(_parse(template))
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name)}


def split_macros(macros: Mapping[str, str]) -> dict[str, tuple[tuple[str, ...], str]]:
    """`NAME(a, b)` keys -> {NAME: ((a, b), body)}."""
    out = {}
    for key, body in macros.items():
        m = _MACRO.match(key)
        if m:
            out[m.group(1)] = (tuple(p.strip() for p in m.group(2).split(",") if p.strip()), body)
    return out


def reads_config(function: Callable) -> Callable:
    """Mark a numpy twin that takes the configuration first: its GLSL twin reads another choice's define (the
    Blinn-Phong normalisation, say), so the template does not pass it and the evaluation does."""
    function.reads_config = True
    return function


def evaluate(template: str, args: Mapping[str, Any], namespace: Mapping[str, Any],
             macros: Mapping[str, tuple[tuple[str, ...], str]], cfg: Any = None,
             globals_: Mapping[str, Any] | None = None) -> Any:
    """Evaluate a call template with numpy twins: names are arguments, `globals_` (uniform values `u_<param>`,
    functions the caller supplies such as the environment lookup), macros (expanded with their own arguments)
    or functions of `namespace`; nothing else (no attribute, operator or literal but true/false)."""
    outer = globals_ or {}

    def value(node: ast.expr, scope: Mapping[str, Any]) -> Any:
        if isinstance(node, ast.Name):
            for table in (scope, outer, _CONSTANTS):
                if node.id in table:
                    return table[node.id]
            raise LookdevError(f"call template {template!r}: unknown name '{node.id}'")
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
            actual = [value(a, scope) for a in node.args]
            name = node.func.id
            if name in macros:
                params, body = macros[name]
                return value(_parse(body), dict(zip(params, actual)))
            function = outer.get(name) if callable(outer.get(name)) else None
            if function is None:
                if name not in namespace:
                    raise LookdevError(f"call template {template!r}: no numpy twin named '{name}'")
                function = namespace[name]
                if getattr(function, "reads_config", False):
                    return function(cfg, *actual)
            return function(*actual)
        raise LookdevError(f"call template {template!r}: only names and calls are allowed")

    return value(_parse(template), args)


class TwinNamespace(Mapping):
    """The functions of the twin modules by name, looked up at each call (a replaced function is seen)."""

    def __init__(self, modules: tuple[str, ...]):
        self._names = modules

    @functools.cached_property
    def _modules(self) -> list:
        return [importlib.import_module(name) for name in reversed(self._names)]

    def __getitem__(self, name: str) -> Callable:
        for module in self._modules:
            value = getattr(module, name, None)
            if callable(value) and not name.startswith("__"):
                return value
        raise KeyError(name)

    def __iter__(self):
        return iter({k for m in self._modules for k, v in vars(m).items() if callable(v) and not k.startswith("__")})

    def __len__(self) -> int:
        return sum(1 for _ in self)


@functools.lru_cache(maxsize=None)
def twin_namespace(modules: tuple[str, ...]) -> TwinNamespace:
    """The twin modules' functions, by name (later modules win)."""
    return TwinNamespace(modules)
