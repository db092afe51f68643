"""The whole layered material (coat + bottom through it, diffuse and specular, what the user sees) against the Monte
Carlo reference: the lacquer and skin presets and the default parameters of layered-bp-lambert and
layered-bp-oren-nayar, under the paper's tiers and the best real-time tiers (docs/ibl_tiers.md, "Layered
materials"), over the bundled (hdri/), shared (../shared/data/hdri/*.exr) and generated (lookdev/environment/generate.py)
environments; the worst case over all of them and over those where no texel is a sun (env_lights splits off no
texel: lookdev/environment/lights.py), beside the targets of 5% and 3%.

The reference is `lookdev render --reference`'s integrator (lookdev/reference/montecarlo.py: the configuration's
direct BRDF, the layered model's included, integrated over the environment texel by texel, the bright texels
summed exactly) at the sphere's shading points (lookdev/reference/ibl_measure.py: read back from the G-buffer, so
both sides evaluate the same normals and eyes), to a relative noise of --noise; the error is the energy-relative
RMS sqrt(sum |rt - ref|^2 / sum |ref|^2) over sphere pixels and RGB, with the reference's own noise removed
(sqrt(max(rms^2 - noise^2, 0)), lookdev/report/errors.py's rms_rel_corrected).

Run: .venv/bin/python benchmarks/bench_ibl_layered.py [--size 64] [--seeds 1] [--gen-size 256] [--noise 0.01]
     [--sets bundled,shared,generated] [--doc docs/ibl_tiers.md]
With --doc the table replaces the block between the BEGIN/END markers in that file (written by the command).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_ibl_worst import environments, read_doc_block, write_doc_block  # noqa: E402
from lookdev.environment import lights as env_lights  # noqa: E402
from lookdev.registry.config import parse_config  # noqa: E402
from lookdev.reference.ibl_measure import render, shading_points, sphere_renderer, sphere_scene  # noqa: E402
from lookdev.reference.montecarlo import MonteCarlo  # noqa: E402
from lookdev.reference.mc_techniques import techniques_for  # noqa: E402
from lookdev.reference.render import integration_environment  # noqa: E402
from lookdev.render.context import headless_context, renderer_string  # noqa: E402
from lookdev.report.errors import full_params  # noqa: E402
from lookdev.scene.presets import preset_path  # noqa: E402

BEGIN = "<!-- BEGIN bench_ibl_layered -->"
END = "<!-- END bench_ibl_layered -->"
TARGET_ALL, TARGET_NO_SUN = 0.05, 0.03
PER_BATCH, MIN_BATCHES, MAX_BATCHES = 64, 4, 96


def _preset(name: str) -> tuple[str, dict]:
    data = tomllib.loads(preset_path(name).read_text())
    return data["config"], dict(data.get("params", {}))


# (material, its configuration, its parameters)
MATERIALS = [("lacquer", *_preset("lacquer")), ("skin", *_preset("skin")),
             ("layered-bp-lambert defaults", "layered-bp-lambert", {}),
             ("layered-bp-oren-nayar defaults", "layered-bp-oren-nayar", {})]
# the tiers: (name, choices added to the material's configuration, parameters). layered_ibl=refracted brings
# sh_diffuse=bent with it for an Oren-Nayar bottom (lookdev/registry/models.py COMPANIONS); "{eq28_29}" sets the
# paper's sh_diffuse instead, where the bottom is Oren-Nayar, to measure the combination without its companion
_BEST = "diffuse_ibl=irradiance_map,layered_ibl=refracted,env_lights=true"
TIERS = [
    ("paper (defaults)", "", {}),
    ("refracted, irradiance map", "diffuse_ibl=irradiance_map,layered_ibl=refracted", {}),
    ("refracted, irradiance map, Eq 28-29", "diffuse_ibl=irradiance_map,layered_ibl=refracted{eq28_29}", {}),
    ("split_sum_fitted + lights", "specular_ibl=split_sum_fitted," + _BEST, {}),
    ("split_sum + lights", "specular_ibl=split_sum," + _BEST, {}),
    ("importance 64 + lights", "specular_ibl=importance," + _BEST, {"ibl_samples": 64}),
    ("importance 128 + lights", "specular_ibl=importance," + _BEST, {"ibl_samples": 128}),
]


def tier_config(material_config: str, choices: str) -> str:
    if not choices:
        return material_config
    oren_nayar = parse_config(material_config).is_oren_nayar
    choices = choices.format(eq28_29=",sh_diffuse=eq28_29" if oren_nayar else "")
    return material_config + ("," if ":" in material_config else ":") + choices


def has_sun(env) -> bool:
    """A texel that carries a large share of the sharpest lobe (env_lights' split finds a light texel)."""
    return env_lights.split(np.asarray(env.radiance, np.float32)).count > 0


def run(args) -> str:
    ctx = headless_context()
    size = (args.size, args.size)
    envs = environments(args.seeds, args.gen_size, tuple(args.sets.split(",")))
    # errors[(material, tier)] -> list of (corrected rms, raw rms, noise, env name, sunny)
    errors: dict = {}
    t0 = time.perf_counter()
    for group, name, env in envs:
        sunny = has_sun(env)
        renderer = sphere_renderer(env, ctx)
        render(renderer, sphere_scene("bp-lambert", {}), size)
        points = shading_points(renderer, sphere_scene("bp-lambert", {}), size)
        mc = MonteCarlo(ctx, integration_environment(env), renderer.programs, bright=512)
        try:
            for material, config, params in MATERIALS:
                p = full_params(tuple(params.items()))
                mc_cfg = parse_config(config).specialise(has_env=False, light_count=1, params=p)
                ref, _ = mc.integrate_converged(mc_cfg, p, points.normals, points.eyes, args.noise, PER_BATCH,
                                                MIN_BATCHES, MAX_BATCHES, techniques_for(mc_cfg, p))
                want = ref.mean * float(p["env_intensity"])
                den = float(np.sum(want ** 2))
                for tier, choices, extra in TIERS:
                    img = render(renderer, sphere_scene(tier_config(config, choices), {**params, **extra}), size)
                    got = img[points.mask]
                    raw = float(np.sqrt(np.sum((got - want) ** 2) / den))
                    noise = ref.noise_rms_rel
                    corrected = float(np.sqrt(max(raw ** 2 - noise ** 2, 0.0)))
                    errors.setdefault((material, tier), []).append((corrected, raw, noise, name, sunny))
        finally:
            mc.release()
        print(f"{group} {name}{' (sun)' if sunny else ''}: done at {time.perf_counter() - t0:.0f} s",
              file=sys.stderr, flush=True)
    sets = {g: sum(1 for e in envs if e[0] == g) for g in ("bundled", "shared", "generated")}
    suns = sorted(n for (_, n, e) in envs if has_sun(e))
    head = (f"`.venv/bin/python benchmarks/bench_ibl_layered.py --size {args.size} --seeds {args.seeds} --gen-size "
            f"{args.gen_size} --noise {args.noise:g} --sets {args.sets}`: {renderer_string(ctx)}; sphere at "
            f"{args.size}x{args.size}; {sets['bundled']} bundled, {sets['shared']} shared, {sets['generated']} generated "
            f"environments ({args.seeds} seed(s) per kind at {args.gen_size}x{args.gen_size // 2}); with a sun "
            f"(a texel env_lights splits off): {', '.join(suns) or 'none'}; {time.perf_counter() - t0:.0f} s at load "
            f"{os.getloadavg()[0]:.1f}. Whole material (both layers, diffuse and specular) against the Monte Carlo "
            f"reference, relative RMS in % with the reference's noise removed: worst (its environment) / median over "
            f"all environments, and worst over those without a sun; the targets are {100 * TARGET_ALL:g}% worst "
            f"case and {100 * TARGET_NO_SUN:g}% without a sun. Largest reference noise: "
            f"{100 * max(x[2] for v in errors.values() for x in v):.2f}%.")
    lines = [head, "", "| material | tier | all: worst / median | no sun: worst | targets |",
             "|---|---|---|---|---|"]
    for material, _, _ in MATERIALS:
        for tier, _, _ in TIERS:
            cells = errors[(material, tier)]
            worst = max(cells, key=lambda x: x[0])
            med = float(np.median([x[0] for x in cells]))
            calm = [x for x in cells if not x[4]]
            calm_worst = max(calm, key=lambda x: x[0]) if calm else None
            calm_txt = f"{100 * calm_worst[0]:.1f} ({calm_worst[3]})" if calm_worst else "-"
            ok = worst[0] <= TARGET_ALL and (calm_worst is None or calm_worst[0] <= TARGET_NO_SUN)
            verdict = "met" if ok else "**not met**"
            lines.append(f"| {material} | {tier} | {100 * worst[0]:.1f} ({worst[3]}) / {100 * med:.1f} | {calm_txt} "
                         f"| {verdict} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=64, help="image side in pixels (the sphere covers ~66%%)")
    ap.add_argument("--seeds", type=int, default=1, help="generated environments per kind")
    ap.add_argument("--gen-size", type=int, default=256, help="width of the generated environments")
    ap.add_argument("--noise", type=float, default=0.01, help="the Monte Carlo reference's relative noise target")
    ap.add_argument("--sets", default="bundled,shared,generated", help="comma-separated sets to run")
    ap.add_argument("--doc", type=Path, help="markdown file whose BEGIN/END block the table replaces")
    args = ap.parse_args()
    if args.size < 8 or args.seeds < 0 or args.gen_size < 16 or args.gen_size % 2 or not 0 < args.noise < 1:
        ap.error("--size >= 8, --seeds >= 0, --gen-size even and >= 16, 0 < --noise < 1")
    text = read_doc_block(ap, args.doc, BEGIN, END)
    table = run(args)
    print(table)
    if args.doc is not None:
        write_doc_block(args.doc, text, table, BEGIN, END)


if __name__ == "__main__":
    main()
