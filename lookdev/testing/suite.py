"""Screenshot-test suites: a TOML file of cases, each a scene `lookdev render` could render and a tolerance.

    golden_dir = "golden"                       # optional; goldens live in golden/ beside the suite by default
    renderer_tolerance = { flip_mean = 0.05 }   # optional: how goldens made on another renderer family compare

    [defaults]                                  # optional: applies to every case (a case's own keys win;
    size = "320x180"                            #   params tables are merged key by key)
    tolerance = { flip_mean = 0.01 }

    [[case]]
    name = "ball"
    mesh = "shaderball"
    environment = "studio"
    config = "bp-lambert"
    params = { base_color = [0.8, 0.3, 0.2] }

A case takes `scene` (a scene TOML file), `mesh`, `environment`, `config`, `preset`, `params`, `lights`,
`camera`, `size`, `tonemap`, `background`, `two_sided`, `samples` (jittered samples per pixel; without it, the
count the golden was made with, lookdev/scene/supersample.py), and `tolerance` (metric = bound, see
`lookdev.testing.compare.METRICS`) and `flip_threshold` (the FLIP level `fraction` counts). The scene file applies first,
then the preset, then the case's own keys. Relative paths resolve against the suite's folder.

Goldens are linear EXRs (what `lookdev render --out x.exr` writes) with the settings and the renderer in their
metadata; cases compare as `lookdev compare golden.exr new.exr` would, with HDR-FLIP.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from .compare import DEFAULT_FLIP_THRESHOLD, check_flip_threshold, check_tolerance
from ..errors import LookdevError
from ..scene.scene import Scene, apply_table, load_scene, parse_size, read_toml

SUITE_KEYS = {"golden_dir", "renderer_tolerance", "defaults", "case"}
SCENE_KEYS = ("mesh", "environment", "config", "params", "lights", "camera")
VIEW_KEYS = ("tonemap", "background", "two_sided", "samples")
CASE_KEYS = {"name", "scene", "preset", "size", "tolerance", "flip_threshold", *SCENE_KEYS, *VIEW_KEYS}
NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


@dataclass
class Case:
    name: str
    scene: Scene
    tolerance: dict[str, float]
    flip_threshold: float = DEFAULT_FLIP_THRESHOLD
    # no `samples` in the case (nor its scene file): it renders with the sample count its golden records
    samples_from_golden: bool = False


@dataclass
class Suite:
    path: Path
    golden_dir: Path
    cases: list[Case]
    renderer_tolerance: dict[str, float] | None = None
    names: list[str] = field(default_factory=list)

    def golden_path(self, case: Case) -> Path:
        return self.golden_dir / f"{case.name}.exr"

    def select(self, names: list[str] | None) -> list[Case]:
        """The cases named (all when none are), in suite order; an unknown name is an error."""
        if not names:
            return list(self.cases)
        known = {c.name for c in self.cases}
        unknown = [n for n in names if n not in known]
        if unknown:
            raise LookdevError(f"{self.path}: no case named {', '.join(repr(n) for n in unknown)}; "
                               f"cases: {', '.join(sorted(known))}")
        return [c for c in self.cases if c.name in names]


def _unknown(table: dict, allowed: set[str], where: str) -> None:
    unknown = set(table) - allowed
    if unknown:
        raise LookdevError(f"unknown key(s) {', '.join(sorted(unknown))} in {where}; "
                           f"allowed: {', '.join(sorted(allowed))}")


def load_suite(path) -> Suite:
    """Read and validate a whole suite (every case's scene is built, so every error shows before any render)."""
    path = Path(path)
    data = read_toml(path)
    try:
        return _build_suite(path, data)
    except LookdevError as exc:
        message = str(exc)
        raise LookdevError(message if message.startswith(str(path)) else f"{path}: {message}") from None


def _build_suite(path: Path, data: dict) -> Suite:
    _unknown(data, SUITE_KEYS, "the top level")
    golden_dir = data.get("golden_dir", "golden")
    if not isinstance(golden_dir, str) or not golden_dir:
        raise LookdevError("'golden_dir' must be a non-empty string (a folder, relative to the suite)")
    from ..io.paths import check_path_text

    check_path_text(path.parent / golden_dir, "golden_dir")
    renderer_tolerance = None
    if "renderer_tolerance" in data:
        renderer_tolerance = check_tolerance(data["renderer_tolerance"], "renderer_tolerance")
    defaults = data.get("defaults", {})
    if not isinstance(defaults, dict):
        raise LookdevError("[defaults] must be a table")
    _unknown(defaults, CASE_KEYS - {"name"}, "[defaults]")
    entries = data.get("case")
    if not isinstance(entries, list) or not entries or not all(isinstance(e, dict) for e in entries):
        raise LookdevError("a suite needs at least one [[case]] table")
    cases, seen = [], set()
    for i, entry in enumerate(entries):
        name = entry.get("name")
        if not isinstance(name, str) or not NAME_RE.match(name):
            raise LookdevError(f"case {i + 1}: 'name' must be a string of letters, digits, '_', '-', '.' "
                               f"(it names the golden file), got {name!r}")
        if name in seen:
            raise LookdevError(f"case name '{name}' is used twice")
        seen.add(name)
        try:
            _unknown(entry, CASE_KEYS, f"case '{name}'")
            cases.append(build_case(merge_case(defaults, entry), path))
        except LookdevError as exc:
            message = str(exc).removeprefix(f"{path}: ")
            raise LookdevError(f"case '{name}': {message}") from None
    root = (path.parent / golden_dir)
    return Suite(path, root, cases, renderer_tolerance, [c.name for c in cases])


def merge_case(defaults: dict, entry: dict) -> dict:
    """A case over the suite's defaults: the case's keys win; `params` tables merge key by key."""
    merged = {**defaults, **entry}
    if isinstance(defaults.get("params"), dict) and isinstance(entry.get("params"), dict):
        merged["params"] = {**defaults["params"], **entry["params"]}
    return merged


def build_case(table: dict, base: Path) -> Case:
    """A validated Case from a merged case table; `base` is the file whose folder relative paths resolve in."""
    from ..scene.presets import load_preset

    name = table["name"]
    scene_samples = False
    if "scene" in table:
        scene_file = table["scene"]
        if not isinstance(scene_file, str) or not scene_file:
            raise LookdevError("'scene' must be a non-empty string (a scene TOML file)")
        scene_path = Path(scene_file)
        scene_path = scene_path if scene_path.is_absolute() else base.parent / scene_path
        scene = load_scene(scene_path)
        scene_samples = "samples" in read_toml(scene_path).get("view", {})
    else:
        scene = Scene(base_dir=base.parent)
    if "preset" in table:
        preset = table["preset"]
        if not isinstance(preset, str) or not preset:
            raise LookdevError("'preset' must be a non-empty string (a bundled name or a TOML file)")
        from ..io.paths import check_path_text

        local = check_path_text(base.parent / preset, "preset")
        load_preset(str(local) if local.is_file() else preset, scene)
    scene_table = {k: table[k] for k in SCENE_KEYS if k in table}
    view = {k: table[k] for k in VIEW_KEYS if k in table}
    if "size" in table:
        view["width"], view["height"] = case_size(table["size"])
    if view:
        scene_table["view"] = view
    apply_table(scene, scene_table, base)
    scene.mesh_path(), scene.environment_path()          # a missing mesh or environment fails before any render
    if "tolerance" not in table:
        raise LookdevError("no 'tolerance' (give one in the case or in [defaults], e.g. { flip_mean = 0.01 })")
    tolerance = check_tolerance(table["tolerance"], "tolerance")
    if not tolerance:
        raise LookdevError("'tolerance' is empty: name at least one metric")
    threshold = check_flip_threshold(table.get("flip_threshold", DEFAULT_FLIP_THRESHOLD), "flip_threshold")
    return Case(name, scene, tolerance, threshold, samples_from_golden=not (scene_samples or "samples" in table))


def case_size(value) -> tuple[int, int]:
    if isinstance(value, str):
        return parse_size(value)
    if (isinstance(value, list) and len(value) == 2
            and all(isinstance(v, int) and not isinstance(v, bool) for v in value)):
        from ..scene.scene import check_size

        check_size(*value)
        return value[0], value[1]
    raise LookdevError(f"'size' must be \"WIDTHxHEIGHT\" or [width, height], got {value!r}")
