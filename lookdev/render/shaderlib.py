"""GLSL assembly: a preprocessor that injects defines after `#version`, includes each file once, keeps line
numbers right with `#line` and fails loudly; and a program cache keyed on a hashable configuration.

Every `#line` carries the file in its line number as well as its source-string number: file k's line n is
numbered `k * LINE_BASE + n`, because some drivers (Mesa) report source string 0 whatever `#line` says. A driver
message such as `0:300017(5): error: ...` is translated back to `material/diffuse.glsl:17: error: ...` by
`Source.translate_log`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

from .. import SHADER_DIR
from ..errors import ShaderError

_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*(//.*)?$')
_VERSION = re.compile(r"^\s*#\s*version\s+\d+")
_LOG_LINE = re.compile(r"^(\d+):(\d+)(\(\d+\))?:?\s*(.*)$")
# a define's name, or a function-like macro's `NAME(a, b)` (the registry's dispatch macros)
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\([A-Za-z_][A-Za-z0-9_]*(, [A-Za-z_][A-Za-z0-9_]*)*\))?$")
LINE_BASE = 100000
GENERATED_CONSTANTS = "constants.glsl"   # generated from lookdev/registry/constants.py, never read from disk
GENERATED_MODELS = "material/models.glsl"  # the models' own files (lookdev.registry.models.model_sources), generated


@dataclass
class Source:
    """Preprocessed GLSL text and the table mapping source-string numbers back to file names."""

    text: str
    files: list[str] = field(default_factory=list)

    def translate_log(self, log: str) -> str:
        """Rewrite `S:LINE(COL): msg` driver messages as `file:LINE: msg`."""
        out = []
        for line in log.splitlines():
            m = _LOG_LINE.match(line.strip())
            fid, number = divmod(int(m.group(2)), LINE_BASE) if m else (0, 0)
            if m and fid < len(self.files):
                out.append(f"{self.files[fid]}:{number}: {m.group(4)}")
            elif line.strip():
                out.append(line.strip())
        return "\n".join(out)


def _format_define(name: str, value: object) -> str:
    if not _NAME.match(name):
        raise ShaderError(f"invalid preprocessor define name {name!r}")
    return f"#define {name} {value}"


def preprocess(
    entry: str,
    defines: dict[str, object] | None = None,
    prelude: Iterable[str] = (),
    root: Path = SHADER_DIR,
    reader: Callable[[Path], str] | None = None,
) -> Source:
    """Assemble `entry` (a path relative to `root`) into one GLSL string.

    The entry must begin with `#version`; `defines` and then the `prelude` lines (generated declarations such as
    uniforms) are injected right after it, followed by `#line` so the entry's own numbering is preserved.
    Each `#include "file"` (relative to `root`) is expanded once; a second include of the same file expands to
    nothing, a cycle or a missing file raises ShaderError naming the including file and line.
    """
    read = reader or (lambda p: p.read_text(encoding="utf-8"))
    src = Source(text="")
    included: set[str] = set()
    out: list[str] = []

    def file_id(name: str) -> int:
        src.files.append(name)
        return len(src.files) - 1

    def load(name: str, where: str) -> list[str]:
        if name == GENERATED_CONSTANTS:
            from ..registry.constants import glsl_constants

            return glsl_constants().splitlines()
        if name == GENERATED_MODELS:
            from ..registry.models import model_sources

            return ["// generated: the declared models' own GLSL files (lookdev/registry/models.py)"] + \
                [f'#include "{source}"' for source in model_sources()]
        path = (root / name).resolve()
        try:
            return read(path).splitlines()
        except FileNotFoundError:
            raise ShaderError(f"{where}: cannot include '{name}': no such file under {root.name}/") from None
        except OSError as exc:
            raise ShaderError(f"{where}: cannot read '{name}': {exc.strerror}") from None

    def expand(name: str, lines: list[str], stack: tuple[str, ...], is_entry: bool) -> None:
        fid = file_id(name)
        start = 0
        if is_entry:
            if not lines or not _VERSION.match(lines[0]):
                raise ShaderError(f"{name}:1: a shader entry point must start with #version")
            out.append(lines[0])
            out.extend(_format_define(k, v) for k, v in (defines or {}).items())
            out.extend(prelude)
            start = 1
        out.append(f"#line {fid * LINE_BASE + start + 1} {fid}")
        for number, line in enumerate(lines[start:], start=start + 1):
            m = _INCLUDE.match(line)
            if m is None:
                if _VERSION.match(line):
                    raise ShaderError(f"{name}:{number}: #version is only allowed at the top of an entry point")
                out.append(line)
                continue
            child = m.group(1)
            if child in stack:
                chain = " -> ".join(stack + (child,))
                raise ShaderError(f"{name}:{number}: include cycle: {chain}")
            if child in included:
                out.append("")  # included once already: keep the line count
                continue
            included.add(child)
            expand(child, load(child, f"{name}:{number}"), stack + (child,), False)
            out.append(f"#line {fid * LINE_BASE + number + 1} {fid}")

    included.add(entry)
    expand(entry, load(entry, "program"), (entry,), True)
    src.text = "\n".join(out) + "\n"
    return src


def uniform_declarations(decls) -> list[str]:
    """`uniform <type> u_<name>;` for each parameter declaration (see lookdev.registry.param.Param)."""
    return [f"uniform {p.glsl_type} {p.uniform};" for p in decls]


@dataclass(frozen=True)
class ProgramSpec:
    """Everything a program is built from: entry files, defines, prelude lines (generated declarations) and any
    generated source files (name -> text, for `lookdev eval` expressions). Frozen and hashable: the spec *is* its
    cache key, so two callers asking for the same program share it and no caller chooses a key."""

    vertex: str
    fragment: str
    defines: tuple[tuple[str, str], ...] = ()
    prelude: tuple[str, ...] = ()
    generated: tuple[tuple[str, str], ...] = ()

    @classmethod
    def of(cls, vertex: str, fragment: str, defines: dict | None = None, prelude: Iterable[str] = (),
           generated: dict[str, str] | None = None) -> "ProgramSpec":
        return cls(vertex, fragment, tuple((k, str(v)) for k, v in (defines or {}).items()), tuple(prelude),
                   tuple((generated or {}).items()))

    @property
    def label(self) -> str:
        return f"{self.vertex} + {self.fragment}"

    def sources(self, root: Path) -> tuple[Source, Source]:
        """The preprocessed vertex and fragment sources (generated files read in place of files under root)."""
        generated = {(root / name).resolve(): text for name, text in self.generated}

        def reader(path: Path) -> str:
            return generated[path] if path in generated else path.read_text(encoding="utf-8")

        defines = dict(self.defines)
        return (preprocess(self.vertex, defines, self.prelude, root=root, reader=reader),
                preprocess(self.fragment, defines, self.prelude, root=root, reader=reader))


def material_spec(fragment: str, cfg, vertex: str = "render/fullscreen.vert") -> ProgramSpec:
    """The spec of a program that shades with the material of `cfg` (a lookdev.registry.config.ShaderConfig; the surface
    pass, `lookdev eval`, the Monte Carlo integrator): its defines and the uniforms of the parameters it reads."""
    from ..registry.config import used_param_decls

    return ProgramSpec.of(vertex, fragment, cfg.defines(), uniform_declarations(used_param_decls(cfg)))


_SHARED: dict[int, "ProgramCache"] = {}


def shared_cache(ctx) -> "ProgramCache":
    """The context's one program cache: the renderer, `lookdev eval` and the Monte Carlo integrator ask it."""
    cache = _SHARED.get(id(ctx))
    if cache is None or cache.ctx is not ctx:
        cache = _SHARED[id(ctx)] = ProgramCache(ctx)
    return cache


