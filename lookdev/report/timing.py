"""GPU cost of each configuration and term: finish-fenced wall-clock medians of the surface pass over many
frames, relative to Blinn-Phong + Lambert (bp-lambert) drawing the same scene, in the spirit of Gotanda 2012's
Figures 2, 3b, 6c, 11 and 14 (cost ratios at 1280x720).

Method: `Renderer.render_hdr(..., measure=True)` fences each pass with glFinish and reads the wall clock
(lookdev/render/renderer.py); the surface pass of the shader ball is the number used. Cases are drawn in rounds, each
round every case once in a shuffled order (seeded), so slow drift of a shared machine falls on all cases alike;
a case's cost ratio is the median over rounds of (its time / the baseline's time in the same round). A GL timer
query (GL_TIME_ELAPSED) is wrapped around the same pass and reported beside the wall clock. On a software
rasteriser (`lookdev.render.context.is_software`) the query times only what is flushed inside it, and llvmpipe rasterises at
flush, so it may miss most of the pass (measured: from under 0.1% to about 85% of the wall clock, depending on
the case): the report says so, gives the measured spread, and never uses the query for a figure.

Two scenes separate the terms: "direct" (one directional light, no environment: the Eq 1 / Oren-Nayar / layered
direct-light code) and "ibl" (the environment, no light: SH diffuse, Eq 26-29, AmbientBRDF + prefiltered specular,
Eq 6-9). A "geometry" case (DEBUG_NORMAL: the same mesh and rasterisation, no shading) measures the fixed cost;
`net_ratio` is the ratio with it subtracted from both sides.
"""

from __future__ import annotations

import contextlib
import os
import random
from dataclasses import dataclass

import numpy as np

from ..render.context import is_software, renderer_string
from .scenes import Renderers, make_scene

SCENE_KINDS = {"direct": dict(lights=1, env=False), "ibl": dict(lights=0, env=True)}


@dataclass(frozen=True)
class Case:
    key: str                  # row id, unique within the report
    label: str
    config: str               # NAME[:choice=value,...]
    scene: str                # "direct" or "ibl"
    params: tuple = ()        # ((name, value), ...) overrides
    family: str = ""
    baseline: bool = False    # the bp-lambert case of its scene
    geometry: bool = False    # the no-shading case of its scene


class QueryTimer:
    """`Renderer.timer`: a GL_TIME_ELAPSED query around the surface pass; `last_ms` after each frame."""

    def __init__(self, ctx):
        self.query = ctx.query(time=True)
        self.last_ms = float("nan")
        self._armed = False

    @contextlib.contextmanager
    def section(self, name: str):
        if name != "surface":
            yield
            return
        with self.query:
            yield
        self._armed = True

    def read(self) -> float:
        if self._armed:
            self.last_ms = self.query.elapsed / 1e6
            self._armed = False
        return self.last_ms


def _quartiles(values):
    v = np.asarray(values, dtype=np.float64)
    return float(np.median(v)), float(np.percentile(v, 25)), float(np.percentile(v, 75))


