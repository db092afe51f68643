"""Peak memory of the jobs with a memory budget (lookdev/io/memory_budget.py), each in its own process: its peak
resident set size (the child's own rusage, os.wait4) against the budget of issue 19, and its wall time.

  reference   `lookdev render --reference --spp 128` at 1920x1080 (the default scene)       budget 2 GB
  map         `lookdev render --map base_color=MAP` at 320x180, MAP a 16384x16384 PNG        budget 2 GB
  compare     `lookdev compare A B` of two 8192x8192 PNGs                                    budget 2.5 GB
  largest     `lookdev render` at the largest size (4096x4096, lookdev/scene/scene.py MAX_PIXELS)  budget 3 GB

The images are generated band by band into a temporary folder and removed afterwards (smooth gradients: small
files, the decoded size is what counts). The two compared images differ in one blob in the middle, so FLIP runs
on the bands around it and skips the identical ones (lookdev/testing/compare.py): the peak holds the FLIP map, a band's
working set and the reads, as any pair's does, while the run takes minutes instead of FLIP over 67 Mpixels.
Each job runs with the cache of environment-derived data in a folder of its own (cold).
Run: .venv/bin/python benchmarks/bench_memory.py [--jobs reference,map,compare,largest] [--compare-size 8192]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import OpenImageIO as oiio

ROOT = Path(__file__).resolve().parents[1]
GB = 1 << 30


def write_png(path: Path, w: int, h: int, blob: bool = False, band: int = 512) -> None:
    """A smooth RGB gradient (a blob of another colour in the middle where `blob`), written band by band."""
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(w, h, 3, "uint8"))
    x = (np.arange(w) / max(w - 1, 1))[None, :]
    for y0 in range(0, h, band):
        y1 = min(y0 + band, h)
        y = (np.arange(y0, y1) / max(h - 1, 1))[:, None]
        rgb = np.stack(np.broadcast_arrays(x * np.ones_like(y), y * np.ones_like(x), 0.5 + 0.0 * x * y), -1)
        if blob:
            d2 = (x - 0.5) ** 2 + (y - 0.5) ** 2
            rgb = rgb + (np.exp(-d2 / 1e-4)[..., None] * np.array([0.3, -0.3, 0.2]))
        out.write_scanlines(y0, y1, 0, np.ascontiguousarray(np.round(np.clip(rgb, 0, 1) * 255), np.uint8))
    out.close()


def measure(args: list[str], env: dict) -> tuple[int, float, int, str]:
    """(peak RSS bytes, wall seconds, exit code, last stderr line) of `python -m lookdev ARGS`."""
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "lookdev", *args], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    seconds = time.perf_counter() - t0
    lines = [line for line in err.splitlines() if line.strip()]
    return usage.ru_maxrss * 1024, seconds, proc.returncode, lines[-1] if lines else ""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", default="reference,map,compare,largest")
    parser.add_argument("--compare-size", type=int, default=8192)
    parser.add_argument("--map-size", type=int, default=16384)
    args = parser.parse_args()
    jobs = args.jobs.split(",")
    rows = []
    with tempfile.TemporaryDirectory(prefix="lookdev-bench-memory-") as tmp:
        tmp = Path(tmp)
        env = {**os.environ, "XDG_CACHE_HOME": str(tmp / "cache"), "PYTHONPATH": str(ROOT)}
        plans = []
        if "reference" in jobs:
            plans.append(("reference 1920x1080, --spp 128", 2.0,
                          ["render", "--reference", "--spp", "128", "--size", "1920x1080",
                           "--out", str(tmp / "ref.exr")]))
        if "map" in jobs:
            n = args.map_size
            t0 = time.perf_counter()
            write_png(tmp / "map.png", n, n)
            print(f"(wrote a {n}x{n} map, {(tmp / 'map.png').stat().st_size / 1e6:.1f} MB, "
                  f"in {time.perf_counter() - t0:.0f} s)", file=sys.stderr)
            plans.append((f"map {n}x{n} PNG, render 320x180", 2.0,
                          ["render", "--map", f"base_color={tmp / 'map.png'}", "--size", "320x180",
                           "--out", str(tmp / "map_render.png")]))
        if "compare" in jobs:
            n = args.compare_size
            write_png(tmp / "a.png", n, n)
            write_png(tmp / "b.png", n, n, blob=True)
            plans.append((f"compare two {n}x{n} PNGs", 2.5, ["compare", str(tmp / "a.png"), str(tmp / "b.png")]))
        if "largest" in jobs:
            plans.append(("render 4096x4096 (largest)", 3.0,
                          ["render", "--size", "4096x4096", "--out", str(tmp / "largest.png")]))
        for name, budget, command in plans:
            peak, seconds, code, last = measure(command, env)
            ok = code in (0, 1) and peak <= budget * GB
            rows.append((name, peak / GB, budget, seconds, code, "yes" if ok else "NO"))
            print(f"{name}: {peak / GB:.2f} GB in {seconds:.0f} s, exit {code} ({last[:100]})", file=sys.stderr)
    print("| job | peak RSS | budget | within | wall | exit |")
    print("|---|---:|---:|---|---:|---:|")
    for name, peak, budget, seconds, code, ok in rows:
        print(f"| {name} | {peak:.2f} GB | {budget:g} GB | {ok} | {seconds:.0f} s | {code} |")
    return 0 if all(r[5] == "yes" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
