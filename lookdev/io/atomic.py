"""Atomic writes: every file lookdev writes goes through a temporary file in the destination's folder that
replaces the destination only once it is complete, so a crash or an error never leaves half a file and never
clobbers an existing one. The result gets the permissions a plain `open()` would give (0666 less the umask).

Temporary files are named `.<name>.lookdev-<pid>-<random><suffix>`. A process killed during a write (kill -9)
cannot remove its own; the next write of the same destination removes every such file whose process is gone."""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

_TAG = "lookdev-"

from ..errors import LookdevError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_target(path: Path, suffix: str = ".tmp") -> Iterator[Path]:
    """Yield a temporary path next to `path` to write; on success it replaces `path`, on failure it is removed."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise LookdevError(f"cannot write '{path}': folder '{folder}' does not exist")
    remove_stale_temporaries(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.{_TAG}{os.getpid()}-", suffix=suffix)
    except OSError as exc:
        raise LookdevError(f"cannot write '{path}': {exc.strerror}") from None
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return pid > 0          # PermissionError: another user's live process
    return True


def remove_stale_temporaries(path: Path) -> int:
    """Remove the temporary files of writes of `path` whose writing process no longer runs; returns the count."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    prefix = f".{path.name}.{_TAG}"
    removed = 0
    try:
        candidates = [p for p in folder.iterdir() if p.name.startswith(prefix)]
    except OSError:
        return 0
    for candidate in candidates:
        pid_text = candidate.name[len(prefix):].split("-", 1)[0]
        if not pid_text.isdigit() or _alive(int(pid_text)):
            continue
        try:
            candidate.unlink()
            removed += 1
        except OSError:
            pass
    return removed


def write_text_atomic(path: Path, text: str) -> None:
    with atomic_target(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_bytes_atomic(path: Path, data: bytes) -> None:
    with atomic_target(path) as tmp:
        tmp.write_bytes(data)
