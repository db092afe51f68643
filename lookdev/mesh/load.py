"""Triangle meshes through trimesh: loading, validation, smooth normals and framing (vectorised throughout).

Supported files: OBJ, PLY, STL, glTF and GLB. A glTF/GLB file is read by lookdev.mesh.gltf_file (trimesh drops its
sparse accessors, second UV set and texture transforms; a Draco or meshopt-compressed one still goes through
trimesh): its scene is flattened with its node transforms (positions by the node matrix, normals by its inverse
transpose, winding flipped under a mirroring matrix; a node with a singular matrix is skipped with a note). Other
meshes load through trimesh with `process=False`, so the vertex order and the vertex splits of the file (UV seams)
are kept. What the loader could not honour (a texture, a node) is a note in `MeshData.notes` or in a part's
material notes; `lookdev.mesh.parts.mesh_notes` lists them all.

Normals: the file's vertex normals when it has them; otherwise smooth area-weighted normals (the sum of the
un-normalised face cross products, whose length is twice the face area) accumulated over vertices *at the same
position*, so a vertex split for UVs or an STL's unshared corners still shade smoothly. A normal that stays
degenerate (zero length or not finite: an unreferenced vertex, only zero-area faces around it) is replaced by
the computed normal where that is valid, else by +Y, and counted in `MeshData.fixed_normals`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import AssetError

SUPPORTED = (".obj", ".ply", ".stl", ".gltf", ".glb")
_FALLBACK_NORMAL = np.array([0.0, 1.0, 0.0])


@dataclass(eq=False)
class MeshData:
    """An indexed triangle mesh ready for upload."""

    positions: np.ndarray        # float32 (n, 3), framed: centred on the origin, unit bounding radius (frame64)
    normals: np.ndarray          # float32 (n, 3), unit length
    indices: np.ndarray          # uint32 (m, 3)
    name: str
    path: Path | None = None
    normals_source: str = "computed"   # "file", "computed", "file+computed" (a scene mixing both) or "analytic"
    fixed_normals: int = 0
    uvs: np.ndarray | None = None      # float32 (n, 2) texture coordinates, v = 0 at the bottom (mesh_parts.py)
    parts: tuple = ()                  # mesh_parts.Part per triangle mesh of the file, with its material
    notes: tuple = ()                  # what the loader could not honour in the file (module docstring)
    sources: tuple = ()                # every file read: the mesh and what it references (OBJ: MTL, textures;
                                       # glTF: buffers, images); () when only the mesh file itself was read

    @property
    def triangles(self) -> int:
        return len(self.indices)

    source_center: np.ndarray = field(default_factory=lambda: np.zeros(3))   # the framing (frame64), float64:
    source_radius: float = 1.0                                                # file = positions * radius + center

    @functools.cached_property
    def local_center(self) -> np.ndarray:
        """Centre of the axis-aligned bounds of `positions` (about 0 once framed), float64 (3,)."""
        p = self.positions
        return (p.min(axis=0).astype(np.float64) + p.max(axis=0)) / 2.0

    @functools.cached_property
    def local_radius(self) -> float:
        """Radius of the bounding sphere of `positions` about `local_center` (about 1 once framed)."""
        return float(np.sqrt(((self.positions - self.local_center) ** 2).sum(axis=1).max()))

    @property
    def center(self) -> np.ndarray:
        """Centre of the axis-aligned bounds in the file's units, float64 (3,)."""
        return self.source_center + self.local_center * self.source_radius

    @property
    def radius(self) -> float:
        """Radius of the bounding sphere about `center` (the farthest vertex from it), in the file's units."""
        return self.local_radius * self.source_radius

    def file_positions(self) -> np.ndarray:
        """Positions in the file's units (after node transforms), float64 (n, 3)."""
        return self.positions.astype(np.float64) * self.source_radius + self.source_center

    def framed(self) -> "MeshData":
        """A copy with positions centred on the origin and scaled to unit bounding radius (normals unchanged)."""
        positions = ((self.positions - self.local_center) / self.local_radius).astype(np.float32)
        return replace(self, positions=positions, source_center=np.zeros(3), source_radius=1.0)

    def summary(self) -> str:
        fixed = f", {self.fixed_normals} degenerate normals replaced" if self.fixed_normals else ""
        return (f"{self.name}: {len(self.positions)} vertices, {self.triangles} triangles, "
                f"{self.normals_source} normals{fixed}")


