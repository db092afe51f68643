"""What the workers of one batch run share: derived data that is expensive to build (an environment's prefiltered
chain), built by the first worker that needs it and read by the others.

The executor (lookdev/batch/executor.py) makes a folder for a run of local processes (or a Dask `LocalCluster`, whose
workers are on the same machine), names it in each worker's RUN_CACHE_VARIABLE and removes it when the run ends.
Only processes of one run on one machine share it (same code, same driver), so an entry is never read by another
version or another GPU, and nothing outlives the run. Entries are named by the SHA-256 of everything they are
built from. Outside such a run (`lookdev render`, the viewer, `--jobs 1`) there is no folder and everything is
built in place.

A worker that needs an entry another worker is building waits for it instead of building it too: the builder
holds a claim file (its process id inside) while it builds; a waiter builds itself if the claim disappears
without an entry or its process is gone.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import time
from pathlib import Path
from typing import Callable

RUN_CACHE_VARIABLE = "LOOKDEV_RUN_CACHE"
POLL_SECONDS = 0.02


def folder() -> Path | None:
    value = os.environ.get(RUN_CACHE_VARIABLE)
    return Path(value) if value else None


def entry_path(kind: str, *parts: bytes | str) -> Path | None:
    """The entry of `kind` built from `parts` (bytes, or text such as a repr of the build's settings); None
    outside a run."""
    where = folder()
    if where is None:
        return None
    digest = hashlib.sha256()
    for part in parts:
        data = part.encode() if isinstance(part, str) else part
        digest.update(len(data).to_bytes(8, "little"))
        digest.update(data)
    return where / f"{kind}-{digest.hexdigest()}.bin"


def shared(path: Path | None, sizes: list[int], build: Callable[[], list[bytes]]) -> list[bytes]:
    """The chunks of `sizes` bytes stored at `path` by a worker of this run, or `build()`'s, stored there for the
    others. `path` None (no run): `build()`."""
    if path is None:
        return build()
    chunks = _read(path, sizes)
    while chunks is None:
        claim = path.with_suffix(".claim")
        try:
            fd = os.open(claim, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            if _claim_alive(claim):
                time.sleep(POLL_SECONDS)          # another worker builds it: wait rather than build it twice
            else:
                claim.unlink(missing_ok=True)     # its builder is gone; take the claim over
            chunks = _read(path, sizes)
            continue
        except OSError:                           # the folder is not usable: build here, share nothing
            return build()
        try:
            os.write(fd, str(os.getpid()).encode())
            os.close(fd)
            chunks = build()
            _write(path, chunks)
        finally:
            claim.unlink(missing_ok=True)
    return chunks


def _claim_alive(claim: Path) -> bool:
    try:
        text = claim.read_text()
        if not text:                              # being written this moment (or its writer died doing it)
            return time.time() - claim.stat().st_mtime < 5.0
        pid = int(text)
    except FileNotFoundError:
        return False
    except (OSError, ValueError):
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _read(path: Path, sizes: list[int]) -> list[bytes] | None:
    try:
        data = path.read_bytes()
    except OSError:
        return None
    if len(data) != sum(sizes):
        return None
    out, start = [], 0
    for size in sizes:
        out.append(data[start:start + size])
        start += size
    return out


def _write(path: Path, chunks: list[bytes]) -> None:
    """Atomically (a reader sees the whole entry or none); a failed write only costs the others a build."""
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".entry-")
    except OSError:
        return
    try:
        with os.fdopen(fd, "wb") as f:
            for chunk in chunks:
                f.write(chunk)
        os.replace(tmp, path)
    except OSError:
        Path(tmp).unlink(missing_ok=True)
