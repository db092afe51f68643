"""A loaded mesh kept in the user's cache between runs (the cache of lookdev/environment/cache.py: same folder,
same atomic writes, checksums, size bound and `--no-cache`), so that a render of a mesh an earlier run loaded
needs neither trimesh's import nor its parse.

trimesh stays the loader: an entry holds what `lookdev.mesh.load` built from trimesh's result (positions, normals,
indices, UVs after validation, framing and smoothing, the parts' names and ranges), never a mesh of its own making.

Key: the SHA-256 of the file's bytes (the same file under another name is one entry, an edited file another), its
format, trimesh's version and lookdev's code key (the text of the loader's modules and of this one). Only a load
that read nothing but the file itself is stored: no other file read (an OBJ's MTL or textures), no note, no part
material; anything else depends on more than the key and is loaded afresh every time. The name and path are the
caller's, not the entry's. An entry that fails its checksum or does not hold a well-formed mesh is removed and
rebuilt. A mesh whose entry would pass MAX_ENTRY is not stored.
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
from pathlib import Path
from typing import Callable

import numpy as np

CACHED_FORMATS = (".ply", ".stl", ".obj")      # read by trimesh; glTF is read by lookdev.mesh.gltf_file
LAYOUT = "mesh-1"
MAX_ENTRY = 64 << 20      # a mesh whose entry would pass this is loaded afresh (the cache holds 256 MB in all)
_ARRAYS = ("positions", "normals", "indices", "source_center", "source_radius", "fixed_normals")


def _trimesh_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("trimesh")
    except PackageNotFoundError:          # a trimesh without metadata: its own module says
        import trimesh

        return trimesh.__version__


def _key(path: Path) -> list[bytes | str]:
    """The entry's key parts; the file is hashed as it is read, in blocks (never whole in memory)."""
    from ..environment.cache import code_key
    from . import load, parts

    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return [LAYOUT, path.suffix.lower(), digest.digest(), _trimesh_version(),
            code_key([load.__file__, parts.__file__, __file__])]


def storable(mesh) -> bool:
    """Whether a load result depends on the file's bytes alone (module docstring)."""
    own = {Path(mesh.path).resolve()} if mesh.path is not None else set()
    return (not mesh.notes and all(Path(s).resolve() in own for s in mesh.sources)
            and all(p.material is None for p in mesh.parts))


def encode(mesh) -> bytes:
    meta = {"normals_source": mesh.normals_source, "sources": bool(mesh.sources),   # () or (the file itself,)
            "parts": [[p.name, int(p.start), int(p.count)] for p in mesh.parts]}
    arrays = {"positions": mesh.positions, "normals": mesh.normals, "indices": mesh.indices,
              "source_center": np.asarray(mesh.source_center, np.float64),
              "source_radius": np.float64(mesh.source_radius), "fixed_normals": np.int64(mesh.fixed_normals),
              "meta": np.frombuffer(json.dumps(meta).encode(), np.uint8)}
    if mesh.uvs is not None:
        arrays["uvs"] = mesh.uvs
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return buffer.getvalue()


def decode(payload: bytes, path: Path):
    """The MeshData of an entry, named by `path`; None when the entry is not a well-formed mesh."""
    from .load import MeshData
    from .parts import Part

    try:
        with np.load(io.BytesIO(payload), allow_pickle=False) as data:
            a = {name: data[name] for name in data.files}
        meta = json.loads(a["meta"].tobytes().decode())
        positions, normals, indices, uvs = a["positions"], a["normals"], a["indices"], a.get("uvs")
        n = len(positions)
        ok = (positions.dtype == np.float32 and positions.shape == (n, 3) and normals.dtype == np.float32
              and normals.shape == (n, 3) and indices.dtype == np.uint32 and indices.ndim == 2
              and indices.shape[1] == 3 and len(indices) > 0 and int(indices.max()) < n
              and (uvs is None or (uvs.dtype == np.float32 and uvs.shape == (n, 2)))
              and a["source_center"].shape == (3,) and all(k in a for k in _ARRAYS))
        parts = tuple(Part(str(name), int(start), int(count)) for name, start, count in meta["parts"])
        if not ok or (parts and sum(p.count for p in parts) != n):
            return None
        return MeshData(positions=positions, normals=normals, indices=indices, name=path.stem, path=path,
                        normals_source=str(meta["normals_source"]), fixed_normals=int(a["fixed_normals"]),
                        uvs=uvs, parts=parts, sources=(path,) if meta["sources"] else (),
                        source_center=a["source_center"],
                        source_radius=float(a["source_radius"]))
    except (OSError, ValueError, KeyError, TypeError, EOFError, UnicodeDecodeError, AttributeError,
            zipfile.BadZipFile):
        return None


def cached_mesh(path: Path, build: Callable[[], object]):
    """The mesh of `path` from the cache, else `build()`'s (trimesh's, through lookdev.mesh.load), stored when it
    is storable. With the cache disabled, `build()`."""
    from ..environment.cache import disabled, entry_path, read_entry, write_entry

    if disabled():
        return build()
    try:
        entry = entry_path("mesh", _key(path))
    except OSError:
        return build()                    # build() names the problem
    chunks = read_entry(entry, None)
    if chunks is not None:
        mesh = decode(chunks[0], path)
        if mesh is not None:
            return mesh
        entry.unlink(missing_ok=True)     # a well-formed entry that holds no mesh: rebuilt
    mesh = build()
    if storable(mesh):
        payload = encode(mesh)
        if len(payload) <= MAX_ENTRY:
            write_entry(entry, [payload])
    return mesh
