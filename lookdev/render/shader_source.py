"""`lookdev shader`: the GLSL a configuration assembles, as the driver receives it, with every generated define
commented with what declared it (lookdev/registry/models.py): the choice and value, the value's doc and its citation.

The program is the renderer's surface program (`Renderer.surface_spec` of the configuration specialised to a scene
with an environment and one light at the parameters' defaults), or with `--entry` the material program of another
fragment entry (`eval/direct.frag`, ...), as `lookdev eval` and the Monte Carlo integrator build it.
"""

from __future__ import annotations

import re

from ..registry.config import ShaderConfig
from ..errors import LookdevError
from ..registry.models import ALL_CHOICES

_DEFINE = re.compile(r"^#define ([A-Za-z_][A-Za-z0-9_]*)(\([^)]*\))? ")


def _described(variant) -> str:
    return variant.doc + (f" ({variant.cite})" if variant.cite else "")


def define_comments(cfg: ShaderConfig) -> dict[str, str]:
    """Define name -> the comment naming its declaration (the dispatch macros by name, without parameters)."""
    cfg = cfg.canonical()
    out: dict[str, str] = {}
    for choice in ALL_CHOICES:
        value = getattr(cfg, choice.name)
        applies = "" if choice.applies(cfg) else " (does not apply: the default)"
        if choice.kind == "enum":
            for v in choice.values:
                out[f"{choice.glsl}_{v.name.upper()}"] = f"{choice.name}={v.name}: {_described(v)}"
            chosen = choice.variant(value)
            out[f"{choice.glsl}_MODE"] = f"{choice.name}={value}{applies}: {_described(chosen)}"
            for op in choice.ops:
                out[f"{choice.macro_prefix}_{op.upper()}"] = (f"{choice.name}={value}, operation {op}: "
                                                             f"{_described(chosen)}")
        else:
            out[choice.glsl] = f"{choice.name}={value}{applies}: {choice.doc}"
        doc = (getattr(choice.extra_defines, "__doc__", None) or "derived from its declaration").split(":")[0].split(". ")[0]
        for name in (choice.extra_defines(value) if choice.extra_defines else {}):
            out.setdefault(name, f"{choice.name}={value}{applies}: {' '.join(doc.split())}")
    return out


def annotate(text: str, comments: dict[str, str]) -> str:
    """Append `// comment` to each `#define` line whose name has one."""
    lines = []
    for line in text.splitlines():
        m = _DEFINE.match(line)
        if m and m.group(1) in comments:
            line = f"{line}   // {comments[m.group(1)]}"
        lines.append(line)
    return "\n".join(lines) + "\n"


def assembled_source(cfg: ShaderConfig, stage: str = "frag", entry: str | None = None) -> str:
    """The preprocessed source of the configuration's program for `stage` ("vert" or "frag"), annotated."""
    from .. import SHADER_DIR
    from ..registry.param import ParamValues
    from .renderer import Renderer
    from .shaderlib import material_spec
    from ..registry.parameters import ALL

    if stage not in ("vert", "frag"):
        raise LookdevError(f"--stage must be vert or frag, got '{stage}'")
    defaults = ParamValues.defaults(ALL).values
    cfg = cfg.specialise(has_env=True, light_count=1, params=defaults)
    if entry is None:
        spec = Renderer.surface_spec(cfg)
    else:
        if not (SHADER_DIR / entry).is_file():
            raise LookdevError(f"--entry '{entry}': no such shader under shaders/ (e.g. surface.frag, "
                               "eval/direct.frag, report/montecarlo.frag)")
        spec = material_spec(entry, cfg)
    vertex, fragment = spec.sources(SHADER_DIR)
    source = vertex if stage == "vert" else fragment
    return annotate(source.text, define_comments(cfg))
