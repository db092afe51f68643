"""glTF 2.0 and GLB files read here, not through trimesh, where trimesh drops what the file says: sparse
accessors (trimesh reads their base as zeros), a second UV set (TEXCOORD_1), the texture slots' `texCoord` and
`KHR_texture_transform` (lookdev.mesh.gltf_material), images that cannot be decoded (skipped in silence) and node
transforms that are singular (a scale with a 0: a traceback on the inverse transpose of the normals).

`read_gltf(path)` parses the JSON (and the GLB container, glTF 2.0 specification section 4.4), loads every buffer
(the GLB chunk, a data URI or a file beside the glTF), refuses an `extensionsRequired` entry lookdev does not
implement (an AssetError naming it), and flattens the default scene (`scene`, else the first; without scenes every
root node) into `Primitive`s in world space: positions by the node's world matrix, normals by its inverse transpose,
winding flipped under a mirroring matrix (section 3.5.3 "Transformations"). A node whose world matrix is singular or
not finite is skipped with a note naming it (its mesh is flat or undefined there). Accessors follow section 3.6.2:
byteStride, normalized integers (the `KHR_mesh_quantization` forms), and sparse substitution (3.6.2.3) over a
bufferView or over zeros. Triangles, strips and fans are drawn; points and lines are counted for the message of a
file that has no triangles.

Every malformed structure (a missing key, an index out of range, a buffer too short) is an AssetError naming the
file and what is wrong. Draco or meshopt-compressed files are left to trimesh (lookdev.mesh.load).
"""

from __future__ import annotations

import base64
import binascii
import json
import struct
import urllib.parse
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import AssetError

# extensions lookdev honours when a file requires them (KHR_draco_mesh_compression: through trimesh and DracoPy)
SUPPORTED_REQUIRED = ("KHR_texture_transform", "KHR_mesh_quantization", "KHR_draco_mesh_compression",
                      "KHR_materials_emissive_strength")
COMPRESSED = ("KHR_draco_mesh_compression", "EXT_meshopt_compression")
_COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_NORMALIZED_MAX = {np.int8: 127.0, np.uint8: 255.0, np.int16: 32767.0, np.uint16: 65535.0}
_JSON, _BIN = 0x4E4F534A, 0x004E4942


@dataclass(eq=False)
class Primitive:
    """One drawn primitive of one node, in world space."""

    name: str
    positions: np.ndarray            # float64 (n, 3)
    faces: np.ndarray                # int64 (m, 3)
    normals: np.ndarray | None       # float64 (n, 3) or None
    uvs: tuple                       # (TEXCOORD_0, TEXCOORD_1): float64 (n, 2) in glTF's convention (v down), or None
    material: int | None