def measure(cases: list[Case], size: tuple[int, int], rounds: int, env: str, renderers: Renderers | None = None,
            warmup: int = 2, seed: int = 0, progress=None) -> dict:
    """Time every case (module docstring). Returns {"settings", "renderer", "software", "gl_query_note",
    "cases": [{...per case...}]}."""
    renderers = renderers or Renderers()
    ctx = renderers.ctx
    scenes = {}
    for case in cases:
        kind = SCENE_KINDS[case.scene]
        scenes[case.key] = make_scene(case.config, env if kind["env"] else None, kind["lights"], dict(case.params))
    timers = {}

    def draw(case: Case) -> tuple[float, float]:
        r = renderers.get(env if SCENE_KINDS[case.scene]["env"] else None)
        timer = timers.get(id(r))
        if timer is None:
            timer = timers[id(r)] = QueryTimer(ctx)
        r.timer = timer
        try:
            r.render_hdr(scenes[case.key], size, measure=True)
        finally:
            r.timer = None
        return r.last_times.ms["surface"], timer.read()

    for _ in range(warmup):
        for case in cases:
            draw(case)
    wall = {c.key: [] for c in cases}
    query = {c.key: [] for c in cases}
    rng = random.Random(seed)
    order = list(cases)
    for _ in range(rounds):
        rng.shuffle(order)
        for case in order:
            w, q = draw(case)
            wall[case.key].append(w)
            query[case.key].append(q)
        if progress is not None:
            progress()
    base = {c.scene: c.key for c in cases if c.baseline}
    geo = {c.scene: c.key for c in cases if c.geometry}
    out = []
    for case in cases:
        med, q1, q3 = _quartiles(wall[case.key])
        row = {"key": case.key, "label": case.label, "config": case.config, "scene": case.scene,
               "family": case.family, "params": dict(case.params), "frames": len(wall[case.key]),
               "wall_ms_median": med, "wall_ms_q1": q1, "wall_ms_q3": q3,
               "wall_ms_min": float(np.min(wall[case.key])),
               "gl_query_ms_median": float(np.median(query[case.key])),
               "wall_ms": [float(x) for x in wall[case.key]]}
        b = base.get(case.scene)
        if b is not None:
            ratios = np.asarray(wall[case.key]) / np.asarray(wall[b])
            row["ratio"], row["ratio_q1"], row["ratio_q3"] = _quartiles(ratios)
            g = geo.get(case.scene)
            if g is not None and not case.geometry:
                num = np.asarray(wall[case.key]) - np.asarray(wall[g])
                den = np.asarray(wall[b]) - np.asarray(wall[g])
                row["net_ratio"] = float(np.median(num / np.where(np.abs(den) > 1e-9, den, np.nan)))
        out.append(row)
    software = is_software(ctx)
    base_row = next((r for r in out if r["key"] == base.get("direct", base.get("ibl"))), None)
    fractions = [r["gl_query_ms_median"] / r["wall_ms_median"] for r in out if r["wall_ms_median"] > 0]
    spread = (f"across the {len(out)} cases the query reads {min(fractions):.4f} to {max(fractions):.2f} of the "
              "fenced wall clock") if fractions else ""
    if software:
        note = ("The renderer is software (" + renderer_string(ctx) + "): a GL_TIME_ELAPSED query times only the "
                "work flushed between its begin and end, and llvmpipe rasterises at flush, so the query misses "
                "whatever is flushed after it ends: " + spread)
        if base_row is not None:
            note += (f" (bp-lambert: {base_row['gl_query_ms_median']:.3f} ms by the query against "
                     f"{base_row['wall_ms_median']:.2f} ms of fenced wall clock)")
        note += (". The query cannot be trusted here: its column is shown for reference only, and every figure "
                 "uses the finish-fenced wall clock.")
    else:
        note = ("Hardware renderer (" + renderer_string(ctx) + "): GL timer queries are shown beside the "
                "finish-fenced wall clock (" + spread + "); the figures use the wall clock on every renderer, "
                "for one method.")
    return {
        "settings": {"size": list(size), "rounds": rounds, "warmup_frames": warmup, "environment": env,
                     "mesh": renderers.mesh_name, "light": "one directional light (0.55, 0.75, 0.35)",
                     "order": f"shuffled per round, seed {seed}",
                     "method": "glFinish-fenced wall clock of the surface pass (Renderer.render_hdr measure=True)",
                     "statistic": "median over frames; ratio = median over rounds of time / baseline time"},
        "renderer": renderer_string(ctx),
        "software": software,
        "gl_query_note": note,
        "gl_query_fraction_range": [min(fractions), max(fractions)] if fractions else None,
        "cases": out,
    }


def pair_ratio(timing: dict, numerator: str, denominator: str) -> dict:
    """Median and quartiles over rounds of time(numerator) / time(denominator), frames of the same round paired."""
    rows = {r["key"]: r for r in timing["cases"]}
    a = np.asarray(rows[numerator]["wall_ms"])
    b = np.asarray(rows[denominator]["wall_ms"])
    med, q1, q3 = _quartiles(a / b)
    return {"ratio": med, "ratio_q1": q1, "ratio_q3": q3, "numerator": numerator, "denominator": denominator}


def load_average() -> list[float] | None:
    """The 1, 5 and 15 minute load averages of the machine (None where the platform has none)."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return None


def load_text(result: dict) -> str:
    """'load average (1 minute) 1.20 at the start, 3.40 after the timing, 5.60 at the end' (of a report)."""
    load = result["machine"].get("load_average") or {}
    parts = [f"{v[0]:.2f} {where.replace('_', ' ')}" for where, v in
             (("at the start", load.get("start")), ("after the timing", load.get("after_timing")),
              ("at the end", load.get("end"))) if v]
    return ("load average (1 minute) " + ", ".join(parts)) if parts else "load average not available"