class ProgramCache:
    """Compiled programs keyed on their `ProgramSpec`.

    A value change never reaches this cache; a structural change looks its program up, compiling once.
    `compile_count` lets tests assert that value changes did not recompile.
    """

    def __init__(self, ctx, root: Path = SHADER_DIR):
        self.ctx = ctx
        self.root = root
        self.programs: dict[ProgramSpec, object] = {}
        self.sources: dict[ProgramSpec, tuple[Source, Source]] = {}
        self.compile_count = 0

    def get(self, spec: ProgramSpec):
        program = self.programs.get(spec)
        if program is None:
            program, sources = self.build(spec)
            self.programs[spec] = program
            self.sources[spec] = sources
        return program

    def build(self, spec: ProgramSpec):
        vs, fs = spec.sources(self.root)
        try:
            program = self.ctx.program(vertex_shader=vs.text, fragment_shader=fs.text)
        except Exception as exc:  # moderngl raises a plain Error carrying the driver log
            log = str(exc)
            stage, source = (vs, spec.vertex) if "vertex_shader" in log.split("\n", 1)[0] else (fs, spec.fragment)
            raise ShaderError(f"compiling {source}:\n{stage.translate_log(log)}") from None
        self.compile_count += 1
        return program, (vs, fs)

    def programs_including(self, changed_files: set[str]) -> list[ProgramSpec]:
        """The specs of the cached programs whose sources include any of `changed_files` (nothing is dropped)."""
        return [spec for spec, (vs, fs) in self.sources.items() if changed_files & (set(vs.files) | set(fs.files))]
