"""Paths a command reads and writes: one rule for outputs, and clear messages for paths that cannot be used.

The rule: every command collects every file it reads (scene, preset, mesh and the files the mesh references,
maps, environments, suites, goldens, compare inputs) and every path it will write, and calls
`refuse_overwriting_inputs` BEFORE any work. An output that is one of the inputs (the same existing file by
(st_dev, st_ino), so also through a symbolic or hard link; the same resolved path for files that do not exist
yet), the same file as another output, or a path inside a folder that is another output file, is an error
naming both. Paths are compared as files, never as strings.

`check_path_text` refuses a path whose component is longer than the file system allows (255 bytes) or whose
whole text is longer than PATH_MAX, with a message saying so (the OS error would be a traceback or a
misleading "no such file"); `check_input_file` gives a missing file, a folder and a device each their own message.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterable

from ..errors import AssetError, LookdevError

NAME_MAX = 255      # bytes in one path component (ext4, XFS, APFS, NTFS in UTF-16 units)
PATH_MAX = 4096     # bytes in a whole path, terminating NUL included (Linux)

Labelled = "dict[str, Path | None] | Iterable[tuple[str, Path | None]]"


def _short(text: str, n: int = 60) -> str:
    return text if len(text) <= n else text[:n // 2] + "..." + text[-n // 2:]


def _unusable(text: str) -> str | None:
    """Why a path's text cannot name a file on this system, or None."""
    raw = os.fsencode(text)
    if b"\0" in raw:
        return "the path holds a NUL character"
    if len(raw) >= PATH_MAX:
        return f"the path is {len(raw)} bytes long; the limit is {PATH_MAX - 1}"
    for part in Path(text).parts:
        n = len(os.fsencode(part))
        if n > NAME_MAX:
            return f"the name '{_short(part, 40)}' is {n} bytes long; a file or folder name may be at most {NAME_MAX} bytes"
    return None


def check_path_text(path, what: str) -> Path:
    """`path` as a Path, or an AssetError when a component or the whole path is too long for the file system."""
    text = os.fspath(path)
    reason = _unusable(text)
    if reason:
        raise AssetError(f"{what} '{_short(text)}': {reason}")
    return Path(text)


def expand_user(path) -> Path:
    """`~` and `~user` expanded where they name a home folder; otherwise the path as written (a file may be
    called `~x`: Path.expanduser raises RuntimeError for an unknown user)."""
    try:
        return Path(path).expanduser()
    except RuntimeError:
        return Path(path)


def check_input_file(path, what: str) -> Path:
    """An input that must be a regular file: a too-long name, a folder, a device and a missing file each get
    their own AssetError ('{path}: is a folder, not {what}')."""
    text = os.fspath(path)
    reason = _unusable(text)
    if reason:
        raise AssetError(f"{_short(text)}: {reason}")
    path = Path(text)
    if path.is_file():
        return path
    if path.is_dir():
        raise AssetError(f"{path}: is a folder, not {what}")
    if path.exists():
        raise AssetError(f"{path}: not a regular file (a device, pipe or socket), not {what}")
    raise AssetError(f"{path}: no such file")


def same_file(a: Path, b: Path) -> bool:
    """Whether two paths name the same existing file (links followed, hard links included)."""
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):
        return False


def _items(labelled) -> list[tuple[str, Path]]:
    pairs = labelled.items() if isinstance(labelled, dict) else labelled
    return [(label, Path(path)) for label, path in pairs if path is not None]


def _identity(path: Path) -> tuple | None:
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    return (st.st_dev, st.st_ino)


def _resolved(path: Path) -> str:
    return os.path.realpath(os.path.abspath(path))


def refuse_overwriting_inputs(outputs: Labelled, inputs: Labelled) -> None:
    """The one output rule (module docstring): raise LookdevError naming both paths when an output (label ->
    path) is an input, another output, or lies under another output file. None entries are skipped."""
    outs, ins = _items(outputs), _items(inputs)
    for label, path in outs + ins:
        check_path_text(path, label)
    by_identity, by_path = {}, {}
    for label, path in ins:
        ident = _identity(path)
        if ident is not None:
            by_identity.setdefault(ident, (label, path))
        by_path.setdefault(_resolved(path), (label, path))
    seen_identity, seen_path = {}, {}
    for label, out in outs:
        if out.is_dir():
            raise LookdevError(f"{label} '{out}' is a folder; give a file name")
        ident, resolved = _identity(out), _resolved(out)
        hit = by_identity.get(ident) if ident is not None else None
        hit = hit or by_path.get(resolved)
        if hit is not None:
            in_label, source = hit
            raise LookdevError(f"{label} '{out}' is the {in_label} '{source}': refusing to overwrite an input; "
                               "choose another output file")
        other = (seen_identity.get(ident) if ident is not None else None) or seen_path.get(resolved)
        if other is not None:
            raise LookdevError(f"{label} '{out}' and {other[0]} '{other[1]}' are the same file")
        if ident is not None:
            seen_identity[ident] = (label, out)
        seen_path[resolved] = (label, out)
    for label, out in outs:                  # a file written where another output needs a folder
        for parent in Path(_resolved(out)).parents:
            other = seen_path.get(str(parent))
            if other is not None:
                raise LookdevError(f"{label} '{out}' would be written inside {other[0]} '{other[1]}', which is a "
                                   "file this command writes; rename one of them")
