"""The user's cache of environment-derived data (the prefiltered chain, SH coefficients, the irradiance table, the
env_lights split), so that a render does not rebuild what an earlier run built from the same environment.

Where: $XDG_CACHE_HOME/lookdev, else ~/.cache/lookdev (the XDG base directory rule). `--no-cache` (or
NO_CACHE_VARIABLE set to 1 in the environment) reads and writes nothing there.

Keys: an entry is named by the SHA-256 of everything that produces it: the data it is built from (the
environment's radiance, as decoded, so the same file under another name is one entry and an edited file is
another), the build's parameters, lookdev's version, the source text of the code and shaders that build it, and,
for what the GPU builds, the GL renderer string (another driver rounds otherwise).

A loaded mesh (lookdev/mesh/cache.py, keyed by its file's bytes and the loader's code) and the models'
pre-integrated tables (lookdev/render/resources.py `cached_table`) are kept here too.

Safe under concurrent runs: an entry is written to a temporary file in the folder and renamed over its name
(os.replace), so a reader sees a whole entry or none; two runs that miss at once both build and the last rename
wins (the same bytes). Each entry carries the SHA-256 of its payload: a truncated or corrupt entry is ignored,
removed and rebuilt. Bounded: after a write, the least recently used entries (a hit refreshes its time) are
removed while the folder holds more than MAX_BYTES.
"""

from __future__ import annotations

import hashlib
import io
import os
import tempfile
import zipfile
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

NO_CACHE_VARIABLE = "LOOKDEV_NO_CACHE"
MAX_BYTES = 256 << 20
MAGIC = b"LKDCACH1"


def disabled() -> bool:
    return os.environ.get(NO_CACHE_VARIABLE, "") not in ("", "0")


def folder() -> Path:
    base = os.environ.get("XDG_CACHE_HOME", "")
    root = Path(base) if base and os.path.isabs(base) else Path.home() / ".cache"
    return root / "lookdev"


def code_key(files: Iterable[str]) -> str:
    """lookdev's version and the text of the Python `files` that build an entry (each caller passes its own
    `__file__`): an entry built by other code is another entry. A file that cannot be read is an error, never a
    key that ignores the code."""
    from .. import __version__

    digest = hashlib.sha256(__version__.encode())
    for name in files:
        path = Path(name).resolve()
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def program_key(programs, spec) -> str:
    """The preprocessed GLSL of a program (includes and generated constants expanded): a shader edit is
    another entry."""
    vs, fs = spec.sources(programs.root)
    return hashlib.sha256((vs.text + "\0" + fs.text).encode()).hexdigest()


def entry_path(kind: str, parts: Iterable[bytes | str]) -> Path:
    digest = hashlib.sha256()
    for part in parts:
        data = part.encode() if isinstance(part, str) else bytes(part)
        digest.update(len(data).to_bytes(8, "little"))
        digest.update(data)
    return folder() / f"{kind}-{digest.hexdigest()}.bin"


def cached(kind: str, parts: Iterable[bytes | str], sizes: list[int],
           build: Callable[[], list[bytes]]) -> list[bytes]:
    """The chunks of `sizes` bytes stored under (kind, parts), or `build()`'s, then stored (module docstring)."""
    if disabled():
        return build()
    path = entry_path(kind, parts)
    chunks = read_entry(path, sizes)
    if chunks is not None:
        return chunks
    chunks = build()
    if [len(c) for c in chunks] == list(sizes):
        write_entry(path, chunks)
    return chunks


def cached_arrays(kind: str, parts: Iterable[bytes | str],
                  build: Callable[[], dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """Named arrays stored under (kind, parts) (an .npz payload, no pickles), or `build()`'s, then stored."""
    if disabled():
        return build()
    path = entry_path(kind, parts)
    chunks = read_entry(path, None)
    if chunks is not None:
        try:
            with np.load(io.BytesIO(chunks[0]), allow_pickle=False) as data:
                return {name: data[name] for name in data.files}
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):   # a whole entry of another layout
            pass
    arrays = build()
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    write_entry(path, [buffer.getvalue()])
    return arrays


def array_digest(array: np.ndarray) -> bytes:
    """SHA-256 of an array's shape, type and bytes (the content part of a key)."""
    a = np.ascontiguousarray(array)
    digest = hashlib.sha256(repr((a.shape, a.dtype.str)).encode())
    digest.update(memoryview(a).cast("B"))
    return digest.digest()


def read_entry(path: Path, sizes: list[int] | None) -> list[bytes] | None:
    """The entry's chunks (sizes None: one, its whole payload), or None when it is missing, of another size, or
    corrupt (then it is removed)."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    payload = data[len(MAGIC) + 32:]
    sizes = [len(payload)] if sizes is None else sizes
    if data[:len(MAGIC)] != MAGIC or len(payload) != sum(sizes) \
            or hashlib.sha256(payload).digest() != data[len(MAGIC):len(MAGIC) + 32]:
        try:
            path.unlink()
        except OSError:
            pass
        return None
    try:
        os.utime(path)                      # least recently used goes first
    except OSError:
        pass
    out, start = [], 0
    for size in sizes:
        out.append(payload[start:start + size])
        start += size
    return out


def write_entry(path: Path, chunks: list[bytes]) -> None:
    """Atomically (temporary file, then os.replace), then evict past MAX_BYTES; a cache that cannot be written
    costs the next run a build, never this one's result."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".entry-", suffix=".tmp")
    except OSError:
        return
    try:
        with os.fdopen(fd, "wb") as f:
            payload = hashlib.sha256()
            for chunk in chunks:
                payload.update(chunk)
            f.write(MAGIC + payload.digest())
            for chunk in chunks:
                f.write(chunk)
        os.replace(tmp, path)
    except OSError:
        Path(tmp).unlink(missing_ok=True)
        return
    evict(path.parent)


def evict(where: Path, limit: int | None = None) -> None:
    """Remove the least recently used entries while the folder holds more than `limit` (MAX_BYTES) bytes."""
    limit = MAX_BYTES if limit is None else limit
    entries = []
    for p in where.glob("*.bin"):
        try:
            st = p.stat()
        except OSError:
            continue
        entries.append((st.st_mtime, st.st_size, p))
    total = sum(size for _, size, _ in entries)
    for _, size, p in sorted(entries):
        if total <= limit:
            break
        try:
            p.unlink()
        except OSError:
            continue
        total -= size


def add_no_cache_argument(p) -> None:
    """The `--no-cache` flag of every command that builds environment-derived data."""
    p.add_argument("--no-cache", action="store_true",
                   help="neither read nor write the cache of environment-derived data (lookdev/environment/cache.py)")
