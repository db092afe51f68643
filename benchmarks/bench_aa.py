"""Anti-aliasing figures, measured in one run on this machine (docs/antialiasing.md):

1. error of the shader ball under the bundled environment at 1280x720 against a 64-sample supersampled image of
   the same view, at 1, 4 and 16 jittered samples per pixel: RMSE of the display-referred sRGB values in [0, 1]
   over all pixels and the three channels. Two references: the first 64 samples of the R2 sequence itself
   (what the viewer converges to with a count of 64), and an independent 8x8 grid of sub-pixel cells' centres
   (both are box filters one pixel wide); also their RMSE to each other (the references' own disagreement);
2. the warm frame cost of a new view (finish-fenced wall clock, median, the G-buffer redrawn as `lookdev render`
   draws it) of 1 and of 16 samples, alternated, and their ratio; the passes of one 16-sample frame;
3. FXAA 3.11 on the one-sample frame: its RMSE to the 8x8 grid reference over the edge pixels (those where the
   one-sample image differs from the reference by more than 2/255 in some channel) and over all pixels, against
   the one-sample frame's; and its cost: the warm one-sample frame with and without it (median, alternated; the
   viewer's still camera: the G-buffer reused), the increase as a fraction of the frame;
4. `lookdev render --samples N` from process start to a written PNG for N = 1 and 16 (fresh processes,
   median): the set-up (process, loading, compiling) is the 1-sample run less its frame; the claim is
   T(16) <= 16 x frame(1) + set-up.

5. with --viewer (needs a display: xvfb-run): the viewer (interface shown, 1280x720 view) converging to its 16
   still samples, the frames it took, and then its idle CPU (process CPU time over wall time, every thread) over
   a few seconds of its event loop (bench_viewer.idle_cpu).

Run: .venv/bin/python benchmarks/bench_aa.py [--repeat N] [--size WxH] [--json out.json] [--viewer]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def rmse(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a - b) ** 2)))


def setup(size):
    from lookdev.render.context import headless_context, renderer_string
    from lookdev.render.headless import load_scene_assets
    from lookdev.render.renderer import Renderer
    from lookdev.scene.scene import Scene

    ctx = headless_context()
    scene = Scene(width=size[0], height=size[1])
    renderer = Renderer(ctx)
    load_scene_assets(renderer, scene)
    return ctx, scene, renderer, renderer_string(ctx)


def displayed(renderer, scene, size, **kw) -> np.ndarray:
    from lookdev.shading.tonemap import display

    renderer.render_samples(scene, size, **kw)
    return display(renderer.read_hdr(size), scene.params["exposure"], scene.tonemap)


def bench_error(ctx, scene, renderer, size) -> dict:
    from lookdev.scene.supersample import grid_offsets

    refs = {"r2_64": displayed(renderer, scene, size, samples=64),
            "grid_8x8": displayed(renderer, scene, size, samples=64, offsets=grid_offsets(8))}
    out = {"references_rmse_to_each_other": rmse(refs["r2_64"], refs["grid_8x8"])}
    for n in (1, 4, 16):
        image = displayed(renderer, scene, size, samples=n)
        out[f"samples_{n}"] = {name: rmse(image, ref) for name, ref in refs.items()}
    for name in refs:
        out[f"ratio_16_to_1_{name}"] = out["samples_16"][name] / out["samples_1"][name]
    return out


def geometric_edges(renderer, size, crease_deg: float = 30.0) -> np.ndarray:
    """The pixels on a geometric edge of the last one-sample frame (what FXAA is for), from its G-buffer: where
    the 3x3 neighbourhood holds both covered and uncovered pixels (a silhouette) or two normals more than
    `crease_deg` apart (the shader ball's ring edges, occlusions within the mesh); (h, w) bool, top row first."""
    w, h = size
    _, _, fbo = renderer.gbuffer(size)
    g = np.frombuffer(fbo.read(components=4, attachment=0, dtype="f4"), np.float32).reshape(h, w, 4)[::-1]
    covered, normal = g[..., 3] > 0.5, g[..., :3].astype(np.float64)
    cos_min = np.cos(np.radians(crease_deg))
    out = np.zeros((h, w), bool)
    pad_c = np.pad(covered, 1, mode="edge")
    pad_n = np.pad(normal, ((1, 1), (1, 1), (0, 0)), mode="edge")
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            c = pad_c[1 + dy: 1 + dy + h, 1 + dx: 1 + dx + w]
            n = pad_n[1 + dy: 1 + dy + h, 1 + dx: 1 + dx + w]
            out |= c != covered
            out |= covered & c & (np.sum(n * normal, axis=-1) < cos_min)
    return out


def bench_fxaa(ctx, scene, renderer, size, repeat: int) -> dict:
    from dataclasses import replace

    from lookdev.render.offscreen import Offscreen
    from lookdev.scene.supersample import grid_offsets

    target = Offscreen(ctx, size)
    images, times = {}, {}
    try:
        renderer.draw(scene, target.fbo, size, samples=64)   # warm
        frames = {mode: replace(scene, aa_motion=mode) for mode in ("none", "fxaa")}
        ts = {mode: [] for mode in frames}

        def frame(mode):
            renderer.draw(frames[mode], target.fbo, size, samples=1)
            ctx.finish()
        for mode in frames:
            frame(mode)
            images[mode] = target.read_rgb().astype(np.float64) / 255.0
        geometric = geometric_edges(renderer, size)      # the one-sample frame's G-buffer (pixel centres)
        for _ in range(repeat):                       # alternated: a change of load falls on both
            for mode in frames:
                t0 = time.perf_counter()
                frame(mode)
                ts[mode].append((time.perf_counter() - t0) * 1e3)
        times = {mode: statistics.median(t) for mode, t in ts.items()}
        passes = _display_and_fxaa_ms(ctx, renderer, scene, target, size, repeat)
        renderer.render_samples(scene, size, samples=64, offsets=grid_offsets(8))
        renderer.show(renderer.hdr_target(size)[0], scene, target.fbo, size, samples=64)
        reference = target.read_rgb().astype(np.float64) / 255.0
    finally:
        target.release()
    edge = np.abs(images["none"] - reference).max(axis=2) > 2.0 / 255.0
    out = {"edge_pixels": int(edge.sum()), "geometric_edge_pixels": int(geometric.sum())}
    for mode, image in images.items():
        out[f"{mode}_edge_rmse"] = rmse(image[edge], reference[edge])
        out[f"{mode}_geometric_edge_rmse"] = rmse(image[geometric], reference[geometric])
        out[f"{mode}_all_rmse"] = rmse(image, reference)
    out["edge_error_ratio"] = out["fxaa_edge_rmse"] / out["none_edge_rmse"]
    out["geometric_edge_error_ratio"] = out["fxaa_geometric_edge_rmse"] / out["none_geometric_edge_rmse"]
    out["frame_none_ms"], out["frame_fxaa_ms"] = times["none"], times["fxaa"]
    out["cost_fraction"] = (times["fxaa"] - times["none"]) / times["none"]
    out.update(passes)
    return out


def _display_and_fxaa_ms(ctx, renderer, scene, target, size, repeat: int) -> dict:
    """The display pass alone and FXAA alone (its edge pass, the depth-tested FXAA pass and the copy out) on the
    last frame's HDR image: medians of `repeat`, alternated."""
    hdr = renderer.hdr_target(size)[0]
    exposure = scene.params["exposure"]
    renderer.display(hdr, target.fbo, size, exposure, scene.tonemap, fxaa=True)     # the encoded image
    ldr_tex, ldr_fbo = renderer._ldr_target(size)
    runs = {"display_ms": lambda: renderer.display(hdr, target.fbo, size, exposure, scene.tonemap),
            "fxaa_alone_ms": lambda: renderer.fxaa(ldr_tex, ldr_fbo, target.fbo, size)}
    ts = {name: [] for name in runs}
    for _ in range(repeat):
        for name, run in runs.items():
            ctx.finish()
            t0 = time.perf_counter()
            run()
            ctx.finish()
            ts[name].append((time.perf_counter() - t0) * 1e3)
    return {name: statistics.median(t) for name, t in ts.items()}


def bench_cost(ctx, scene, renderer, size, repeat: int) -> dict:
    """Warm frames of a new view (the G-buffer redrawn, as `lookdev render` draws it once): 1 and 16 samples
    alternated, so a change in the machine's load falls on both; then one fenced 16-sample frame per pass."""
    from lookdev.render.offscreen import Offscreen

    target = Offscreen(ctx, size)
    times = {1: [], 16: []}
    try:
        def frame(n):
            renderer._gbuffer_key = None              # a new view: the geometry pass runs
            renderer.draw(scene, target.fbo, size, samples=n)
            ctx.finish()
        frame(1), frame(16)                           # programs compiled, targets made
        for _ in range(repeat):
            for n in (1, 16):
                t0 = time.perf_counter()
                frame(n)
                times[n].append((time.perf_counter() - t0) * 1e3)
        renderer._gbuffer_key = None
        renderer.draw(scene, target.fbo, size, samples=16, measure=True)
        passes = dict(renderer.last_times.ms)
    finally:
        target.release()
    out = {f"frame_{n}_ms": statistics.median(t) for n, t in times.items()}
    out["ratio_16_to_1"] = out["frame_16_ms"] / out["frame_1_ms"]
    out["passes_16_ms"] = passes
    return out


def bench_process(repeat: int, size: str, frame_1_ms: float) -> dict:
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for n in (1, 16):
            times = []
            for _ in range(repeat):
                t0 = time.perf_counter()
                subprocess.run([sys.executable, "-m", "lookdev", "render", "--samples", str(n), "--size", size,
                                "--out", str(Path(tmp) / f"s{n}.png")], check=True, capture_output=True,
                               cwd=ROOT, env={"PYTHONPATH": str(ROOT), **_env()})
                times.append((time.perf_counter() - t0) * 1e3)
            out[f"render_{n}_ms"] = statistics.median(times)
    out["setup_ms"] = out["render_1_ms"] - frame_1_ms
    out["bound_16_ms"] = 16 * frame_1_ms + out["setup_ms"]
    out["within_bound"] = out["render_16_ms"] <= out["bound_16_ms"]
    return out


def bench_viewer_idle(size, seconds: float = 4.0) -> dict:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_viewer import idle_cpu

    from lookdev.scene.scene import Scene
    from lookdev.viewer.app import ViewerApp

    with ViewerApp(Scene(width=size[0], height=size[1]), size=size, vsync=False, strict=True) as app:
        t0, frames = time.perf_counter(), 0
        app.frame()
        while app.last_frame_drew or frames < 3:
            app.frame()
            frames += 1
        out = {"still_samples": app.state.still_samples, "frames_to_converge": frames,
               "seconds_to_converge": round(time.perf_counter() - t0, 2),
               "samples_shown": app.compositor.shown.get(0)}
        out["idle"] = idle_cpu(app, seconds)
    return out


def _env() -> dict:
    import os

    return {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--size", default="1280x720")
    parser.add_argument("--json", help="also write the figures to this file")
    parser.add_argument("--viewer", action="store_true", help="also the viewer's convergence and idle CPU")
    parser.add_argument("--only-viewer", action="store_true", help="the viewer's figures alone")
    parser.add_argument("--only-fxaa", action="store_true", help="FXAA's figures alone (item 3)")
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    ctx, scene, renderer, name = setup(size)
    result = {"renderer": name, "size": list(size), "scene": "shaderball under studio, bp-lambert, aces",
              "filter": "box, one pixel wide (R2 jitter)"}
    if args.only_fxaa:
        result["fxaa"] = bench_fxaa(ctx, scene, renderer, size, args.repeat)
    elif not args.only_viewer:
        result["error"] = bench_error(ctx, scene, renderer, size)
        result["cost"] = bench_cost(ctx, scene, renderer, size, args.repeat)
        result["fxaa"] = bench_fxaa(ctx, scene, renderer, size, args.repeat)
        result["process"] = bench_process(max(1, args.repeat // 2), args.size, result["cost"]["frame_1_ms"])
    if args.viewer or args.only_viewer:
        result["viewer"] = bench_viewer_idle(size)
    text = json.dumps(result, indent=2)
    print(text)
    if args.json:
        Path(args.json).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
