"""The mapping between lookdev's material and the neutral OpenPBR record (surface.py), both ways: the one place
that says how each lookdev model is carried. Format modules translate the record into their own inputs.

lookdev -> record (`to_surface`):

    diffuse albedo        base_color = rho, base_weight = 1, base_metalness = 0
    diffuse roughness     base_diffuse_roughness = the sigma the model reads (Eq 21 from the shininess when the
                          configuration takes it from there), kept in [0, 1]. lookdev's `eon` reads sigma as EON's
                          r (lookdev/registry/models.py), which is OpenPBR's base_diffuse_roughness (Portsmouth, Kutz and
                          Hill 2025, "EON: a practical energy-preserving rough diffuse BRDF"; OpenPBR v1.1 section
                          "Base"): exact. Standard Surface's diffuse_roughness is the qualitative Oren-Nayar sigma
                          (Georgiev et al. 2019, "Autodesk Standard Surface", "Base"; Oren and Nayar 1994):
                          exact for `on_qualitative`. Lambert: 0. Another Oren-Nayar variant is carried with the
                          same sigma under the target's model (a note says so).
    specular lobe         specular_roughness = r. GGX (specular = ggx): r itself, exact. The Eq 1 Blinn-Phong
                          lobe (Gotanda 2010): the GGX roughness fitted to the lobe (bp_ggx_fit.py, tabulated per
                          normalisation), not Walter's s = 2/alpha^2 - 2.
    f0                    single layer: specular_ior = n with ((n - 1)/(n + 1))^2 = max(f0) (the dielectric F0 of
                          an index n, Schlick 1994), specular_color = f0 / F0(n) (so F0(n) specular_color = f0 at
                          normal incidence), specular_weight = specular_scale.
    coat                  layered (Gotanda 2012 section 2): coat_weight = 1, coat_ior = n1 (coat_ior),
                          coat_roughness = the fitted roughness of coat_shininess, specular_ior = n2 (base_ior:
                          OpenPBR's base index under a coat is relative to the coat, n2/n1, as lookdev's bottom
                          Fresnel F0 = ((n1 - n2)/(n1 + n2))^2, Eq 5), specular_color = 1, specular_weight =
                          specular_scale, specular_roughness = the fitted roughness of the bottom shininess.
    absorption            coat_color = the absorption law's factor at normal incidence, the closest match there:
                          Eq 2 exact exp(-2 alpha), Eq 3 linear max(1 - 2 alpha', 0), none 1 (both refracted
                          cosines are 1 at normal incidence). The growth of the path towards grazing is the
                          target's own.

record -> lookdev (`from_surface`): the inverse. A record with a coat becomes a layered configuration (lookdev's
coat and bottom lobes are Blinn-Phong: the shininess whose fitted roughness is the record's), coat_absorption =
-ln(coat_color)/2 (the exact law's inverse at normal incidence). Without a coat: the single-layer GGX lobe
(specular = ggx, roughness = specular_roughness, exact), f0 = min(F0(specular_ior) specular_color, 1),
specular_scale = specular_weight, base_metalness blended as glTF does (Appendix B of the glTF 2.0
specification). The diffuse model is the record's: eon (OpenPBR), on_qualitative (Standard Surface) or Lambert.
"""

from __future__ import annotations

import numpy as np

from ..errors import LookdevError
from . import bp_ggx_fit
from .surface import Surface

SIGMA_MAX = 1.0                  # OpenPBR base_diffuse_roughness and Standard Surface diffuse_roughness: [0, 1]
IOR_MAX = 3.0                    # the soft range of OpenPBR specular_ior, Standard Surface specular_IOR
ABSORPTION_MAX = 10.0            # lookdev's coat_absorption range (lookdev/registry/parameters.py)
COLOR_FLOOR = np.exp(-2.0 * ABSORPTION_MAX)
# the diffuse model each record's base_diffuse_roughness belongs to, as a lookdev configuration
DIFFUSE_CONFIGS = {"eon": "diffuse=eon,sh_diffuse=exact", "on_qualitative": "diffuse=on_qualitative,sh_diffuse=exact",
                   "lambert": ""}


def f0_of_ior(n):
    """Normal-incidence reflectance of a dielectric of index n in air: ((n - 1)/(n + 1))^2."""
    n = np.asarray(n, np.float64)
    return ((n - 1.0) / (n + 1.0)) ** 2


