"""glTF 2.0 (Khronos glTF 2.0 Specification) with the KHR_materials_ior, KHR_materials_specular and
KHR_materials_clearcoat extensions: the scene's mesh with the record's material, buffers in a .bin and textures
as PNG files beside the .gltf. The material's semantics (the specification's Appendix B and the extensions'
texts):

    base          baseColorFactor = base_color x base_weight (x coat_color: glTF's clearcoat has no colour, so
                  the absorption's normal-incidence tint goes into the base, whose specular it then misses)
    dielectric    dielectric_f0 = min(F0(ior) specularColorFactor, 1) specularFactor, f90 = specularFactor
                  (KHR_materials_specular): specularFactor = specular_weight is exactly lookdev's specular_scale
                  on a Schlick term (Eq 1), specularColorFactor = specular_color
    ior           KHR_materials_ior, relative to the outside; under a coat the base index is n2/n1 (the coat of
                  KHR_materials_clearcoat does not change the base's Fresnel)
    roughness     roughnessFactor = specular_roughness (alpha = r^2, as lookdev's GGX)
    coat          clearcoatFactor = coat_weight, clearcoatRoughnessFactor = coat_roughness; the clearcoat's index
                  is fixed at 1.5 by the extension (another coat_ior is noted)
    diffuse       Lambertian (a diffuse roughness is noted)

The notes go to `asset.extras.lookdev_notes`. Reading (`read`) takes the first material of the file (of its
first mesh's first primitive), with the same semantics backwards.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import LookdevError
from .dialects import relative_ior
from .surface import Surface

GLTF_COAT_IOR = 1.5
EXTENSIONS = ("KHR_materials_ior", "KHR_materials_specular", "KHR_materials_clearcoat")
_READ_EXTENSIONS = EXTENSIONS + ("KHR_texture_transform", "KHR_materials_emissive_strength")
# record field -> (glTF texture slot, channel it reads: None for RGB)
TEXTURE_SLOTS = {"base_color": ("baseColorTexture", None), "specular_roughness": ("metallicRoughnessTexture", 1),
                 "specular_color": ("specularColorTexture", None), "coat_roughness": ("clearcoatRoughnessTexture", 1)}


def material_json(s: Surface, textures: dict, notes: list, normal_index: int | None, normal_scale: float) -> dict:
    """The glTF material of a record; `textures` maps record fields to texture indices."""
    color = np.asarray(s.base_color, np.float64) * s.base_weight
    if s.coat_weight > 0.0 and min(s.coat_color) < 1.0:
        color = color * np.asarray(s.coat_color, np.float64)
        notes.append("glTF's clearcoat has no colour: the coat colour is folded into baseColorFactor (the base "
                     "specular is not tinted)")
    if s.base_diffuse_roughness > 0.0:
        notes.append(f"glTF's diffuse is Lambertian: diffuse roughness {s.base_diffuse_roughness:.4g} is not "
                     "carried")
    pbr = {"baseColorFactor": [float(v) for v in np.clip(color, 0.0, 1.0)] + [1.0],
           "metallicFactor": float(s.base_metalness), "roughnessFactor": float(s.specular_roughness)}
    ior = relative_ior(s.specular_ior, s.coat_ior) if s.coat_weight > 0.0 else float(s.specular_ior)
    ext = {"KHR_materials_ior": {"ior": float(ior)},
           "KHR_materials_specular": {"specularFactor": float(s.specular_weight),
                                      "specularColorFactor": [float(v) for v in s.specular_color]}}
    if s.coat_weight > 0.0:
        ext["KHR_materials_clearcoat"] = {"clearcoatFactor": float(s.coat_weight),
                                          "clearcoatRoughnessFactor": float(s.coat_roughness)}
        if abs(s.coat_ior - GLTF_COAT_IOR) > 1e-6:
            notes.append(f"KHR_materials_clearcoat fixes the coat's index at {GLTF_COAT_IOR}: coat_ior "
                         f"{s.coat_ior:g} is not carried")
    if "base_color" in textures:
        pbr["baseColorTexture"] = {"index": textures["base_color"]}
    if "specular_roughness" in textures:
        pbr["metallicRoughnessTexture"] = {"index": textures["specular_roughness"]}
    if "specular_color" in textures:
        ext["KHR_materials_specular"]["specularColorTexture"] = {"index": textures["specular_color"]}
    if "coat_roughness" in textures and "KHR_materials_clearcoat" in ext:
        ext["KHR_materials_clearcoat"]["clearcoatRoughnessTexture"] = {"index": textures["coat_roughness"]}
    for field in textures:
        if field not in TEXTURE_SLOTS:
            notes.append(f"glTF has no texture slot for {field}: its constant is written")
    out = {"name": "lookdev_material", "pbrMetallicRoughness": pbr, "extensions": ext}
    if normal_index is not None:
        out["normalTexture"] = {"index": normal_index, "scale": float(normal_scale)}
    return out


def _pad4(data: bytes) -> bytes:
    return data + b"\0" * (-len(data) % 4)


def document(mesh, material: dict, images: list[str], bin_name: str, notes: list) -> tuple[dict, bytes]:
    """(glTF JSON, binary buffer) of a lookdev MeshData (file space, y up) with one material."""
    positions = (mesh.positions.astype(np.float64) * mesh.source_radius + mesh.source_center).astype(np.float32)
    normals = mesh.normals.astype(np.float32)
    indices = np.ascontiguousarray(mesh.indices, np.uint32).reshape(-1)
    chunks, views, accessors = [], [], []
    offset = 0

    def add(array: np.ndarray, target: int, component: int, kind: str, minmax: bool = False):
        nonlocal offset
        data = _pad4(np.ascontiguousarray(array).tobytes())
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": int(array.nbytes), "target": target})
        acc = {"bufferView": len(views) - 1, "componentType": component, "count": int(len(array)), "type": kind}
        if minmax:
            acc["min"] = [float(v) for v in array.min(axis=0)]
            acc["max"] = [float(v) for v in array.max(axis=0)]
        accessors.append(acc)
        chunks.append(data)
        offset += len(data)
        return len(accessors) - 1

    attributes = {"POSITION": add(positions, 34962, 5126, "VEC3", True), "NORMAL": add(normals, 34962, 5126, "VEC3")}
    if mesh.uvs is not None:
        uv = mesh.uvs.astype(np.float32).copy()
        uv[:, 1] = 1.0 - uv[:, 1]            # lookdev's v = 0 at the bottom; glTF's at the top
        attributes["TEXCOORD_0"] = add(uv, 34962, 5126, "VEC2")
        if material.get("normalTexture") is not None:
            from ..mesh.parts import tangents

            # MikkTSpace-style frames (lookdev/mesh/parts.py) in lookdev's v-up convention: their bitangent points
            # up the image, glTF's +Y normal-map convention, so a viewer needs not generate its own
            frame = tangents(positions, normals, mesh.uvs, mesh.indices)
            attributes["TANGENT"] = add(frame, 34962, 5126, "VEC4")
    elif images:
        raise LookdevError(f"the mesh '{mesh.name}' has no texture coordinates: its maps cannot be exported")
    index = add(indices, 34963, 5125, "SCALAR")
    binary = b"".join(chunks)
    used = [e for e in EXTENSIONS if e in material.get("extensions", {})]
    doc = {
        "asset": {"version": "2.0", "generator": "lookdev export", **({"extras": {"lookdev_notes": notes}}
                                                                        if notes else {})},
        "extensionsUsed": used,
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "name": mesh.name}],
        "meshes": [{"name": mesh.name, "primitives": [{"attributes": attributes, "indices": index, "material": 0,
                                                      "mode": 4}]}],
        "materials": [material],
        "buffers": [{"byteLength": len(binary), "uri": bin_name}],
        "bufferViews": views, "accessors": accessors,
    }
    if images:
        doc["images"] = [{"uri": name} for name in images]
        doc["samplers"] = [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}]
        doc["textures"] = [{"sampler": 0, "source": i} for i in range(len(images))]
    return doc, binary


# -- reading ---------------------------------------------------------------------------------------------------
def read(path: Path) -> Surface:
    path = Path(path)
    if not path.is_file():
        raise LookdevError(f"material '{path}': no such file")
    data = path.read_bytes()
    if data[:4] == b"glTF":
        doc = _glb_json(data, path)
    else:
        try:
            doc = json.loads(data.decode("utf-8"))
        except (UnicodeDecodeError, ValueError) as exc:
            raise LookdevError(f"material '{path}': not glTF JSON ({exc})") from None
    version = str(doc.get("asset", {}).get("version", ""))
    if not version.startswith("2."):
        raise LookdevError(f"material '{path}': glTF version '{version}' is not supported (2.x only)")
    required = set(doc.get("extensionsRequired", [])) - set(_READ_EXTENSIONS)
    if required:
        raise LookdevError(f"material '{path}': requires unsupported extension(s) {', '.join(sorted(required))}")
    materials = doc.get("materials") or []
    if not materials:
        raise LookdevError(f"material '{path}': the file has no material")
    index = 0
    for mesh in doc.get("meshes", []):
        for prim in mesh.get("primitives", []):
            if "material" in prim:
                index = int(prim["material"])
                break
        break
    m = materials[index]
    pbr = m.get("pbrMetallicRoughness", {})
    ext = m.get("extensions", {})
    color = pbr.get("baseColorFactor", [1.0, 1.0, 1.0, 1.0])
    s = Surface(diffuse_model="lambert", base_color=tuple(float(v) for v in color[:3]),
                base_metalness=float(pbr.get("metallicFactor", 1.0)),
                specular_roughness=float(pbr.get("roughnessFactor", 1.0)),
                specular_ior=float(ext.get("KHR_materials_ior", {}).get("ior", 1.5)))
    spec = ext.get("KHR_materials_specular", {})
    s.specular_weight = float(spec.get("specularFactor", 1.0))
    s.specular_color = tuple(float(v) for v in spec.get("specularColorFactor", [1.0, 1.0, 1.0]))
    coat = ext.get("KHR_materials_clearcoat")
    if coat is not None and float(coat.get("clearcoatFactor", 0.0)) > 0.0:
        s.coat_weight = float(coat["clearcoatFactor"])
        s.coat_roughness = float(coat.get("clearcoatRoughnessFactor", 0.0))
        s.coat_ior = GLTF_COAT_IOR
        s.specular_ior = s.specular_ior * GLTF_COAT_IOR      # the base index whose n2/n1 is the file's ior
    slots = {"base_color": pbr.get("baseColorTexture"), "specular_roughness": pbr.get("metallicRoughnessTexture"),
             "specular_color": spec.get("specularColorTexture"),
             "coat_roughness": (coat or {}).get("clearcoatRoughnessTexture")}
    for field, ref in slots.items():
        if ref is not None:
            s.texture_files[field] = (str(_image_path(doc, ref, path)), TEXTURE_SLOTS[field][1])
    if m.get("normalTexture") is not None:
        s.normal_file = str(_image_path(doc, m["normalTexture"], path))
    for key in ("occlusionTexture", "emissiveTexture"):
        if m.get(key) is not None:
            s.note(f"{key} is not shaded (no such term in the models)")
    if any(float(v) > 0 for v in m.get("emissiveFactor", [0, 0, 0])):
        s.note("emissiveFactor is not shaded")
    for name in sorted(set(ext) - set(EXTENSIONS)):
        s.note(f"extension {name} is not carried")
    return s


def _glb_json(data: bytes, path: Path) -> dict:
    import struct

    if len(data) < 20:
        raise LookdevError(f"material '{path}': a truncated GLB file")
    version, = struct.unpack_from("<I", data, 4)
    if version != 2:
        raise LookdevError(f"material '{path}': GLB container version {version} is not supported (2 only)")
    length, kind = struct.unpack_from("<II", data, 12)
    if kind != 0x4E4F534A:
        raise LookdevError(f"material '{path}': the GLB's first chunk is not JSON")
    try:
        return json.loads(data[20:20 + length].decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as exc:
        raise LookdevError(f"material '{path}': the GLB's JSON chunk is broken ({exc})") from None


def _image_path(doc: dict, ref: dict, path: Path) -> Path:
    try:
        image = doc["images"][doc["textures"][int(ref["index"])]["source"]]
    except (KeyError, IndexError, TypeError, ValueError):
        raise LookdevError(f"material '{path}': a texture reference points at no image") from None
    uri = image.get("uri")
    if uri is None or uri.startswith("data:"):
        raise LookdevError(f"material '{path}': embedded images (buffer views, data URIs) are not read as maps; "
                           "use the file as a mesh (--mesh) to shade with them")
    from urllib.parse import unquote

    file = path.parent / unquote(uri)
    if not file.is_file():
        raise LookdevError(f"material '{path}': image '{uri}' not found (looked for {file})")
    return file