@dataclass(eq=False)
class GltfFile:
    path: Path
    header: dict
    buffers: list
    notes: list[str] = field(default_factory=list)
    sources: list[Path] = field(default_factory=list)     # the files beside it that were read (buffers, images)

    def fail(self, message: str) -> AssetError:
        return AssetError(f"{self.path}: {message}")

    # -- data -----------------------------------------------------------------------------------------
    def view_bytes(self, index: int) -> tuple[bytes, int, int, int | None]:
        """(buffer, start, length, byteStride) of a bufferView, bounds checked."""
        view = _item(self.header, "bufferViews", index, self)
        try:
            buffer = self.buffer(int(view["buffer"]))
            start, length = int(view.get("byteOffset", 0)), int(view["byteLength"])
        except (KeyError, TypeError, ValueError, OverflowError) as exc:
            raise self.fail(f"bufferView {index} is malformed ({type(exc).__name__}: {exc})") from None
        if start < 0 or length < 0 or start + length > len(buffer):
            raise self.fail(f"bufferView {index} spans bytes {start}..{start + length} of a {len(buffer)}-byte buffer")
        stride = view.get("byteStride")
        return buffer, start, length, None if stride is None else int(stride)

    def buffer(self, index: int) -> bytes:
        data = self.buffers[index] if 0 <= index < len(self.buffers) else None
        if data is None:
            raise self.fail(f"buffer {index} is missing or could not be read")
        return data

    def _strided(self, view_index: int, offset: int, dtype, width: int, count: int, stride: int | None) -> np.ndarray:
        buffer, start, length, view_stride = self.view_bytes(view_index)
        item = np.dtype(dtype).itemsize * width
        stride = int(stride or view_stride or item)
        if stride < item or offset < 0:
            raise self.fail(f"bufferView {view_index}: byteStride {stride} is shorter than an element ({item} bytes)")
        need = offset + (count - 1) * stride + item if count else 0
        if need > length:
            raise self.fail(f"bufferView {view_index} holds {length} bytes, its accessor needs {need}")
        raw = np.frombuffer(buffer, np.uint8, count=length, offset=start)
        rows = np.lib.stride_tricks.as_strided(raw[offset:], (count, item), (stride, 1)) if count else raw[:0]
        return np.ascontiguousarray(rows).view(np.dtype(dtype).newbyteorder("<")).reshape(count, width)

    def accessor(self, index) -> np.ndarray:
        """The elements of an accessor: (count, width), float64 for floats and normalized integers."""
        try:
            return self._accessor(index)
        except (KeyError, TypeError, ValueError, IndexError, OverflowError) as exc:
            raise self.fail(f"accessor {index!r} is malformed ({type(exc).__name__}: {exc})") from None

    def _accessor(self, index) -> np.ndarray:
        a = _item(self.header, "accessors", index, self)
        dtype = _COMPONENTS.get(a.get("componentType")) if isinstance(a.get("componentType"), int) else None
        width = _WIDTH.get(a.get("type")) if isinstance(a.get("type"), str) else None
        count = a.get("count")
        if dtype is None or width is None or not isinstance(count, int) or count < 0:
            raise self.fail(f"accessor {index}: componentType {a.get('componentType')!r}, type {a.get('type')!r} "
                            f"or count {count!r} is not valid")
        if "bufferView" in a:
            data = self._strided(a["bufferView"], int(a.get("byteOffset", 0)), dtype, width, count, None)
        else:
            data = np.zeros((count, width), dtype)
        sparse = a.get("sparse")
        if sparse is not None:
            data = data.copy()
            n = int(sparse["count"])
            ind = sparse["indices"]
            itype = _COMPONENTS.get(ind.get("componentType")) if isinstance(ind.get("componentType"), int) else None
            if itype not in (np.uint8, np.uint16, np.uint32):
                raise self.fail(f"accessor {index}: sparse indices of componentType {ind.get('componentType')!r}")
            rows = self._strided(ind["bufferView"], int(ind.get("byteOffset", 0)), itype, 1, n, None)[:, 0]
            values = sparse["values"]
            vals = self._strided(values["bufferView"], int(values.get("byteOffset", 0)), dtype, width, n, None)
            if n and int(rows.max()) >= count:
                raise self.fail(f"accessor {index}: a sparse index {int(rows.max())} is outside its {count} elements")
            data[rows.astype(np.int64)] = vals
        if dtype == np.float32:
            return data.astype(np.float64)
        if a.get("normalized"):
            return np.maximum(data.astype(np.float64) / _NORMALIZED_MAX[dtype], -1.0)
        return data.astype(np.float64) if width > 1 else data


def _item(header: dict, key: str, index, gltf: GltfFile) -> dict:
    items = header.get(key)
    if isinstance(index, bool) or not isinstance(index, int) or not isinstance(items, list) \
            or not 0 <= index < len(items) or not isinstance(items[index], dict):
        raise gltf.fail(f"{key}[{index!r}] does not exist")
    return items[index]


# -- reading ----------------------------------------------------------------------------------------------
def read_header(path: Path, max_bytes: int | None = None) -> dict:
    """The JSON of a .gltf, or of a .glb's JSON chunk, reading no more of the file than that (a GLB's binary chunk
    is not read): what needs only the header (the output rule's referenced files, lookdev.mesh.files; the
    extensions a file uses) reads it here, as `read_gltf` does. A JSON larger than `max_bytes`, and every other
    problem, is an AssetError."""
    with open(path, "rb") as f:
        head = f.read(20)
        if head[:4] == b"glTF":
            size = _glb_json_size(head, path)
            if max_bytes is not None and size > max_bytes:
                raise AssetError(f"{path}: its JSON chunk of {size} bytes is larger than {max_bytes} bytes")
            return _glb_json(head + f.read(size), path)[0]
        if max_bytes is not None and path.stat().st_size > max_bytes:
            raise AssetError(f"{path}: its JSON is larger than {max_bytes} bytes")
        return _gltf_json(head + f.read(), path)


