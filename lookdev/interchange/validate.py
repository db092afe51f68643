"""The formats' own validators, for the tests and for anyone checking an export by hand:

* MaterialX: `Document.validate()` of the MaterialX library, against its standard node definitions (mtlx.py);
* USD: usd-core opens the layer and the material's surface output resolves to a UsdPreviewSurface shader whose
  inputs (and the textures they connect to) are valid attributes;
* glTF: the Khronos glTF-Validator (the `gltf-validator` npm package, run by node through
  scripts/gltf_validate.mjs; scripts/setup.sh installs it into .cache/gltf-validator). `gltf_validator_status`
  says why it cannot run where it cannot (no node, not installed).
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

from .. import ROOT
from ..errors import LookdevError

SCRIPT = ROOT / "scripts" / "gltf_validate.mjs"
VALIDATOR_DIR = ROOT / ".cache" / "gltf-validator"


def validate_mtlx(path: Path) -> None:
    from .mtlx import validate_file

    ok, message = validate_file(Path(path))
    if not ok:
        raise LookdevError(f"{path}: MaterialX validate() failed: {message.strip()}")


def validate_usd(path: Path) -> dict:
    """Open the layer, resolve the surface shader and every connected texture; return {input: value}."""
    from . import require

    require("pxr")
    from pxr import Usd, UsdShade

    stage = Usd.Stage.Open(str(path))
    from .usd import _preview_shader

    shader = _preview_shader(stage, str(path))
    values = {}
    for inp in shader.GetInputs():
        if inp.HasConnectedSource():
            api, output, _ = inp.GetConnectedSource()
            source = UsdShade.Shader(api.GetPrim())
            if not source or source.GetIdAttr().Get() != "UsdUVTexture":
                raise LookdevError(f"{path}: input {inp.GetBaseName()} connects to no UsdUVTexture")
            values[inp.GetBaseName()] = str(source.GetInput("file").Get().path)
        else:
            values[inp.GetBaseName()] = inp.Get()
    return values


def gltf_validator_status() -> str | None:
    """None when the Khronos validator can run here, else the reason it cannot."""
    if not SCRIPT.is_file():
        return f"{SCRIPT} is not here (an installed wheel: run the validator from a checkout)"
    if shutil.which("node") is None:
        return "node is not installed (the Khronos glTF-Validator runs on node)"
    if not (VALIDATOR_DIR / "node_modules" / "gltf-validator").is_dir():
        return f"gltf-validator is not installed in {VALIDATOR_DIR} (scripts/setup.sh installs it with npm)"
    return None


def validate_gltf(path: Path) -> dict:
    """The Khronos glTF-Validator's report summary of a file ({"errors", "warnings", "messages", ...})."""
    reason = gltf_validator_status()
    if reason is not None:
        raise LookdevError(f"cannot validate {path}: {reason}")
    run = subprocess.run(["node", str(SCRIPT), str(path)], capture_output=True, text=True, timeout=120,
                         env={"LOOKDEV_GLTF_VALIDATOR": str(VALIDATOR_DIR), "PATH": _path()})
    if run.returncode not in (0, 1) or not run.stdout.strip():
        raise LookdevError(f"the glTF-Validator did not run on {path}: {run.stderr.strip()[:500]}")
    report = json.loads(run.stdout.strip().splitlines()[-1])
    if report["errors"]:
        raise LookdevError(f"{path}: glTF-Validator errors: {'; '.join(report['messages'])}")
    return report


def _path() -> str:
    import os

    return os.environ.get("PATH", "/usr/bin:/bin")