def _weld_inverse(positions: np.ndarray) -> np.ndarray:
    """For each vertex, the id of its exact position among the distinct positions."""
    keys = np.ascontiguousarray(positions, dtype=np.float32) + np.float32(0.0)   # -0.0 welds to +0.0
    bits = keys.view(np.uint32).astype(np.uint64)
    # one 64-bit hash per position, then a check that every group really holds a single position
    mixed = (bits[:, 0] * np.uint64(0x9E3779B97F4A7C15) ^ bits[:, 1] * np.uint64(0xC2B2AE3D27D4EB4F)
             ^ bits[:, 2] * np.uint64(0x165667B19E3779F9))
    _, first, inverse = np.unique(mixed, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    if np.array_equal(keys[first[inverse]], keys):
        return inverse
    rows = keys.view(np.dtype((np.void, keys.dtype.itemsize * 3))).ravel()   # a hash collision: exact path
    return np.unique(rows, return_inverse=True)[1].ravel()


def _unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Normalised rows and the mask of rows that could be normalised (finite, non-zero length)."""
    with np.errstate(over="ignore", invalid="ignore", under="ignore"):
        length = np.sqrt((v * v).sum(axis=1))
    ok = np.isfinite(length) & (length > 1e-30)
    out = np.zeros_like(v)
    np.divide(v, length[:, None], out=out, where=ok[:, None])
    return out, ok


def smooth_normals(positions: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Area-weighted vertex normals over welded positions: (n, 3) float64 and the mask of valid rows."""
    # Area weighting: sum over adjacent faces of (p1 - p0) x (p2 - p0), |.| = 2 area (one of the weightings
    # compared by Max 1999, "Weights for Computing Vertex Normals from Facet Normals", JGT 4(2))
    p = np.asarray(positions, dtype=np.float64)
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    i0, i1, i2 = faces[:, 0], faces[:, 1], faces[:, 2]
    ax, ay, az = x[i0], y[i0], z[i0]
    bx, by, bz = x[i1] - ax, y[i1] - ay, z[i1] - az
    cx, cy, cz = x[i2] - ax, y[i2] - ay, z[i2] - az
    cross = (by * cz - bz * cy, bz * cx - bx * cz, bx * cy - by * cx)
    weld = _weld_inverse(positions)
    slots = weld[faces.T].ravel()
    count = int(weld.max()) + 1
    acc = np.stack([np.bincount(slots, weights=np.tile(c, 3), minlength=count) for c in cross], axis=1)
    return _unit(acc[weld])


def _parts(loaded, path: Path) -> list[tuple[np.ndarray, np.ndarray, np.ndarray | None]]:
    """(positions float64, faces int64, file normals or None) for each triangle mesh, transforms applied."""
    import trimesh

    if isinstance(loaded, trimesh.Trimesh):
        items = [(np.eye(4), loaded)]
    elif isinstance(loaded, trimesh.Scene):
        items = []
        for node in loaded.graph.nodes_geometry:
            transform, geometry_name = loaded.graph[node]
            items.append((np.asarray(transform, dtype=np.float64), loaded.geometry[geometry_name]))
    else:
        items = [(np.eye(4), loaded)]
    parts, points, others = [], 0, set()
    for transform, geometry in items:
        if not isinstance(geometry, trimesh.Trimesh):
            points += len(getattr(geometry, "vertices", ()))
            others.add(type(geometry).__name__)
            continue
        if len(geometry.faces) == 0:
            points += len(geometry.vertices)
            continue
        # trimesh keeps normals read from the file in its cache; it computes them otherwise (trimesh 5.2)
        normals = geometry._cache.cache.get("vertex_normals")
        positions = np.asarray(geometry.vertices, dtype=np.float64)
        faces = np.asarray(geometry.faces, dtype=np.int64)
        if normals is not None and np.shape(normals) != positions.shape:
            normals = None
        linear = transform[:3, :3]
        from .gltf_file import orientation

        if not np.isfinite(linear).all() or orientation(linear) == 0.0:
            raise AssetError(f"{path}: a node's transform is singular or not finite (a scale of 0?)")
        if not np.allclose(transform, np.eye(4)):
            positions = positions @ linear.T + transform[:3, 3]
            if normals is not None:
                normals = np.asarray(normals, dtype=np.float64) @ np.linalg.inv(linear)
            if np.linalg.det(linear) < 0.0:
                faces = faces[:, ::-1]
        parts.append((positions, faces, None if normals is None else np.asarray(normals, dtype=np.float64)))
    if not parts:
        if points:
            kind = "a point cloud" if "PointCloud" in others or not others else "only " + ", ".join(sorted(others))
            raise AssetError(f"{path}: has {points} vertices but no faces ({kind}); a mesh needs triangles")
        if others:
            raise AssetError(f"{path}: contains no triangles (only {', '.join(sorted(others))})")
        raise AssetError(f"{path}: contains no mesh data (an empty file, or not a valid {path.suffix.lower()} file)")
    return parts


def frame64(positions: np.ndarray, where) -> tuple[np.ndarray, np.ndarray, float]:
    """float64 positions centred on the centre of their bounds and scaled to unit bounding radius (the framing of
    `MeshData.framed`), done in float64 and only then cast to float32: a mesh far from the origin or at a huge or
    tiny scale keeps its shape (casting first quantised a mesh 1e7 from the origin to 26 distinct vertices of 642).
    An extent that is not finite in float64 is an AssetError. Returns (framed float32, centre, radius)."""
    with np.errstate(over="ignore", invalid="ignore"):
        lo, hi = positions.min(axis=0), positions.max(axis=0)
        center = lo / 2.0 + hi / 2.0                       # halves first: no overflow near the float64 limit
        half = np.maximum(hi / 2.0 - lo / 2.0, 0.0).max()  # the largest half extent, finite whenever lo, hi are
        offset = (positions - center) / half if half > 0 else positions - center
        radius = float(np.sqrt((offset * offset).sum(axis=1).max())) * half
    if not (np.isfinite(radius) and np.isfinite(half)):
        raise AssetError(f"{where}: the mesh's extent is not finite in double precision "
                         f"(coordinates up to {np.abs(positions).max():.3g})")
    if not radius > 0.0:
        raise AssetError(f"{where}: every vertex is at the same position in double precision (degenerate mesh)")
    return ((positions - center) / radius).astype(np.float32), center, radius


def _build(parts, name: str, path: Path | None) -> MeshData:
    offsets = np.cumsum([0] + [len(p) for p, _, _ in parts])
    positions = np.concatenate([p for p, _, _ in parts])
    faces = np.concatenate([f + o for (_, f, _), o in zip(parts, offsets)])
    where = path or name
    bad = ~np.isfinite(positions).all(axis=1)
    if bad.any():
        raise AssetError(f"{where}: {int(bad.sum())} vertex positions are NaN or Inf")
    if faces.min() < 0 or faces.max() >= len(positions):
        raise AssetError(f"{where}: face indices out of range [0, {len(positions)})")
    if len(positions) >= 2 ** 32:
        raise AssetError(f"{where}: {len(positions)} vertices do not fit 32-bit indices")
    positions, source_center, source_radius = frame64(positions, where)
    computed, computed_ok = smooth_normals(positions, faces)
    if not computed_ok[faces].any():
        raise AssetError(f"{where}: every triangle has zero area (degenerate mesh)")
    have = [n is not None for _, _, n in parts]
    from_file = np.concatenate([np.full(len(p), n is not None) for p, _, n in parts])
    if any(have):
        file_normals = np.concatenate([n if n is not None else np.zeros((len(p), 3)) for p, _, n in parts])
        normals, file_ok = _unit(file_normals)
        fixed = int((from_file & ~file_ok).sum())       # degenerate normals in the file
        normals[~file_ok] = computed[~file_ok]
        ok = file_ok | computed_ok
        source = "file" if all(have) else "file+computed"
    else:
        normals, ok, fixed, source = computed, computed_ok, 0, "computed"
    fixed += int((~ok & ~from_file).sum())              # computed normals that stayed degenerate
    normals[~ok] = _FALLBACK_NORMAL
    return MeshData(positions=np.ascontiguousarray(positions), normals=np.ascontiguousarray(normals, np.float32),
                    indices=np.ascontiguousarray(faces, dtype=np.uint32), name=name, path=path,
                    normals_source=source, fixed_normals=fixed, source_center=source_center,
                    source_radius=source_radius)


def load_mesh(path) -> MeshData:
    """Load and validate a triangle mesh (OBJ, PLY, STL, glTF, GLB); every problem is an AssetError naming it."""
    path = Path(path)
    check_regular_file(path)
    ext = path.suffix.lower()
    if ext not in SUPPORTED:
        raise AssetError(f"{path}: unsupported mesh format '{ext or '(none)'}'; supported: {', '.join(SUPPORTED)}")
    if ext in (".gltf", ".glb"):
        mesh = _load_gltf(path)
        if mesh is not None:
            return mesh
    from .cache import CACHED_FORMATS, cached_mesh

    if ext in CACHED_FORMATS:
        return cached_mesh(path, lambda: _load_trimesh(path, ext))
    return _load_trimesh(path, ext)


def _load_trimesh(path: Path, ext: str) -> MeshData:
    """A mesh file read by trimesh (an OBJ through lookdev.mesh.obj_material's resolver), then built here."""
    import trimesh

    kind = ext[1:].upper()
    resolver = None
    if ext == ".obj":
        from .obj_material import BlenderResolver

        resolver = BlenderResolver(path)
    try:
        loaded = trimesh.load(str(path), file_type=ext[1:], process=False, resolver=resolver)
    except ImportError:
        # trimesh reaches for an optional parser only when the file is not what its name says (a garbage binary
        # STL is retried as text) or uses an extension whose decoder is missing
        if ext in (".glb", ".gltf") and "KHR_draco_mesh_compression" in _gltf_extensions(path):
            raise AssetError(f"{path}: Draco-compressed glTF (KHR_draco_mesh_compression) needs the DracoPy "
                             "package, which is not installed") from None
        raise AssetError(f"{path}: not a valid {kind} file (cannot parse it as binary or text {kind})") from None
    except Exception as exc:  # trimesh's parsers raise anything from KeyError to struct.error on bad input
        raise AssetError(f"{path}: cannot parse as {kind}: {type(exc).__name__}: {exc}") from None
    from .parts import with_texcoords

    return with_texcoords(_build(_parts(loaded, path), name=path.stem, path=path), loaded, resolver)


_GLTF_ERRORS = (KeyError, IndexError, TypeError, ValueError, AttributeError, OverflowError, ZeroDivisionError,
                FloatingPointError, OSError, RecursionError)


def _load_gltf(path: Path) -> MeshData | None:
    """A glTF or GLB read by lookdev.mesh.gltf_file, or None for a compressed file (left to trimesh)."""
    import struct

    from .gltf_file import primitives, read_gltf, uses_compression
    from .gltf_parts import with_gltf_parts

    try:
        gltf = read_gltf(path)
        if uses_compression(gltf.header):
            return None
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):    # checked below, not trapped
            prims, others = primitives(gltf)
        if not prims:
            if gltf.notes:
                raise AssetError(f"{path}: no mesh is left to draw: " + "; ".join(n.removeprefix(f"{path}: ")
                                                                              for n in gltf.notes))
            if others:
                raise AssetError(f"{path}: has {others} vertices but no faces (only points or lines); a mesh "
                                 "needs triangles")
            raise AssetError(f"{path}: contains no mesh data (an empty file, or not a valid {path.suffix.lower()} "
                             "file)")
        mesh = _build([(p.positions, p.faces, p.normals) for p in prims], name=path.stem, path=path)
        with np.errstate(over="ignore", invalid="ignore"):         # UVs not finite: checked, maps dropped
            return with_gltf_parts(mesh, gltf, prims)
    except AssetError:
        raise
    except (*_GLTF_ERRORS, struct.error) as exc:
        raise AssetError(f"{path}: not a valid glTF file: {type(exc).__name__}: {exc}") from None


