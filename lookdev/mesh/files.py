"""The files a mesh file references, so that no output is written over one of them (lookdev.io.paths).

    glTF / GLB    buffers[].uri and images[].uri that are not data: URIs (percent-decoded, relative to the file)
    OBJ           each `mtllib` file, and in each MTL every texture statement (map_Kd, map_Ks, map_Bump, bump,
                  norm, disp, decal, refl, map_*): its file name after the options, with backslashes read as
                  folder separators (as Blender does), relative to the MTL's folder and to the OBJ's folder, and
                  its bare name in those folders (trimesh's resolver falls back to it)

Only candidates that exist as regular files are returned: a name that resolves to nothing cannot be
overwritten. The lists are read with no decoding of images or buffers; a file that cannot be parsed references
nothing here (the mesh loader reports what is wrong with it).
"""

from __future__ import annotations

import struct
from pathlib import Path
from urllib.parse import unquote

from ..errors import AssetError
from .obj_material import candidates as _candidates, strip_options

MAX_HEADER = 64 << 20            # a glTF JSON larger than this is not read here (the loader judges it)
_MTL_FILE_KEYS = {"bump", "norm", "disp", "decal", "refl"}


def referenced_files(mesh: Path) -> list[tuple[str, Path]]:
    """(label, path) of each existing file `mesh` references; labels name the kind and the mesh."""
    mesh = Path(mesh)
    ext = mesh.suffix.lower()
    try:
        if ext in (".gltf", ".glb"):
            found = _gltf(mesh)
        elif ext == ".obj":
            found = _obj(mesh)
        else:
            return []
    except (OSError, ValueError, UnicodeDecodeError, struct.error, RecursionError, AssetError):
        return []
    out, seen = [], set()
    for label, path in found:
        try:
            if not path.is_file():
                continue
        except (OSError, ValueError):
            continue
        key = str(path.resolve())
        if key not in seen:
            seen.add(key)
            out.append((f"{label} of the mesh '{mesh.name}'", path))
    return out


def _gltf(path: Path) -> list[tuple[str, Path]]:
    from .gltf_file import read_header

    header = read_header(path, MAX_HEADER)
    out = []
    for key, label in (("buffers", "glTF buffer"), ("images", "glTF image")):
        entries = header.get(key)
        if not isinstance(entries, list):
            continue
        for entry in entries:
            uri = entry.get("uri") if isinstance(entry, dict) else None
            if isinstance(uri, str) and uri and not uri.startswith("data:") and "://" not in uri:
                out.append((label, path.parent / unquote(uri)))
    return out


def _lines(path: Path) -> list[str]:
    if path.stat().st_size > MAX_HEADER * 4:
        return []
    return path.read_bytes().decode("utf-8", errors="replace").splitlines()


def _obj(path: Path) -> list[tuple[str, Path]]:
    out = []
    for line in _lines(path):
        stripped = line.strip()
        if not stripped.lower().startswith("mtllib"):
            continue
        rest = stripped[6:].strip()
        names = {rest, *rest.split()}
        for name in names:
            for mtl in _candidates(name, [path.parent]):
                out.append(("MTL file", mtl))
                try:
                    if mtl.is_file():
                        out += _mtl(mtl, path.parent)
                except OSError:
                    continue
    return out


def _mtl(mtl: Path, obj_folder: Path) -> list[tuple[str, Path]]:
    out = []
    folders = [mtl.parent] if mtl.parent == obj_folder else [mtl.parent, obj_folder]
    for line in _lines(mtl):
        tokens = line.strip().split()
        if len(tokens) < 2:
            continue
        key = tokens[0].lower()
        if key.startswith("map_") or key in _MTL_FILE_KEYS:
            name = strip_options(" ".join(tokens[1:]))
            for candidate in _candidates(name, folders) + _candidates(tokens[-1], folders):
                out.append((f"MTL texture ({tokens[0]})", candidate))
    return out
