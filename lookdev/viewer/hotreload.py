"""Hot reload of shaders: mtime polling of the shader tree and a program cache that recompiles what changed.

`ShaderWatcher.poll()` returns the files (relative to the shader root, posix separators, the names
`Source.files` records) whose modification time or size changed, appeared or disappeared since the last poll.

`ReloadingProgramCache` is the foundation's `ProgramCache` that remembers how each program was built, so
`reload(changed)` can rebuild exactly the programs that include a changed file:

* a successful rebuild replaces the program (the old one is handed to `on_replace` then released);
* a failed rebuild keeps the last good program drawing and records the error, whose text names the user's file
  and line (`material/diffuse.glsl:17: error: ...`, translated by `Source.translate_log`);
* a program that has never compiled raises its error from `get` without recompiling every frame; the next
  change under the root retries it.

Slider values live in the viewer state, never in the cache: a reload keeps every one of them.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from ..errors import ShaderError
from ..render.shaderlib import ProgramCache, ProgramSpec

SHADER_SUFFIXES = (".glsl", ".vert", ".frag", ".comp", ".geom", ".tesc", ".tese")


class ShaderWatcher:
    """Polls the modification times of every shader file under `root`; cheap enough for every frame."""

    def __init__(self, root: Path, interval_s: float = 0.25):
        self.root = Path(root)
        self.interval_s = interval_s
        self._last_poll = 0.0
        self.snapshot = self._scan()

    def _scan(self) -> dict[str, tuple[int, int]]:
        out = {}
        for dirpath, _, files in os.walk(self.root):
            for name in files:
                if not name.endswith(SHADER_SUFFIXES):
                    continue
                path = Path(dirpath) / name
                try:
                    st = path.stat()
                except OSError:      # removed between walk and stat
                    continue
                out[path.relative_to(self.root).as_posix()] = (st.st_mtime_ns, st.st_size)
        return out

    def poll(self, force: bool = False) -> set[str]:
        now = time.monotonic()
        if not force and now - self._last_poll < self.interval_s:
            return set()
        self._last_poll = now
        current = self._scan()
        changed = {k for k in current.keys() | self.snapshot.keys() if current.get(k) != self.snapshot.get(k)}
        self.snapshot = current
        return changed


SHORT_DEFINE = 12       # a define whose value is longer (a function-like macro's body) does not name a variant


def variant_names(specs) -> dict:
    """A name for each program spec: its files, and where several specs share them, the defines that tell them
    apart (`DIFFUSE_MODE=4, SH_DIFFUSE_MODE=2`: plain values only, not the bodies of function-like macros, nor
    the defines they all share); `variant k` where only such bodies or the prelude differ."""
    by_label: dict[str, list] = {}
    for spec in specs:
        by_label.setdefault(spec.label, []).append(spec)
    names = {}
    for label, group in by_label.items():
        if len(group) == 1:
            names[group[0]] = label
            continue
        values = [{k: v for k, v in spec.defines if "(" not in k and len(v) <= SHORT_DEFINE} for spec in group]
        keys = sorted({k for v in values for k in v})
        differ = [k for k in keys if len({v.get(k) for v in values}) > 1]
        for n, (spec, v) in enumerate(zip(group, values), 1):
            told = ", ".join(f"{k}={v[k]}" if k in v else f"no {k}" for k in differ)
            names[spec] = f"{label} ({told or f'variant {n}'})"
    return names


def grouped_errors(errors: dict) -> list[tuple[list, str]]:
    """Identical messages once, each with the program specs that hit it, in the order they were first met: a
    broken include fails every variant that includes it with one message, which is shown once."""
    groups: dict[str, list] = {}
    for spec, message in errors.items():
        groups.setdefault(message, []).append(spec)
    return [(specs, message) for message, specs in groups.items()]


def errors_text(errors: dict, names: dict | None = None) -> str | None:
    """The errors as the interface shows them: each message once, headed by the program variants it hit, each
    by its name in `names` (the viewer names its lanes' programs by their lanes) or else by `variant_names`.
    `errors`: ProgramSpec -> message."""
    names = {**variant_names(errors), **(names or {})}
    parts = []
    for specs, message in grouped_errors(errors):
        head = names[specs[0]] if len(specs) == 1 else (f"{len(specs)} program variants: "
                                                          + "; ".join(names[s] for s in specs))
        parts.append(f"[{head}] {message}")
    return "\n\n".join(parts) if parts else None


@dataclass
class ReloadReport:
    changed: set[str]
    recompiled: list[ProgramSpec] = field(default_factory=list)
    failed: dict[ProgramSpec, str] = field(default_factory=dict)

    def summary(self) -> str:
        names = ", ".join(sorted(self.changed))
        if self.failed:
            return (f"{names}: {len(self.failed)} program(s) failed to compile, last good kept running; "
                    f"{len(self.recompiled)} recompiled")
        return f"{names}: {len(self.recompiled)} program(s) recompiled"


class ReloadingProgramCache(ProgramCache):
    def __init__(self, ctx, root: Path | None = None, on_replace: Callable | None = None):
        if root is None:
            super().__init__(ctx)
        else:
            super().__init__(ctx, Path(root))
        self.errors: dict[ProgramSpec, str] = {}       # spec -> error of the latest failed build (last good kept)
        self.never_built: dict[ProgramSpec, str] = {}  # spec -> error; no good program to fall back on
        self.on_replace = on_replace
        self.generation = 0                            # bumps whenever a program is replaced
        self.reloads = 0

    def get(self, spec: ProgramSpec):
        program = self.programs.get(spec)
        if program is not None:
            return program
        if spec in self.never_built:
            raise ShaderError(self.never_built[spec])
        try:
            program = super().get(spec)
        except ShaderError as exc:
            self.never_built[spec] = str(exc)
            raise
        return program

    def reload(self, changed: set[str]) -> ReloadReport:
        """Rebuild the programs that include a changed file; keep the last good one where a rebuild fails."""
        report = ReloadReport(set(changed))
        if not changed:
            return report
        self.reloads += 1
        self.never_built.clear()        # their include lists may be unknown (a missing file): retry them all
        for spec in self.programs_including(set(changed)):
            try:
                program, sources = self.build(spec)
            except ShaderError as exc:
                self.errors[spec] = str(exc)
                report.failed[spec] = str(exc)
                continue
            old = self.programs[spec]
            self.programs[spec] = program
            self.sources[spec] = sources
            self.errors.pop(spec, None)
            report.recompiled.append(spec)
            self.generation += 1
            if self.on_replace is not None:
                self.on_replace(old)
            old.release()
        return report

    def error_text(self, names: dict | None = None) -> str | None:
        """Every current error once, headed by the programs it hit (`errors_text`, `names` as there): what the
        interface shows."""
        return errors_text({**self.never_built, **self.errors}, names)
