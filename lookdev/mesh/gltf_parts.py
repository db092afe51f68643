"""The parts of a glTF file read by lookdev.mesh.gltf_file: each primitive's material converted from the file's JSON
(lookdev.mesh.gltf_material.from_factors), its images decoded through OpenImageIO, and its texture coordinates.

Images: a texture's `source` (a file beside the glTF, a data URI or a bufferView) is decoded by OpenImageIO, so a
16-bit PNG keeps its 16 bits and alpha is dropped, never multiplied in (lookdev.maps.textures). An image lookdev cannot
use (missing, undecodable, empty, a KTX2 image of `KHR_texture_basisu`) is a note naming the mesh file, the
material, the slot and the image, and what is used instead (the slot's factor; the mesh normal for a normal map).

Texture coordinates: a texture slot reads TEXCOORD_0 or TEXCOORD_1 (`texCoord`) through an optional
`KHR_texture_transform` (its `texCoord` overrides the slot's). The renderer samples every map of a part with one
UV set, so the set and transform of the part's first textured slot (baseColor, metallicRoughness, normal) are
baked into the part's UVs at load: uv' = T(offset) R(rotation) S(scale) uv in glTF's top-left convention
(KHR_texture_transform specification, "Texture Transform"), then v = 1 - v' (lookdev's bottom-left origin). A slot
asking for another set or transform is read through the first one's, with a note.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from ..errors import AssetError
from .gltf_file import GltfFile, Primitive, uri_bytes
from .gltf_material import PartMaterial, from_factors
from ..maps.textures import Texture, load_texture

_SLOTS = (("baseColorTexture", True), ("metallicRoughnessTexture", True), ("normalTexture", False),
          ("occlusionTexture", False), ("emissiveTexture", False))
_INSTEAD = {"baseColorTexture": "the baseColorFactor is used instead",
            "metallicRoughnessTexture": "the metallic and roughness factors are used instead",
            "normalTexture": "the mesh normal is used instead"}
_MIME_SUFFIX = {"image/png": ".png", "image/jpeg": ".jpg", "image/webp": ".webp", "image/ktx2": ".ktx2"}
_HANDLED_MATERIAL_EXTENSIONS = ("KHR_materials_emissive_strength",)


class _Unusable(Exception):
    """A texture that cannot be used; the message says why (it becomes a note)."""


def uv_transform(info: dict) -> tuple[int, np.ndarray]:
    """(texCoord, 3x3 matrix) of a textureInfo with its optional KHR_texture_transform."""
    try:
        return _uv_transform(info)
    except (TypeError, ValueError, AttributeError, OverflowError) as exc:
        raise _Unusable(f"its texCoord or KHR_texture_transform is malformed ({exc})") from None


def _uv_transform(info: dict) -> tuple[int, np.ndarray]:
    tex_coord = info.get("texCoord", 0)
    matrix = np.eye(3)
    ext = (info.get("extensions") or {}).get("KHR_texture_transform")
    if isinstance(ext, dict):
        ox, oy = (float(v) for v in ext.get("offset", (0.0, 0.0)))
        angle = float(ext.get("rotation", 0.0))
        sx, sy = (float(v) for v in ext.get("scale", (1.0, 1.0)))
        c, s = math.cos(angle), math.sin(angle)
        translation = np.array([[1.0, 0.0, ox], [0.0, 1.0, oy], [0.0, 0.0, 1.0]])
        rotation = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        matrix = translation @ rotation @ np.diag([sx, sy, 1.0])
        tex_coord = ext.get("texCoord", tex_coord)
    if tex_coord not in (0, 1) or isinstance(tex_coord, bool):
        raise _Unusable(f"texCoord {tex_coord!r}: lookdev reads TEXCOORD_0 and TEXCOORD_1")
    return int(tex_coord), matrix


def lookdev_uvs(uv_gltf: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """glTF UVs (v down) through a KHR_texture_transform matrix, in lookdev's convention (v up)."""
    moved = uv_gltf @ matrix[:2, :2].T + matrix[:2, 2]
    return np.stack([moved[:, 0], 1.0 - moved[:, 1]], axis=1)