def _gltf_json(data: bytes, path: Path) -> dict:
    """The JSON object of a .gltf file."""
    try:
        header = json.loads(data.decode("utf-8-sig"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise AssetError(f"{path}: not a valid glTF file (the JSON does not parse: {exc})") from None
    if not isinstance(header, dict):
        raise AssetError(f"{path}: not a valid glTF file (the JSON is not an object)")
    return header


def read_gltf(path: Path) -> GltfFile:
    """The parsed file with its buffers loaded (module docstring); every problem is an AssetError."""
    data = path.read_bytes()
    binary = None
    if data[:4] == b"glTF":
        header, binary = _glb(data, path)
    else:
        header = _gltf_json(data, path)
    gltf = GltfFile(path, header, [])
    required = header.get("extensionsRequired", [])
    unknown = sorted(str(e) for e in required if e not in SUPPORTED_REQUIRED) if isinstance(required, list) else []
    if unknown:
        raise AssetError(f"{path}: requires the glTF extension(s) {', '.join(unknown)}, which lookdev does not "
                         f"support (supported: {', '.join(SUPPORTED_REQUIRED)})")
    buffers = header.get("buffers", [])
    if not isinstance(buffers, list):
        raise gltf.fail("'buffers' is not a list")
    for index, buffer in enumerate(buffers):
        gltf.buffers.append(_buffer(gltf, index, buffer, binary))
    return gltf


def _glb_json_size(data: bytes, path: Path) -> int:
    """The length of a GLB's JSON chunk, from the 12-byte header and the first chunk's header (glTF 2.0 section
    4.4: the first chunk is the JSON chunk)."""
    if len(data) < 20:
        raise AssetError(f"{path}: not a valid GLB file (shorter than its header)")
    version, _ = struct.unpack_from("<II", data, 4)
    if version != 2:
        raise AssetError(f"{path}: GLB version {version}; lookdev reads glTF 2.0")
    size, kind = struct.unpack_from("<II", data, 12)
    if kind != _JSON:
        raise AssetError(f"{path}: not a valid GLB file (its first chunk is not the JSON chunk)")
    return size


def _glb_json(data: bytes, path: Path) -> tuple[dict, int]:
    """The JSON object of a GLB's JSON chunk and the offset of the chunk after it: the one reader of that chunk,
    for the whole container (`_glb`) and for the header alone (`read_header`). `data`: the file, or at least its
    first 20 bytes and its JSON chunk."""
    size = _glb_json_size(data, path)
    chunk = data[20:20 + size]
    if len(chunk) != size:
        raise AssetError(f"{path}: not a valid GLB file (a chunk runs past the end of the file)")
    try:
        header = json.loads(chunk.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise AssetError(f"{path}: not a valid GLB file (its JSON does not parse: {exc})") from None
    if not isinstance(header, dict):
        raise AssetError(f"{path}: not a valid glTF file (the JSON is not an object)")
    return header, 20 + size + (-size % 4)


def _glb(data: bytes, path: Path) -> tuple[dict, bytes | None]:
    """The JSON header and the BIN chunk of a GLB container (glTF 2.0 section 4.4)."""
    header, offset = _glb_json(data, path)
    binary = None
    end = min(struct.unpack_from("<I", data, 8)[0], len(data))
    while offset + 8 <= end:
        size, kind = struct.unpack_from("<II", data, offset)
        chunk = data[offset + 8: offset + 8 + size]
        if len(chunk) != size:
            raise AssetError(f"{path}: not a valid GLB file (a chunk runs past the end of the file)")
        if kind == _BIN and binary is None:
            binary = chunk
        offset += 8 + size + (-size % 4)
    return header, binary


def _buffer(gltf: GltfFile, index: int, buffer, binary: bytes | None) -> bytes | None:
    if not isinstance(buffer, dict):
        raise gltf.fail(f"buffers[{index}] is not an object")
    uri = buffer.get("uri")
    if uri is None:
        if binary is None:
            raise gltf.fail(f"buffers[{index}] has no uri and the file has no binary chunk")
        return binary
    data = uri_bytes(gltf.path, uri, f"buffers[{index}]", gltf.sources)
    declared = buffer.get("byteLength", 0)
    if isinstance(declared, bool) or not isinstance(declared, int):
        raise gltf.fail(f"buffers[{index}]: byteLength {declared!r} is not an integer")
    if len(data) < declared:
        raise gltf.fail(f"buffers[{index}] ({uri[:60]}) holds {len(data)} bytes, byteLength says "
                        f"{buffer.get('byteLength')}")
    return data


def uri_bytes(path: Path, uri, what: str, sources: list | None = None) -> bytes:
    """The bytes of a data URI or of a file relative to the glTF (percent-decoded, added to `sources`); an
    AssetError otherwise."""
    if not isinstance(uri, str):
        raise AssetError(f"{path}: {what}: uri is not a string")
    if uri.startswith("data:"):
        head, comma, payload = uri.partition(",")
        if not comma or not head.endswith(";base64"):
            raise AssetError(f"{path}: {what}: a data URI must be base64 ('data:...;base64,...')")
        try:
            return base64.b64decode(payload, validate=True)
        except (binascii.Error, ValueError):
            raise AssetError(f"{path}: {what}: the data URI is not valid base64") from None
    if "://" in uri:
        raise AssetError(f"{path}: {what}: '{uri}' is not a local file (lookdev reads no URLs)")
    target = path.parent / urllib.parse.unquote(uri)
    try:
        data = target.read_bytes()
        if sources is not None:
            sources.append(target)
        return data
    except OSError as exc:
        raise AssetError(f"{path}: {what}: cannot read '{uri}': {exc.strerror or exc}") from None


# -- the scene ----------------------------------------------------------------------------------------------
def _node_matrix(node: dict) -> np.ndarray:
    """The node's local matrix: `matrix` (column-major) or T * R * S (glTF 2.0 section 3.5.3)."""
    if "matrix" in node:
        return np.asarray(node["matrix"], np.float64).reshape(4, 4).T
    t = np.asarray(node.get("translation", (0.0, 0.0, 0.0)), np.float64).reshape(3)
    x, y, z, w = np.asarray(node.get("rotation", (0.0, 0.0, 0.0, 1.0)), np.float64).reshape(4)
    s = np.asarray(node.get("scale", (1.0, 1.0, 1.0)), np.float64).reshape(3)
    rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    out = np.eye(4)
    out[:3, :3] = rot * s[None, :]
    out[:3, 3] = t
    return out


def _roots(gltf: GltfFile) -> list:
    header = gltf.header
    scenes = header.get("scenes")
    if isinstance(scenes, list) and scenes:
        scene = _item(header, "scenes", header.get("scene", 0), gltf)
        roots = scene.get("nodes", [])
        if not isinstance(roots, list):
            raise gltf.fail("the scene's nodes are not a list")
        return roots
    nodes = header.get("nodes", [])
    if not isinstance(nodes, list):
        raise gltf.fail("'nodes' is not a list")
    children = {c for n in nodes if isinstance(n, dict) and isinstance(n.get("children"), list)
                for c in n["children"] if isinstance(c, int)}
    return [i for i in range(len(nodes)) if i not in children]


def primitives(gltf: GltfFile) -> tuple[list[Primitive], int]:
    """The drawn primitives of the default scene in world space, and the number of vertices of primitives that
    are not triangles (points, lines)."""
    out, others = [], 0
    stack = [(root, np.eye(4), ()) for root in reversed(_roots(gltf))]
    while stack:
        index, parent, path = stack.pop()
        if index in path:
            raise gltf.fail(f"node {index} is its own ancestor (a cycle in the node hierarchy)")
        node = _item(gltf.header, "nodes", index, gltf)
        name = str(node.get("name", f"node{index}"))
        try:
            world = parent @ _node_matrix(node)
        except (ValueError, TypeError):
            raise gltf.fail(f"node '{name}': its matrix, translation, rotation or scale is malformed") from None
        children = node.get("children", [])
        if not isinstance(children, list):
            raise gltf.fail(f"node '{name}': children is not a list")
        stack.extend((child, world, path + (index,)) for child in reversed(children))
        if "mesh" not in node:
            continue
        linear = world[:3, :3]
        det = orientation(linear) if np.isfinite(world).all() else 0.0
        if det == 0.0:
            gltf.notes.append(f"{gltf.path}: node '{name}': its transform is singular or not finite (a scale of "
                              "0?): its mesh is not drawn")
            continue
        mesh = _item(gltf.header, "meshes", node["mesh"], gltf)
        prims = mesh.get("primitives")
        if not isinstance(prims, list):
            raise gltf.fail(f"node '{name}': its mesh's primitives are not a list")
        for p_index, prim in enumerate(prims):
            drawn = _primitive(gltf, prim, name if len(prims) == 1 else f"{name}.{p_index}", world, det)
            if isinstance(drawn, int):
                others += drawn
            elif drawn is not None:
                out.append(drawn)
    return out, others


def orientation(linear: np.ndarray) -> float:
    """+1 or -1 (a mirroring matrix) for an invertible 3x3 matrix, 0 for a singular one: its smallest singular
    value under 1e-12 of its largest (relative, so a node at a tiny but valid scale is not singular)."""
    sv = np.linalg.svd(linear, compute_uv=False)
    if not (np.isfinite(sv).all() and sv[-1] > sv[0] * 1e-12):
        return 0.0
    return 1.0 if np.linalg.det(linear / sv[0]) > 0.0 else -1.0


def _primitive(gltf: GltfFile, prim: dict, name: str, world: np.ndarray, det: float):
    if not isinstance(prim, dict) or not isinstance(prim.get("attributes"), dict):
        raise gltf.fail(f"mesh primitive of '{name}' has no attributes")
    attributes = prim["attributes"]
    if "POSITION" not in attributes:
        raise gltf.fail(f"mesh primitive of '{name}' has no POSITION")
    positions = gltf.accessor(attributes["POSITION"])
    if positions.shape[1] != 3:
        raise gltf.fail(f"'{name}': POSITION is not VEC3")
    mode = prim.get("mode", 4)
    n = len(positions)
    if mode not in (4, 5, 6):
        return n
    if "indices" in prim:
        idx = gltf.accessor(prim["indices"]).reshape(-1).astype(np.int64)
    else:
        idx = np.arange(n, dtype=np.int64)
    if mode == 4:
        faces = idx[: len(idx) // 3 * 3].reshape(-1, 3)
    elif len(idx) < 3:
        faces = np.zeros((0, 3), np.int64)
    elif mode == 5:                                   # strip: every other triangle reversed (section 3.7.2.1)
        k = np.arange(len(idx) - 2)
        faces = np.stack([idx[k], idx[k + 1 + (k % 2)], idx[k + 2 - (k % 2)]], axis=1)
    else:                                             # fan
        k = np.arange(1, len(idx) - 1)
        faces = np.stack([np.full(len(k), idx[0]), idx[k], idx[k + 1]], axis=1)
    if len(faces) == 0:
        return n
    if faces.min() < 0 or faces.max() >= n:
        raise gltf.fail(f"'{name}': face indices out of range [0, {n})")
    normals = gltf.accessor(attributes["NORMAL"]) if "NORMAL" in attributes else None
    if normals is not None and normals.shape != positions.shape:
        normals = None
    uvs = []
    for key in ("TEXCOORD_0", "TEXCOORD_1"):
        uv = gltf.accessor(attributes[key]) if key in attributes else None
        uvs.append(uv if uv is not None and uv.shape == (n, 2) else None)
    linear = world[:3, :3]
    positions = positions @ linear.T + world[:3, 3]
    if normals is not None:
        normals = normals @ np.linalg.inv(linear)
    if det < 0.0:
        faces = faces[:, ::-1]
    material = prim.get("material")
    return Primitive(name, positions, np.ascontiguousarray(faces), normals, tuple(uvs),
                     material if isinstance(material, int) and not isinstance(material, bool) else None)


def uses_compression(header: dict) -> bool:
    used = [e for key in ("extensionsUsed", "extensionsRequired")
            for e in (header.get(key) if isinstance(header.get(key), list) else ())]
    return any(e in used for e in COMPRESSED)
