"""Image-based lighting tiers against the brute force that sums every environment texel.

A unit sphere under the default camera, per environment (the bundled hdri/ and, when present, the shared real
environments in ../shared/data/hdri, including the sunny city, interior and sunrise), per tier, per N.E band:
the energy-relative RMS error of lookdev/reference/ibl_measure.py; then, on the first environment, the finish-fenced
wall-clock cost of each tier's surface pass relative to the first tier of its kind (ratios taken in one run).

Run: .venv/bin/python benchmarks/bench_ibl.py [--size 128] [--env NAME_OR_PATH ...] [--kind diffuse|specular]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lookdev import HDRI_DIR  # noqa: E402
from lookdev.environment.image import load_environment  # noqa: E402
from lookdev.render.context import headless_context, renderer_string  # noqa: E402
from lookdev.reference.ibl_measure import (
    NE_BANDS,
    Reference,
    Tier,
    measure,
    render,
    shading_points,
    sphere_renderer,
    sphere_scene,
)

SHARED_HDRI = ROOT.parent / "shared" / "data" / "hdri"

DIFFUSE_TIERS = [
    Tier("sh3", "diffuse", "bp-lambert:sh_bands=3"),
    Tier("sh5", "diffuse", "bp-lambert:sh_bands=5"),
    Tier("irradiance_map", "diffuse", "bp-lambert:diffuse_ibl=irradiance_map"),
]
SPECULAR_TIERS = [
    Tier("split_sum_classic", "specular", "bp-lambert"),
    Tier("split_sum_dominant", "specular", "bp-lambert:specular_ibl=split_sum_dominant"),
    Tier("importance 16", "specular", "bp-lambert:specular_ibl=importance", (("ibl_samples", 16),)),
    Tier("importance 64", "specular", "bp-lambert:specular_ibl=importance", (("ibl_samples", 64),)),
    Tier("split_sum_fitted", "specular", "bp-lambert:specular_ibl=split_sum_fitted"),
    Tier("split_sum", "specular", "bp-lambert:specular_ibl=split_sum"),
    Tier("split_sum_classic + lights", "specular", "bp-lambert:env_lights=true"),
    Tier("split_sum_fitted + lights", "specular", "bp-lambert:specular_ibl=split_sum_fitted,env_lights=true"),
    Tier("split_sum + lights", "specular", "bp-lambert:specular_ibl=split_sum,env_lights=true"),
    Tier("importance 16 + lights", "specular", "bp-lambert:specular_ibl=importance,env_lights=true",
         (("ibl_samples", 16),)),
    Tier("importance 64 + lights", "specular", "bp-lambert:specular_ibl=importance,env_lights=true",
         (("ibl_samples", 64),)),
    Tier("importance 128 + lights", "specular", "bp-lambert:specular_ibl=importance,env_lights=true",
         (("ibl_samples", 128),)),
]
_GGX = "bp-lambert:specular=ggx"
GGX_TIERS = [
    Tier("split_sum_classic", "ggx", _GGX),
    Tier("split_sum_fitted + lights", "ggx", _GGX + ",specular_ibl=split_sum_fitted,env_lights=true"),
    Tier("split_sum", "ggx", _GGX + ",specular_ibl=split_sum"),
    Tier("split_sum + lights", "ggx", _GGX + ",specular_ibl=split_sum,env_lights=true"),
    Tier("importance 64", "ggx", _GGX + ",specular_ibl=importance", (("ibl_samples", 64),)),
    Tier("importance 64 + lights", "ggx", _GGX + ",specular_ibl=importance,env_lights=true", (("ibl_samples", 64),)),
]
SHININESS = (16.0, 64.0, 512.0)
ROUGHNESS = (0.3, 0.5)       # GGX; the Blinn-Phong powers of the same width, 2/alpha^2 - 2: 245, 30
F0 = ((0.04, 0.04, 0.04), (1.0, 1.0, 1.0))


def environments(names: list[str]) -> list[Path]:
    if names:
        out = []
        for n in names:
            p = Path(n)
            out.append(p if p.suffix else HDRI_DIR / f"{n}.exr")
        return out
    paths = {p.stem: p for p in sorted(HDRI_DIR.glob("*.exr"))}
    if SHARED_HDRI.is_dir():
        for p in sorted(SHARED_HDRI.glob("*.exr")):
            paths.setdefault(p.stem, p)
    return list(paths.values())


def cost_ms(renderer, config: str, params: dict, size, repeats: int = 5) -> float:
    scene = sphere_scene(config, params)
    render(renderer, scene, size)        # compile and build once
    times = []
    for _ in range(repeats):
        renderer.ctx.finish()
        renderer.render_hdr(scene, size, None, measure=True)
        renderer.ctx.finish()
        times.append(renderer.last_times.ms["surface"])
    return float(np.median(times))


def row(label: str, errs: dict[str, float]) -> str:
    cols = [errs["all"]] + [errs[name] for name, _, _ in NE_BANDS] + ([errs["dark"]] if "dark" in errs else [])
    return f"{label:<38} " + " ".join(f"{100 * c:7.2f}" for c in cols)


def table_build_ms(renderer) -> float:
    """Finish-fenced build time of the environment's irradiance table (diffuse_ibl = irradiance_map)."""
    from lookdev.render.env_maps import IrradianceMap

    renderer.ctx.finish()
    t0 = time.perf_counter()
    table = IrradianceMap(renderer.ctx, renderer.programs, renderer.env.env.radiance)
    renderer.ctx.finish()
    ms = (time.perf_counter() - t0) * 1e3
    table.release()
    return ms


