"""What is rendered: mesh, environment, shader configuration, parameter values, lights, camera and view.

Scenes and presets are TOML files; every key is validated, unknown keys are errors, and parameter values go
through their declarations. Relative paths are resolved against the TOML file's folder; bare names select
bundled assets (`mesh = "bunny"`, `environment = "studio"`).
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import ASSET_DIR, HDRI_DIR
from .camera import OrbitCamera
from ..registry.config import CONFIGS, DEFAULT_CONFIG, MAX_LIGHTS, ShaderConfig
from ..errors import LookdevError
from ..registry.named_config import NamedConfig
from ..registry.param import ParamValues
from ..registry.parameters import ALL as ALL_PARAMS
from ..shading.tonemap import TONEMAPPERS

DEFAULT_MESH = "shaderball"
DEFAULT_ENV = "studio"
MESH_EXTS = (".ply", ".obj", ".stl", ".glb", ".gltf", ".off")


@dataclass
class Light:
    """A directional light: `direction` points from the surface towards the light (world space)."""

    direction: tuple[float, float, float]
    weight: float = 1.0

    def unit(self) -> np.ndarray:
        d = np.asarray(self.direction, np.float64)
        d = d / np.abs(d).max()          # first to the largest component: no overflow for huge components
        return d / np.linalg.norm(d)


@dataclass
class Scene:
    mesh: str = DEFAULT_MESH
    environment: str | None = DEFAULT_ENV
    config: NamedConfig = field(default_factory=lambda: NamedConfig.named(DEFAULT_CONFIG))
    params: ParamValues = field(default_factory=lambda: ParamValues.defaults(ALL_PARAMS))
    lights: list[Light] = field(default_factory=list)
    camera: OrbitCamera = field(default_factory=OrbitCamera)
    tonemap: str = "aces"
    background: bool = True
    two_sided: bool = False      # shade back faces (open meshes) instead of culling them
    up: str = "y"                # the mesh's up axis, turned to the world's +Y on load (lookdev/mesh/upaxis.py)
    width: int = 1280
    height: int = 720
    samples: int = 1             # jittered samples per pixel, averaged in linear HDR (lookdev/scene/supersample.py)
    aa_motion: str = "none"      # FXAA on a one-sample image: none | fxaa (shaders/render/fxaa.frag)
    base_dir: Path = field(default_factory=Path.cwd)
    maps: dict = field(default_factory=dict)   # parameter name -> lookdev.maps.spec.MapSpec
    mesh_materials: bool = True  # parts shade with the materials of the mesh file (glTF, OBJ/MTL; part_passes.py)
    part_overrides: set = field(default_factory=set)   # part indices shaded with this scene's material instead
    # (label, path) of the scene and preset files read into this scene (lookdev.io.paths: no output over them)
    source_files: list = field(default_factory=list, init=False, compare=False, repr=False)

    def __setattr__(self, name: str, value: Any) -> None:
        # configuration text given to a scene (a constructor argument, an assignment) is parsed here, once
        if name == "config":
            value = NamedConfig.parse(value)
        super().__setattr__(name, value)

    def set_lights(self, lights: list[Light]) -> None:
        if len(lights) > MAX_LIGHTS:
            raise LookdevError(f"at most {MAX_LIGHTS} lights, got {len(lights)}")
        self.lights = list(lights)

    def shader_config(self) -> ShaderConfig:
        return self.config.cfg

    def mesh_path(self) -> Path:
        return resolve_asset(self.mesh, ASSET_DIR / "meshes", ".ply", self.base_dir, "mesh")

    def environment_path(self) -> Path | None:
        if self.environment is None:
            return None
        return resolve_asset(self.environment, HDRI_DIR, ".exr", self.base_dir, "environment")

    def settings(self) -> dict[str, Any]:
        """Everything that determines the image, for metadata stamps and reports."""
        return {
            "mesh": str(self.mesh),
            "environment": str(self.environment) if self.environment else "none",
            "config": self.config.text,
            "params": {k: list(v) if isinstance(v, tuple) else v for k, v in self.params.values.items()},
            "lights": [{"direction": list(l.direction), "weight": l.weight} for l in self.lights],
            "camera": {"yaw": self.camera.yaw, "pitch": self.camera.pitch, "distance": self.camera.distance,
                       "fov_y": self.camera.fov_y},
            "tonemap": self.tonemap,
            "background": self.background,
            "two_sided": self.two_sided,
            "up": self.up,
            "mesh_materials": self.mesh_materials,
            "size": [self.width, self.height],
            "samples": self.samples,
            **({"aa_motion": self.aa_motion} if self.aa_motion != "none" else {}),
            **({"maps": {name: spec.settings() for name, spec in sorted(self.maps.items())}} if self.maps else {}),
        }


def resolve_asset(name: str, bundled_dir: Path, ext: str, base_dir: Path, what: str) -> Path:
    """A file named `name` (relative to `base_dir`), else the bundled asset of that name. Only a regular file
    counts as the user's file: a folder named like a bundled asset (a `studio/` in the current folder) does not
    hide the bundled one; a path that is neither gets the loader's message (folder, device, too long)."""
    from ..io.paths import check_path_text, expand_user

    check_path_text(name, what)
    candidate = expand_user(name)
    if not candidate.is_absolute():
        candidate = base_dir / candidate
    check_path_text(candidate, what)
    if candidate.is_file():
        return candidate
    bundled = bundled_dir / f"{name}{ext}"
    if "/" not in name and bundled.is_file():
        return bundled
    if candidate.exists():
        return candidate        # a folder or a device: its loader says which
    known = sorted(p.stem for p in bundled_dir.glob(f"*{ext}"))
    raise LookdevError(f"{what} '{name}' not found (neither a file nor a bundled {what}: {', '.join(known)})")


