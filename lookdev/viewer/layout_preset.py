"""The lane layout in a viewer preset, so that a comparison can be saved and reopened: the `[viewer]` table.

```toml
[viewer]
layout = "grid"            # grid, wipe or difference
linked = ["base_color", "exposure"]   # parameters every lane shares
focus = 1
reference = 0
wipe = 0.5
wipe_lanes = [0, 1]
panel_width = 440
reference_noise = 0.005    # reference lanes stop at this relative noise

[[viewer.lanes]]           # one per lane, in order
config = "bp-lambert"
mode = "reference"         # realtime (the default) or reference: its Monte Carlo ground truth

[[viewer.lanes]]
config = "bp-oren-nayar:sh_diffuse=eq28"
[viewer.lanes.params]      # the lane's own (unlinked) values
shininess = 400.0
```

The rest of the preset (the [params] of the focused lane, camera, view) is the ordinary preset; `lookdev
render --preset` ignores this table. `parse_layout` validates everything before anything is applied, so a bad
table changes nothing and its error names the key.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..registry.named_config import NamedConfig
from ..errors import LookdevError
from ..registry.param import ParamValues
from ..scene.presets import _toml_value
from .dock import clamp_panel_width
from .state import LANE_MODES, LAYOUTS, MAX_LANES, Lane, ViewerState, reference_noise_value

VIEWER_KEYS = {"layout", "linked", "focus", "reference", "wipe", "wipe_lanes", "panel_width", "lanes",
               "reference_noise"}
LANE_KEYS = {"config", "params", "mode"}


@dataclass
class LayoutPlan:
    layout: str
    linked: set[str]
    lanes: list[tuple[NamedConfig, dict]]   # (configuration, the lane's own values, validated)
    focus: int = 0
    reference: int = 0
    wipe: float = 0.5
    wipe_lanes: tuple[int, int] = (0, 1)
    panel_width: int | None = None
    modes: tuple[str, ...] = ()             # per lane, LANE_MODES (empty: all real-time)
    reference_noise: float | None = None


def layout_toml(state: ViewerState, panel_width: int | None = None) -> str:
    """The [viewer] table of `state` (appended to a preset's text)."""
    lines = ["", "[viewer]", f"layout = {_toml_value(state.layout)}",
             f"linked = {_toml_value(sorted(state.linked))}", f"focus = {int(state.focus)}",
             f"reference = {int(state.reference)}", f"wipe = {_toml_value(float(state.wipe))}",
             f"wipe_lanes = {_toml_value([int(v) for v in state.wipe_lanes])}",
             f"reference_noise = {_toml_value(float(state.reference_noise))}"]
    if panel_width is not None:
        lines.append(f"panel_width = {int(panel_width)}")
    for lane in state.lanes:
        lines += ["", "[[viewer.lanes]]", f"config = {_toml_value(lane.config_text)}"]
        if lane.mode != "realtime":
            lines.append(f"mode = {_toml_value(lane.mode)}")
        own = {k: v for k, v in lane.params.values.items() if k not in state.linked}
        if own:
            lines.append("[viewer.lanes.params]")
            lines += [f"{k} = {_toml_value(v)}" for k, v in sorted(own.items())]
    return "\n".join(lines) + "\n"


def _index(value, key: str, n: int) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or not 0 <= value < n:
        raise LookdevError(f"viewer.{key} must be a lane index in [0, {n - 1}], got {value!r}")
    return value


def parse_layout(table, template: ParamValues, path: Path | str) -> LayoutPlan:
    """Validate a [viewer] table against the parameter declarations of `template`; LookdevError names the
    file and the key."""
    try:
        if not isinstance(table, dict):
            raise LookdevError("[viewer] must be a table")
        unknown = set(table) - VIEWER_KEYS
        if unknown:
            raise LookdevError(f"unknown key(s) {', '.join(sorted(unknown))} in [viewer]; allowed: "
                               f"{', '.join(sorted(VIEWER_KEYS))}")
        lanes = table.get("lanes")
        if not isinstance(lanes, list) or not 1 <= len(lanes) <= MAX_LANES:
            raise LookdevError(f"[[viewer.lanes]] must hold 1 to {MAX_LANES} lanes")
        plan_lanes, modes = [], []
        for i, entry in enumerate(lanes):
            if not isinstance(entry, dict) or set(entry) - LANE_KEYS or "config" not in entry:
                raise LookdevError(f"viewer.lanes[{i}] must be a table with 'config' (and optionally 'params', "
                                   "'mode')")
            mode = entry.get("mode", "realtime")
            if mode not in LANE_MODES:
                raise LookdevError(f"viewer.lanes[{i}].mode must be one of {', '.join(LANE_MODES)}, got {mode!r}")
            modes.append(mode)
            if not isinstance(entry["config"], str):
                raise LookdevError(f"viewer.lanes[{i}].config must be a string")
            try:
                config = NamedConfig.parse(entry["config"])
            except LookdevError as exc:
                raise LookdevError(f"viewer.lanes[{i}].config: {exc}") from None
            own = entry.get("params", {})
            if not isinstance(own, dict):
                raise LookdevError(f"viewer.lanes[{i}].params must be a table")
            trial = template.copy()
            try:
                trial.update(own)
            except LookdevError as exc:
                raise LookdevError(f"viewer.lanes[{i}].params: {exc}") from None
            plan_lanes.append((config, {k: trial.values[k] for k in own}))
        n = len(plan_lanes)
        layout = table.get("layout", "grid")
        if layout not in LAYOUTS:
            raise LookdevError(f"viewer.layout must be one of {', '.join(LAYOUTS)}, got {layout!r}")
        linked = table.get("linked", sorted(template.decls))
        if not isinstance(linked, list) or not all(isinstance(v, str) for v in linked):
            raise LookdevError("viewer.linked must be a list of parameter names")
        for name in linked:
            template.decl(name)
        wipe = table.get("wipe", 0.5)
        if not isinstance(wipe, (int, float)) or isinstance(wipe, bool) or not 0.0 <= wipe <= 1.0:
            raise LookdevError(f"viewer.wipe must be a number in [0, 1], got {wipe!r}")
        pair = table.get("wipe_lanes", [0, min(1, n - 1)])
        if not isinstance(pair, list) or len(pair) != 2:
            raise LookdevError("viewer.wipe_lanes must be two lane indices")
        noise = table.get("reference_noise")
        if noise is not None:
            try:
                noise = reference_noise_value(noise)
            except LookdevError as exc:
                raise LookdevError(f"viewer.reference_noise: {exc}") from None
        width = table.get("panel_width")
        if width is not None and (not isinstance(width, int) or isinstance(width, bool)):
            raise LookdevError(f"viewer.panel_width must be an integer, got {width!r}")
        return LayoutPlan(layout, set(linked), plan_lanes, _index(table.get("focus", 0), "focus", n),
                          _index(table.get("reference", 0), "reference", n), float(wipe),
                          (_index(pair[0], "wipe_lanes", n), _index(pair[1], "wipe_lanes", n)),
                          None if width is None else clamp_panel_width(width), tuple(modes),
                          None if noise is None else float(noise))
    except LookdevError as exc:
        raise LookdevError(f"{path}: {exc}") from None


def preset_layout(name_or_path: str, scene) -> LayoutPlan | None:
    """The validated [viewer] table of a preset already applied to `scene` (None when it has none): what
    `lookdev view --preset FILE` restores, checked before the window opens (a bad table is an error, exit 2)."""
    from ..scene.presets import preset_path
    from ..scene.scene import read_toml

    path = preset_path(str(name_or_path))
    table = read_toml(path).get("viewer")
    return None if table is None else parse_layout(table, scene.params, path)


def apply_layout(state: ViewerState, plan: LayoutPlan) -> None:
    """Rebuild the lanes from `plan`: every lane starts from the shared values (lane 0's, which are the
    scene's) and takes its own on top; lane 0 keeps the scene's ParamValues object."""
    shared = dict(state.lanes[state.focus].params.values)
    state.scene.params.values = dict(shared)
    lanes = []
    for i, (config, own) in enumerate(plan.lanes):
        params = state.scene.params if i == 0 else state.scene.params.copy()
        params.values.update(own)
        lanes.append(Lane.from_config(config, params))
        if plan.modes:
            lanes[-1].set_mode(plan.modes[i])
    state.lanes = lanes
    state.linked = set(plan.linked)
    state.layout = plan.layout
    state.focus, state.reference, state.baseline = plan.focus, plan.reference, 0
    state.wipe, state.wipe_lanes = plan.wipe, plan.wipe_lanes
    if plan.reference_noise is not None:
        state.set_reference_noise(plan.reference_noise)