def costs(renderer, size, rounds: int = 3) -> None:
    """Surface-pass time of every tier (median of fenced frames, then the median over `rounds` interleaved rounds
    of all tiers, so that a load spike on the shared machine lands in one round), as ratios to the first tier of
    its kind."""
    print(f"\nirradiance table build: {table_build_ms(renderer):.0f} ms (once per environment)")
    print(f"cost: surface pass at {size[0]}x{size[1]}, median of 7 finish-fenced frames, median of {rounds} "
          f"rounds; load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    groups = ((DIFFUSE_TIERS, {"specular_scale": 0.0}), (SPECULAR_TIERS, {"shininess": 64.0}),
              (GGX_TIERS, {"roughness": 0.3}))
    times: dict[str, list[float]] = {}
    for _ in range(rounds):
        for tiers, params in groups:
            for tier in tiers:
                ms = cost_ms(renderer, tier.config, dict(params, **dict(tier.params)), size, repeats=7)
                times.setdefault(tier.kind + tier.name, []).append(ms)
    for tiers, _ in groups:
        base = None
        for tier in tiers:
            ms = float(np.median(times[tier.kind + tier.name]))
            base = base or ms
            print(f"{tier.kind:<9} {tier.name:<28} {ms:7.2f} ms  {ms / base:5.2f}x")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=128, help="image side in pixels (the sphere covers ~66%%)")
    ap.add_argument("--env", nargs="*", default=[], help="environment names (bundled) or paths")
    ap.add_argument("--cost-size", type=int, default=512, help="image side of the cost measurement")
    ap.add_argument("--no-cost", action="store_true", help="errors only")
    ap.add_argument("--cost-only", action="store_true", help="costs only (on the first environment)")
    ap.add_argument("--kind", choices=("diffuse", "specular", "both"), default="both")
    ap.add_argument("--tiers", default="", help="comma-separated tier names to run (default: all)")
    args = ap.parse_args()
    if args.tiers:
        wanted = {n.strip() for n in args.tiers.split(",")}
        known = {t.name for t in DIFFUSE_TIERS + SPECULAR_TIERS + GGX_TIERS}
        if wanted - known:
            ap.error(f"unknown tiers: {', '.join(sorted(wanted - known))} (known: {', '.join(sorted(known))})")
        for tiers in (DIFFUSE_TIERS, SPECULAR_TIERS, GGX_TIERS):
            tiers[:] = [t for t in tiers if t.name in wanted]
    size = (args.size, args.size)
    ctx = headless_context()
    print(f"renderer: {renderer_string(ctx)}; sphere at {args.size}x{args.size}; relative RMS in %; "
          f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    header = "    all grazing  middle head-on"
    first = not args.no_cost
    for path in environments(args.env):
        env = load_environment(path)
        renderer = sphere_renderer(env, ctx)
        render(renderer, sphere_scene("bp-lambert", {}), size)
        points = shading_points(renderer, sphere_scene("bp-lambert", {}), size)
        ref = Reference(env.radiance, points)
        if args.cost_only:
            print(f"\n== {path.stem} ({env.width}x{env.height})")
            costs(renderer, (args.cost_size, args.cost_size))
            return
        from lookdev.environment.lights import split

        lights = split(env.radiance)
        print(f"\n== {path.stem} ({env.width}x{env.height}, max {env.max:.0f}, {len(points.normals)} points; "
              f"env_lights: {lights.count} lights, {int(lights.mask.sum())} texels)")
        if args.kind in ("diffuse", "both"):
            print(f"{'diffuse tier':<38} {header}    dark")
            for tier in DIFFUSE_TIERS:
                print(row(tier.name, measure(renderer, ref, tier, {"base_color": (1.0, 1.0, 1.0)}, size)))
        if args.kind in ("specular", "both"):
            print(f"{'specular tier':<38} {header}")
            for tier in SPECULAR_TIERS:
                for s in SHININESS:
                    for f0 in F0:
                        params = {"shininess": s, "f0": f0}
                        errs = measure(renderer, ref, tier, params, size)
                        print(row(f"{tier.name} s={s:g} f0={f0[0]:g}", errs))
            print(f"{'GGX tier':<38} {header}")
            for tier in GGX_TIERS:
                for r in ROUGHNESS:
                    for f0 in F0:
                        errs = measure(renderer, ref, tier, {"roughness": r, "f0": f0}, size)
                        print(row(f"{tier.name} r={r:g} f0={f0[0]:g}", errs))
        if first:
            first = False
            costs(renderer, (args.cost_size, args.cost_size))


if __name__ == "__main__":
    main()
