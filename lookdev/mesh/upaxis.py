"""The mesh's up axis. The world is +Y up (docs/conventions.md); a mesh authored Z-up (Blender's default export
of OBJ/STL/PLY, 3ds Max) is turned to it on load by a -90 degree rotation about +X:
(x, y, z) -> (x, z, -y), normals alike, so +Z becomes +Y and +Y becomes -Z (a right-handed rotation: the
mesh's front, -Y in Blender, faces the default camera on +Z). The framing (the unit bounding sphere about
the bounds' centre) is taken after the turn, so the camera frames the standing mesh.

glTF is +Y up by its specification: asking a glTF file for `z` is an error, not a silent double turn.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from ..errors import LookdevError

UP_AXES = ("y", "z")
Y_UP_FORMATS = (".gltf", ".glb")


def check_up(up: str, mesh_path: Path | str | None = None) -> str:
    if up not in UP_AXES:
        raise LookdevError(f"up axis must be one of {', '.join(UP_AXES)}, got {up!r}")
    if up == "z" and mesh_path is not None and Path(str(mesh_path)).suffix.lower() in Y_UP_FORMATS:
        raise LookdevError(f"'{Path(str(mesh_path)).name}': glTF is +Y up by its specification; "
                           "--up z does not apply to it")
    return up


def z_up_to_y_up(v: np.ndarray) -> np.ndarray:
    """(x, y, z) -> (x, z, -y): the -90 degree rotation about +X taking +Z to +Y."""
    v = np.asarray(v)
    return np.stack([v[..., 0], v[..., 2], -v[..., 1]], axis=-1).astype(v.dtype, copy=False)


def oriented(mesh, up: str):
    """The mesh turned to the +Y-up world from its `up` axis (the mesh itself when it is already +Y up)."""
    check_up(up, getattr(mesh, "path", None))
    if up == "y":
        return mesh
    # a new MeshData: its bounds (centre, radius) are measured afresh, on the turned positions; the framing's
    # offset turns with them, so that file_positions() are the file's positions turned
    return replace(mesh, positions=np.ascontiguousarray(z_up_to_y_up(mesh.positions)),
                   normals=np.ascontiguousarray(z_up_to_y_up(mesh.normals)),
                   source_center=z_up_to_y_up(np.asarray(mesh.source_center, np.float64)))
