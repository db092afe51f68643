"""The specular IBL tiers' claims as worst cases: every tier against the brute force over the bundled (hdri/), the
shared (../shared/data/hdri/*.exr) and generated (lookdev/environment/generate.py) environments, per lobe (Blinn-Phong s = 16,
64, 512; GGX r = 0.1, 0.3, 0.5) and per N.E band, f0 0.04 and 1: the worst case and the median over environments
and f0, beside each tier's stated bound and whether it holds.

Run: .venv/bin/python benchmarks/bench_ibl_worst.py [--size 48] [--seeds 2] [--gen-size 256] [--env-width 256]
     [--sets bundled,shared,generated] [--doc docs/ibl_tiers.md]
With --doc the table replaces the block between the BEGIN/END markers in that file (written by the command, never
by hand).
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

from lookdev import HDRI_DIR
from lookdev.environment import generate as envgen, latlong  # noqa: E402
from lookdev.environment.image import Environment, load_environment  # noqa: E402
from lookdev.io.atomic import write_text_atomic  # noqa: E402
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
)  # noqa: E402

SHARED_HDRI = ROOT.parent / "shared" / "data" / "hdri"
BEGIN = "<!-- BEGIN bench_ibl_worst -->"
END = "<!-- END bench_ibl_worst -->"


def _tier(name, config, samples=None):
    return Tier(name, "specular", config, (("ibl_samples", samples),) if samples else ())


# (tier, its stated bound overall, head-on bound or None): the bounds docs/ibl_tiers.md states (issue targets)
TIERS = [
    (_tier("split_sum_classic", "bp-lambert"), None, None),
    (_tier("split_sum_fitted + lights", "bp-lambert:specular_ibl=split_sum_fitted,env_lights=true"), 0.15, None),
    (_tier("split_sum + lights", "bp-lambert:specular_ibl=split_sum,env_lights=true"), 0.10, 0.05),
    (_tier("importance 64", "bp-lambert:specular_ibl=importance", 64), None, None),
    (_tier("importance 64 + lights", "bp-lambert:specular_ibl=importance,env_lights=true", 64), 0.05, None),
    (_tier("importance 128 + lights", "bp-lambert:specular_ibl=importance,env_lights=true", 128), 0.03, None),
    (_tier("importance 256 + lights", "bp-lambert:specular_ibl=importance,env_lights=true", 256), None, None),
]
LOBES = [("s", 16.0), ("s", 64.0), ("s", 512.0), ("r", 0.1), ("r", 0.3), ("r", 0.5)]
F0 = ((0.04, 0.04, 0.04), (1.0, 1.0, 1.0))
BANDS = ["all"] + [name for name, _, _ in NE_BANDS]


def environments(seeds: int, gen_size: int, sets=("bundled", "shared", "generated"),
                 env_width: int = 0) -> list[tuple[str, str, object]]:
    """(set, name, Environment) of the bundled, shared and generated sets; env_width > 0: the bundled and shared
    ones box-downsampled (flux-preserving, latlong.downsample) to that width, tiers and reference alike."""
    out = []
    for p in sorted(HDRI_DIR.glob("*.exr")):
        out.append(("bundled", p.stem, p))
    if SHARED_HDRI.is_dir():
        bundled = {p.stem for p in HDRI_DIR.glob("*.exr")}
        for p in sorted(SHARED_HDRI.glob("*.exr")):
            if p.stem not in bundled:
                out.append(("shared", p.stem, p))
    for kind in envgen.KINDS:
        for seed in range(seeds):
            out.append(("generated", envgen.name(kind, seed), (kind, seed)))
    loaded = []
    for group, name, src in [o for o in out if o[0] in sets]:
        if isinstance(src, Path):
            env = load_environment(src)
            factor = env.radiance.shape[1] // env_width if env_width else 1
            if factor > 1:
                env = Environment.from_array(latlong.downsample(env.radiance, factor).astype(np.float32), name)
        else:
            env = Environment.from_array(envgen.generate(src[0], src[1], (gen_size, gen_size // 2)), name)
        loaded.append((group, name, env))
    return loaded


def config_of(tier: Tier, lobe: str) -> Tier:
    if lobe == "r":
        return Tier(tier.name, "ggx", tier.config.replace("bp-lambert", "bp-lambert:specular=ggx", 1)
                    .replace("ggx:", "ggx,", 1), tier.params)
    return tier


def run(args) -> tuple[str, dict]:
    ctx = headless_context()
    size = (args.size, args.size)
    # errors[(tier, lobe)][band] -> list of (value, env, f0)
    errors: dict = {}
    envs = environments(args.seeds, args.gen_size, tuple(args.sets.split(",")), args.env_width)
    t0 = time.perf_counter()
    for group, name, env in envs:
        renderer = sphere_renderer(env, ctx)
        render(renderer, sphere_scene("bp-lambert", {}), size)
        points = shading_points(renderer, sphere_scene("bp-lambert", {}), size)
        ref = Reference(env.radiance, points)
        for tier, _, _ in TIERS:
            for lobe, value in LOBES:
                for f0 in F0:
                    params = {"shininess" if lobe == "s" else "roughness": value, "f0": f0}
                    errs = measure(renderer, ref, config_of(tier, lobe), params, size)
                    for band in BANDS:
                        errors.setdefault((tier.name, lobe, value), {}).setdefault(band, []).append(
                            (errs[band], f"{name} f0 {f0[0]:g}"))
        print(f"{group} {name}: done at {time.perf_counter() - t0:.0f} s", file=sys.stderr, flush=True)
    sets = {g: sum(1 for e in envs if e[0] == g) for g in ("bundled", "shared", "generated")}
    head = (f"`.venv/bin/python benchmarks/bench_ibl_worst.py --size {args.size} --seeds {args.seeds} --gen-size "
            f"{args.gen_size} --sets {args.sets} --env-width {args.env_width}`: {renderer_string(ctx)}; sphere at "
            f"{args.size}x{args.size}; {sets['bundled']} bundled, {sets['shared']} shared"
            f"{f' (at {args.env_width} wide)' if args.env_width else ''}, {sets['generated']} generated environments "
            f"({args.seeds} seeds per kind at "
            f"{args.gen_size}x{args.gen_size // 2}); f0 0.04 and 1; {time.perf_counter() - t0:.0f} s at load "
            f"{os.getloadavg()[0]:.1f}. Relative RMS in %, worst / median over environments and f0 (the worst's "
            f"environment in brackets); 'holds' against the stated bound (overall, and head-on where one is stated).")
    lines = [head, "", "| tier | lobe | bound | " + " | ".join(f"{b} worst / median" for b in BANDS) + " | holds |",
             "|---|---|---|" + "---|" * len(BANDS) + "---|"]
    for tier, bound, head_on in TIERS:
        for lobe, value in LOBES:
            cells = errors[(tier.name, lobe, value)]
            worst = {b: max(cells[b], key=lambda x: (np.nan_to_num(x[0], nan=-1.0))) for b in BANDS}
            med = {b: float(np.nanmedian([x[0] for x in cells[b]])) for b in BANDS}
            txt = [f"{100 * worst[b][0]:.1f} / {100 * med[b]:.1f}" + (f" ({worst[b][1]})" if b == "all" else "")
                   for b in BANDS]
            if bound is None:
                holds, btxt = "no bound stated", "-"
            else:
                ok = worst["all"][0] <= bound and (head_on is None or worst["head-on"][0] <= head_on)
                btxt = f"{100 * bound:g}%" + (f", head-on {100 * head_on:g}%" if head_on else "")
                holds = "holds" if ok else f"**does not hold** (worst {100 * worst['all'][0]:.1f}%)"
            lines.append(f"| {tier.name} | {lobe} = {value:g} | {btxt} | " + " | ".join(txt) + f" | {holds} |")
    return "\n".join(lines), errors


def read_doc_block(ap, doc: Path | None, begin: str, end: str) -> str | None:
    """The text of `--doc`, checked before the run: a file holding the begin ... end block the table replaces."""
    if doc is None:
        return None
    if not doc.is_file():
        ap.error(f"--doc {doc}: no such file")
    text = doc.read_text()
    if begin not in text or end not in text:
        ap.error(f"{doc} has no {begin} ... {end} block")
    return text


def write_doc_block(doc: Path, text: str, table: str, begin: str, end: str) -> None:
    """`text` with its begin ... end block replaced by `table`, written over `doc` atomically."""
    a, b = text.index(begin) + len(begin), text.index(end)
    write_text_atomic(doc, text[:a] + "\n" + table + "\n" + text[b:])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=48, help="image side in pixels (the sphere covers ~66%%)")
    ap.add_argument("--seeds", type=int, default=2, help="generated environments per kind")
    ap.add_argument("--gen-size", type=int, default=256, help="width of the generated environments")
    ap.add_argument("--sets", default="bundled,shared,generated", help="comma-separated sets to run")
    ap.add_argument("--env-width", type=int, default=0,
                    help="downsample the bundled and shared environments to this width (0: as loaded)")
    ap.add_argument("--doc", type=Path, help="markdown file whose BEGIN/END block the table replaces")
    args = ap.parse_args()
    if args.size < 8 or args.seeds < 0 or args.gen_size < 16 or args.gen_size % 2 or args.env_width < 0:
        ap.error("--size >= 8, --seeds >= 0, --gen-size even and >= 16, --env-width >= 0")
    text = read_doc_block(ap, args.doc, BEGIN, END)
    table, _ = run(args)
    print(table)
    if args.doc is not None:
        write_doc_block(args.doc, text, table, BEGIN, END)


if __name__ == "__main__":
    main()
