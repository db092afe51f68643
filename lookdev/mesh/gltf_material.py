"""glTF metallic-roughness materials (and OBJ/MTL materials, as trimesh reads them) converted to this project's
single-layer Blinn-Phong material, one per mesh part.

The conversion (glTF 2.0 specification, Appendix B, "BRDF Implementation", for the metallic blend):

    diffuse albedo   base_color = c (1 - m)                       c: baseColorFactor x baseColorTexture (linear)
    specular F0      f0         = 0.04 (1 - m) + c m              m: metallicFactor (x texture, see below)
    shininess        s          = 2 / alpha^2 - 2, alpha = r^2    r: roughnessFactor x roughness (G channel)
    normal map       normalTexture; its `scale` is the part's normal_strength (n.xy *= scale, glTF 2.0 section
                     5.20.3; files read through trimesh, which drops it, keep the scene's normal_strength)
    GGX roughness    roughness  = r                                (read when the configuration's specular = ggx)

The shininess is the Blinn-Phong exponent whose normal distribution matches the Beckmann / GGX one of the same
alpha near the peak (Walter et al. 2007, section 5.2; the same mapping as Karis 2013); `lookdev report` states
its error against GGX (lookdev/report/map_cost.py). r is kept in [maps.R_MIN, 1] so s is in [0, 1e5]. A
configuration with the GGX lobe (`specular = ggx`) reads r itself: no conversion, no error.

Textures: baseColorTexture becomes a `base_color` map (sRGB decoded, gain (1 - m) |factor|) and, when m > 0,
an `f0` map of the same image (scale m |factor|, bias 0.04 (1 - m)): both are affine in the texture, so the
conversion is exact per texel. The roughness channel of metallicRoughnessTexture becomes a `shininess` map
(curve `roughness`, scale = roughnessFactor) and a linear `roughness` map (scale = roughnessFactor) for GGX. Documented fallbacks, each reported as a note on stderr: a
non-grey baseColorFactor with a texture keeps its mean (the gain is a scalar); a metallic *texture* is
replaced by its mean times metallicFactor (f0 and base_color would need the product of two textures);
occlusion and emissive are not shaded (the models have no ambient-occlusion or emission term).

The values keep the untextured conversion (the factors), so a part whose maps cannot apply (a mesh without UVs:
lookdev.mesh.parts drops them with a note) still shades with its factors.

A glTF file's materials are read from its JSON by lookdev.mesh.gltf_parts (images decoded by OpenImageIO) and
converted by `from_factors`; `convert` serves trimesh materials (an OBJ's MTL, as trimesh reads it, with its
map_Kd read by lookdev.mesh.obj_material; an in-memory trimesh with PIL images). Decoded images become
`lookdev.maps.textures.Texture`s under a key `FILE#...`, which the renderer's `MapTextures` serves like a file. A
factor that is not finite numbers is a note and its default is used; an MTL's Kd is a dielectric's (m = 0:
trimesh's conversion leaves metallic unset, which glTF reads as 1, a metal).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..environment.image import srgb_to_linear
from ..maps.spec import MapSpec
from ..maps.textures import Texture

DIELECTRIC_F0 = 0.04


@dataclass
class PartMaterial:
    """A part's own material: parameter values, maps (with their in-memory images) and conversion notes."""

    values: dict[str, Any] = field(default_factory=dict)
    maps: dict[str, MapSpec] = field(default_factory=dict)
    images: dict[str, Texture] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


def shininess_of_roughness(r: float) -> float:
    from ..maps.spec import shininess_from_roughness

    return float(shininess_from_roughness(r))


def _image(img, srgb: bool, key: str) -> Texture:
    """A decoded texture of a PIL image: RGB float32 in [0, 1], sRGB decoded when `srgb`."""
    rgb = np.asarray(img.convert("RGB"), dtype=np.float32) / np.float32(255.0)
    if srgb:
        rgb = srgb_to_linear(rgb)
    return Texture(np.ascontiguousarray(rgb), "color", Path(key), srgb)


def _grey(texture: Texture, channel: int) -> Texture:
    return Texture(np.ascontiguousarray(texture.texels[..., channel:channel + 1]), "scalar", texture.path, False)


def _factor(value, default, n, notes: list[str], where: str) -> np.ndarray:
    """A material factor as n float64 values; a value that is not n finite numbers is the default, with a note."""
    default = np.asarray(default, np.float64)
    if value is None:
        return default
    try:
        v = np.asarray(value, np.float64).reshape(-1)[:n]
        if np.asarray(value).dtype == np.uint8:
            v = v / 255.0
    except (TypeError, ValueError):
        v = np.zeros(0)
    if v.shape != default.shape or not np.isfinite(v).all():
        notes.append(f"{where} is {value!r}, not {n} finite number(s): {tuple(float(d) for d in default)} is used")
        return default
    return v


