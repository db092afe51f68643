"""A proxy mesh for interaction: a decimated copy of a heavy mesh that the geometry pass draws while the camera
moves, so that a software rasteriser keeps its frame rate (on llvmpipe the shader ball's 55k-triangle
geometry pass costs about as much as the rest of the frame, whatever the resolution).

The proxy is the mesh welded by position (split normals would tear it apart along every seam), reduced by
quadric edge collapse (Garland and Heckbert 1997, "Surface Simplification Using Quadric Error Metrics",
SIGGRAPH; the `fast-simplification` implementation) to about `PROXY_TRIANGLES` triangles, with smooth
normals. It is framed exactly as the full mesh (the renderer uses the full mesh's centre and radius), so the
switch back to the full mesh when the interaction stops changes detail, never framing.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .load import MeshData, _weld_inverse, smooth_normals

PROXY_TRIANGLES = 16000
MIN_REDUCTION = 2.0          # a mesh gets a proxy only when it has at least this many times more triangles


def proxy_mesh(mesh: MeshData, triangles: int = PROXY_TRIANGLES) -> MeshData | None:
    """A decimated copy of `mesh` with about `triangles` triangles, or None when `mesh` is light enough."""
    if mesh.triangles < MIN_REDUCTION * triangles:
        return None
    import fast_simplification

    weld = _weld_inverse(mesh.positions)
    count = int(weld.max()) + 1
    points = np.zeros((count, 3), np.float64)
    points[weld] = mesh.positions
    faces = weld[mesh.indices]
    faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])]
    points, faces = fast_simplification.simplify(points, faces.astype(np.int32), target_count=int(triangles))
    if len(faces) == 0:
        return None
    positions = np.ascontiguousarray(points, np.float32)
    normals, ok = smooth_normals(positions, faces)
    normals[~ok] = (0.0, 1.0, 0.0)
    return replace(mesh, positions=positions, normals=np.ascontiguousarray(normals, np.float32),
                   indices=np.ascontiguousarray(faces, np.uint32), name=f"{mesh.name} (proxy)",
                   normals_source="computed", fixed_normals=int((~ok).sum()))
