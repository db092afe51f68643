"""The Monte Carlo ground truth of many points (an image's pixels) in tiles, with running batch statistics: its
memory grows with the tile, not the image, apart from a few numbers per point (the estimate, its spread, the
plan's coefficients: about 150 bytes).

`MonteCarlo.integrate_converged` keeps every batch estimate of every point ((B, P, 3) float64: at the noise target
of `lookdev render --reference`, up to 2048 batches, 48 KB per pixel) and sums the control variate's irradiance
over all points at once. Here the points are cut into tiles of TILE_POINTS; each tile has its own plan (control
variates, pilot passes) and each batch of a tile is folded into per-point running statistics as it is read
(Welford 1962: the mean and the sum of squared deviations), then dropped. The stop rule is the image's, as there:
RMS of the per-point standard error over the RMS of the estimate, after each round of batches over all tiles.

The split does not change a number: a point's samples are seeded by its index in the whole point set
(`MonteCarlo.prepare` index0), its albedo table covers the whole set's N.E range, and every point sees the same
seeds and the same sequence of running-statistics updates in any tiling, so a tiled reference equals the
unsplit one exactly (tests/reference/test_reference_tiles.py).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .montecarlo import STRETCH, _projected_batches, describe_plan

TILE_POINTS = 1 << 16
GRID = 4096              # points per chunk of the control variates' CPU sums (fixed from the first point)


def control_variate_inputs(mc, cfg, params, normals, eyes) -> tuple[np.ndarray, np.ndarray]:
    """c and E(N) of every point (`control_coefficient`, the sampler's irradiance), in chunks of GRID points
    from the first: the chunks are the same in any tiling, so the sums (BLAS blocks its products by the size of
    the arrays it is given) are too."""
    from .montecarlo import control_coefficient

    program_cfg = mc.program(cfg)[1]
    n = len(normals)
    control, irradiance = np.empty((n, 3)), np.empty((n, 3))
    for i in range(0, n, GRID):
        sl = slice(i, min(i + GRID, n))
        control[sl] = control_coefficient(program_cfg, params, normals[sl], eyes[sl])
        irradiance[sl] = mc.sampler.irradiance(normals[sl])
    return control, irradiance


class BatchStats:
    """Per-point running mean and sum of squared deviations of batch estimates (Welford 1962), (P, 3) each."""

    def __init__(self, n: int):
        self.count = 0
        self.mean = np.zeros((n, 3))
        self.m2 = np.zeros((n, 3))

    def add(self, sl: slice, k: int, x: np.ndarray) -> None:
        """Fold batch estimate x of points sl in as the (k+1)-th."""
        delta = x - self.mean[sl]
        self.mean[sl] += delta / (k + 1)
        self.m2[sl] += delta * (x - self.mean[sl])

    @property
    def stderr(self) -> np.ndarray:
        b = self.count
        if b < 2:
            return np.full_like(self.mean, np.inf)
        return np.sqrt(self.m2 / (b - 1)) / np.sqrt(b)

    @property
    def noise_rms_rel(self) -> float:
        """RMS of the per-point standard error over the RMS of the estimate (MCResult.noise_rms_rel)."""
        return float(np.sqrt(np.mean(self.stderr ** 2)) / max(np.sqrt(np.mean(self.mean ** 2)), 1e-30))


@dataclass
class TiledResult:
    mean: np.ndarray
    samples: int
    seconds: float
    techniques: str
    noise_rms_rel: float
    projected_samples: int = 0


class TiledIntegration:
    """One point set integrated tile by tile (module docstring)."""

    def __init__(self, mc, cfg, params, normals, eyes, techniques, per_batch: int, seed: int = 1,
                 tile: int = TILE_POINTS):
        self.mc, self.per_batch, self.seed = mc, per_batch, seed
        n = len(normals)
        mu_lo = float(np.clip(np.sum(normals * eyes, axis=1), 0.0, 1.0).min())
        self.tiles = [slice(i, min(i + tile, n)) for i in range(0, n, max(1, int(tile)))]
        control, irradiance = control_variate_inputs(mc, cfg, params, normals, eyes)
        self.plans = [mc.prepare(cfg, params, normals[sl], eyes[sl], techniques, per_batch, seed, mu_lo=mu_lo,
                                 index0=sl.start, control=control[sl], irradiance=irradiance[sl])
                      for sl in self.tiles]
        del control, irradiance
        self.stats = BatchStats(n)
        self.seconds = 0.0

    def add(self, batches: int, seed: int) -> None:
        """`batches` more batches of every tile, seeded from `seed` as `MonteCarlo.integrate` seeds them."""
        t0 = time.perf_counter()
        base = self.stats.count
        for sl, plan in zip(self.tiles, self.plans):
            def fold(b, data, sl=sl, plan=plan):
                self.stats.add(sl, base + b, data[:, :3] + plan.constant)
            self.mc.run(plan, batches, self.per_batch, seed, consume=fold)
        self.stats.count += batches
        self.seconds += time.perf_counter() - t0

    def result(self, projected: int = 0) -> TiledResult:
        weights = np.concatenate([plan.weights for plan in self.plans])
        return TiledResult(self.stats.mean, self.stats.count * self.per_batch, self.seconds,
                           describe_plan(weights, self.plans[0]), self.stats.noise_rms_rel, projected)

    def fixed(self, batches: int) -> TiledResult:
        """`batches` batches (the --spp stop rule), as `MonteCarlo.integrate` draws them."""
        self.add(batches, self.seed)
        return self.result()

    def converged(self, target_noise: float, min_batches: int, max_batches: int,
                  stretch: float = STRETCH) -> tuple[TiledResult, bool]:
        """Rounds of batches until the noise target or the cap, by `MonteCarlo.integrate_converged`'s rule and
        seeds (its docstring)."""
        self.add(min_batches, self.seed)
        longest = max(int(stretch * max_batches), max_batches)
        noise = self.stats.noise_rms_rel
        needed = _projected_batches(noise, target_noise, self.stats.count)
        while noise > target_noise:
            cap = longest if needed <= longest else max_batches
            count = self.stats.count
            if count >= cap:
                break
            more = min(max(count // 2, 2), cap - count, max(needed - count, 1))
            self.add(more, self.seed + 1000 + count)
            noise = self.stats.noise_rms_rel
            needed = _projected_batches(noise, target_noise, self.stats.count)
        return self.result(int(min(needed, 2 ** 40)) * self.per_batch), noise <= target_noise
