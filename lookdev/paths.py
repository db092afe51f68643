"""Output paths against input paths: no command writes over a file it reads.

An output that resolves to one of the command's inputs (the same file, also through a symbolic or hard link) is
refused before any work is done, with a message naming both. Paths that do not exist yet cannot collide.
"""

from __future__ import annotations

import os
from pathlib import Path

from .errors import LookdevError


def same_file(a: Path, b: Path) -> bool:
    """Whether two paths name the same existing file (links followed, hard links included)."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def refuse_overwriting_inputs(outputs: dict[str, Path | None], inputs: dict[str, Path | None]) -> None:
    """Raise LookdevError if an output (label -> path) is the same file as an input (label -> path).
    None entries are skipped."""
    for out_label, out in outputs.items():
        if out is None:
            continue
        for in_label, source in inputs.items():
            if source is not None and same_file(Path(out), Path(source)):
                raise LookdevError(f"{out_label} '{out}' is the {in_label} '{source}': refusing to overwrite an "
                                   "input; choose another output file")


def scene_inputs(args, scene) -> dict[str, Path | None]:
    """The files a scene command reads: the scene and preset files, the mesh and the environment."""
    from .presets import preset_path

    preset = None
    if getattr(args, "preset", None):
        try:
            preset = preset_path(args.preset)
        except LookdevError:
            preset = None
    return {"scene file": Path(args.scene) if getattr(args, "scene", None) else None,
            "preset file": preset, "mesh": scene.mesh_path(), "environment": scene.environment_path()}