def check_regular_file(path: Path) -> None:
    """A missing path, a folder, a device or pipe and a name too long each get their own message."""
    from ..io.paths import check_input_file

    check_input_file(path, "a mesh file")


def _gltf_extensions(path: Path) -> set[str]:
    """extensionsUsed and extensionsRequired of a .gltf or .glb (empty when the header cannot be read)."""
    from .gltf_file import read_header

    try:
        header = read_header(path)
        return set(header.get("extensionsUsed", [])) | set(header.get("extensionsRequired", []))
    except (OSError, AssetError, TypeError):
        return set()


def from_trimesh(mesh: "trimesh.Trimesh", name: str) -> MeshData:
    """MeshData of an in-memory trimesh (its own vertex normals if cached, else computed as for files)."""
    from .parts import with_texcoords

    return with_texcoords(_build(_parts(mesh, Path(name)), name=name, path=None), mesh)


def sphere(subdivisions: int = 4) -> MeshData:
    """A unit icosphere with exact (radial) normals, for oracle renders and tests."""
    import trimesh.creation

    ico = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
    positions = np.asarray(ico.vertices, dtype=np.float64)
    normals = positions / np.linalg.norm(positions, axis=1, keepdims=True)
    return MeshData(positions=positions.astype(np.float32), normals=normals.astype(np.float32),
                    indices=np.ascontiguousarray(ico.faces, dtype=np.uint32), name=f"sphere({subdivisions})",
                    normals_source="analytic")
