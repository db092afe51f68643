"""`--material FILE` and a scene's `material = "FILE"`: the material of a MaterialX document, a USD layer or a
glTF file applied to a scene (its configuration, its material and coat values, its maps), through the record
(surface.py) and the mapping's inverse (mapping.from_surface). What is not carried is printed as notes on
stderr; bad input (an unknown node type, a missing image, an unsupported version) is a LookdevError and
leaves the scene as it was.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import LookdevError

READERS = {".mtlx": "mtlx", ".usda": "usd", ".usd": "usd", ".usdc": "usd", ".usdz": "usd", ".gltf": "gltf",
           ".glb": "gltf"}


def read_surface(path: Path):
    """The record of a material file, by its extension."""
    path = Path(path)
    kind = READERS.get(path.suffix.lower())
    if kind is None:
        raise LookdevError(f"material '{path}': unknown material file type '{path.suffix}'; known: "
                           f"{', '.join(READERS)}")
    if kind == "mtlx":
        from .mtlx import read
    elif kind == "usd":
        from .usd import read
    else:
        from .gltf import read
    return read(path)


def material_of_file(path: Path) -> tuple[str, dict, dict, list]:
    """(configuration text, values, maps, notes) of a material file."""
    from .mapping import from_surface

    return from_surface(read_surface(path))


def apply_material(scene, path: Path, log=None) -> list:
    """Apply a material file to `scene` (material and coat parameters reset to their defaults first, the
    scene's material maps replaced by the file's); return the notes (also printed through `log`)."""
    from ..registry.named_config import NamedConfig
    from ..registry.parameters import BY_NAME

    text, values, maps, notes = material_of_file(path)
    if hasattr(scene, "source_files"):          # the one rule for outputs reads it (lookdev.io.paths.scene_inputs)
        scene.source_files.append(("material file", Path(path)))
    config = NamedConfig.parse(text)
    for name, decl in BY_NAME.items():
        if decl.group in ("material", "coat") and name != "normal_strength":
            scene.params.set(name, decl.default)
    scene.config = config
    scene.params.update(values)
    scene.maps = {k: v for k, v in scene.maps.items() if k not in BY_NAME or BY_NAME[k].group not in
                  ("material", "coat")}
    scene.maps.pop("normal", None)
    scene.maps.update(maps)
    log = log or (lambda msg: print(msg, file=sys.stderr))
    for note in notes:
        log(f"note: {path.name}: {note}")
    return notes
