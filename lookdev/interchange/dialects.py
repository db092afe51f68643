"""The node-based targets' inputs for the record (surface.py): OpenPBR Surface, Autodesk Standard Surface and
UsdPreviewSurface. MaterialX (mtlx.py) writes and reads all three as nodes; USD (usd.py) the last one.

Each dialect turns the record into {input name: value} (`inputs`), names the input that takes each record
field's texture (`texture_input`), and turns a node's inputs back into a record (`surface`). Their semantics:

* OpenPBR Surface (ASWF OpenPBR Surface Specification v1.1): the record's own names. Under a coat the base's
  index is divided by coat_ior (the specification's "Coat" section; MaterialX's open_pbr_surface graph,
  specular_to_coat_ior_ratio), so specular_ior = n2 carries lookdev's bottom Fresnel of n1 -> n2 exactly.
  coat_darkening = 0: lookdev's layered model (Gotanda 2012 section 2) has no internal-reflection darkening.
  base_diffuse_roughness is EON's r (energy_compensation = true in the graph's oren_nayar_diffuse_bsdf).
* Standard Surface (Georgiev et al. 2019, "Autodesk Standard Surface" 1.0): base, diffuse_roughness
  (the qualitative Oren-Nayar sigma: oren_nayar_diffuse_bsdf without energy compensation), metalness,
  specular, specular_IOR (relative to the outside medium, coated or not: its graph feeds specular_IOR straight
  to the dielectric BSDF, so a coated base writes n2/n1), coat, coat_color (a tint of everything under the coat,
  once: the closest match of the normal-incidence absorption), coat_IOR.
* UsdPreviewSurface (Pixar, "UsdPreviewSurface Specification" 2.6; MaterialX's usd_preview_surface graph): the
  specular workflow (useSpecularWorkflow = 1) takes the normal-incidence reflectance specularColor itself
  (Schlick to white at grazing); `ior` sets the clearcoat's F0 (the graph's coat_F0) and so is the coat's index
  when there is a coat; no diffuse roughness (Lambert), no coat colour (folded into diffuseColor, a note says
  so), no specular weight (folded into specularColor).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .mapping import f0_of_ior, ior_of_f0
from .surface import COLOR_FIELDS, Surface


def _rgb(v) -> tuple:
    return tuple(float(x) for x in np.broadcast_to(np.asarray(v, np.float64), (3,)))


def relative_ior(n2: float, n1: float, at_least_one: bool = True) -> float:
    """The index of the base seen from inside the coat, n2/n1; `at_least_one` gives max(n2/n1, n1/n2) (the
    same normal-incidence reflectance) for the formats whose index must be >= 1 (glTF's KHR_materials_ior)."""
    r = n2 / n1 if n1 > 0 else 1.0
    return max(r, 1.0 / r) if at_least_one and r > 0 else r


@dataclass(frozen=True)
class Dialect:
    node: str                     # the MaterialX node category / the USD shader id
    diffuse_model: str            # the model of its diffuse roughness (mapping.DIFFUSE_CONFIGS)
    names: dict                   # record field -> input name
    normal_input: str
    doc: str

    def texture_input(self, field: str) -> str | None:
        if self is PREVIEW:
            return {"base_color": "diffuseColor", "specular_roughness": "roughness",
                    "coat_roughness": "clearcoatRoughness"}.get(field)
        return self.names.get(field)

    def inputs(self, s: Surface) -> tuple[dict, list]:
        """{input: value} of the record, and the notes of what this dialect cannot hold."""
        notes = []
        if self is PREVIEW:
            return _preview_inputs(s, notes), notes
        out = {self.names[f]: (_rgb(v) if f in COLOR_FIELDS else float(v)) for f, v in s.values().items()}
        if s.diffuse_model != self.diffuse_model and s.base_diffuse_roughness > 0.0:
            notes.append(f"{self.node}: the diffuse model {s.diffuse_model} is carried with the same roughness "
                         f"under {self.node}'s {self.diffuse_model}")
        if s.specular_weight != 1.0:
            notes.append(f"{self.node}: specular_scale {s.specular_weight:g} is its specular weight, which scales "
                         "the reflectance its own way towards grazing (glTF's specularFactor is exact)")
        if self is STANDARD and s.coat_weight > 0.0:
            out["specular_IOR"] = relative_ior(s.specular_ior, s.coat_ior, at_least_one=False)
        if self is OPENPBR:
            out["coat_darkening"] = 0.0
        return out, notes

    def surface(self, get) -> Surface:
        """The record of a node whose inputs `get(name)` returns (the node definition's default when unset)."""
        if self is PREVIEW:
            return _preview_surface(get)
        s = Surface(diffuse_model=self.diffuse_model)
        for field, name in self.names.items():
            value = get(name)
            setattr(s, field, _rgb(value) if field in COLOR_FIELDS else float(value))
        if self is STANDARD and s.coat_weight > 0.0:
            s.specular_ior = s.specular_ior * s.coat_ior
        return s


_IDENTITY = {f: f for f in Surface.value_fields()}
OPENPBR = Dialect("open_pbr_surface", "eon", _IDENTITY, "geometry_normal", "OpenPBR Surface")
STANDARD = Dialect("standard_surface", "on_qualitative", {
    "base_weight": "base", "base_color": "base_color", "base_diffuse_roughness": "diffuse_roughness",
    "base_metalness": "metalness", "specular_weight": "specular", "specular_color": "specular_color",
    "specular_roughness": "specular_roughness", "specular_ior": "specular_IOR", "coat_weight": "coat",
    "coat_color": "coat_color", "coat_roughness": "coat_roughness", "coat_ior": "coat_IOR"},
    "normal", "Autodesk Standard Surface")
PREVIEW = Dialect("UsdPreviewSurface", "lambert", {}, "normal", "UsdPreviewSurface")
DIALECTS = {d.node: d for d in (OPENPBR, STANDARD, PREVIEW)}


def base_f0(s: Surface) -> np.ndarray:
    """The base's normal-incidence reflectance, specular weight included: F0 of the index the base sees (n2/n1
    under a coat) times specular_color, at most 1."""
    n = relative_ior(s.specular_ior, s.coat_ior) if s.coat_weight > 0.0 else s.specular_ior
    return np.minimum(float(f0_of_ior(n)) * np.asarray(s.specular_color, np.float64), 1.0) * s.specular_weight


def _preview_inputs(s: Surface, notes: list) -> dict:
    color = np.asarray(s.base_color, np.float64) * s.base_weight
    if s.coat_weight > 0.0 and min(s.coat_color) < 1.0:
        color = color * np.asarray(s.coat_color, np.float64)
        notes.append("UsdPreviewSurface has no coat colour: it is folded into diffuseColor (the base specular "
                     "is not tinted)")
    if s.base_diffuse_roughness > 0.0:
        notes.append(f"UsdPreviewSurface is Lambertian: diffuse roughness {s.base_diffuse_roughness:.4g} is not "
                     "carried")
    if s.specular_weight < 1.0:
        notes.append("UsdPreviewSurface has no specular weight: it scales specularColor (the grazing "
                     "reflectance stays 1)")
    out = {"diffuseColor": _rgb(color), "useSpecularWorkflow": 1, "specularColor": _rgb(base_f0(s)),
           "metallic": float(s.base_metalness), "roughness": float(s.specular_roughness),
           "clearcoat": float(s.coat_weight), "clearcoatRoughness": float(s.coat_roughness),
           "ior": float(s.coat_ior if s.coat_weight > 0.0 else s.specular_ior)}
    return out


def _preview_surface(get) -> Surface:
    s = Surface(diffuse_model="lambert", base_color=_rgb(get("diffuseColor")),
                specular_roughness=float(get("roughness")), coat_weight=float(get("clearcoat")),
                coat_roughness=float(get("clearcoatRoughness")))
    ior = float(get("ior"))
    if int(get("useSpecularWorkflow")):
        f0 = np.asarray(_rgb(get("specularColor")))
        peak = float(np.max(f0))
        if s.coat_weight > 0.0:
            s.coat_ior = ior
            n = float(ior_of_f0(peak)) if peak > 0.0 else 1.0
            s.specular_ior = n * ior                  # the base index that gives this reflectance under the coat
        else:
            s.specular_ior = float(ior_of_f0(peak)) if peak > 0.0 else 1.0
        base = float(f0_of_ior(relative_ior(s.specular_ior, s.coat_ior) if s.coat_weight > 0 else s.specular_ior))
        s.specular_color = _rgb(np.clip(f0 / base, 0.0, 1.0)) if base > 0.0 else (1.0, 1.0, 1.0)
    else:
        s.base_metalness = float(get("metallic"))
        if s.coat_weight > 0.0:
            s.coat_ior = ior
        else:
            s.specular_ior = ior
    if float(get("opacity")) < 1.0:
        s.note("UsdPreviewSurface opacity is not carried (lookdev's materials are opaque)")
    if max(_rgb(get("emissiveColor"))) > 0.0:
        s.note("UsdPreviewSurface emissiveColor is not shaded (no emission term in the models)")
    return s
