"""Shader configurations: the structural choices that select a compiled program.

A `ShaderConfig` is frozen and hashable; it is the key of the program cache. It is made of two parts:

* the *model* choices a user picks (diffuse model, layered or not, absorption law, ...), named in `CONFIGS`;
* the *scene* features derived from what the scene holds (`specialise`): no environment means no SH or IBL code,
  no direct light means no light loop, and a term whose parameters make it a no-op is compiled out.

Every choice becomes a `#define` through `defines()`; the enumerated values are emitted as named constants
(`DIFFUSE_LAMBERT`, ...) from the same table, so GLSL and Python never disagree on a number.
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
from dataclasses import asdict, dataclass, fields, replace
from typing import Any

from ..errors import LookdevError
from .choice import evaluate, split_macros, twin_namespace
from .models import ALL_CHOICES, ALWAYS_READ, COMPANIONS, MAX_LIGHTS  # noqa: F401  (MAX_LIGHTS: re-exported)
from .models import BY_NAME as CHOICE_DECLS
from .parameters import BY_NAME as PARAMS

# enumerated choice name -> allowed values, in the order that gives each its GLSL constant (from lookdev.registry.models)
CHOICES: dict[str, tuple[str, ...]] = {c.name: c.names for c in ALL_CHOICES if c.kind == "enum"}
# choices a configuration override (`NAME:choice=value`) may set
USER_CHOICES = tuple(c for c in ALL_CHOICES if not c.derived)


class _ConfigMethods:
    """Methods of `ShaderConfig`; its fields are the declarations of lookdev.registry.models, in their order."""

    def __post_init__(self) -> None:
        for choice in ALL_CHOICES:
            choice.validate(getattr(self, choice.name))

    # -- derived views ------------------------------------------------------------------------------------
    def variant(self, name: str):
        """The declaration (lookdev.registry.choice.Variant) of the value this configuration holds for choice `name`."""
        return CHOICE_DECLS[name].variant(getattr(self, name))

    @property
    def reads_sigma(self) -> bool:
        """The diffuse model reads the Oren-Nayar roughness pair (its declaration's `roughness`)."""
        return self.variant("diffuse").reads_sigma

    @property
    def is_oren_nayar(self) -> bool:
        """The diffuse model is of the Oren-Nayar family (its declaration's `family`)."""
        return self.variant("diffuse").family == "Oren-Nayar"

    def applies(self, name: str) -> bool:
        """Whether the choice `name` matters to this configuration (its declaration's `applies`)."""
        return CHOICE_DECLS[name].applies(self)

    def canonical(self) -> "ShaderConfig":
        """The configuration with every choice that does not apply reset to its default: two configurations with
        the same canonical form compile the same shading code."""
        reset = {c.name: c.default for c in ALL_CHOICES if not c.applies(self) and getattr(self, c.name) != c.default}
        return replace(self, **reset) if reset else self

    def environment_choices(self) -> tuple[str, ...]:
        """The user choices set away from their default that matter only with an environment (their
        declarations' `applies`: diffuse_ibl, specular_ibl, env_lights), as `choice=value` texts. Without an
        environment they would be dropped silently (`specialise`); `check_environment_choices` refuses them."""
        with_env, without = replace(self, has_env=True), replace(self, has_env=False)
        out = []
        for c in USER_CHOICES:
            value = getattr(self, c.name)
            if value != c.default and c.applies(with_env) and not c.applies(without):
                out.append(f"{c.name}={str(value).lower() if c.kind == 'bool' else value}")
        return tuple(out)

    def used_params(self) -> tuple[str, ...]:
        """Names of the parameters this configuration's program reads (uniforms it declares): those every program
        reads plus what each applicable choice's value declares."""
        cfg = self.canonical()
        names = list(ALWAYS_READ)
        for choice in ALL_CHOICES:
            if choice.applies(cfg):
                names += choice.params_read(cfg)
        return tuple(dict.fromkeys(names))

    def defines(self) -> dict[str, str]:
        """All preprocessor defines of the canonical configuration: named constants, modes, and the dispatch
        macros of the model choices (`DIFFUSE_RADIANCE(N, L, E, rho, sigma, shininess)` -> the model's call)."""
        cfg = self.canonical()
        out: dict[str, str] = {}
        for choice in ALL_CHOICES:
            out.update(choice.defines(getattr(cfg, choice.name)))
        for choice in ALL_CHOICES:
            out.update(choice.macros(cfg))
        return out

    def key(self) -> tuple:
        return tuple(getattr(self, f.name) for f in fields(self))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def label(self) -> str:
        """A short human-readable description, for titles and metadata."""
        cfg = self.canonical()
        lobe = "blinn_phong" if cfg.layered or not cfg.applies("specular") else cfg.specular
        family = CHOICE_DECLS["specular"].variant(lobe).family.lower() or lobe
        parts = [("layered " if self.layered else "") + f"{family} + {self.diffuse}"]
        if self.layered:
            parts.append(f"absorption {self.absorption}, bottom fresnel {self.bottom_fresnel}")
        if self.reads_sigma:
            parts.append(f"roughness from {self.roughness_source}")
        return "; ".join(parts)

    def specialise(self, *, has_env: bool, light_count: int, params: dict[str, Any]) -> "ShaderConfig":
        """Derive the scene part of the configuration and compile out the terms the values make no-ops (each
        choice's `specialise` / each value's `compiles_to`), then drop the choices that no longer apply."""
        cfg = replace(self, has_env=bool(has_env), light_count=int(light_count))
        for choice in ALL_CHOICES:
            value = getattr(cfg, choice.name)
            if choice.kind == "enum" and choice.applies(cfg):
                rule = choice.variant(value).compiles_to
                target = rule(cfg, params) if rule else None
            else:
                target = choice.specialise(cfg, params) if choice.specialise else None
            if target is not None and target != value:
                cfg = replace(cfg, **{choice.name: target})
        return cfg.canonical()


ShaderConfig = dataclass(frozen=True)(type("ShaderConfig", (_ConfigMethods,), {
    "__doc__": "Structural choices (lookdev.registry.models). Field order is the cache key order; all fields are hashable.",
    "__module__": __name__,
    "__qualname__": "ShaderConfig",
    "__annotations__": {c.name: c.type.__name__ for c in ALL_CHOICES},
    **{c.name: c.default for c in ALL_CHOICES},
}))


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


def with_choices(cfg: ShaderConfig, changes: dict[str, Any]) -> ShaderConfig:
    """`cfg` with `changes` (choice -> value, already coerced), and the companions their values declare
    (lookdev.registry.models.COMPANIONS) where those apply and the changes do not set them themselves."""
    out = replace(cfg, **changes)
    for name, value in changes.items():
        for companion, companion_value in COMPANIONS.get((name, value), ()):
            if companion not in changes and CHOICE_DECLS[companion].applies(out):
                out = replace(out, **{companion: companion_value})
    return out


def parse_config(text: str) -> ShaderConfig:
    """`NAME` or `NAME:choice=value,choice=value`, for example `layered-bp-lambert:absorption=linear`.

    Every override is checked against its declaration (lookdev.registry.models): an unknown or derived choice, a value
    outside the declared set, an empty or repeated override, and a choice that does not apply to the resulting
    configuration are errors that name the choice and what it allows. A value's companions come with it
    (`with_choices`): `layered-bp-oren-nayar:layered_ibl=refracted` reads sh_diffuse=bent unless it says otherwise."""
    name, colon, rest = text.partition(":")
    if name not in CONFIGS:
        raise LookdevError(f"unknown configuration '{name}'; known: {', '.join(CONFIGS)}")
    cfg = CONFIGS[name][0]
    if not colon:
        return cfg
    known = {c.name: c for c in USER_CHOICES}
    changes: dict[str, Any] = {}
    if not rest.strip():
        raise LookdevError(f"configuration '{text}': nothing after ':'; expected CHOICE=VALUE[,CHOICE=VALUE...]")
    for item in rest.split(","):
        key, eq, value = (part.strip() for part in item.partition("="))
        if not eq or not value or key not in known:
            raise LookdevError(f"configuration override '{item}' must be CHOICE=VALUE with CHOICE one of "
                               f"{', '.join(sorted(known))}")
        if key in changes:
            raise LookdevError(f"configuration choice '{key}' is given twice in '{text}'")
        changes[key] = known[key].coerce(value)
    cfg = with_choices(cfg, changes)
    for key in changes:
        if not known[key].applies(cfg):
            raise LookdevError(f"configuration choice '{key}' does not apply to '{text}': {known[key].doc}; "
                               f"it matters only when {known[key].when}")
    return cfg


def check_environment_choices(cfg: ShaderConfig, has_env: bool, where: str = "--env none") -> None:
    """Refuse a configuration that asks for environment lighting choices a scene without an environment cannot
    honour (the headless front doors: `lookdev render`, batches, presets); the viewer draws such a lane without
    them and shows the same reason on it (lookdev/viewer/lanes.py)."""
    if has_env:
        return
    choices = cfg.environment_choices()
    if choices:
        raise LookdevError(environment_choices_text(choices, where))


def environment_choices_text(choices, where: str = "--env none") -> str:
    return (f"configuration choice{'s' if len(choices) > 1 else ''} {', '.join(choices)} "
            f"{'need' if len(choices) > 1 else 'needs'} an environment: this scene has none ({where}); "
            "give an environment or drop the choice from the configuration")


@functools.lru_cache(maxsize=512)
def _macros(cfg: ShaderConfig) -> dict:
    return split_macros(cfg.defines())


_TWINS = tuple(dict.fromkeys(m for c in ALL_CHOICES for m in c.twin_modules))


_UNIFORMS: contextvars.ContextVar[dict] = contextvars.ContextVar("lookdev_twin_uniforms", default={})


@contextlib.contextmanager
def uniform_scope(uniforms: dict):
    """The uniforms (`u_<param>` -> value) every twin_call inside sees, as every GLSL function of a program sees
    the uniforms it declares: the numpy dispatcher (lookdev.shading.model) opens one with the values of all the
    parameters the configuration reads, so any chosen variant's template may read its own parameters."""
    token = _UNIFORMS.set({**_UNIFORMS.get(), **uniforms})
    try:
        yield
    finally:
        _UNIFORMS.reset(token)


def twin_call(cfg: ShaderConfig, choice: str, op: str, scope: dict | None = None, **args):
    """The numpy twin of the GLSL dispatch macro `<CHOICE>_<OP>(...)`: the chosen variant's call template of
    operation `op`, evaluated with the twin modules (lookdev.registry.choice.evaluate). `args` are the macro's parameters
    by name; `scope` the uniform values (`u_<param>`) and caller-supplied functions the template may use, on top
    of the enclosing `uniform_scope`."""
    scope = {**_UNIFORMS.get(), **(scope or {})}
    cfg = cfg.canonical()
    macros = _macros(cfg)
    name = f"{CHOICE_DECLS[choice].macro_prefix}_{op.upper()}"
    params, _ = macros[name]
    if set(args) != set(params):
        raise LookdevError(f"{name} takes ({', '.join(params)}), got ({', '.join(args)})")
    return evaluate(f"{name}({', '.join(params)})", args, twin_namespace(_TWINS), macros, cfg, scope)


def tables() -> dict[str, str]:
    """Every pre-integrated table a value declares: sampler uniform -> "module:function" (lookdev.registry.models)."""
    return {name: builder for c in ALL_CHOICES for v in c.values for name, builder in v.tables.items()}


def used_param_decls(cfg: ShaderConfig):
    return [PARAMS[name] for name in cfg.used_params()]
