"""How many taps the tapped split sum (specular_ibl = split_sum, lookdev/shading/lobe_taps.py) needs: its numpy twin
at 1..n taps per Fresnel term against the brute force that sums every environment texel, beside split_sum_fitted.

The sphere, shading points and brute force of benchmarks/bench_ibl.py (lookdev/reference/ibl_measure.py); the split sums
read the GPU's prefiltered chain read back (the twins match the GLSL to 2e-3, tests/shading/test_specular_ibl.py), so a
tap count the shader does not compile (it has lobe_taps.TAPS) is measured as it would render. With --lights the
chain is the env_lights remainder's and the split-off texels are taken as exact (the brute force of the whole
environment minus that of the remainder is added to every tier), as the GPU's exact lights make them.

Run: .venv/bin/python benchmarks/bench_lobe_taps.py [--env NAME_OR_PATH ...] [--taps 1,2,3,4] [--lights]
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lookdev.reference import brute_force as ibl_reference  # noqa: E402
from lookdev.registry.config import ShaderConfig  # noqa: E402
from lookdev.environment.lights import split  # noqa: E402
from lookdev.environment.image import load_environment  # noqa: E402
from lookdev.render.context import headless_context, renderer_string  # noqa: E402
from lookdev.reference.ibl_measure import band_errors, render, shading_points, sphere_renderer, sphere_scene  # noqa: E402
from lookdev.render.env_maps import PrefilteredEnvironment  # noqa: E402
from lookdev.render.shaderlib import ProgramCache  # noqa: E402
from lookdev.shading import lobe_taps  # noqa: E402
from lookdev.shading.ambient_brdf import ambient_brdf_lookup, norm_ratio, s_to_t, table_lookup  # noqa: E402
from lookdev.shading.ggx import ggx_brdf  # noqa: E402
from lookdev.shading.specular import EPS  # noqa: E402
from lookdev.shading.lobe_ibl import lobe_ibl  # noqa: E402
from lookdev.shading.specular_ibl import specular_ibl_taps  # noqa: E402

SHININESS = (16.0, 64.0, 512.0)
ROUGHNESS = (0.3, 0.5)
F0 = (0.04, 1.0)
CFG = ShaderConfig(has_env=True, light_count=0)


def read_chain(ctx, radiance: np.ndarray) -> tuple[list[np.ndarray], float]:
    pre = PrefilteredEnvironment(ctx, ProgramCache(ctx), radiance)
    try:
        return [np.frombuffer(pre.chain.read(level=k), np.float16)
                .reshape(pre.layout.height >> k, pre.layout.width >> k, 4)[..., :3].astype(np.float64)
                for k in range(pre.layout.levels)], pre.layout.p0
    finally:
        pre.release()


def fitted_split_sum(N, E, lobe: str, x: float, f0, chain, p0) -> np.ndarray:
    """split_sum_fitted of the lobe ("bp" or "ggx") through the one ladder (lookdev/shading/lobe_ibl.py)."""
    cfg = replace(CFG, specular="blinn_phong" if lobe == "bp" else "ggx", specular_ibl="split_sum_fitted")
    return lobe_ibl(cfg, {cfg.variant("specular").roughness: x}, N, E, f0, chain, p0)


def tapped(N, E, lobe: str, x: float, f0, chain, p0, taps: int) -> np.ndarray:
    ne = np.maximum(np.sum(N * E, axis=1), EPS)
    if lobe == "bp":
        tabs, row = lobe_taps.bp_taps(taps=taps), np.full(len(ne), float(s_to_t(x)))
        ab = ambient_brdf_lookup(ne, np.full(len(ne), x)) * np.asarray(norm_ratio(CFG, x))
    else:
        tabs, row = lobe_taps.ggx_taps(taps=taps), np.full(len(ne), x)
        ab = ggx_brdf(ne, row)
    return specular_ibl_taps(N, E, table_lookup(tabs[0], ne, row), table_lookup(tabs[1], ne, row), ab, f0, chain, p0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", nargs="*", default=["courtyard"], help="environment names (bundled) or paths")
    ap.add_argument("--size", type=int, default=64, help="image side in pixels")
    ap.add_argument("--taps", default="1,2,3,4", help="comma-separated tap counts")
    ap.add_argument("--lights", action="store_true", help="the env_lights remainder, the split texels exact")
    args = ap.parse_args()
    try:
        counts = [int(k) for k in args.taps.split(",")]
    except ValueError:
        ap.error(f"--taps: not a list of integers: {args.taps!r}")
    if any(k < 1 or k > 16 for k in counts):
        ap.error(f"--taps: tap counts must be 1..16, got {args.taps!r}")
    from lookdev import HDRI_DIR

    ctx = headless_context()
    size = (args.size, args.size)
    print(f"renderer: {renderer_string(ctx)}; sphere at {args.size}x{args.size}; relative RMS in % (all / grazing / "
          f"head-on); load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    for name in args.env:
        path = Path(name) if Path(name).suffix else HDRI_DIR / f"{name}.exr"
        env = load_environment(path)
        renderer = sphere_renderer(env, ctx)
        render(renderer, sphere_scene("bp-lambert", {}), size)
        pts = shading_points(renderer, sphere_scene("bp-lambert", {}), size)
        N, E = pts.normals, pts.eyes
        rest = split(env.radiance).remainder if args.lights else env.radiance
        chain, p0 = read_chain(ctx, rest)
        print(f"\n== {path.stem}{' (env_lights remainder)' if args.lights else ''}")
        print(f"{'':<22}{'split_sum_fitted':>22}" + "".join(f"{f'{k} taps':>22}" for k in counts))
        cases = [("bp", s) for s in SHININESS] + [("ggx", r) for r in ROUGHNESS]
        for lobe, x in cases:
            brute = ibl_reference.blinn_phong if lobe == "bp" else ibl_reference.ggx
            whole = brute(env.radiance, N, E, x)
            part = brute(rest, N, E, x) if args.lights else whole
            for f0v in F0:
                f0 = np.full(3, f0v)
                ref = f0 * whole[0] + whole[1]
                exact = ref - (f0 * part[0] + part[1])        # the split-off texels, exact
                fitted = fitted_split_sum(N, E, lobe, x, f0, chain, p0)
                cells = []
                for img in [fitted] + [tapped(N, E, lobe, x, f0, chain, p0, k) for k in counts]:
                    e = band_errors(img + exact, ref, pts, "specular")
                    cells.append(f"{100 * e['all']:6.2f} {100 * e['grazing']:6.2f} {100 * e['head-on']:6.2f}")
                label = f"{'s' if lobe == 'bp' else 'GGX r'}={x:g} f0={f0v:g}"
                print(f"{label:<22}" + "".join(f"{c:>22}" for c in cells), flush=True)
    print(f"\nload average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
