"""`lookdev export SCENE_OR_PRESET --to gltf|mtlx|usda --out FILE`: the scene's material in a target format.

Every file is planned before anything is written: the main file and what goes beside it (glTF: FILE.bin and
the textures; MaterialX and USD: the textures) are named `<stem>_<field>.png`, each is checked against the
command's inputs (no output may be an input: refused, nothing written), the whole content is built in memory,
and each file is written atomically (lookdev/io/atomic.py). A failure part-way removes the files this export had
written. What cannot be carried is printed on stderr (`note: ...`) and stored in the file's metadata.

Textures: colour fields sRGB-encoded 8-bit PNG, scalar ones linear 8-bit grey (glTF's metallicRoughness and
clearcoatRoughness read green: the roughness is written there, metalness 0 in blue, 1 in red); normal maps as
the OpenGL-convention (+Y green) texels they were read as.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import LookdevError
from .surface import COLOR_FIELDS, Surface

FORMATS = {"gltf": ".gltf", "mtlx": ".mtlx", "usda": ".usda"}
MODELS = {"openpbr": "open_pbr_surface", "standard_surface": "standard_surface",
          "usd_preview_surface": "UsdPreviewSurface"}


@dataclass
class Planned:
    path: Path
    pixels: np.ndarray | None = None        # a PNG's uint8 pixels
    data: bytes | None = None               # or bytes


@dataclass
class Export:
    files: list = field(default_factory=list)     # [Planned], the main file last
    notes: list = field(default_factory=list)


def _encode(values: np.ndarray, colour: bool) -> np.ndarray:
    v = np.clip(np.asarray(values, np.float64), 0.0, 1.0)
    if colour:
        v = np.where(v <= 0.0031308, 12.92 * v, 1.055 * np.power(v, 1.0 / 2.4) - 0.055)
    return np.round(v * 255.0).astype(np.uint8)


def plan(scene, fmt: str, out: Path, model: str = "openpbr") -> Export:
    """Build every file of the export in memory (nothing is written)."""
    from .mapping import to_surface

    if fmt not in FORMATS:
        raise LookdevError(f"--to must be one of {', '.join(FORMATS)}, got '{fmt}'")
    out = Path(out)
    if out.suffix.lower() != FORMATS[fmt]:
        raise LookdevError(f"--out '{out}' must end in {FORMATS[fmt]} for --to {fmt}")
    folder = out.parent if str(out.parent) else Path(".")
    if not folder.is_dir():
        raise LookdevError(f"--out folder '{folder}' does not exist")
    if out.is_dir():
        raise LookdevError(f"--out '{out}' is a folder")
    if model not in MODELS:
        raise LookdevError(f"--model must be one of {', '.join(MODELS)}, got '{model}'")
    surface = to_surface(scene)
    result = Export(notes=list(surface.notes))
    if scene.maps.get("normal") is not None and fmt == "usda" and scene.params["normal_strength"] != 1.0:
        result.notes.append("UsdPreviewSurface has no normal-map strength: normal_strength is not carried")
    names = {}
    for name, values in surface.textures.items():
        pixels = _encode(values, name in COLOR_FIELDS)
        if fmt == "gltf" and name in ("specular_roughness", "coat_roughness"):
            pixels = np.stack([np.full_like(pixels[..., 0], 255), pixels[..., 0], np.zeros_like(pixels[..., 0])], -1)
        file = folder / f"{out.stem}_{name}.png"
        result.files.append(Planned(file, pixels=pixels))
        names[name] = file.name
    normal_name = None
    if surface.normal is not None:
        file = folder / f"{out.stem}_normal.png"
        result.files.append(Planned(file, pixels=np.round(np.clip(surface.normal, 0, 1) * 255).astype(np.uint8)))
        normal_name = file.name
    strength = float(scene.params["normal_strength"])
    if fmt == "gltf":
        result.files.insert(0, Planned(folder / f"{out.stem}.bin"))
        main = _gltf(scene, surface, names, normal_name, strength, result)
    elif fmt == "mtlx":
        from .dialects import DIALECTS
        from .mtlx import document_text

        main = document_text(surface, DIALECTS[MODELS[model]], names, result.notes, normal_name, strength)
    else:
        if model not in ("openpbr", "usd_preview_surface"):
            raise LookdevError("--to usda writes UsdPreviewSurface; --model applies to --to mtlx")
        from .usd import check_layer_text, layer_text

        main = layer_text(surface, names, result.notes, normal_name)
        check_layer_text(main)
    result.files.append(Planned(out, data=main.encode("utf-8")))
    result.notes = list(dict.fromkeys(result.notes))
    return result


def _gltf(scene, surface: Surface, names: dict, normal_name, strength: float, result: Export) -> str:
    import json

    from ..mesh.load import load_mesh
    from ..mesh.upaxis import oriented
    from .gltf import document, material_json

    mesh = oriented(load_mesh(scene.mesh_path()), scene.up)
    images = list(names.values()) + ([normal_name] if normal_name else [])
    textures = {name: i for i, name in enumerate(names)}
    material = material_json(surface, textures, result.notes, len(names) if normal_name else None, strength)
    bin_planned = result.files[0]
    doc, binary = document(mesh, material, images, bin_planned.path.name, list(dict.fromkeys(result.notes)))
    bin_planned.data = binary
    return json.dumps(doc, indent=1)


def write(export: Export, inputs) -> list[Path]:
    """Refuse outputs that are inputs, then write every planned file atomically; on failure remove them."""
    from ..io.atomic import write_bytes_atomic
    from ..io.images import write_png_atomic
    from ..io.paths import refuse_overwriting_inputs

    refuse_overwriting_inputs([(f"output '{p.path.name}'", p.path) for p in export.files], inputs)
    written = []
    try:
        for p in export.files:
            if p.pixels is not None:
                write_png_atomic(p.path, p.pixels)
            else:
                write_bytes_atomic(p.path, p.data)
            written.append(p.path)
    except BaseException:
        for path in written:
            path.unlink(missing_ok=True)
        raise
    return written


def add_export_arguments(p) -> None:
    p.add_argument("--to", required=True, choices=tuple(FORMATS), help="target format")
    p.add_argument("--out", required=True, help="output file (.gltf, .mtlx or .usda); textures go beside it")
    p.add_argument("--model", choices=tuple(MODELS),
                   help="MaterialX surface model (default openpbr); USD writes usd_preview_surface")
    p.add_argument("--measure", action="store_true",
                   help="read the written file back, render it beside the original and print RMSE, PSNR and FLIP")
