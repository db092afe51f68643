"""Material and viewer presets: TOML files holding a subset of a scene's keys, read and written atomically."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from . import ROOT
from .errors import LookdevError
from .scene import Scene, apply_table, read_toml

PRESET_DIR = ROOT / "lookdev" / "presets"


def preset_path(name: str) -> Path:
    path = Path(name)
    if path.suffix == ".toml" or path.exists():
        return path
    bundled = PRESET_DIR / f"{name}.toml"
    if bundled.exists():
        return bundled
    known = ", ".join(sorted(p.stem for p in PRESET_DIR.glob("*.toml")))
    raise LookdevError(f"preset '{name}' not found (neither a file nor a bundled preset: {known})")


def load_preset(name: str, scene: Scene) -> Scene:
    path = preset_path(name)
    return apply_table(scene, read_toml(path), path)


def write_text_atomic(path: Path, text: str) -> None:
    """Write via a temporary file in the same folder and os.replace: a crash never leaves half a file."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise LookdevError(f"cannot write '{path}': folder '{folder}' does not exist")
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