def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise LookdevError(f"--size must be WIDTHxHEIGHT, for example 1280x720, got '{text}'") from None
    check_size(w, h)
    return w, h


MAX_SIDE = 8192
MAX_PIXELS = 4096 * 4096     # the largest image: a render's peak memory grows with its pixels (memory_budget.py);
                             # 8192x8192 peaked at 5 GB, 4096x4096 at 1.5 GB (benchmarks/bench_memory.py)


def check_size(w: int, h: int) -> None:
    if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
        raise LookdevError(f"image size {w}x{h} is out of range: each side must be in [1, {MAX_SIDE}]")
    if w * h > MAX_PIXELS:
        raise LookdevError(f"image size {w}x{h} is out of range: at most {MAX_PIXELS} pixels (4096x4096, "
                           "8192x2048), as a render's memory grows with its pixels")


_TOP_KEYS = {"mesh", "environment", "config", "params", "maps", "mesh_materials", "lights", "camera", "view",
             "viewer", "material"}
# camera key -> (lowest, highest, whether the ends are allowed, what it is); yaw is any finite angle
CAMERA_RANGES = {
    "yaw": (-1e6, 1e6, True, "degrees about +Y"),
    "pitch": (-89.0, 89.0, True, "degrees above the horizon"),
    "distance": (0.0, 1000.0, False, "units of the framed mesh radius"),
    "fov_y": (0.0, 180.0, False, "vertical field of view in degrees"),
}
_CAMERA_KEYS = set(CAMERA_RANGES)
LIGHT_WEIGHT_MAX = 1.0e4
LIGHT_COMPONENT_MAX = 1.0e30
_VIEW_KEYS = {"tonemap", "background", "two_sided", "width", "height", "up", "samples", "aa_motion"}


def _check_keys(table: dict, allowed: set[str], where: str, path: Path) -> None:
    unknown = set(table) - allowed
    if unknown:
        raise LookdevError(f"{path}: unknown key(s) {', '.join(sorted(unknown))} in {where}; "
                           f"allowed: {', '.join(sorted(allowed))}")


