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

    def error_text(self) -> str | None:
        """Every current error, each headed by its program: what the interface shows."""
        parts = [f"[{spec.label}] {msg}" for spec, msg in {**self.never_built, **self.errors}.items()]
        return "\n\n".join(parts) if parts else None
