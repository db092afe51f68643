"""Contact sheets rendered headlessly: parameter wedges (one or two parameters), configuration rows, turntables
and environment-rotation sweeps, tiled into one image. Every tile is a frame of the shared renderer; the
settings of each tile are stamped into the image metadata."""

from __future__ import annotations

import copy
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..registry.named_config import NamedConfig
from ..errors import LookdevError
from ..scene.scene import Scene

MAX_TILES = 64


@dataclass(frozen=True)
class Axis:
    """One axis of the sheet: a label and the (key, value) assignments of its steps."""

    label: str
    steps: tuple[tuple[str, object], ...]


def param_axis(scene: Scene, text: str) -> Axis:
    """`KEY=V1,V2,...` (colours as `r:g:b`) -> an axis over one declared parameter, each value validated."""
    key, eq, values = text.partition("=")
    key = key.strip()
    if not eq or not values:
        raise LookdevError(f"--vary expects KEY=V1,V2,..., got '{text}'")
    decl = scene.params.decl(key)
    steps = tuple((key, decl.parse(v.replace(":", ","))) for v in values.split(",") if v.strip())
    if len(steps) < 2:
        raise LookdevError(f"--vary {key}: give at least two values")
    return Axis(key, steps)


def config_axis(text: str) -> Axis:
    names = [c for c in text.split(";") if c.strip()] if ";" in text else [c for c in text.split() if c]
    if len(names) < 2:
        raise LookdevError("--configs expects at least two configurations separated by spaces or ';'")
    return Axis("config", tuple(("config", NamedConfig.parse(name)) for name in names))


def sweep_axis(kind: str, count: int) -> Axis:
    if not 2 <= count <= MAX_TILES:
        raise LookdevError(f"--{kind.replace('_', '-')} takes a step count in [2, {MAX_TILES}], got {count}")
    values = tuple(360.0 * i / count for i in range(count))
    key = "camera.yaw" if kind == "turntable" else "env_rotation"
    return Axis(kind, tuple((key, v) for v in values))


def apply_step(scene: Scene, key: str, value) -> None:
    if key == "config":
        scene.config = value
    elif key == "camera.yaw":
        scene.camera.yaw = float(value)
    else:
        scene.params.set(key, value)


def _json_value(value):
    """Step values in the metadata: a configuration as its text, colours as lists."""
    return value.text if isinstance(value, NamedConfig) else list(value)


def render_sheet(scene: Scene, rows: Axis, columns: Axis | None, out: Path, executor=None,
                 labels: bool = True) -> tuple[int, int]:
    """Render every tile (through `executor`: in-process by default, or processes / Dask) and tile them."""
    from .executor import Executor, render_frame
    from ..render.headless import check_output_path, metadata
    from ..io.images import write_png_atomic

    out = Path(out)
    check_output_path(out)
    if out.suffix.lower() != ".png":
        raise LookdevError(f"a contact sheet is written as .png, got '{out}'")
    columns = columns or Axis("", (("", None),))
    if len(rows.steps) * len(columns.steps) > MAX_TILES:
        raise LookdevError(f"a sheet holds at most {MAX_TILES} tiles, asked for "
                           f"{len(rows.steps)} x {len(columns.steps)}")
    scene.mesh_path(), scene.environment_path()
    tiles, tiles_meta = [], []
    for row_key, row_value in rows.steps:
        for col_key, col_value in columns.steps:
            tile = copy.deepcopy(scene)
            apply_step(tile, row_key, row_value)
            if col_key:
                apply_step(tile, col_key, col_value)
            tiles.append(tile)
            tiles_meta.append({row_key: row_value, **({col_key: col_value} if col_key else {})})
    frames = (executor or Executor()).map(render_frame, tiles)
    n = len(columns.steps)
    grid = [np.hstack([f.rgb for f in frames[r * n:(r + 1) * n]]) for r in range(len(rows.steps))]
    sheet = np.ascontiguousarray(np.vstack(grid))
    meta = metadata(scene, frames[0].renderer, f"sheet: rows {rows.label}, columns {columns.label or '-'}")
    meta["lookdev:tiles"] = json.dumps(tiles_meta, default=_json_value)
    if labels:
        from .sheet_labels import label_sheet, scene_title, step_text

        sheet, origin = label_sheet(sheet, (scene.width, scene.height), [step_text(k, v) for k, v in rows.steps],
                                    [step_text(k, v) for k, v in columns.steps] if columns.label else None,
                                    scene_title(scene, {k for k, _ in rows.steps + columns.steps}))
        meta["lookdev:grid_origin"] = json.dumps(list(origin))
    write_png_atomic(out, sheet, meta)
    return len(rows.steps), len(columns.steps)
