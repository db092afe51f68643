"""MaterialX documents (ASWF MaterialX Specification 1.39): a `surfacematerial` whose surface shader is an
`open_pbr_surface`, a `standard_surface` or a `UsdPreviewSurface` node (dialects.py), constants as input values,
textures as `image` nodes (colour ones in `srgb_texture`, scalar ones `raw`) and the normal map through a
`normalmap` node. Written and read with the MaterialX library itself (pip `materialx`), which also validates
the document against its node definitions.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import LookdevError
from . import require
from .dialects import DIALECTS, OPENPBR, Dialect
from .surface import COLOR_FIELDS, Surface

SUPPORTED_VERSION = (1, 39)
IMAGE_NODES = ("image", "tiledimage", "gltf_image", "gltf_colorimage")


def library():
    """A document holding MaterialX's standard data libraries (its node definitions)."""
    mx = require("MaterialX")
    lib = mx.createDocument()
    mx.loadLibraries(mx.getDefaultDataLibraryFolders(), mx.getDefaultDataSearchPath(), lib)
    return lib


def _value(mx, v):
    if isinstance(v, tuple):
        return mx.Color3(*v)
    return v


def document_text(surface: Surface, dialect: Dialect, texture_names: dict, notes: list,
                  normal_name: str | None = None, normal_scale: float = 1.0) -> str:
    """The .mtlx text of a record; `texture_names` maps record fields to the image files written beside it."""
    mx = require("MaterialX")
    doc = mx.createDocument()
    inputs, more = dialect.inputs(surface)
    notes.extend(more)
    shader = doc.addNode(dialect.node, "lookdev_surface", "surfaceshader")
    for name, value in inputs.items():
        if dialect.node == "UsdPreviewSurface" and name == "useSpecularWorkflow":
            shader.setInputValue(name, int(value), "integer")
        else:
            shader.setInputValue(name, _value(mx, value))
    for field, file in texture_names.items():
        name = dialect.texture_input(field)
        if name is None:
            notes.append(f"{dialect.node} has no textured input for {field}: its constant is written")
            continue
        kind = "color3" if field in COLOR_FIELDS else "float"
        image = doc.addNode("image", f"{field}_image", kind)
        image.setInputValue("file", file, "filename")
        image.getInput("file").setColorSpace("srgb_texture" if kind == "color3" else "raw")
        _connect(shader, name, kind, image)
    if normal_name is not None:
        image = doc.addNode("image", "normal_image", "vector3")
        image.setInputValue("file", normal_name, "filename")
        image.getInput("file").setColorSpace("raw")
        normal = doc.addNode("normalmap", "normal_map", "vector3")
        normal.addInput("in", "vector3").setConnectedNode(image)
        if normal_scale != 1.0:
            normal.setInputValue("scale", float(normal_scale))
        _connect(shader, dialect.normal_input, "vector3", normal)
    doc.addMaterialNode("lookdev_material", shader)
    if notes:
        doc.setDocString("lookdev export; notes: " + " | ".join(notes))
    ok, message = validate_document(doc)
    if not ok:
        raise LookdevError(f"the MaterialX document lookdev made does not validate (a bug): {message}")
    options = mx.XmlWriteOptions()
    options.writeXIncludeEnable = False
    return mx.writeToXmlString(doc, options)


def _connect(shader, name: str, kind: str, node) -> None:
    """Drive a shader input by a node (in place of its constant value)."""
    inp = shader.getInput(name) or shader.addInput(name, kind)
    inp.removeAttribute("value")
    inp.setConnectedNode(node)


def validate_document(doc) -> tuple[bool, str]:
    """MaterialX's own validation of `doc` against the standard libraries' node definitions."""
    mx = require("MaterialX")
    check = mx.createDocument()
    check.copyContentFrom(doc)
    check.importLibrary(library())
    return check.validate()


def validate_file(path: Path) -> tuple[bool, str]:
    mx = require("MaterialX")
    doc = mx.createDocument()
    mx.readFromXmlFile(doc, str(path))
    return validate_document(doc)


