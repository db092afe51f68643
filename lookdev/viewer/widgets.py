"""The imgui widgets generated from parameter declarations (lookdev/registry/param.py): a colour picker for a "color",
a logarithmic drag when `log` is set, the range from `lo`/`hi`, the unit in the format and the declaration's
`doc` (with its range) as the tooltip; and the combo of a structural choice."""

from __future__ import annotations

import math
from typing import Any

from ..registry.param import Param


def tooltip(decl: Param) -> str:
    scale = ", logarithmic" if decl.log else ""
    unit = f" {decl.unit}" if decl.unit else ""
    return f"{decl.doc}\nrange {decl.range_text()}{unit}{scale}"


def clamp_value(decl: Param, value: Any) -> Any:
    if decl.kind == "color":
        return tuple(min(max(float(v), decl.lo), decl.hi) for v in value)
    if decl.kind in ("float", "int"):
        v = min(max(float(value), decl.lo), decl.hi)
        return int(round(v)) if decl.kind == "int" else v
    return bool(value)


LOG_DECADES = 5.0          # a logarithmic control spans this many decades below its upper bound (at most)
ITEM_RECTS: dict[str, tuple[float, float, float, float]] = {}   # name -> (x0, y0, x1, y1) of its last frame


def log_floor(decl: Param) -> float:
    """The low end of a logarithmic control: the declared lower bound, or LOG_DECADES below the upper one
    when the declaration starts at 0 (0 and the values below stay reachable by typing, right-click menu)."""
    return float(decl.lo) if decl.lo > 0 else float(decl.hi) * 10.0 ** -LOG_DECADES


def log_drag(imgui, label: str, decl: Param, value: float) -> tuple[bool, float]:
    """A logarithmic control: a drag of the exponent t = log10(value) over [log10(log_floor), log10(hi)], one
    widget width spanning the whole range (imgui's drag modifiers: Alt 100x finer, Shift 10x coarser). The
    widget shows the value itself; typing one (0 included) goes through the right-click menu."""
    lo, hi = math.log10(log_floor(decl)), math.log10(float(decl.hi))
    t = math.log10(min(max(float(value), log_floor(decl)), float(decl.hi)))
    speed = (hi - lo) / max(imgui.calc_item_width(), 1.0)
    text = f"{float(value):.4g}" + (f" {decl.unit}" if decl.unit else "")
    changed, t = imgui.drag_float(label, t, speed, lo, hi, text.replace("%", "%%"),
                                  imgui.SliderFlags_.no_input | imgui.SliderFlags_.always_clamp)
    return changed, 10.0 ** t if changed else value


def param_widget(imgui, decl: Param, value: Any, label: str) -> tuple[bool, Any]:
    """One widget for one declaration; returns (changed, value clamped into the declared range).

    Linear floats are sliders (Ctrl+click types a value); logarithmic ones are `log_drag`s. Colours have a
    picker. A right click offers the reset to the declared default and, for a logarithmic value, a field to
    type it."""
    frame_width = imgui.calc_item_width()
    if decl.kind == "color":
        flags = imgui.ColorEditFlags_.float
        if decl.hi > 1.0:
            flags |= imgui.ColorEditFlags_.hdr
        changed, rgb = imgui.color_edit3(label, list(value), flags)
        new = tuple(rgb)
    elif decl.kind == "float" and decl.log:
        changed, new = log_drag(imgui, label, decl, value)
    elif decl.kind == "float":
        fmt = "%.3f" + (f" {decl.unit}" if decl.unit else "")
        changed, new = imgui.slider_float(label, float(value), float(decl.lo), float(decl.hi), fmt)
    elif decl.kind == "int":
        changed, new = imgui.slider_int(label, int(value), int(decl.lo), int(decl.hi))
    else:
        changed, new = imgui.checkbox(label, bool(value))
    lo, hi = imgui.get_item_rect_min(), imgui.get_item_rect_max()
    ITEM_RECTS[decl.name] = (lo.x, lo.y, lo.x + frame_width, hi.y)     # the frame, less the label
    imgui.set_item_tooltip(tooltip(decl) + "\nright click: reset to the default" +
                           (", type a value" if decl.log else ""))
    if imgui.begin_popup_context_item(f"reset {decl.name}"):
        default = decl.default
        text = ", ".join(f"{v:g}" for v in default) if decl.kind == "color" else f"{default:g}" \
            if decl.kind in ("float", "int") else str(default)
        if imgui.menu_item(f"reset to the default ({text})", "", False)[0]:
            changed, new = True, default
        r0, r1 = imgui.get_item_rect_min(), imgui.get_item_rect_max()
        ITEM_RECTS["reset " + decl.name] = (r0.x, r0.y, r1.x, r1.y)
        if decl.kind == "float" and decl.log:
            typed, v = imgui.input_float("value", float(value), 0.0, 0.0, "%.6g",
                                         imgui.InputTextFlags_.enter_returns_true)
            if typed:
                changed, new = True, v
        imgui.end_popup()
    return changed, clamp_value(decl, new) if changed else value


def combo(imgui, label: str, current: str, items, doc: str | None = None) -> tuple[bool, str]:
    items = list(items)
    index = items.index(current) if current in items else 0
    changed, index = imgui.combo(label, index, items)
    if doc:
        imgui.set_item_tooltip(doc)
    return changed, items[index]
