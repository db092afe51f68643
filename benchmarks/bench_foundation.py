"""Foundation figures, measured in one run on this machine:

1. SH projection time of a 1024x512 environment (median of repeated runs, after one warm-up);
2. headless frame time of the shader ball at 1280x720 with IBL (finish-fenced wall clock, median);
3. time from process start to a written PNG (`lookdev render`, a fresh process each time, median);
4. a ~890k-triangle mesh (the shader ball subdivided twice) loaded and rendered, process start to PNG.

Run: .venv/bin/python benchmarks/bench_foundation.py [--repeat N]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def median_ms(fn, repeat: int) -> float:
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def bench_sh(repeat: int) -> dict:
    from lookdev import HDRI_DIR
    from lookdev.environment import sh
    from lookdev.environment.image import load_environment

    env = load_environment(HDRI_DIR / "studio.exr")
    read = median_ms(lambda: load_environment(HDRI_DIR / "studio.exr"), repeat)
    out = {"size": list(env.radiance.shape[:2][::-1]), "read_ms": read}
    for bands in (3, 5):
        out[f"project_{bands}_bands_ms"] = median_ms(lambda: sh.project(env.radiance, bands), repeat)
    return out


def bench_frame(repeat: int, config: str) -> dict:
    from lookdev.render.context import headless_context, renderer_string
    from lookdev.render.headless import load_scene_assets
    from lookdev.render.renderer import Renderer
    from lookdev.scene.scene import Scene

    ctx = headless_context()
    scene = Scene(config=config)
    renderer = Renderer(ctx)
    load_scene_assets(renderer, scene)
    size = (1280, 720)
    tex = ctx.texture(size, 4)
    fbo = ctx.framebuffer(color_attachments=[tex])
    renderer.draw(scene, fbo, size)
    ctx.finish()

    def frames(step_yaw: float) -> list[float]:
        out = []
        for _ in range(repeat):
            scene.camera.yaw += step_yaw
            t0 = time.perf_counter()
            renderer.draw(scene, fbo, size)
            ctx.finish()
            out.append((time.perf_counter() - t0) * 1e3)
        return out

    static = frames(0.0)      # nothing moved: the G-buffer is reused (a slider drag)
    orbit = frames(0.5)       # the camera orbits: every pass runs (a turntable)
    renderer.draw(scene, fbo, size, measure=True)
    return {"config": config, "renderer": renderer_string(ctx),
            "frame_ms_median_static": statistics.median(static), "frame_ms_median_orbit": statistics.median(orbit),
            "frame_ms_min_orbit": min(orbit), "passes_ms": renderer.last_times.ms,
            "method": "wall clock around one whole frame + glFinish; passes_ms fences every pass (on llvmpipe each "
                      "fence adds a fixed flush cost, so the passes sum to more than a frame)",
            "load_average": os.getloadavg()}


def bench_process(repeat: int, extra: list[str]) -> float:
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeat):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "lookdev", "render", "--out", f"{tmp}/o.png", *extra],
                           check=True, capture_output=True, cwd=ROOT)
            times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def big_mesh(path: Path) -> int:
    import trimesh

    from lookdev import ASSET_DIR

    mesh = trimesh.load(ASSET_DIR / "meshes" / "shaderball.ply", process=False)
    mesh = mesh.subdivide().subdivide()
    mesh.export(path)
    return len(mesh.faces)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=10)
    args = parser.parse_args()
    result = {"sh": bench_sh(args.repeat)}
    result["frame"] = [bench_frame(args.repeat, c) for c in ("bp-lambert", "layered-bp-oren-nayar")]
    result["process_to_png_ms"] = bench_process(max(3, args.repeat // 3), [])
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "big.ply"
        result["big_mesh_triangles"] = big_mesh(path)
        result["big_mesh_process_to_png_ms"] = bench_process(3, ["--mesh", str(path)])
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