class MaterialReader:
    """Converts the file's materials once each (their textures are shared by every part that uses them)."""

    def __init__(self, gltf: GltfFile):
        self.gltf = gltf
        self.cache: dict[int, tuple[PartMaterial, tuple | None]] = {}
        self._tmp: tempfile.TemporaryDirectory | None = None

    def material(self, index: int) -> tuple[PartMaterial, tuple | None]:
        """(PartMaterial, (texCoord, matrix) of its first textured slot or None)."""
        if index not in self.cache:
            try:
                self.cache[index] = self._convert(index)
            finally:
                if self._tmp is not None:
                    self._tmp.cleanup()
                    self._tmp = None
        return self.cache[index]

    def _convert(self, index: int) -> tuple[PartMaterial, tuple | None]:
        materials = self.gltf.header.get("materials")
        if not isinstance(materials, list) or not 0 <= index < len(materials) or not isinstance(materials[index], dict):
            raise self.gltf.fail(f"materials[{index}] does not exist")
        mat = materials[index]
        label = str(mat.get("name", index))
        key = f"{self.gltf.path}#material{index}"
        where = f"{self.gltf.path}: material '{label}'"
        pbr = mat.get("pbrMetallicRoughness") or {}
        if not isinstance(pbr, dict):
            raise self.gltf.fail(f"material '{label}': pbrMetallicRoughness is not an object")
        out = PartMaterial()
        c = _number(pbr, "baseColorFactor", (1.0, 1.0, 1.0, 1.0), where, out.notes)[:3]
        m = float(_number(pbr, "metallicFactor", (1.0,), where, out.notes)[0])
        r = float(_number(pbr, "roughnessFactor", (1.0,), where, out.notes)[0])
        textures: dict[str, Texture] = {}
        unshaded, uv_set, first_slot = [], None, None
        for slot, in_pbr in _SLOTS:
            info = (pbr if in_pbr else mat).get(slot)
            if not isinstance(info, dict):
                continue
            if slot in ("occlusionTexture", "emissiveTexture"):
                unshaded.append(slot)
                continue
            try:
                tex_uv = uv_transform(info)
                if uv_set is not None and (tex_uv[0] != uv_set[0] or not np.allclose(tex_uv[1], uv_set[1])):
                    out.notes.append(f"{where}: {slot} uses another texCoord or KHR_texture_transform than "
                                     f"{first_slot}: it is read through {first_slot}'s")
                decoded = self._slot(slot, info, f"{key}/{slot[:-7]}")
            except _Unusable as exc:
                out.notes.append(f"{where}: {slot}: {exc}; {_INSTEAD[slot]}")
                continue
            except (TypeError, ValueError, KeyError, AttributeError) as exc:      # a malformed texture or image
                out.notes.append(f"{where}: {slot}: its texture or image is malformed ({type(exc).__name__}: "
                                 f"{exc}); {_INSTEAD[slot]}")
                continue
            textures.update(decoded)
            if uv_set is None:
                uv_set, first_slot = tex_uv, slot
        emissive = _number(mat, "emissiveFactor", (0.0, 0.0, 0.0), where, out.notes)
        if np.any(emissive > 0):
            unshaded.append("emissiveFactor")
        extensions = mat.get("extensions") or {}
        for ext in sorted(str(e) for e in (extensions if isinstance(extensions, dict) else {})):
            if ext not in _HANDLED_MATERIAL_EXTENSIONS:
                out.notes.append(f"{where}: the extension {ext} is not shaded")
        normal_info = mat.get("normalTexture")
        if "normal" in textures and isinstance(normal_info, dict) and "scale" in normal_info:
            from ..registry.parameters import BY_NAME

            scale = _number(normal_info, "scale", (1.0,), where, out.notes, BY_NAME["normal_strength"].hi)[0]
            out.values["normal_strength"] = float(scale)          # n.xy *= scale (glTF 2.0 section 5.20.3)
        return from_factors(c, m, r, textures, unshaded, key, out), uv_set

    def _slot(self, slot: str, info: dict, name: str) -> dict[str, Texture]:
        path, label = self._image_file(info.get("index"))
        what = f"{self.gltf.path}: {slot}"
        try:
            if slot == "baseColorTexture":
                return {"base_color": _renamed(load_texture(path, "color", what), name)}
            if slot == "normalTexture":
                return {"normal": _renamed(load_texture(path, "normal", what), name)}
            return {"roughness": _renamed(load_texture(path, "scalar", what, channel=1), name),
                    "metallic": _renamed(load_texture(path, "scalar", what, channel=2), name)}
        except AssetError as exc:
            raise _Unusable(str(exc).removeprefix(what + ": ").replace(str(path), label)) from None

    def _image_file(self, texture_index) -> tuple[Path, str]:
        """A file OpenImageIO can open holding the texture's image (a temporary one for embedded images), and
        the image's name in notes."""
        textures = self.gltf.header.get("textures")
        if isinstance(texture_index, bool) or not isinstance(texture_index, int) or not isinstance(textures, list) \
                or not 0 <= texture_index < len(textures) or not isinstance(textures[texture_index], dict):
            raise _Unusable(f"textures[{texture_index!r}] does not exist")
        texture = textures[texture_index]
        extensions = texture.get("extensions") or {}
        source = texture.get("source")
        if "KHR_texture_basisu" in extensions:
            basisu = extensions["KHR_texture_basisu"].get("source") if isinstance(extensions["KHR_texture_basisu"],
                                                                                   dict) else None
            if source is None or basisu is not None:
                raise _Unusable("a KTX2 image (KHR_texture_basisu), which lookdev cannot decode")
        for ext in ("EXT_texture_webp", "MSFT_texture_dds"):
            if source is None and isinstance(extensions.get(ext), dict):
                source = extensions[ext].get("source")
        images = self.gltf.header.get("images")
        if isinstance(source, bool) or not isinstance(source, int) or not isinstance(images, list) \
                or not 0 <= source < len(images) or not isinstance(images[source], dict):
            raise _Unusable(f"its image ({source!r}) does not exist")
        image = images[source]
        mime = image.get("mimeType", "")
        uri = image.get("uri")
        label = f"image {source}" + (f" '{uri[:60]}'" if isinstance(uri, str) and not uri.startswith("data:") else "")
        if mime == "image/ktx2" or (isinstance(uri, str) and uri.lower().endswith(".ktx2")):
            raise _Unusable(f"{label} is a KTX2 image, which lookdev cannot decode")
        try:
            if "bufferView" in image:
                buffer, start, length, _ = self.gltf.view_bytes(image["bufferView"])
                data = buffer[start:start + length]
            elif isinstance(uri, str) and not uri.startswith("data:"):
                import urllib.parse

                path = self.gltf.path.parent / urllib.parse.unquote(uri)
                if not path.is_file():
                    raise _Unusable(f"{label}: no such file ({path})")
                self.gltf.sources.append(path)
                return path, str(path)
            else:
                data = uri_bytes(self.gltf.path, uri, label)
        except AssetError as exc:
            raise _Unusable(str(exc).removeprefix(f"{self.gltf.path}: ")) from None
        if self._tmp is None:
            self._tmp = tempfile.TemporaryDirectory(prefix="lookdev-gltf-")
        suffix = _MIME_SUFFIX.get(mime) or _sniff(data)
        path = Path(self._tmp.name) / f"image{source}{suffix}"
        path.write_bytes(data)
        return path, f"{label} (embedded)"


