"""`lookdev render --reference` in tiles: the reference of a tile-split point set equals the unsplit one exactly
(same seeds per point, one albedo table, the same running-statistics updates), agrees with the batch-stack
estimator it replaces, and the control variate's irradiance in chunks equals the sum over all blocks."""

from __future__ import annotations

import numpy as np
import pytest

from tests.reference.test_mc_albedo import _cfg, _points, _sky, full_params

pytestmark = pytest.mark.gpu


@pytest.mark.parametrize("spec, extra", [("bp-lambert", {"shininess": 64.0}), ("bp-oren-nayar:specular=ggx", {"roughness": 0.4})])
def test_tiled_reference_equals_the_unsplit_one_exactly(gl_ctx, spec, extra):
    from lookdev.reference.mc_tiles import TiledIntegration
    from lookdev.reference.montecarlo import MonteCarlo, techniques_for

    env = _sky()
    N, E = _points()
    cfg, p = _cfg(spec), full_params(extra)
    mc = MonteCarlo(gl_ctx, env)
    try:
        tech = techniques_for(cfg, p)
        whole = TiledIntegration(mc, cfg, p, N, E, tech, 64, tile=len(N))
        split = TiledIntegration(mc, cfg, p, N, E, tech, 64, tile=37)
        assert len(split.tiles) > 2
        a, converged_a = whole.converged(0.02, 4, 16)
        b, converged_b = split.converged(0.02, 4, 16)
        stack = mc.integrate(cfg, p, N, E, tech, batches=4, per_batch=64, seed=1)
    finally:
        mc.release()
    assert np.array_equal(a.mean, b.mean)
    assert a.noise_rms_rel == b.noise_rms_rel and a.samples == b.samples and converged_a == converged_b
    assert a.techniques == b.techniques
    # the first round (4 batches, seed 1) is what the batch-stack estimator draws: the same numbers, summed alike
    four = TiledIntegration(mc := MonteCarlo(gl_ctx, env), cfg, p, N, E, tech, 64, tile=37)
    try:
        first = four.fixed(4)
    finally:
        mc.release()
    np.testing.assert_allclose(first.mean, stack.mean, rtol=1e-12, atol=1e-15)
    assert first.noise_rms_rel == pytest.approx(stack.noise_rms_rel, rel=1e-9)


def test_chunked_irradiance_equals_the_one_pass_sum(monkeypatch):
    from lookdev.reference import mc_environment

    env = _sky()
    blocks = mc_environment._IrradianceBlocks(env.radiance.astype(np.float64))
    N, _ = _points()
    whole = blocks._irradiance(N)
    monkeypatch.setattr(mc_environment, "CHUNK_BYTES", 20 * len(blocks.centres) * 7)   # 7 points a chunk
    np.testing.assert_allclose(blocks.irradiance(N), whole, rtol=1e-12, atol=1e-14)
    # and the sum is the texel sum itself
    v = mc_environment.cell_vectors(*env.radiance.shape[:2]).reshape(-1, 3)
    texel = np.maximum(N @ v.T, 0.0) @ env.radiance.reshape(-1, 3).astype(np.float64)
    np.testing.assert_allclose(whole, texel, rtol=1e-10, atol=1e-12)
