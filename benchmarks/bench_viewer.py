"""Viewer figures, measured in one run in a real window (under Xvfb where there is no display):

1. frame time of the shader ball at 1280x720 with one lane, and with two lanes (grid: two 640x720 cells;
   wipe: two full-size lanes, each drawn on its side of the line), every lane redrawn every frame;
2. the same frame without the interface, and an idle frame (nothing changed: nothing redrawn);
3. the time from a slider change to the end of the next presented frame (swap + glFinish), checking that this
   frame shows the new value, at full resolution and at the "while dragging" resolutions (1/2, 1/4);
4. the per-pass breakdown of a one-lane frame;
5. interaction that adapts (the default: the governor picks the render scale from the measured cost): frames
   per second while orbiting (a camera change every frame, as a drag makes) with one and two lanes and in
   turntable, as frames / wall time over N frames with a glFinish at both ends; the scales chosen; the time
   from the end of an interaction to the end of the first full-resolution frame (glFinish); the CPU used by
   the process (all threads: process_time / wall time) while it idles in its event loop for a few seconds;
6. a real-time lane beside a reference lane (its Monte Carlo ground truth, lookdev/viewer/reference_lane.py):
   frames per second while orbiting (the reference restarts every frame), then, left alone, the samples per
   second it accumulates (point samples and samples per pixel), the frame rate while it does, and the time
   to its noise target.

Method, for every figure: finish-fenced wall clock. glFinish, perf_counter, the frame (events, interface,
lane draws, blits, imgui, swap), glFinish, perf_counter; median over N frames after warm-up frames. GL timer
queries are printed next to the fenced figures only where the renderer makes them trustworthy (not llvmpipe).

Run: xvfb-run -a -s "-screen 0 1920x1080x24" .venv/bin/python benchmarks/bench_viewer.py [--frames N]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
SIZE = (1280, 720)


def shader_ball() -> Path:
    from lookdev import ASSET_DIR

    for path in (ASSET_DIR / "meshes" / "shaderball.ply", ROOT.parent / "shared" / "data" / "meshes" / "shaderball.ply"):
        if path.exists():
            return path
    raise SystemExit("no shaderball.ply (bundled in assets/meshes or in ../shared/data/meshes)")


class _Done(Exception):
    pass


def fenced_frames(app, n: int, warm: int = 2) -> list[float]:
    ctx = app.ctx
    for _ in range(warm):
        app.frame()
    out = []
    for _ in range(n):
        ctx.finish()
        t0 = time.perf_counter()
        app.frame()
        ctx.finish()
        out.append((time.perf_counter() - t0) * 1e3)
    return out


def summary(ms: list[float]) -> dict:
    return {"median_ms": round(statistics.median(ms), 2), "min_ms": round(min(ms), 2),
            "max_ms": round(max(ms), 2), "fps_at_median": round(1000.0 / statistics.median(ms), 1), "n": len(ms)}


def slider_latency(app, n: int, scale: float | None = None) -> dict:
    """Change base_color through the controller (what the colour picker calls), then time the next frame."""
    import numpy as np

    ctx = app.ctx
    app.always_redraw = False
    if scale is not None:
        app.state.interactive_scale = scale
        app.force_interactive = True
    for _ in range(3):
        app.frame()
    times, shown = [], 0
    lane = app.compositor.lanes.targets
    for k in range(n):
        before = lane[0].read_rgb()
        a, b = (0.8, 0.2, 0.1), (0.1, 0.4, 0.8)
        value = b if app.state.lanes[0].params["base_color"] == a else a   # always a change
        ctx.finish()
        t0 = time.perf_counter()
        app.actions.set_param(0, "base_color", value)
        app.frame()                      # interface, draw, present, swap
        ctx.finish()
        times.append((time.perf_counter() - t0) * 1e3)
        after = lane[0].read_rgb()
        shown += int(app.last_frame_drew == [0] and not np.array_equal(before, after))
    app.force_interactive = False
    return {**summary(times), "frames_until_shown": 1, "shown_in_that_frame": f"{shown}/{n}",
            "render_scale": scale or 1.0}


def interaction(app, n: int, move) -> dict:
    """n frames of an interaction (`move` called before each), then the refinement to full resolution."""
    ctx = app.ctx
    app.always_redraw = False
    app.force_interactive = True
    for _ in range(5):                   # the governor learns the cost (and the lane targets settle)
        move()
        app.frame()
    scales = []
    ctx.finish()
    t0 = time.perf_counter()
    for _ in range(n):
        move()
        app.frame()
        scales.append(app.last_scale)
    ctx.finish()
    wall = time.perf_counter() - t0
    app.force_interactive = False
    app.state.turntable = False
    t_end = time.perf_counter()          # the interaction ends here
    frames = 0
    while True:
        app.frame()
        frames += 1
        if app.last_scale == 1.0 and app.last_frame_drew:
            break
    ctx.finish()
    refine_ms = (time.perf_counter() - t_end) * 1e3
    return {"fps": round(n / wall, 1), "frames": n, "mean_frame_ms": round(wall / n * 1e3, 2),
            "render_scale": {"min": min(scales), "max": max(scales), "last": scales[-1]},
            "to_full_resolution_ms": round(refine_ms, 1), "frames_to_full_resolution": frames}


def idle_cpu(app, seconds: float) -> dict:
    """The event loop left alone: CPU time of the process (every thread) over wall time, and frames drawn."""
    app.force_interactive = app.always_redraw = False
    app.run(max_seconds=1.0)             # settle
    c0, t0, s0 = time.process_time(), time.perf_counter(), app.sleeps
    drawn = app.run(max_seconds=seconds)
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    return {"cpu_percent_of_one_core": round(100.0 * cpu / wall, 2), "seconds": round(wall, 2),
            "frames_drawn": drawn, "sleeps_on_events": app.sleeps - s0}


def reference_lane(app, n: int, seconds: float) -> dict:
    """Figure 6: lane 0 real time, lane 1 its reference (`--only-reference` runs this with figure 5's first)."""
    from lookdev.viewer.reference_lane import PER_BATCH

    act = app.actions
    act.add_lane()
    act.set_choice(1, "mode", "reference")
    out = {"orbit": interaction(app, 3 * n, lambda: act.orbit(2.0, 0.0))}
    refs = app.compositor.references
    app.force_interactive = app.always_redraw = False
    app.frame()                                    # the restart at full resolution
    ref = refs[1]
    points = len(ref.estimate.count) if ref.estimate is not None else 0
    ctx = app.ctx
    ctx.finish()
    t0, c0, frames = time.perf_counter(), time.process_time(), 0
    start = int(ref.estimate.count.sum()) if ref.estimate is not None else 0
    times = []
    while time.perf_counter() - t0 < seconds and not ref.converged:
        t = time.perf_counter()
        app.frame()
        ctx.finish()
        times.append((time.perf_counter() - t) * 1e3)
        frames += 1
    wall = time.perf_counter() - t0
    done = int(ref.estimate.count.sum()) - start
    out["idle_accumulating"] = {
        "seconds": round(wall, 2), "frames": frames, "fps": round(frames / wall, 1),
        "frame_ms": summary(times) if times else None, "mesh_pixels": points,
        "samples_per_second": round(done * PER_BATCH / wall),
        "spp_per_second": round(done * PER_BATCH / wall / max(points, 1), 1),
        "samples_per_pixel_reached": ref.samples, "noise_reached": ref.noise,
        "noise_target": app.state.reference_noise, "converged": ref.converged,
        "cpu_percent_of_one_core": round(100.0 * (time.process_time() - c0) / wall, 1),
        "reference_budget_ms": round(app.reference_budget_ms(), 1)}
    act.remove_lane(1)
    return out


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=15)
    parser.add_argument("--config", default="bp-lambert")
    parser.add_argument("--only-interaction", action="store_true", help="skip figures 1-4")
    parser.add_argument("--only-reference", action="store_true",
                        help="figure 6 with the one-lane orbit of figure 5 as its baseline (same run)")
    parser.add_argument("--reference-seconds", type=float, default=20.0,
                        help="figure 6: how long the reference lane accumulates when left alone")
    args = parser.parse_args()
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        if shutil.which("xvfb-run"):
            os.execvp("xvfb-run", ["xvfb-run", "-a", "-s", "-screen 0 1920x1080x24", sys.executable, *sys.argv])
        raise SystemExit("no display and no xvfb-run")

    from lookdev.scene.scene import Scene
    from lookdev.viewer.app import ViewerApp

    scene = Scene(mesh=str(shader_ball()), environment="studio", config=args.config, width=SIZE[0],
                  height=SIZE[1])
    app = ViewerApp(scene, size=SIZE, vsync=False, fence_every=0, strict=True)
    n = args.frames
    out = {"renderer": app.renderer_name, "software_renderer": app.software,
           "cpu_cores": os.cpu_count(), "LP_NUM_THREADS": os.environ.get("LP_NUM_THREADS", "(default: all cores)"),
           "load_average_at_start": [round(v, 2) for v in os.getloadavg()],
           "mesh": shader_ball().name, "environment": "studio", "config": args.config,
           "window": f"{SIZE[0]}x{SIZE[1]}",
           "method": "finish-fenced wall clock around whole frames (glFinish; perf_counter; frame incl. swap; "
                     f"glFinish; perf_counter), median of {n} frames after warm-up"}
    out["view"] = "x".join(map(str, app.view_size()))
    try:
        while app._warm_queue or app.frames < 3:       # compile the value variants first: no compile inside
            app.frame()
        orbit = lambda: app.actions.orbit(2.0, 0.0)   # noqa: E731
        out["adaptive_method"] = ("frames / wall time over N frames (glFinish at both ends), render scale chosen "
                                  "by the governor from the measured frame cost, budget "
                                  f"{app.governor.budget_ms:.1f} ms")
        out["orbit_one_lane"] = interaction(app, 3 * n, orbit)
        if args.only_reference:
            out["reference_lane"] = reference_lane(app, n, args.reference_seconds)
            out["load_average_at_end"] = [round(v, 2) for v in os.getloadavg()]
            raise _Done
        app.state.turntable = True
        out["turntable_one_lane"] = interaction(app, 3 * n, lambda: app.state.__setattr__("turntable", True))
        out["idle_one_lane"] = idle_cpu(app, 4.0)
        app.actions.add_lane("bp-oren-nayar")
        while app._warm_queue:
            app.frame()
        out["orbit_two_lanes"] = interaction(app, 3 * n, orbit)
        app.actions.remove_lane(1)
        out["reference_lane"] = reference_lane(app, n, args.reference_seconds)
        out["load_average_after_interaction"] = [round(v, 2) for v in os.getloadavg()]
        if args.only_interaction:
            raise _Done
        app.always_redraw = True
        out["one_lane"] = summary(fenced_frames(app, n))
        ui = app.ui
        app.ui = None
        out["one_lane_no_interface"] = summary(fenced_frames(app, n))
        app.ui = ui
        app.actions.add_lane(args.config)
        app.actions.set_choice(1, "config", "bp-oren-nayar")
        while app._warm_queue:
            app.frame()
        out["two_lanes_grid"] = summary(fenced_frames(app, n))
        app.actions.set_layout("wipe")
        out["two_lanes_wipe"] = summary(fenced_frames(app, n))
        app.always_redraw = False
        out["idle_frame_two_lanes"] = summary(fenced_frames(app, n))
        app.actions.remove_lane(1)
        app.actions.set_layout("grid")
        out["slider_to_screen"] = slider_latency(app, n)
        out["slider_to_screen_while_dragging_half"] = slider_latency(app, n, scale=0.5)
        out["slider_to_screen_while_dragging_quarter"] = slider_latency(app, n, scale=0.25)
        # per-pass breakdown of one-lane frames, fenced per pass (these fences add their own cost)
        app.always_redraw = True
        app.timers.fence_every = 1
        fenced_frames(app, n, warm=0)
        report = app.timers.report()
        out["one_lane_passes_fenced_ms"] = {
            k: round(v["fenced"]["mean"], 2) for k, v in report["sections_ms"].items()
            if v["fenced"] and (k.startswith("frame/lane0") or k in ("frame", "frame/present", "frame/interface"))}
        if app.timers.query_trusted:
            out["one_lane_passes_gpu_query_ms"] = {
                k: round(v["gpu-query"]["mean"], 3) for k, v in report["sections_ms"].items() if v["gpu-query"]}
        else:
            out["gpu_timer_queries"] = report["warning"]
        out["load_average_at_end"] = [round(v, 2) for v in os.getloadavg()]
    except _Done:
        pass
    finally:
        app.close()
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
