"""Materials in and out: lookdev's material exported to glTF 2.0 (KHR_materials_*), MaterialX (OpenPBR Surface,
Autodesk Standard Surface) and USD (UsdPreviewSurface), and such files read back as a lookdev material.

Modules (docs/export.md tells the whole story; the export's measured error, the material rendered back beside
the original, is lookdev/report/export_error.py):

    surface.py      the neutral record: an OpenPBR Surface's inputs (constants and texture images), with notes
    mapping.py      THE mapping between lookdev's models and that record, both ways, with its citations
    bp_ggx_fit.py   the Eq 1 Blinn-Phong lobe as a GGX roughness (a tabulated fit, bp_ggx_fit.json)
    gltf.py, mtlx.py, usd.py   each format's own names and semantics for the record, writer and reader
    export.py       what `lookdev export` writes (plan) and its atomic writes (the command is in lookdev/cli.py)
    readback.py     `--material FILE` / `material = "FILE"`: a file's material applied to a scene
    validate.py     the formats' own validators (MaterialX validate(), the Khronos glTF-Validator, usd-core)

The MaterialX and USD libraries are optional (`pip install lookdev[interchange]`): `require` imports them only
when a command needs them and names the extra when they are missing.
"""

from __future__ import annotations

import importlib

from ..errors import LookdevError

EXTRA = "interchange"
_PACKAGES = {"MaterialX": "materialx", "pxr": "usd-core"}


def require(module: str):
    """Import an optional library (MaterialX, pxr), or raise a LookdevError naming the pip extra."""
    try:
        return importlib.import_module(module)
    except ImportError:
        top = module.split(".")[0]
        raise LookdevError(f"this needs the '{_PACKAGES.get(top, top)}' package, which is not installed: "
                           f"pip install 'lookdev[{EXTRA}]'") from None
