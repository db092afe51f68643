"""Per-vertex attributes beyond positions and normals: texture coordinates and tangent frames.

`lookdev.mesh.load` flattens a file's triangle meshes in scene-graph order; `texcoords` walks the same geometries in the
same order and concatenates their UVs, so row i of the UVs belongs to vertex i of `MeshData`.

UV convention: v = 0 at the bottom of the image (OpenGL, OBJ). trimesh converts glTF's top-left origin to it on
load, and so does lookdev.mesh.gltf_parts for the glTF files lookdev reads itself, so every format arrives the same
way. A mesh has UVs only when every one of its parts has them
(a map on a mesh without UVs is an error naming the mesh, `lookdev.render.renderer`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np


@dataclass(frozen=True, eq=False)
class Part:
    """One triangle mesh of a file (a glTF primitive, an OBJ group with its own material): its vertices are
    `start` .. `start + count` of the MeshData, and `material` its own converted material (gltf_material.py)."""

    name: str
    start: int
    count: int
    material: object = None


def _named_geometries(loaded) -> list[tuple[str, "trimesh.Trimesh"]]:
    """The triangle meshes `lookdev.mesh.load._parts` keeps, in its order (point clouds and empty meshes skipped)."""
    import trimesh

    if isinstance(loaded, trimesh.Scene):
        items = [(str(node), loaded.geometry[loaded.graph[node][1]]) for node in loaded.graph.nodes_geometry]
    else:
        items = [(str(getattr(loaded, "metadata", {}).get("name", "mesh")), loaded)]
    return [(n, g) for n, g in items if isinstance(g, trimesh.Trimesh) and len(g.faces) > 0]


def _triangle_geometries(loaded) -> list["trimesh.Trimesh"]:
    return [g for _, g in _named_geometries(loaded)]


MATERIAL_FORMATS = (".gltf", ".glb", ".obj")   # files whose materials are read (OBJ: its MTL, through trimesh)


def parts(loaded, source: str, with_materials: bool, obj=None) -> tuple[Part, ...]:
    """The parts of a loaded file, with their materials converted when `with_materials`; `source` names them
    in notes and keys. PLY vertex colours and STL have no material here: their parts take the scene's. `obj`
    is the lookdev.mesh.obj_material.BlenderResolver an OBJ was read through: its MTL decides which materials the
    file defines (trimesh's placeholder material is not one)."""
    from .gltf_material import convert
    from .obj_material import obj_part_material

    out, start, done = [], 0, {}
    for name, geometry in _named_geometries(loaded):
        material = getattr(geometry.visual, "material", None) if with_materials else None
        if material is None:
            converted = None
        elif obj is None:
            converted = convert(material, f"{source}#{name}")
        else:
            label = getattr(material, "name", None)
            if label not in done:
                done[label] = obj_part_material(material, obj, f"{source}#{name}")
            converted = done[label]
        out.append(Part(name, start, len(geometry.vertices), converted))
        start += len(geometry.vertices)
    return tuple(out)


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


def with_texcoords(mesh, loaded, obj=None):
    """`mesh` (built from `loaded` by lookdev.mesh.load) with its UVs, its parts and its notes attached; `obj`: the
    resolver an OBJ was read through (lookdev.mesh.obj_material)."""
    suffix = Path(str(mesh.path or "")).suffix.lower()
    found = parts(loaded, str(mesh.path or mesh.name), suffix in MATERIAL_FORMATS, obj)
    if obj is not None:
        mesh = replace(mesh, notes=tuple(obj.file_notes()), sources=tuple(obj.sources))
    if sum(p.count for p in found) == len(mesh.positions):
        mesh = replace(mesh, parts=found)
    uv = texcoords(loaded)
    if uv is None or len(uv) != len(mesh.positions):
        return replace(mesh, parts=tuple(without_maps(p) for p in mesh.parts))
    return replace(mesh, uvs=np.ascontiguousarray(uv))


def without_maps(part: Part, why: str | None = None) -> Part:
    """A part of a mesh without texture coordinates keeps its material's values, not its textures."""
    m = part.material
    if m is None or not m.maps:
        return part
    because = f" ({why})" if why else ""
    note = (f"{part.name}: the mesh has no texture coordinates{because}; {', '.join(sorted(m.maps))} textures "
            "ignored")
    return replace(part, material=replace(m, maps={}, images={}, notes=m.notes + [note]))


def mesh_notes(mesh, with_materials: bool = True) -> list[str]:
    """Every note of a loaded mesh, each once: the file's own (a texture or node it could not honour) and, when
    its materials are used, those of its parts' materials."""
    notes = list(getattr(mesh, "notes", ()))
    if with_materials:
        for part in getattr(mesh, "parts", ()):
            notes.extend(part.material.notes if part.material is not None else ())
    return list(dict.fromkeys(notes))


def tangents(positions: np.ndarray, normals: np.ndarray, uvs: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Per-vertex tangent frames (n, 4) float32: a unit tangent T orthogonal to the normal and the handedness
    sign w, with the bitangent B = w cross(N, T) rebuilt per pixel (the MikkTSpace convention).

    The construction follows MikkTSpace (Mikkelsen 2008, "Simulation of wrinkled surfaces revisited", section
    2.6, the reference implementation's weighting): each face's tangent is the direction of increasing u,
    T_f = (e1 dv2 - e2 dv1) / (du1 dv2 - du2 dv1) and B_f = (e2 du1 - e1 du2) / (...) (Lengyel 2001); at each
    corner T_f is projected into the plane of the vertex normal, normalised and weighted by the corner angle,
    then summed per vertex; w = sign(cross(N, T) . B). Vertices are the file's (already split at UV seams);
    MikkTSpace additionally splits a vertex whose faces disagree in handedness, which this does not (such a
    vertex gets the majority sign). Faces with degenerate UVs (zero UV area) add nothing; a vertex left without
    a tangent gets one perpendicular to its normal."""
    p = np.asarray(positions, np.float64)
    n = np.asarray(normals, np.float64)
    uv = np.asarray(uvs, np.float64)
    f = np.asarray(faces, np.int64)
    e1, e2 = p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]]
    d1, d2 = uv[f[:, 1]] - uv[f[:, 0]], uv[f[:, 2]] - uv[f[:, 0]]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    ok = np.abs(det) > 1e-20
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)[:, None]
    t_face = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inv
    b_face = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inv
    t_acc = np.zeros_like(p)
    b_acc = np.zeros_like(p)
    for corner in range(3):
        v = f[:, corner]
        a = p[f[:, (corner + 1) % 3]] - p[v]
        b = p[f[:, (corner + 2) % 3]] - p[v]
        cos = (a * b).sum(1) / np.maximum(np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1), 1e-30)
        angle = np.arccos(np.clip(cos, -1.0, 1.0)) * ok
        nv = n[v]
        for face_vec, acc in ((t_face, t_acc), (b_face, b_acc)):
            proj = face_vec - nv * (face_vec * nv).sum(1, keepdims=True)
            length = np.linalg.norm(proj, axis=1, keepdims=True)
            unit = np.divide(proj, length, out=np.zeros_like(proj), where=length > 1e-30)
            np.add.at(acc, v, unit * angle[:, None])
    t = t_acc - n * (t_acc * n).sum(1, keepdims=True)
    length = np.linalg.norm(t, axis=1, keepdims=True)
    missing = length[:, 0] <= 1e-12
    if missing.any():        # any unit vector perpendicular to N
        helper = np.where(np.abs(n[missing, 0:1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
        fallback = np.cross(n[missing], helper)
        t[missing] = fallback
        length[missing] = np.linalg.norm(fallback, axis=1, keepdims=True)
    t = t / np.maximum(length, 1e-30)
    sign = np.where((np.cross(n, t) * b_acc).sum(1) < 0.0, -1.0, 1.0)
    return np.ascontiguousarray(np.hstack([t, sign[:, None]]), np.float32)