def ior_of_f0(f0):
    """The index whose normal-incidence reflectance is f0 (inverse of `f0_of_ior`), f0 in [0, 1)."""
    root = np.sqrt(np.clip(np.asarray(f0, np.float64), 0.0, 0.999999))
    return (1.0 + root) / (1.0 - root)


def coat_color_of_absorption(alpha, law: str):
    """The absorption factor at normal incidence (Eq 2 or Eq 3 with both refracted cosines 1)."""
    alpha = np.asarray(alpha, np.float64)
    if law == "exact":
        return np.exp(-2.0 * alpha)
    if law == "linear":
        return np.clip(1.0 - 2.0 * alpha, 0.0, 1.0)
    return np.ones_like(alpha)


def absorption_of_coat_color(color):
    """Eq 2's alpha whose normal-incidence factor exp(-2 alpha) is `color` (kept in lookdev's range)."""
    c = np.clip(np.asarray(color, np.float64), COLOR_FLOOR, 1.0)
    return np.clip(-0.5 * np.log(c), 0.0, ABSORPTION_MAX) + 0.0      # + 0.0: no negative zero


# -- lookdev -> record --------------------------------------------------------------------------------------------
def _fields(cfg, p: dict, ior: float | None = None) -> dict:
    """The record's fields of lookdev values `p` (arrays broadcast: a texture's texels give per-texel fields).
    `ior`: the single-layer specular_ior, fixed by the constant f0 (an index cannot vary per texel in the
    formats); None derives it from p["f0"]."""
    from ..shading.model import diffuse_roughness

    out = {"base_color": np.asarray(p["base_color"], np.float64), "base_weight": 1.0, "base_metalness": 0.0}
    sigma, _ = diffuse_roughness(cfg, p)
    out["base_diffuse_roughness"] = np.clip(sigma, 0.0, SIGMA_MAX) if cfg.is_oren_nayar else 0.0
    k = np.asarray(p["specular_scale"], np.float64) if cfg.has_specular else 0.0
    out["specular_weight"] = k
    if cfg.layered:
        out["specular_roughness"] = bp_ggx_fit.roughness_of_shininess(p["shininess"], cfg.normalization)
        out["specular_ior"] = np.asarray(p["base_ior"], np.float64)
        out["specular_color"] = np.ones(3)
        out["coat_weight"] = 1.0
        out["coat_ior"] = np.asarray(p["coat_ior"], np.float64)
        out["coat_roughness"] = bp_ggx_fit.roughness_of_shininess(p["coat_shininess"], cfg.normalization)
        law = cfg.absorption
        out["coat_color"] = coat_color_of_absorption(p.get("coat_absorption", (0.0, 0.0, 0.0)), law)
        return out
    if cfg.specular == "ggx":
        out["specular_roughness"] = np.asarray(p["roughness"], np.float64)
    else:
        out["specular_roughness"] = bp_ggx_fit.roughness_of_shininess(p["shininess"], cfg.normalization)
    f0 = np.asarray(p["f0"], np.float64)
    if ior is None:
        ior = float(np.clip(ior_of_f0(np.max(f0)), 1.0, IOR_MAX))
    base = float(f0_of_ior(ior))
    out["specular_ior"] = ior
    out["specular_color"] = np.clip(f0 / base, 0.0, 1.0) if base > 0.0 else np.ones(3)
    out["coat_weight"] = 0.0
    return out


def _constant(value):
    v = np.asarray(value, np.float64)
    return tuple(float(x) for x in v.reshape(-1)[:3]) if v.size >= 3 else float(v.reshape(-1)[0])


_SAME_MODEL = {"eon": "eon", "on_qualitative": "on_qualitative", "lambert": "lambert"}


def shader_config(scene):
    """The configuration the scene's material renders with (its terms that its values make no-ops compiled out)."""
    values = {k: v for k, v in scene.params.values.items() if k not in scene.maps}   # a mapped slider: no no-op
    return scene.shader_config().specialise(has_env=True, light_count=max(1, len(scene.lights)), params=values)