# -- reading ---------------------------------------------------------------------------------------------------
def read(path: Path) -> Surface:
    """The record of a MaterialX file's first material (clear errors for what it cannot hold)."""
    mx = require("MaterialX")
    path = Path(path)
    if not path.is_file():
        raise LookdevError(f"material '{path}': no such file")
    text = path.read_text(encoding="utf-8", errors="replace")
    version = _declared_version(text)
    if version is not None and version > SUPPORTED_VERSION:
        raise LookdevError(f"material '{path}': MaterialX version {'.'.join(map(str, version))} is newer than "
                           f"the supported {'.'.join(map(str, SUPPORTED_VERSION))}")
    doc = mx.createDocument()
    try:
        mx.readFromXmlFile(doc, str(path))
    except Exception as exc:          # MaterialX raises its own ExceptionParseError / ExceptionFileMissing
        raise LookdevError(f"material '{path}': not a readable MaterialX document: {exc}") from None
    shader = _surface_shader(doc, path)
    dialect = DIALECTS.get(shader.getCategory())
    if dialect is None:
        raise LookdevError(f"material '{path}': surface shader '{shader.getName()}' is a "
                           f"'{shader.getCategory()}' node; supported: {', '.join(DIALECTS)}")
    doc.importLibrary(library())
    ok, message = doc.validate()
    if not ok:
        raise LookdevError(f"material '{path}': the MaterialX document does not validate: {message.strip()}")
    nodedef = shader.getNodeDef()
    notes: list = []
    textures: dict = {}

    def get(name):
        inp = shader.getActiveInput(name)
        if inp is not None and (inp.getConnectedNode() is not None or inp.getNodeGraphString()
                                or inp.getOutputString() or inp.getInterfaceName()):
            textures[name] = inp
        value = inp.getValue() if inp is not None and inp.hasValueString() else None
        if value is None:
            value = nodedef.getActiveInput(name).getValue()
        return tuple(value.asTuple()) if hasattr(value, "asTuple") else value

    surface = dialect.surface(get)
    names = dialect.names if dialect.names else {f: dialect.texture_input(f) for f in Surface.value_fields()}
    by_input = {v: k for k, v in names.items() if v}
    base = path.parent
    for name, inp in textures.items():
        field = by_input.get(name)
        file, channel = _image_file(inp, base, path, name)
        if field is None or file is None:
            notes.append(f"input '{name}' is driven by a node graph lookdev does not read: its value is used")
            continue
        surface.texture_files[field] = (str(file), channel)
    normal = shader.getActiveInput(dialect.normal_input)
    if normal is not None and normal.getConnectedNode() is not None:
        node = normal.getConnectedNode()
        if node.getCategory() == "normalmap" and node.getInput("in") is not None:
            file, _ = _image_file(node.getInput("in"), base, path, dialect.normal_input)
            if file is not None:
                surface.normal_file = str(file)
        if surface.normal_file is None:
            notes.append(f"the normal input is not an image through a normalmap node: not carried")
    for name in ("emission_luminance", "transmission_weight", "subsurface_weight", "fuzz_weight",
                 "thin_film_weight", "emission", "transmission", "subsurface", "sheen", "thin_film_thickness"):
        inp = shader.getActiveInput(name)
        if inp is not None and inp.hasValueString() and isinstance(inp.getValue(), float) and inp.getValue() > 0:
            notes.append(f"{dialect.node} input {name} = {inp.getValue():g} is not carried (no such lobe in "
                         "lookdev's models)")
    surface.notes = surface.notes + notes
    return surface


def _declared_version(text: str):
    import re

    m = re.search(r"<materialx[^>]*\sversion\s*=\s*\"(\d+)\.(\d+)", text)
    return (int(m.group(1)), int(m.group(2))) if m else None


def _surface_shader(doc, path):
    materials = [n for n in doc.getMaterialNodes()]
    if not materials:
        raise LookdevError(f"material '{path}': the document has no surfacematerial node")
    for material in materials:
        inp = material.getInput("surfaceshader")
        node = inp.getConnectedNode() if inp is not None else None
        if node is not None:
            return node
    raise LookdevError(f"material '{path}': its material node has no connected surface shader")


def _image_file(inp, base: Path, path: Path, name: str):
    """(file, channel) of an input driven directly by an image node, or (None, None)."""
    node = inp.getConnectedNode()
    if node is None and inp.getConnectedOutput() is not None:      # through a node graph's output
        node = inp.getConnectedOutput().getConnectedNode()
    if node is None or node.getCategory() not in IMAGE_NODES:
        return None, None
    file_input = node.getInput("file")
    if file_input is None or not file_input.getValueString():
        raise LookdevError(f"material '{path}': image node '{node.getName()}' (input '{name}') names no file")
    file = Path(file_input.getResolvedValueString() if hasattr(file_input, "getResolvedValueString")
                else file_input.getValueString())
    if not file.is_absolute():
        file = base / file
    if not file.is_file():
        raise LookdevError(f"material '{path}': image '{file_input.getValueString()}' of input '{name}' not "
                           f"found (looked for {file})")
    channel = 0 if node.getType() == "float" else None
    return file, channel
