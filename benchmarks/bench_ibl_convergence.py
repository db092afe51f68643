"""Importance-sampled specular IBL against the brute force as its sample count grows (consistency), with and
without env_lights, on the generated environments (lookdev/environment/generate.py): the numpy twin of specular_ibl_importance
(tests/shading/test_specular_ibl.py holds it to the GLSL) at 16 / 64 / 256 / 1024 samples on the chain the GPU prefilters,
relative RMS over shading points with N.E > 0.1, f0 0.04.

Run: .venv/bin/python benchmarks/bench_ibl_convergence.py [--size 128] [--points 60] [--seeds 1] [--out FILE]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path


ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "reference"))

from lookdev.environment import lights as env_lights, generate as envgen  # noqa: E402
from lookdev.render.context import headless_context, renderer_string  # noqa: E402
from test_ibl_generated import chain_of, importance, lights_part, points, reference, rel  # noqa: E402

COUNTS = (16, 64, 256, 1024)
LOBES = (("blinn_phong", 16.0), ("blinn_phong", 64.0), ("blinn_phong", 512.0), ("ggx", 0.3), ("ggx", 0.5))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=128, help="width of the generated environments")
    ap.add_argument("--points", type=int, default=60)
    ap.add_argument("--seeds", type=int, default=1, help="environments per kind")
    ap.add_argument("--out", type=Path, help="also write the table (markdown) to this file")
    args = ap.parse_args()
    ctx = headless_context()
    N, E = points(args.points)
    t0 = time.perf_counter()
    rows = []
    for kind in envgen.KINDS:
        for seed in range(args.seeds):
            rad = envgen.generate(kind, seed, (args.size, args.size // 2))
            chain, p0 = chain_of(ctx, rad)
            lights = env_lights.split(rad)
            rest, _ = chain_of(ctx, lights.remainder)
            for lobe, value in LOBES:
                want = reference(rad, N, E, lobe, value, 0.04)
                lit = lights_part(lights, N, E, lobe, value, 0.04)
                off = [rel(importance(chain, p0, N, E, lobe, value, 0.04, n), want) for n in COUNTS]
                on = [rel(importance(rest, p0, N, E, lobe, value, 0.04, n) + lit, want) for n in COUNTS]
                name = f"s = {value:g}" if lobe == "blinn_phong" else f"GGX r = {value:g}"
                rows.append(f"| {envgen.name(kind, seed)} | {lights.count} | {name} | "
                            + " / ".join(f"{100 * e:.2f}" for e in off) + " | "
                            + " / ".join(f"{100 * e:.2f}" for e in on) + " |")
                print(rows[-1], flush=True)
    head = (f"`.venv/bin/python benchmarks/bench_ibl_convergence.py --size {args.size} --points {args.points} "
            f"--seeds {args.seeds}`: {renderer_string(ctx)} (the chain); {len(N)} points; "
            f"{time.perf_counter() - t0:.0f} s at load {os.getloadavg()[0]:.1f}. Relative RMS in % at "
            f"{' / '.join(str(n) for n in COUNTS)} samples.")
    table = "\n".join([head, "", "| environment | lights | lobe | importance | importance + env_lights |",
                       "|---|---|---|---|---|"] + rows)
    print(table)
    if args.out is not None:
        tmp = args.out.with_suffix(".tmp")
        tmp.write_text("# Importance sampling as its sample count grows\n\n(Written by the command below; "
                       "docs/ibl_tiers.md says what it shows.)\n\n" + table + "\n")
        tmp.replace(args.out)


if __name__ == "__main__":
    main()
