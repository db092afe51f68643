"""Material and viewer presets: TOML files holding a subset of a scene's keys, read and written atomically."""

from __future__ import annotations

import os
from pathlib import Path

from .. import PACKAGE_DIR
from ..io.atomic import write_text_atomic
from ..errors import LookdevError
from .scene import Scene, apply_table, read_toml

PRESET_DIR = PACKAGE_DIR / "presets"


def preset_path(name: str) -> Path:
    from ..io.paths import check_path_text

    path = check_path_text(name, "preset")
    if path.suffix == ".toml" or path.is_file():
        return path
    for folder in (user_preset_dir(), PRESET_DIR):     # presets saved by name first, then bundled ones
        candidate = folder / f"{name}.toml"
        if candidate.is_file():
            return candidate
    if path.exists():
        return path                  # a folder or device named like no preset: read_toml says which
    known = ", ".join(sorted({p.stem for d in (user_preset_dir(), PRESET_DIR) for p in d.glob("*.toml")}))
    raise LookdevError(f"preset '{name}' not found (neither a file nor a saved or bundled preset: {known})")


def load_preset(name: str, scene: Scene) -> Scene:
    path = preset_path(name)
    apply_table(scene, read_toml(path), path)
    scene.source_files.append(("preset file", path))
    return scene


# -- saving ---------------------------------------------------------------------------------------------------
def user_preset_dir() -> Path:
    """Where presets saved by name go: $LOOKDEV_PRESET_DIR, else ~/.config/lookdev/presets."""
    env = os.environ.get("LOOKDEV_PRESET_DIR")
    return Path(env).expanduser() if env else Path.home() / ".config" / "lookdev" / "presets"


def save_path(name_or_path: str | Path) -> Path:
    """A name (no folder, no .toml) goes to `user_preset_dir()`; anything else is a file path."""
    text = str(name_or_path)
    from ..io.paths import expand_user

    path = expand_user(text)
    if path.suffix == ".toml" or len(path.parts) > 1:
        return path if path.suffix == ".toml" else path.with_suffix(".toml")
    if not text or not all(c.isalnum() or c in "-_." for c in text):
        raise LookdevError(f"preset name '{text}' may hold letters, digits, '-', '_' and '.' only "
                           "(or give a path ending in .toml)")
    return user_preset_dir() / f"{text}.toml"


def _toml_value(value) -> str:
    import json
    import math

    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise LookdevError(f"cannot write the non-finite number {value!r} to a preset")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise LookdevError(f"cannot write {value!r} to a preset")


def _asset_entry(name: str, resolve) -> str:
    """A bundled name stays a name; anything else is written as an absolute path (presets move around)."""
    try:
        path = resolve()
    except LookdevError:
        return name
    if "/" not in name and Path(name).suffix == "" and path is not None:
        return name
    return str(Path(path).resolve()) if path is not None else name


def preset_text(scene: Scene, material: bool = True, view: bool = True, base_dir: Path | None = None) -> str:
    """The TOML of a preset: the configuration, every parameter value and the maps (material; map files
    relative to `base_dir`, the preset's folder), and the mesh, environment, lights, camera and view settings
    (view); `load_preset` reads it back."""
    from .. import __version__

    lines = [f"# lookdev {__version__} preset: apply with `lookdev render --preset FILE` or `lookdev view --preset FILE`"]
    if material:
        lines.append(f"config = {_toml_value(scene.config.text)}")
    if view:
        lines.append(f"mesh = {_toml_value(_asset_entry(scene.mesh, scene.mesh_path))}")
        env = "none" if scene.environment is None else _asset_entry(scene.environment, scene.environment_path)
        lines.append(f"environment = {_toml_value(env)}")
        if not scene.lights:
            lines.append("lights = []")
    if material:
        lines += ["", "[params]"]
        for name in scene.params.decls:
            if name in scene.params.values:
                lines.append(f"{name} = {_toml_value(scene.params.values[name])}")
        if scene.maps:
            lines += ["", "[maps]"]
            for name, spec in sorted(scene.maps.items()):
                entry = ", ".join(f"{k} = {_toml_value(v)}" for k, v in spec.settings(base_dir).items())
                lines.append(f"{name} = {{ {entry} }}")
    if view:
        cam = scene.camera
        lines += ["", "[camera]"] + [f"{k} = {_toml_value(float(getattr(cam, k)))}"
                                     for k in ("yaw", "pitch", "distance", "fov_y")]
        lines += ["", "[view]", f"tonemap = {_toml_value(scene.tonemap)}",
                  f"background = {_toml_value(bool(scene.background))}", f"up = {_toml_value(scene.up)}",
                  f"width = {int(scene.width)}", f"height = {int(scene.height)}"]
        for light in scene.lights:
            lines += ["", "[[lights]]", f"direction = {_toml_value([float(v) for v in light.direction])}",
                      f"weight = {_toml_value(float(light.weight))}"]
    return "\n".join(lines) + "\n"


def save_preset(scene: Scene, name_or_path: str | Path, material: bool = True, view: bool = True,
                extra: str = "") -> Path:
    """Write `scene` as a preset, atomically (temporary file + os.replace); return the file written.

    A bare name is saved under `user_preset_dir()` (created if missing), where `load_preset(name)` finds it.
    `extra` is appended (the viewer's [viewer] table)."""
    path = save_path(name_or_path)
    if path.parent == user_preset_dir():
        path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, preset_text(scene, material, view, base_dir=path.parent) + extra)
    return path