def to_surface(scene, log_mesh_parts: bool = True) -> Surface:
    """The record of a scene's material, its maps as per-texel fields, and the notes of what is approximated."""
    from ..maps.textures import load_texture
    from ..maps.spec import NORMAL, remap

    cfg = shader_config(scene)
    p = scene.params.as_arrays()
    fields = _fields(cfg, p)
    surface = Surface(**{name: _constant(v) for name, v in fields.items()}, diffuse_model=cfg.diffuse)
    _notes(cfg, scene, surface)
    ior = surface.specular_ior if not cfg.layered else None
    for name, spec in sorted(scene.maps.items()):
        texture = load_texture(spec.path, spec.kind, spec.what, spec.channel)
        if name == NORMAL:
            texels = texture.texels.astype(np.float64)
            if spec.directx:
                texels = texels.copy()
                texels[..., 1] = 1.0 - texels[..., 1]
            surface.normal = texels
            continue
        values = remap(spec, texture.texels.astype(np.float64))
        per_texel = _fields(cfg, {**p, name: values}, ior)
        found = []
        for field, value in per_texel.items():
            value = np.asarray(value, np.float64)
            if value.ndim == 3:
                if field in surface.textures:
                    surface.note(f"'{field}' depends on two maps; the {name} map's is dropped")
                    continue
                surface.textures[field] = np.ascontiguousarray(np.broadcast_to(
                    value if value.shape[-1] == 3 else value[..., :1], value.shape[:2] + (3,)))
                found.append(field)
        if not found:
            surface.note(f"the {name} map drives nothing the formats carry: left out")
        if name == "f0" and np.any(np.asarray(per_texel["specular_color"]) >= 1.0) and not cfg.layered:
            surface.note(f"the f0 map exceeds F0(specular_ior = {ior:.4g}) = max of the constant f0 in places: "
                         "those texels are clipped to specular_color 1")
    from ..mesh.parts import MATERIAL_FORMATS

    if getattr(scene, "mesh_materials", False) and scene.mesh_path().suffix.lower() in MATERIAL_FORMATS:
        try:
            from ..mesh.load import load_mesh

            parts = load_mesh(scene.mesh_path()).parts
        except Exception:          # the mesh is checked again where it is written; here only the note matters
            parts = ()
        if any(part.material is not None for part in parts):
            surface.note("the mesh file's own part materials are not exported: the scene's material is")
    return surface


def _notes(cfg, scene, surface: Surface) -> None:
    """What the record cannot hold of this configuration (the format modules add their own)."""
    p = scene.params.values
    if cfg.is_oren_nayar:
        from ..shading.model import diffuse_roughness

        sigma = float(diffuse_roughness(cfg, scene.params.as_arrays())[0])
        if sigma > SIGMA_MAX:
            surface.note(f"diffuse roughness sigma = {sigma:.4g} is above the formats' range: carried as "
                         f"{SIGMA_MAX:g}")
    if not cfg.layered and cfg.specular == "blinn_phong" or cfg.layered:
        surface.note("the Eq 1 Blinn-Phong lobe is carried as the GGX roughness fitted to it "
                     "(lookdev/interchange/bp_ggx_fit.py; the lobes differ in shape, the export error says how much)")
    if not cfg.layered:
        f0 = np.asarray(p["f0"], np.float64)
        if float(np.max(f0)) > float(f0_of_ior(IOR_MAX)):
            surface.note(f"f0 {tuple(np.round(f0, 4))} is beyond a dielectric of index {IOR_MAX:g}: "
                         f"specular_color is clipped (a metal's f0 is not carried)")
    else:
        if cfg.bottom_fresnel == "constant":
            surface.note("bottom_fresnel = constant (Eq 5): the targets use the angle-dependent Fresnel (Eq 4)")
        if cfg.absorption != "none":
            surface.note(f"coat absorption ({cfg.absorption} law) is carried as its normal-incidence factor "
                         "(coat_color); its growth towards grazing is the target's own")


