"""The configuration as it travels: a named configuration (a `CONFIGS` key) and its structural choices.

Text (`NAME:choice=value,...`) is parsed once, where it enters (the command line, a scene or preset file, a
catalogue row): `NamedConfig.parse`. From there the typed value goes through the scene, the renderer and the
viewer's lanes unchanged; the text written to TOML files, image metadata and titles is derived from it
(`NamedConfig.text`), and reads back to the same value.
"""

from __future__ import annotations

from dataclasses import dataclass

from .config import CONFIGS, USER_CHOICES, ShaderConfig, parse_config, with_choices
from ..errors import LookdevError


@dataclass(frozen=True)
class NamedConfig:
    """`base` (a named configuration) and `cfg`, its choices with the overrides applied, held canonical (the
    choices that do not apply at their defaults), so two values that compile the same program are equal."""

    base: str
    cfg: ShaderConfig

    def __post_init__(self) -> None:
        if self.base not in CONFIGS:
            raise LookdevError(f"unknown configuration '{self.base}'; known: {', '.join(CONFIGS)}")
        if not isinstance(self.cfg, ShaderConfig):
            raise TypeError(f"NamedConfig.cfg must be a ShaderConfig, got {type(self.cfg).__name__}")
        object.__setattr__(self, "cfg", self.cfg.canonical())

    @classmethod
    def parse(cls, text: "str | NamedConfig") -> "NamedConfig":
        """The one reader of configuration text (`lookdev.registry.config.parse_config` checks every override)."""
        if isinstance(text, NamedConfig):
            return text
        if not isinstance(text, str):
            raise LookdevError(f"a configuration must be a string such as 'bp-lambert', got {text!r}")
        return cls(text.partition(":")[0], parse_config(text))

    @classmethod
    def named(cls, base: str) -> "NamedConfig":
        if base not in CONFIGS:
            raise LookdevError(f"unknown configuration '{base}'; known: {', '.join(CONFIGS)}")
        return cls(base, CONFIGS[base][0])

    @property
    def overrides(self) -> tuple[tuple[str, object], ...]:
        """(choice, value) for each choice that applies and differs from the named configuration's, in
        declaration order."""
        ref = CONFIGS[self.base][0]
        differ = {c.name for c in USER_CHOICES
                  if self.cfg.applies(c.name) and getattr(self.cfg, c.name) != getattr(ref, c.name)}
        # a choice at the named configuration's value that another override's companion would change is said too
        implied = with_choices(ref, {name: getattr(self.cfg, name) for name in differ})
        differ |= {c.name for c in USER_CHOICES
                   if self.cfg.applies(c.name) and getattr(self.cfg, c.name) != getattr(implied, c.name)}
        return tuple((c.name, getattr(self.cfg, c.name)) for c in USER_CHOICES if c.name in differ)

    @property
    def text(self) -> str:
        """`base[:choice=value,...]`: what `parse` reads back to this value."""
        items = [f"{k}={str(v).lower() if isinstance(v, bool) else v}" for k, v in self.overrides]
        return self.base + (":" + ",".join(items) if items else "")

    def __str__(self) -> str:
        return self.text


def config_text(base: str, cfg: ShaderConfig) -> str:
    """`base` plus the overrides that turn its configuration into `cfg`."""
    return NamedConfig(base, cfg).text
