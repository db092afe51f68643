"""Error and cost of the GPU prefiltered environment chain against the brute-force numpy lobe average.

For each bundled environment (downsampled to 256x128 so the brute force stays cheap) and each level, the
energy-relative RMS error  sqrt(mean((gpu - ref)^2) / mean(ref^2)); and the build time of the chain of the
full-resolution environment (finish-fenced wall clock); beside it, in the same run, the earlier direct build
(every level from the source, 32 samples at level 1). Run: .venv/bin/python benchmarks/bench_prefilter.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from lookdev import HDRI_DIR
from lookdev.environment import latlong  # noqa: E402
from lookdev.environment.image import load_environment  # noqa: E402
from lookdev.render.context import headless_context, renderer_string  # noqa: E402
from lookdev.environment.prefilter import reference_lobe_average  # noqa: E402
from lookdev.render.env_maps import PrefilteredEnvironment  # noqa: E402
from lookdev.render.shaderlib import ProgramCache  # noqa: E402


def level_errors(ctx, programs, radiance, chain_class=PrefilteredEnvironment):
    pre = chain_class(ctx, programs, radiance)
    h0, w0, _ = radiance.shape
    errors = []
    for level in range(1, pre.layout.levels):
        w, h = w0 >> level, h0 >> level
        gpu = np.frombuffer(pre.chain.read(level=level), np.float16).reshape(h, w, 4)[..., :3].astype(np.float64)
        dirs = latlong.texel_directions(h, w).reshape(-1, 3)
        ref = reference_lobe_average(radiance, dirs, pre.layout.power(level)).reshape(h, w, 3)
        errors.append(float(np.sqrt(((gpu - ref) ** 2).mean() / (ref ** 2).mean())))
    pre.release()
    return errors


class DirectChain(PrefilteredEnvironment):
    """The earlier build, for comparison in the same run: every level from the source, 32 samples at level 1."""

    RECURSIVE_MIN_POWER = float("inf")

    @classmethod
    def samples(cls, level: int) -> int:
        return min(cls.MAX_SAMPLES, 32 << (level - 1))


def build_ms(ctx, programs, chain_class, radiance) -> float:
    ctx.finish()
    t0 = time.perf_counter()
    pre = chain_class(ctx, programs, radiance)
    ctx.finish()
    ms = (time.perf_counter() - t0) * 1e3
    pre.release()
    return ms


def main() -> None:
    ctx = headless_context()
    programs = ProgramCache(ctx)
    print(f"renderer: {renderer_string(ctx)}")
    print("levels: power p_k and samples per texel (256x128 source):")
    for path in sorted(HDRI_DIR.glob("*.exr")):
        env = load_environment(path)
        h, w, _ = env.radiance.shape
        small = env.radiance.reshape(128, h // 128, 256, w // 256, 3).mean(axis=(1, 3))
        for label, chain_class in (("chain", PrefilteredEnvironment), ("direct-32", DirectChain)):
            errors = level_errors(ctx, programs, small, chain_class)
            ms = build_ms(ctx, programs, chain_class, env.radiance)
            print(f"{path.stem:<10} {label:<9} build {w}x{h}: {ms:6.0f} ms   energy-relative RMS per level: "
                  + " ".join(f"{e:.3f}" for e in errors))


if __name__ == "__main__":
    main()