def read_toml(path: Path) -> dict:
    from ..io.paths import check_path_text

    check_path_text(path, "TOML file")
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise LookdevError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise LookdevError(f"{path}: is a folder, not a TOML file") from None
    except tomllib.TOMLDecodeError as exc:
        raise LookdevError(f"{path}: not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise LookdevError(f"{path}: not a text file") from None
    except RecursionError:
        raise LookdevError(f"{path}: not a usable TOML file: arrays or tables nested too deeply") from None
    except OSError as exc:
        raise LookdevError(f"{path}: cannot read: {exc.strerror or exc}") from None


def apply_table(scene: Scene, data: dict, path: Path) -> Scene:
    """Apply a scene or preset table onto `scene` (presets hold a subset of the same keys)."""
    _check_keys(data, _TOP_KEYS, "the top level", path)
    base = path.parent
    try:
        _table(data.get("viewer", {}), "viewer")   # the viewer's lane layout (lookdev/viewer/layout_preset.py)
        if "mesh" in data:
            scene.mesh = _string(data["mesh"], "mesh", path)
            scene.base_dir = base
        if "environment" in data:
            env = _string(data["environment"], "environment", path)
            scene.environment = None if env.lower() == "none" else env
            scene.base_dir = base
        if "material" in data:      # a MaterialX / USD / glTF material; config and params below refine it
            from ..interchange.readback import apply_material

            apply_material(scene, base / _string(data["material"], "material", path))
        if "config" in data:
            scene.config = NamedConfig.parse(_string(data["config"], "config", path))
        params = _table(data.get("params", {}), "params")
        scene.params.update(params)
        if "mesh_materials" in data:
            if not isinstance(data["mesh_materials"], bool):
                raise LookdevError("mesh_materials must be true or false")
            scene.mesh_materials = data["mesh_materials"]
        if "maps" in data:
            from ..maps.spec import maps_from_table

            scene.maps.update(maps_from_table(data["maps"], base))
        if "lights" in data:
            scene.set_lights([light_from_table(entry, f"lights[{i}]")
                              for i, entry in enumerate(_list(data["lights"], "lights"))])
        camera = _table(data.get("camera", {}), "camera")
        _check_keys(camera, _CAMERA_KEYS, "[camera]", path)
        for key, value in camera.items():
            setattr(scene.camera, key, camera_value(key, _number(value, f"camera.{key}")))
        view = _table(data.get("view", {}), "view")
        _check_keys(view, _VIEW_KEYS, "[view]", path)
        if "tonemap" in view:
            scene.tonemap = _choice(view["tonemap"], TONEMAPPERS, "view.tonemap")
        if "up" in view:
            from ..mesh.upaxis import UP_AXES

            scene.up = _choice(view["up"], UP_AXES, "view.up")
        for key in ("background", "two_sided"):
            if key in view:
                if not isinstance(view[key], bool):
                    raise LookdevError(f"view.{key} must be true or false")
                setattr(scene, key, view[key])
        for key in ("width", "height"):
            if key in view:
                value = view[key]
                if not isinstance(value, int) or isinstance(value, bool):
                    raise LookdevError(f"view.{key} must be an integer")
                setattr(scene, key, value)
        check_size(scene.width, scene.height)
        if "samples" in view:
            from .supersample import SAMPLES

            scene.samples = SAMPLES.check(view["samples"], "view.samples")
        if "aa_motion" in view:
            from .supersample import AA_MOTION

            scene.aa_motion = _choice(view["aa_motion"], AA_MOTION, "view.aa_motion")
    except LookdevError as exc:
        if str(exc).startswith(str(path)):
            raise
        raise LookdevError(f"{path}: {exc}") from None
    return scene


def load_scene(path: str | Path, scene: Scene | None = None) -> Scene:
    path = Path(path)
    scene = apply_table(scene or Scene(), read_toml(path), path)
    scene.source_files.append(("scene file", path))
    return scene


def _string(value: Any, key: str, path: Path) -> str:
    if not isinstance(value, str) or not value:
        raise LookdevError(f"'{key}' must be a non-empty string")
    return value


def camera_value(key: str, value: float) -> float:
    """A camera setting checked against CAMERA_RANGES (the message names the key and the range)."""
    lo, hi, closed, what = CAMERA_RANGES[key]
    inside = lo <= value <= hi if closed else lo < value < hi
    if not inside:
        brackets = "[]" if closed else "()"
        raise LookdevError(f"'camera.{key}' = {value:g} is out of its range {brackets[0]}{lo:g}, {hi:g}{brackets[1]} "
                           f"({what})")
    return value


def _table(value: Any, key: str) -> dict:
    if not isinstance(value, dict):
        raise LookdevError(f"[{key}] must be a table, got {type(value).__name__} {value!r}"[:200])
    return value


def _number(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise LookdevError(f"'{key}' must be a finite number, got {value!r}")
    return float(value)


def _list(value: Any, key: str) -> list:
    if not isinstance(value, list):
        raise LookdevError(f"'{key}' must be an array of tables ([[{key}]])")
    return value


def _choice(value: Any, allowed, key: str) -> str:
    if value not in allowed:
        raise LookdevError(f"'{key}' must be one of {', '.join(allowed)}, got {value!r}")
    return value


def light_from_table(entry: Any, where: str) -> Light:
    """A directional light from {direction = [x, y, z], weight = w}; `where` names it in errors."""
    if not isinstance(entry, dict):
        raise LookdevError(f"{where} must be a table with 'direction' (and optional 'weight')")
    unknown = set(entry) - {"direction", "weight"}
    if unknown:
        raise LookdevError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
    direction = entry.get("direction")
    if not isinstance(direction, list) or len(direction) != 3:
        raise LookdevError(f"{where}.direction must be three numbers")
    d = tuple(_number(v, f"{where}.direction") for v in direction)
    largest = max(abs(v) for v in d)
    if largest > LIGHT_COMPONENT_MAX:
        raise LookdevError(f"{where}.direction components must be within [-{LIGHT_COMPONENT_MAX:g}, "
                           f"{LIGHT_COMPONENT_MAX:g}], got {largest:g}")
    if largest < 1e-8:
        raise LookdevError(f"{where}.direction must not be the zero vector (some component of magnitude >= 1e-8)")
    weight = _number(entry.get("weight", 1.0), f"{where}.weight")
    if not 0.0 <= weight <= LIGHT_WEIGHT_MAX:
        raise LookdevError(f"{where}.weight = {weight:g} is out of its range [0, {LIGHT_WEIGHT_MAX:g}]")
    return Light(d, weight)


def config_names() -> list[str]:
    return list(CONFIGS)