def convert(material, key: str, base_texture: Texture | None = None, use_trimesh_image: bool = True) -> PartMaterial:
    """The PartMaterial of a trimesh material (PBRMaterial, SimpleMaterial or None); `key` names its images.
    Without `use_trimesh_image` the base colour texture is `base_texture` (read by lookdev itself: an MTL's map_Kd
    through OpenImageIO, lookdev.mesh.obj_material; None: untextured) instead of the image trimesh decoded."""
    out = PartMaterial()
    if material is None:
        return out
    dielectric = False
    if not hasattr(material, "metallicFactor") and hasattr(material, "to_pbr"):
        gloss = getattr(material, "glossiness", None)
        if gloss is not None and not (isinstance(gloss, (int, float)) and 0.0 <= gloss < 1e30):
            out.notes.append(f"{key}: Ns {gloss!r} is not a specular exponent >= 0: Ns 0 is used")
            material.glossiness = 0.0
        material = material.to_pbr()              # OBJ/MTL SimpleMaterial: trimesh's own conversion
        dielectric = True                         # an MTL's Kd is a diffuse colour, not a metal's (glTF's m = 1)
    c = np.clip(_factor(getattr(material, "baseColorFactor", None), (1.0, 1.0, 1.0), 3, out.notes,
                        f"{key}: the base colour"), 0.0, 1.0)
    m = float(np.clip(_factor(getattr(material, "metallicFactor", None), [0.0 if dielectric else 1.0], 1, out.notes,
                              f"{key}: metallicFactor")[0], 0.0, 1.0))
    r = float(np.clip(_factor(getattr(material, "roughnessFactor", None), [1.0], 1, out.notes,
                              f"{key}: roughnessFactor")[0], 0.0, 1.0))
    textures: dict[str, Texture] = {}
    base_tex = getattr(material, "baseColorTexture", None) if use_trimesh_image else None
    if base_texture is not None:
        textures["base_color"] = base_texture
    elif base_tex is not None:
        textures["base_color"] = _image(base_tex, True, f"{key}/baseColor")
    mr_tex = getattr(material, "metallicRoughnessTexture", None)
    if mr_tex is not None:
        mr = _image(mr_tex, False, f"{key}/metallicRoughness")
        textures["roughness"] = _grey(mr, 1)
        textures["metallic"] = _grey(mr, 2)
    normal_tex = getattr(material, "normalTexture", None)
    if normal_tex is not None:
        tex = _image(normal_tex, False, f"{key}/normal")
        textures["normal"] = Texture(tex.texels, "normal", tex.path, False)
    unshaded = [slot for slot in ("occlusionTexture", "emissiveTexture") if getattr(material, slot, None) is not None]
    emissive = getattr(material, "emissiveFactor", None)
    if emissive is not None and np.any(np.asarray(emissive) > 0):
        unshaded.append("emissiveFactor")
    return from_factors(c, m, r, textures, unshaded, key, out)


def from_factors(c: np.ndarray, m: float, r: float, textures: dict[str, Texture], unshaded: list[str], key: str,
                 out: PartMaterial) -> PartMaterial:
    """The conversion of the module docstring from the factors and the decoded textures (slots base_color,
    metallic and roughness (scalar), normal); `unshaded` lists the slots with no term in the models."""
    if "metallic" in textures:
        metal_texels = textures["metallic"].texels
        metal = float(metal_texels.mean())
        if np.ptp(metal_texels) > 1e-3:
            out.notes.append(f"{key}: metallic texture replaced by its mean {metal:.3g} (x factor {m:.3g})")
        m *= metal
    if "roughness" in textures:
        rough = textures["roughness"]
        name = str(rough.path) + "#G"
        out.images[name] = rough
        out.maps["shininess"] = MapSpec("shininess", Path(name), scale=r, roughness=True)
        out.maps["roughness"] = MapSpec("roughness", Path(name), scale=r)
    out.values["shininess"] = shininess_of_roughness(r)
    out.values["roughness"] = r
    out.values["base_color"] = tuple(float(v) for v in np.clip(c * (1.0 - m), 0.0, 1.0))
    out.values["f0"] = tuple(float(v) for v in np.clip(DIELECTRIC_F0 * (1.0 - m) + c * m, 0.0, 1.0))
    if "base_color" in textures:
        tex = textures["base_color"]
        out.images[str(tex.path)] = tex
        f = float(c.mean())
        if np.ptp(c) > 1e-3:
            out.notes.append(f"{key}: baseColorFactor {tuple(round(float(v), 3) for v in c)} with a texture: its mean {f:.3g} "
                             "is used")
        out.maps["base_color"] = MapSpec("base_color", tex.path, gain=f * (1.0 - m))
        if m > 0.0:
            out.maps["f0"] = MapSpec("f0", tex.path, scale=m * f, bias=DIELECTRIC_F0 * (1.0 - m))
    if "normal" in textures:
        tex = textures["normal"]
        out.images[str(tex.path)] = tex
        out.maps["normal"] = MapSpec("normal", tex.path)
    for tex in textures.values():
        out.notes.extend(tex.notes)
    for slot in unshaded:
        out.notes.append(f"{key}: {slot} is not shaded" + (" (no such term in the models)"
                                                           if slot.endswith("Texture") else ""))
    return out
