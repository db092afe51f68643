"""Small glTF files written by the tests themselves: numpy arrays packed into one buffer, the JSON by hand
(glTF 2.0 specification sections 3.6 "Binary data storage" and 4.4 "GLB file format")."""

from __future__ import annotations

import base64
import json
import struct
from pathlib import Path

import numpy as np

_TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}
_COMPONENT = {np.dtype(np.float32): 5126, np.dtype(np.uint32): 5125, np.dtype(np.uint16): 5123,
              np.dtype(np.uint8): 5121}


class Gltf:
    def __init__(self):
        self.blob = bytearray()
        self.json: dict = {"asset": {"version": "2.0"}, "bufferViews": [], "accessors": [], "meshes": [],
                           "nodes": [], "scenes": [{"nodes": []}], "scene": 0}

    def view(self, data: bytes) -> int:
        self.blob.extend(b"\0" * (-len(self.blob) % 4))
        self.json["bufferViews"].append({"buffer": 0, "byteOffset": len(self.blob), "byteLength": len(data)})
        self.blob.extend(data)
        return len(self.json["bufferViews"]) - 1

    def accessor(self, array, **extra) -> int:
        a = np.ascontiguousarray(array)
        width = 1 if a.ndim == 1 else a.shape[1]
        entry = {"bufferView": self.view(a.tobytes()), "componentType": _COMPONENT[a.dtype], "count": len(a),
                 "type": _TYPES[width], **extra}
        if a.dtype == np.float32 and width == 3:
            entry["min"], entry["max"] = a.min(axis=0).tolist(), a.max(axis=0).tolist()
        self.json["accessors"].append(entry)
        return len(self.json["accessors"]) - 1

    def mesh(self, positions, faces, *, normals=None, uv0=None, uv1=None, material=None) -> int:
        attributes = {"POSITION": self.accessor(np.asarray(positions, np.float32))}
        if normals is not None:
            attributes["NORMAL"] = self.accessor(np.asarray(normals, np.float32))
        for key, uv in (("TEXCOORD_0", uv0), ("TEXCOORD_1", uv1)):
            if uv is not None:
                attributes[key] = self.accessor(np.asarray(uv, np.float32))
        prim = {"attributes": attributes, "indices": self.accessor(np.asarray(faces, np.uint32).reshape(-1))}
        if material is not None:
            prim["material"] = material
        self.json["meshes"].append({"primitives": [prim]})
        return len(self.json["meshes"]) - 1

    def node(self, mesh: int, root: bool = True, **fields) -> int:
        self.json["nodes"].append({"mesh": mesh, **fields})
        index = len(self.json["nodes"]) - 1
        if root:
            self.json["scenes"][0]["nodes"].append(index)
        return index

    def image(self, data: bytes | None = None, *, uri: str | None = None, mime: str = "image/png",
              embed: str = "bufferView", sampler_ext: dict | None = None) -> int:
        """A texture of an image: in a bufferView, a data URI or a file `uri`; returns the texture index."""
        images = self.json.setdefault("images", [])
        if uri is not None:
            images.append({"uri": uri})
        elif embed == "bufferView":
            images.append({"bufferView": self.view(data), "mimeType": mime})
        else:
            images.append({"uri": f"data:{mime};base64," + base64.b64encode(data).decode()})
        texture = {"source": len(images) - 1}
        if sampler_ext:
            texture["extensions"] = sampler_ext
        self.json.setdefault("textures", []).append(texture)
        return len(self.json["textures"]) - 1

    def material(self, **pbr) -> int:
        extra = {k: pbr.pop(k) for k in list(pbr) if k in ("normalTexture", "extensions", "emissiveFactor", "name")}
        self.json.setdefault("materials", []).append({"pbrMetallicRoughness": pbr, **extra})
        return len(self.json["materials"]) - 1

    def save(self, path: Path) -> Path:
        path = Path(path)
        if path.suffix == ".glb":
            body = json.dumps({**self.json, "buffers": [{"byteLength": len(self.blob)}]}).encode()
            body += b" " * (-len(body) % 4)
            binary = bytes(self.blob) + b"\0" * (-len(self.blob) % 4)
            chunks = struct.pack("<II", len(body), 0x4E4F534A) + body + struct.pack("<II", len(binary), 0x004E4942) + binary
            path.write_bytes(b"glTF" + struct.pack("<II", 2, 12 + len(chunks)) + chunks)
        else:
            uri = "data:application/octet-stream;base64," + base64.b64encode(bytes(self.blob)).decode()
            path.write_text(json.dumps({**self.json, "buffers": [{"byteLength": len(self.blob), "uri": uri}]}))
        return path


QUAD_POSITIONS = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
QUAD_FACES = np.array([[0, 1, 2], [0, 2, 3]], np.uint32)
QUAD_UV = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32)      # glTF: v = 0 at the top of the image


def png_bytes(pixels: np.ndarray) -> bytes:
    """PNG bytes of uint8 or uint16 pixels (h, w, c) written by OpenImageIO, alpha stored unassociated."""
    import tempfile

    import OpenImageIO as oiio

    with tempfile.TemporaryDirectory() as tmp:
        path = str(Path(tmp) / "image.png")
        h, w, c = pixels.shape
        spec = oiio.ImageSpec(w, h, c, "uint16" if pixels.dtype == np.uint16 else "uint8")
        spec.attribute("oiio:UnassociatedAlpha", 1)
        out = oiio.ImageOutput.create(path)
        assert out.open(path, spec) and out.write_image(np.ascontiguousarray(pixels)) and out.close()
        return Path(path).read_bytes()


def textured_quad(path: Path, image: bytes | None = None, *, info: dict | None = None, uv1=None, **image_kw) -> Path:
    """A quad facing +Z with TEXCOORD_0 spanning the image (and `uv1` as TEXCOORD_1), its material's base colour
    the texture of `image` (textureInfo `info` extra fields)."""
    g = Gltf()
    texture = g.image(image, **image_kw)
    material = g.material(baseColorTexture={"index": texture, **(info or {})}, metallicFactor=0.0)
    g.node(g.mesh(QUAD_POSITIONS, QUAD_FACES, normals=np.tile([0, 0, 1.0], (4, 1)), uv0=QUAD_UV, uv1=uv1,
                  material=material))
    return g.save(path)


def struct_glb(gltf_path: Path) -> Path:
    """The JSON of a .gltf in a GLB container of its own (a JSON chunk only: its buffers keep their URIs)."""
    body = Path(gltf_path).read_bytes()
    body += b" " * (-len(body) % 4)
    chunk = struct.pack("<II", len(body), 0x4E4F534A) + body
    out = Path(gltf_path).with_suffix(".glb")
    out.write_bytes(b"glTF" + struct.pack("<II", 2, 12 + len(chunk)) + chunk)
    return out
