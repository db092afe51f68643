"""Every file a scene reads, for the one rule for outputs (lookdev.io.paths.refuse_overwriting_inputs)."""

from __future__ import annotations

from pathlib import Path

from ..errors import LookdevError
from ..mesh.files import referenced_files


# -- what a command reads -----------------------------------------------------------------------------------
def scene_inputs(scene, args=None) -> list[tuple[str, Path]]:
    """Every file a scene reads: its scene and preset files, the mesh and the files it references (glTF buffers
    and images, OBJ's MTL and its textures), the environment and the maps."""
    files = list(getattr(scene, "source_files", ()))
    if args is not None and getattr(args, "scene", None) and not any(l == "scene file" for l, _ in files):
        files.append(("scene file", Path(args.scene)))
    try:
        mesh = scene.mesh_path()
    except LookdevError:
        mesh = None
    if mesh is not None:
        files.append(("mesh", mesh))
        files += referenced_files(mesh)
    try:
        env = scene.environment_path()
    except LookdevError:
        env = None
    files.append(("environment", env))
    for name, spec in sorted(getattr(scene, "maps", {}).items()):
        files.append((f"map for '{name}'", Path(spec.path)))
    return [(label, path) for label, path in files if path is not None]
