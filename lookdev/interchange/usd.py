"""USD layers (.usda) holding a UsdShade Material whose surface is a UsdPreviewSurface shader (the dialect in
dialects.py), textures as UsdUVTexture shaders reading the `st` primvar (UsdPrimvarReader_float2), the normal
map with scale 2 and bias -1 (UsdPreviewSurface Specification 2.6, "UsdUVTexture"). Written and read with
usd-core (`pxr`); a written layer is reopened and its shader graph resolved before it is kept.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import LookdevError
from . import require
from .dialects import PREVIEW
from .surface import COLOR_FIELDS, Surface

MATERIAL_PATH = "/Looks/lookdev_material"
_CHANNELS = {"r": 0, "g": 1, "b": 2, "a": 3, "rgb": None}


def layer_text(surface: Surface, texture_names: dict, notes: list, normal_name: str | None = None) -> str:
    pxr = require("pxr")
    from pxr import Gf, Sdf, Usd, UsdShade, Vt

    stage = Usd.Stage.CreateInMemory()
    material = UsdShade.Material.Define(stage, MATERIAL_PATH)
    shader = UsdShade.Shader.Define(stage, MATERIAL_PATH + "/PreviewSurface")
    shader.CreateIdAttr("UsdPreviewSurface")
    inputs, more = PREVIEW.inputs(surface)
    notes.extend(more)
    for name, value in inputs.items():
        if isinstance(value, tuple):
            shader.CreateInput(name, Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(*value))
        elif name == "useSpecularWorkflow":
            shader.CreateInput(name, Sdf.ValueTypeNames.Int).Set(int(value))
        else:
            shader.CreateInput(name, Sdf.ValueTypeNames.Float).Set(float(value))
    material.CreateSurfaceOutput().ConnectToSource(shader.ConnectableAPI(), "surface")
    reader = None
    if texture_names or normal_name:
        reader = UsdShade.Shader.Define(stage, MATERIAL_PATH + "/st_reader")
        reader.CreateIdAttr("UsdPrimvarReader_float2")
        reader.CreateInput("varname", Sdf.ValueTypeNames.Token).Set("st")
        reader.CreateOutput("result", Sdf.ValueTypeNames.Float2)

    def texture(name: str, file: str, colour_space: str, output: str, kind):
        tex = UsdShade.Shader.Define(stage, f"{MATERIAL_PATH}/{name}")
        tex.CreateIdAttr("UsdUVTexture")
        tex.CreateInput("file", Sdf.ValueTypeNames.Asset).Set(file)
        tex.CreateInput("sourceColorSpace", Sdf.ValueTypeNames.Token).Set(colour_space)
        tex.CreateInput("st", Sdf.ValueTypeNames.Float2).ConnectToSource(reader.ConnectableAPI(), "result")
        tex.CreateOutput(output, kind)
        return tex

    for field, file in texture_names.items():
        name = PREVIEW.texture_input(field)
        if name is None:
            notes.append(f"UsdPreviewSurface has no textured input for {field}: its constant is written")
            continue
        colour = field in COLOR_FIELDS
        kind = Sdf.ValueTypeNames.Float3 if colour else Sdf.ValueTypeNames.Float
        tex = texture(f"{field}_texture", file, "sRGB" if colour else "raw", "rgb" if colour else "r", kind)
        shader.CreateInput(name, Sdf.ValueTypeNames.Color3f if colour else Sdf.ValueTypeNames.Float) \
            .ConnectToSource(tex.ConnectableAPI(), "rgb" if colour else "r")
    if normal_name is not None:
        tex = texture("normal_texture", normal_name, "raw", "rgb", Sdf.ValueTypeNames.Float3)
        tex.CreateInput("scale", Sdf.ValueTypeNames.Float4).Set(Gf.Vec4f(2.0, 2.0, 2.0, 1.0))
        tex.CreateInput("bias", Sdf.ValueTypeNames.Float4).Set(Gf.Vec4f(-1.0, -1.0, -1.0, 0.0))
        shader.CreateInput("normal", Sdf.ValueTypeNames.Normal3f).ConnectToSource(tex.ConnectableAPI(), "rgb")
    layer = stage.GetRootLayer()
    layer.customLayerData = {"lookdev:notes": Vt.StringArray(list(notes))} if notes else {}
    layer.documentation = "lookdev export" + ("; notes: " + " | ".join(notes) if notes else "")
    del pxr
    return layer.ExportToString()


def check_layer_text(text: str) -> None:
    """The layer opens and its material's surface resolves to a UsdPreviewSurface shader (else LookdevError)."""
    from pxr import Sdf, Usd

    layer = Sdf.Layer.CreateAnonymous(".usda")
    if not layer.ImportFromString(text):
        raise LookdevError("the USD layer lookdev made does not parse (a bug)")
    _preview_shader(Usd.Stage.Open(layer), "the exported layer")