# -- record -> lookdev --------------------------------------------------------------------------------------------
def from_surface(surface: Surface, base_dir=None) -> tuple[str, dict, dict, list]:
    """(configuration text, parameter values, maps, notes) of a record: the lookdev material that renders it."""
    from pathlib import Path

    from ..maps.spec import MapSpec

    notes = list(surface.notes)
    model = surface.diffuse_model if surface.base_diffuse_roughness > 0.0 or "base_diffuse_roughness" in \
        surface.texture_files else "lambert"
    layered = surface.coat_weight > 0.0
    if layered and surface.coat_weight < 1.0:
        notes.append(f"coat_weight {surface.coat_weight:g} is read as a full coat (lookdev's coat has no weight)")
    options = DIFFUSE_CONFIGS[model]
    text = ("layered-bp-lambert" if layered else "bp-lambert") + ":" + ",".join(
        o for o in (options, "" if layered else "specular=ggx") if o)
    text = text.rstrip(":")
    m = float(np.clip(surface.base_metalness, 0.0, 1.0))
    color = np.asarray(surface.base_color, np.float64) * float(surface.base_weight)
    values: dict = {"base_color": tuple(float(v) for v in np.clip(color * (1.0 - m), 0.0, 1.0)),
                    "specular_scale": float(np.clip(surface.specular_weight, 0.0, 1.0))}
    if model != "lambert":
        values["sigma"] = float(np.clip(surface.base_diffuse_roughness, 0.0, 10.0))
    if m > 0.0:
        notes.append(f"base_metalness {m:g}: blended into base_color and f0 as glTF does (Appendix B)")
    dielectric = np.minimum(float(f0_of_ior(surface.specular_ior)) * np.asarray(surface.specular_color), 1.0)
    if layered:
        if m > 0.0:
            notes.append("a metallic base under a coat is read as a dielectric one (lookdev's bottom is dielectric)")
        values["shininess"] = float(bp_ggx_fit.shininess_of_roughness(surface.specular_roughness))
        values["base_ior"] = float(np.clip(surface.specular_ior, 1.0, 3.0))
        values["coat_ior"] = float(np.clip(surface.coat_ior, 0.5, 3.0))
        values["coat_shininess"] = float(bp_ggx_fit.shininess_of_roughness(surface.coat_roughness))
        values["coat_absorption"] = tuple(float(v) for v in absorption_of_coat_color(surface.coat_color))
        if np.ptp(np.asarray(surface.specular_color)) > 1e-6 or min(surface.specular_color) < 1.0 - 1e-6:
            notes.append("specular_color under a coat is not carried (lookdev's bottom Fresnel is of base_ior)")
        notes.append("lookdev's coat and bottom lobes are Blinn-Phong: read as the shininess whose fitted GGX "
                     "roughness is the file's (lookdev/interchange/bp_ggx_fit.py)")
    else:
        values["roughness"] = float(np.clip(surface.specular_roughness, 0.0, 1.0))
        values["f0"] = tuple(float(v) for v in np.clip(dielectric * (1.0 - m) + color * m, 0.0, 1.0))
    maps = {}
    for field, (file, channel) in surface.texture_files.items():
        path = Path(file)
        if base_dir is not None and not path.is_absolute():
            path = Path(base_dir) / path
        spec = _map_of_field(field, path, channel, layered, surface, notes)
        if spec is not None:
            maps[spec.param] = spec
    if surface.normal_file is not None:
        path = Path(surface.normal_file)
        maps["normal"] = MapSpec("normal", Path(base_dir) / path if base_dir and not path.is_absolute() else path)
    return text, values, maps, notes


def _map_of_field(field, path, channel, layered, surface, notes):
    """The lookdev map that reads a record field's texture file, or None (with a note) where none can."""
    from ..maps.spec import MapSpec

    if field == "base_color":
        return MapSpec("base_color", path, gain=float(surface.base_weight))
    if field == "specular_roughness":
        if layered:
            notes.append("a specular_roughness texture under a coat drives the bottom shininess through the "
                         "s = 2/r^4 - 2 curve of lookdev's maps, not the fit")
            return MapSpec("shininess", path, channel=channel, roughness=True)
        return MapSpec("roughness", path, channel=channel)
    if field == "coat_roughness" and layered:
        notes.append("a coat_roughness texture drives coat_shininess through the s = 2/r^4 - 2 curve of "
                     "lookdev's maps, not the fit")
        return MapSpec("coat_shininess", path, channel=channel, roughness=True)
    if field == "base_diffuse_roughness":
        return MapSpec("sigma", path, channel=channel)
    if field == "specular_color" and not layered:
        return MapSpec("f0", path, scale=float(f0_of_ior(surface.specular_ior)))
    notes.append(f"the {field} texture ({path.name}) is not carried: its constant is used")
    return None