def _number(table: dict, key: str, default: tuple, where: str, notes: list[str], hi: float = 1.0) -> np.ndarray:
    """A factor of the material in [0, hi] (glTF 2.0 section 5.19: factors are in [0, 1]); one that is not
    len(default) finite numbers is the default, with a note."""
    value = table.get(key, default)
    try:
        v = np.asarray(value, np.float64).reshape(-1)
    except (TypeError, ValueError):
        v = np.zeros(0)
    if v.shape != (len(default),) or not np.isfinite(v).all():
        notes.append(f"{where}: {key} {value!r} is not {len(default)} finite number(s): {list(default)} is used")
        v = np.asarray(default, np.float64)
    return np.clip(v, 0.0, hi)


def _sniff(data: bytes) -> str:
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return ".png"
    if data[:3] == b"\xff\xd8\xff":
        return ".jpg"
    if data[:4] == b"RIFF" and data[8:12] == b"WEBP":
        return ".webp"
    return ".img"


def _renamed(texture: Texture, name: str) -> Texture:
    """The texture under its in-memory key (served to the renderer by that name, lookdev.render.map_textures)."""
    return Texture(texture.texels, texture.kind, Path(name), texture.srgb_decoded, texture.notes)


def part_uvs(prim: Primitive, uv_set: tuple | None) -> tuple[np.ndarray | None, str | None]:
    """The part's UVs in lookdev's convention through its material's UV set and transform, and a note when the
    set it asks for is missing."""
    tex_coord, matrix = uv_set if uv_set is not None else (0, np.eye(3))
    uv = prim.uvs[tex_coord]
    if uv is None:
        return None, (f"'{prim.name}' has no TEXCOORD_{tex_coord}" if uv_set is not None else None)
    return lookdev_uvs(uv, matrix), None


def with_gltf_parts(mesh, gltf: GltfFile, prims: list[Primitive]):
    """`mesh` (built from `prims` by lookdev.mesh.load) with its parts, their materials, its UVs and the file's notes."""
    from dataclasses import replace

    from .parts import Part, without_maps

    reader = MaterialReader(gltf)
    parts, uvs, missing, start = [], [], [], 0
    for prim in prims:
        material, uv_set = reader.material(prim.material) if prim.material is not None else (None, None)
        uv, note = part_uvs(prim, uv_set)
        if note:
            missing.append(note)
        uvs.append(uv)
        parts.append(Part(prim.name, start, len(prim.positions), material))
        start += len(prim.positions)
    mesh = replace(mesh, parts=tuple(parts), notes=tuple(gltf.notes),
                   sources=tuple(dict.fromkeys([gltf.path, *gltf.sources])))
    joined = None if any(u is None for u in uvs) else np.concatenate(uvs).astype(np.float32)
    if joined is None or not np.isfinite(joined).all():
        why = "; ".join(missing) if missing else None
        return replace(mesh, parts=tuple(without_maps(p, why) for p in parts))
    return replace(mesh, uvs=np.ascontiguousarray(joined))
