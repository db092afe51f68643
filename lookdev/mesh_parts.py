"""Per-vertex attributes beyond positions and normals: texture coordinates (and, later, tangents and parts).

`lookdev.mesh` flattens a file's triangle meshes in scene-graph order; `texcoords` walks the same geometries in the
same order and concatenates their UVs, so row i of the UVs belongs to vertex i of `MeshData`.

UV convention: v = 0 at the bottom of the image (OpenGL, OBJ). trimesh already converts glTF's top-left origin
to it on load, so every format arrives the same way. A mesh has UVs only when every one of its parts has them
(a map on a mesh without UVs is an error naming the mesh, `lookdev.renderer`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import trimesh


def _triangle_geometries(loaded) -> list[trimesh.Trimesh]:
    """The triangle meshes `lookdev.mesh._parts` keeps, in its order (point clouds and empty meshes skipped)."""
    if isinstance(loaded, trimesh.Scene):
        items = [loaded.geometry[loaded.graph[node][1]] for node in loaded.graph.nodes_geometry]
    else:
        items = [loaded]
    return [g for g in items if isinstance(g, trimesh.Trimesh) and len(g.faces) > 0]


def texcoords(loaded) -> np.ndarray | None:
    """float32 (n, 2) UVs of every vertex, or None when any part has none."""
    uvs = []
    for geometry in _triangle_geometries(loaded):
        uv = getattr(geometry.visual, "uv", None)
        if uv is None or np.shape(uv) != (len(geometry.vertices), 2):
            return None
        uvs.append(np.asarray(uv, dtype=np.float64))
    if not uvs:
        return None
    out = np.concatenate(uvs).astype(np.float32)
    return out if np.isfinite(out).all() else None


def with_texcoords(mesh, loaded):
    """`mesh` (built from `loaded` by lookdev.mesh) with its UVs attached when the file has them."""
    uv = texcoords(loaded)
    if uv is None or len(uv) != len(mesh.positions):
        return mesh
    return replace(mesh, uvs=np.ascontiguousarray(uv))
