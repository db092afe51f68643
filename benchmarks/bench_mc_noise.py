"""Where the Monte Carlo references' noise comes from, and what the albedo control variate takes away: the report's
specular references (lookdev/report/catalogue.py, the shader ball at the report's image size) integrated with a
fixed number of samples, with and without the albedo control variate (lookdev/reference/montecarlo.py), the same
seeds. Per reference: the image noise (RMS stderr / RMS mean, batch means), the share of the variance at grazing
(N.E < 0.3) and in the noisiest 1% of the pixels, the noise by N.E band, and the wall time; the load average is
printed beside it. Needs the environments of the shared data folder (skipped where absent).
--images DIR writes each reference's per-pixel standard error (luminance, relative to the image's RMS; black 0,
white 10x the image noise) with and without the variate as PNGs.
Run: nice -n 10 .venv/bin/python benchmarks/bench_mc_noise.py [--envs courtyard,sunset] [--batches 8] [--images DIR]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lookdev.reference import montecarlo  # noqa: E402
from lookdev.report.errors import _direct_cfg, full_params  # noqa: E402
from lookdev.report.scenes import ENVIRONMENTS, Renderers, make_scene  # noqa: E402

REFERENCES = [("bp-lambert:debug_view=specular", {"shininess": s}) for s in (5.0, 16.0, 64.0, 512.0)] + [
    ("bp-lambert:specular=ggx,debug_view=specular", {"roughness": 0.5}),
    ("bp-lambert", {})]
BANDS = (0.0, 0.1, 0.2, 0.3, 0.6, 1.01)


def breakdown(result, n_dot_e) -> str:
    var = np.sum(result.stderr ** 2, axis=1)
    total = max(var.sum(), 1e-300)
    top = np.sort(var)[::-1][:max(len(var) // 100, 1)].sum() / total
    bands = " ".join(f"{a:.1f}-{min(b, 1.0):.1f}:{var[(n_dot_e >= a) & (n_dot_e < b)].sum() / total:4.0%}"
                     for a, b in zip(BANDS[:-1], BANDS[1:]))
    return f"top 1% {top:4.0%}; variance by N.E {bands}"


def write_stderr_image(path: Path, mask: np.ndarray, result) -> None:
    """Per-pixel luminance standard error over the image's RMS, as grey levels (10x the image noise = white)."""
    import OpenImageIO as oiio

    from lookdev.environment.image import LUMINANCE

    rel = (result.stderr @ LUMINANCE) / max(np.sqrt(np.mean((result.mean @ LUMINANCE) ** 2)), 1e-30)
    img = np.zeros(mask.shape, np.float64)
    img[mask] = rel / max(10.0 * result.noise_rms_rel, 1e-30)
    grey = np.round(np.clip(img, 0.0, 1.0) * 255.0).astype(np.uint8)
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(mask.shape[1], mask.shape[0], 1, "uint8"))
    out.write_image(grey)
    out.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envs", default=",".join(ENVIRONMENTS))
    ap.add_argument("--batches", type=int, default=8)
    ap.add_argument("--per-batch", type=int, default=128)
    ap.add_argument("--size", default="224x126")
    ap.add_argument("--images", type=Path, metavar="DIR", help="write per-pixel standard error images here")
    args = ap.parse_args()
    if args.batches < 2 or args.per_batch < 1:
        ap.error("--batches must be at least 2 and --per-batch at least 1")
    try:
        size = tuple(int(v) for v in args.size.split("x"))
        assert len(size) == 2 and min(size) > 0
    except (ValueError, AssertionError):
        ap.error(f"--size must be WIDTHxHEIGHT in pixels, got {args.size!r}")
    if args.images:
        args.images.mkdir(parents=True, exist_ok=True)
    renderers = Renderers()
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}; {args.batches} x {args.per_batch} "
          f"samples per point")
    for env in args.envs.split(","):
        try:
            renderer = renderers.get(env)
        except Exception as exc:          # an environment the shared data folder lacks
            print(f"{env}: skipped ({exc})")
            continue
        mask, normals, eyes = montecarlo.surface_points(renderer, make_scene("bp-lambert", env), size)
        n_dot_e = np.sum(normals * eyes, axis=1)
        mc = montecarlo.MonteCarlo(renderers.ctx, renderers.environment(env), bright=512)
        try:
            for text, over in REFERENCES:
                p = full_params(tuple(over.items()))
                cfg = _direct_cfg(text)
                tech = montecarlo.techniques_for(cfg, p)
                line = []
                for albedo in (False, True):
                    saved = montecarlo.uses_albedo
                    if not albedo:
                        montecarlo.uses_albedo = lambda *a: False
                    try:
                        t0 = time.perf_counter()
                        r = mc.integrate(replace(cfg), p, normals, eyes, tech, args.batches, args.per_batch, seed=3)
                        dt = time.perf_counter() - t0
                    finally:
                        montecarlo.uses_albedo = saved
                    line.append((r, dt))
                (a, ta), (b, tb) = line
                label = text + "".join(f", {k} = {v:g}" for k, v in over.items())
                print(f"{env:9s} {label}: noise {a.noise_rms_rel:.3%} -> {b.noise_rms_rel:.3%} with the albedo "
                      f"variate ({ta:.1f} s -> {tb:.1f} s; means differ by "
                      f"{np.sqrt(np.mean((a.mean - b.mean) ** 2)) / np.sqrt(np.mean(b.mean ** 2)):.3%} RMS)")
                print(f"{'':9s}   without: {breakdown(a, n_dot_e)}")
                print(f"{'':9s}   with:    {breakdown(b, n_dot_e)}")
                if args.images:
                    for name, r in (("plain", a), ("albedo", b)):
                        stem = f"{env}_{text.replace(':', '_').replace(',', '_').replace('=', '-')}" + "".join(
                            f"_{k}{v:g}" for k, v in over.items())
                        write_stderr_image(args.images / f"{stem}_{name}.png", mask, r)
        finally:
            mc.release()
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}")


if __name__ == "__main__":
    main()
