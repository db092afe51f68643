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
from ..shaderlib import ProgramCache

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
    recompiled: list[tuple] = field(default_factory=list)
    failed: dict[tuple, str] = field(default_factory=dict)

    def summary(self) -> str:
        names = ", ".join(sorted(self.changed))
        if self.failed:
            return (f"{names}: {len(self.failed)} program(s) failed to compile, last good kept running; "
                    f"{len(self.recompiled)} recompiled")
        return f"{names}: {len(self.recompiled)} program(s) recompiled"


def key_label(key: tuple) -> str:
    vertex, fragment, _ = key
    return f"{vertex} + {fragment}"


class ReloadingProgramCache(ProgramCache):
    def __init__(self, ctx, root: Path | None = None, on_replace: Callable | None = None):
        if root is None:
            super().__init__(ctx)
        else:
            super().__init__(ctx, Path(root))
        self.build_args: dict[tuple, tuple[dict, list[str]]] = {}
        self.errors: dict[tuple, str] = {}          # key -> error of the latest failed build (last good kept)
        self.never_built: dict[tuple, str] = {}     # key -> error; no good program to fall back on
        self.on_replace = on_replace
        self.generation = 0                         # bumps whenever a program is replaced
        self.reloads = 0

    def get(self, vertex: str, fragment: str, key: tuple, defines: dict, prelude: list[str]):
        full_key = (vertex, fragment, key)
        program = self.programs.get(full_key)
        if program is not None:
            return program
        if full_key in self.never_built:
            raise ShaderError(self.never_built[full_key])
        self.build_args[full_key] = (dict(defines), list(prelude))
        try:
            program = super().get(vertex, fragment, key, defines, prelude)
        except ShaderError as exc:
            self.never_built[full_key] = str(exc)
            raise
        return program

    def reload(self, changed: set[str]) -> ReloadReport:
        """Rebuild the programs that include a changed file; keep the last good one where a rebuild fails."""
        report = ReloadReport(set(changed))
        if not changed:
            return report
        self.reloads += 1
        self.never_built.clear()        # their include lists may be unknown (a missing file): retry them all
        for full_key in self.invalidate(set(changed)):
            vertex, fragment, _ = full_key
            defines, prelude = self.build_args.get(full_key, ({}, []))
            try:
                program, sources = self.build(vertex, fragment, defines, prelude)
            except ShaderError as exc:
                self.errors[full_key] = str(exc)
                report.failed[full_key] = str(exc)
                continue
            old = self.programs[full_key]
            self.programs[full_key] = program
            self.sources[full_key] = sources
            self.errors.pop(full_key, None)
            report.recompiled.append(full_key)
            self.generation += 1
            if self.on_replace is not None:
                self.on_replace(old)
            old.release()
        return report

    def error_text(self) -> str | None:
        """Every current error, each headed by its program: what the interface shows."""
        parts = [f"[{key_label(k)}] {msg}" for k, msg in {**self.never_built, **self.errors}.items()]
        return "\n\n".join(parts) if parts else None