def _preview_shader(stage, where):
    from pxr import UsdShade

    materials = [UsdShade.Material(p) for p in stage.Traverse() if p.IsA(UsdShade.Material)]
    if not materials:
        raise LookdevError(f"{where}: no UsdShade Material in the stage")
    for material in materials:
        source = material.ComputeSurfaceSource()
        shader = source[0] if source else None
        if shader is None or not shader.GetPrim().IsValid():
            continue
        ident = shader.GetIdAttr().Get()
        if ident != "UsdPreviewSurface":
            raise LookdevError(f"{where}: material {material.GetPath()}'s surface is a '{ident}' shader; "
                               "supported: UsdPreviewSurface")
        return shader
    raise LookdevError(f"{where}: no material's surface output is connected to a shader")


def read(path: Path) -> Surface:
    require("pxr")
    from pxr import Sdf, Usd, UsdShade

    path = Path(path)
    if not path.is_file():
        raise LookdevError(f"material '{path}': no such file")
    try:
        stage = Usd.Stage.Open(str(path))
    except Exception as exc:          # pxr raises Tf.ErrorException
        raise LookdevError(f"material '{path}': not a readable USD layer: {str(exc).strip()[:300]}") from None
    if stage is None:
        raise LookdevError(f"material '{path}': not a readable USD layer")
    shader = _preview_shader(stage, f"material '{path}'")
    defaults = _defaults()
    textures = {}

    def get(name):
        inp = shader.GetInput(name)
        if inp and inp.HasConnectedSource():
            textures[name] = inp
        value = inp.Get() if inp else None
        if value is None:
            value = defaults[name]
        return tuple(float(x) for x in value) if hasattr(value, "__len__") else value

    surface = PREVIEW.surface(get)
    normal = shader.GetInput("normal")
    if normal and normal.HasConnectedSource():
        textures["normal"] = normal
    by_input = {PREVIEW.texture_input(f): f for f in Surface.value_fields() if PREVIEW.texture_input(f)}
    for name, inp in textures.items():
        api, output, _ = inp.GetConnectedSource()
        source = UsdShade.Shader(api.GetPrim()) if api else None
        ident = source.GetIdAttr().Get() if source else None
        if ident != "UsdUVTexture":
            surface.note(f"input '{name}' is driven by a '{ident}' shader: its value is used")
            continue
        asset = source.GetInput("file").Get() if source.GetInput("file") else None
        file = Path(asset.resolvedPath or asset.path) if isinstance(asset, Sdf.AssetPath) else None
        if file is None or not str(file):
            raise LookdevError(f"material '{path}': texture of input '{name}' names no file")
        if not file.is_absolute():
            file = path.parent / file
        if not file.is_file():
            raise LookdevError(f"material '{path}': texture '{asset.path}' of input '{name}' not found "
                               f"(looked for {file})")
        if name == "normal":
            surface.normal_file = str(file)
            continue
        field = by_input.get(name)
        if field is None:
            surface.note(f"the texture of input '{name}' is not carried: its value is used")
            continue
        surface.texture_files[field] = (str(file), _CHANNELS.get(str(output), 0))
    return surface


def _defaults() -> dict:
    """UsdPreviewSurface's input defaults (its specification, section "Core Nodes")."""
    return {"diffuseColor": (0.18, 0.18, 0.18), "emissiveColor": (0.0, 0.0, 0.0), "useSpecularWorkflow": 0,
            "specularColor": (0.0, 0.0, 0.0), "metallic": 0.0, "roughness": 0.5, "clearcoat": 0.0,
            "clearcoatRoughness": 0.01, "opacity": 1.0, "ior": 1.5}
