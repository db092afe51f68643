"""The Monte Carlo reference's albedo control variate (lookdev/reference/mc_albedo.py, montecarlo.py): the directional
albedo quadrature against a brute-force sum over directions and against the plain GPU estimator under a constant
environment; the variate with its per-point mixture against the plain estimator and the independent brute-force
texel sum (lookdev/reference/brute_force.py) under a structured sky: unbiased (within the noise) and less noisy."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from lookdev.registry.config import parse_config
from lookdev.report.errors import full_params
from lookdev.reference.mc_albedo import AlbedoTable, albedo_direct
from lookdev.shading.model import direct

MUS = np.array([0.12, 0.45, 0.95])


def _cfg(text):
    return replace(parse_config(text), has_env=False, light_count=1)


def _brute(cfg, p, mu, n=900):
    """Midpoint sum over (cos theta_L, phi_L) of the hemisphere, n x 2n cells of equal solid angle."""
    z = (np.arange(n) + 0.5) / n
    phi = (np.arange(2 * n) + 0.5) / (2 * n) * 2.0 * np.pi
    zz, pp = np.meshgrid(z, phi, indexing="ij")
    r = np.sqrt(1.0 - zz * zz)
    L = np.stack([r * np.cos(pp), r * np.sin(pp), zz], -1).reshape(-1, 3)
    E = np.broadcast_to([np.sqrt(1.0 - mu * mu), 0.0, mu], L.shape)
    f = direct(cfg, {k: np.asarray(v, float) for k, v in p.items()}, np.broadcast_to([0.0, 0.0, 1.0], L.shape), L, E)
    return f.sum(axis=0) * (1.0 / n) * (np.pi / n)


@pytest.mark.parametrize("text, over, s", [
    ("bp-lambert:debug_view=specular", {"shininess": 5.0}, 5.0),
    ("bp-lambert:debug_view=specular", {"shininess": 16.0, "f0": (1.0, 0.8, 0.5)}, 16.0),
    ("bp-lambert:specular=ggx,debug_view=specular", {"roughness": 0.5}, 14.0),
    ("bp-lambert", {"shininess": 64.0}, 64.0),
])
def test_albedo_quadrature_matches_a_brute_force_sum(text, over, s):
    cfg, p = _cfg(text), full_params(over)
    a = albedo_direct(cfg, p, MUS, (s,))
    brute = np.array([_brute(cfg, p, mu) for mu in MUS])
    assert np.all(a > 0.0)
    assert np.allclose(a, brute, rtol=2e-5), np.abs(a / brute - 1.0).max()


def test_sharp_lobe_albedo_is_converged_and_lambert_is_closed_form():
    """s = 512 (a lobe of a few degrees): doubling the nodes moves it by under 1e-5, and the brute-force sum
    (too coarse for the lobe to better than about 5e-4) agrees; Lambert: pi f_r (N.L at L = N is 1)."""
    cfg, p = _cfg("bp-lambert:debug_view=specular"), full_params({"shininess": 512.0})
    a = albedo_direct(cfg, p, MUS, (512.0,))
    fine = albedo_direct(cfg, p, MUS, (512.0,), phi_nodes=192, gauss_nodes=24)
    assert np.allclose(a, fine, rtol=1e-5)
    assert np.allclose(a, [_brute(cfg, p, mu, 1500) for mu in MUS], rtol=1e-3)
    lam, pl = _cfg("bp-lambert:debug_view=diffuse"), full_params({})
    N = np.array([[0.0, 0.0, 1.0]])
    for mu in MUS:
        E = np.array([[np.sqrt(1 - mu * mu), 0.0, mu]])
        assert np.allclose(albedo_direct(lam, pl, [mu]), np.pi * direct(lam, pl, N, N, E), rtol=1e-12)


def test_albedo_table_interpolates_and_rejects_what_it_does_not_cover():
    cfg, p = _cfg("bp-lambert:debug_view=specular"), full_params({"shininess": 64.0})
    table = AlbedoTable(cfg, p, 0.1, (64.0,))
    mu = np.random.default_rng(2).uniform(0.1, 1.0, 40)
    exact = albedo_direct(cfg, p, mu, (64.0,))
    assert np.abs(table(mu) - exact).max() < 1e-6 * np.abs(exact).max()
    with pytest.raises(ValueError, match="outside the albedo table"):
        table(np.array([0.05]))


def _points(n=240, seed=9, lo=0.15):
    rng = np.random.default_rng(seed)
    N = rng.normal(size=(n, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    E = N + 0.8 * rng.normal(size=(n, 3))
    E /= np.linalg.norm(E, axis=1, keepdims=True)
    keep = np.sum(N * E, axis=1) > lo
    return N[keep], E[keep]


def _sky(h=64, w=128):
    """A bright sky over a dark ground with a horizon glow and a few bright patches (none a 'sun': below the bright
    texels' contrast), the structure that leaves the courtyard's references noisy."""
    from lookdev.environment.image import Environment

    theta = (np.arange(h) + 0.5) / h * np.pi
    rad = np.where(theta < np.pi / 2, 2.0 + 6.0 * np.exp(-((theta - np.pi / 2) / 0.15) ** 2), 0.15)[:, None, None]
    rad = np.broadcast_to(rad, (h, w, 3)).astype(np.float32).copy()
    rad[10:14, 20:30] = (20.0, 18.0, 15.0)
    rad[40:44, 70:90] = (3.0, 2.0, 1.0)
    return Environment.from_array(rad, name="structured test sky")


@pytest.mark.gpu
def test_albedo_variate_is_exact_under_a_constant_environment(gl_ctx):
    """Constant radiance: L_env - beta vanishes, so the estimate is the albedo table with no noise; the plain
    estimator (no control variate) meets the same table within its noise: the quadrature and the GPU BRDF agree."""
    from lookdev.environment.image import Environment
    from lookdev.reference.montecarlo import MonteCarlo, techniques_for

    N, E = _points()
    cfg, p = _cfg("bp-lambert:debug_view=specular"), full_params({"shininess": 32.0})
    mc = MonteCarlo(gl_ctx, Environment.constant(2.0, 64, 128))
    try:
        tech = techniques_for(cfg, p)
        cv = mc.integrate(cfg, p, N, E, tech, batches=4, per_batch=64)
        plain = mc.integrate(cfg, p, N, E, tech, batches=8, per_batch=256, control_variate=False)
    finally:
        mc.release()
    expected = 2.0 * albedo_direct(cfg, p, np.sum(N * E, axis=1), (32.0,))
    assert "albedo control variate" in cv.techniques and "albedo" not in plain.techniques
    assert np.allclose(cv.beta, 2.0, rtol=1e-5)
    assert cv.noise_rms_rel < 1e-5
    assert np.allclose(cv.mean, expected, rtol=2e-5)
    err = np.sqrt(np.mean((plain.mean - expected) ** 2)) / np.sqrt(np.mean(expected ** 2))
    assert err < 3.0 * plain.noise_rms_rel, (err, plain.noise_rms_rel)


@pytest.mark.gpu
@pytest.mark.parametrize("s, gain", [(8.0, None), (128.0, 0.8)])
def test_albedo_variate_and_per_point_mixture_are_unbiased_and_cut_the_noise(gl_ctx, s, gain):
    """A structured sky: the variate with the mixture chosen per point agrees with the plain estimator and with the
    brute-force texel sum within their noise; for a sharp lobe at a lower noise than the plain estimator for the
    same samples (at s = 8 the stratified plain estimator is as good: 2.4% against 2.3%, the noise being mostly
    the sky's own structure across the lobe)."""
    from lookdev.reference import brute_force as ibl_reference
    from lookdev.reference.montecarlo import MonteCarlo, candidate_mixtures, techniques_for

    env = _sky()
    N, E = _points()
    cfg, p = _cfg("bp-lambert:debug_view=specular"), full_params({"shininess": s})
    mc = MonteCarlo(gl_ctx, env)
    try:
        tech = techniques_for(cfg, p)
        cv = mc.integrate(cfg, p, N, E, tech, batches=8, per_batch=128, seed=3)
        plain = mc.integrate(cfg, p, N, E, tech, batches=8, per_batch=128, seed=3, control_variate=False)
    finally:
        mc.release()
    assert np.all(np.isfinite(cv.mean)) and np.all(np.isfinite(cv.beta))
    chosen = {tuple(np.round(w, 6)) for w in cv.weights}
    assert chosen <= {tuple(np.round(c, 6)) for c in candidate_mixtures()}
    rms = np.sqrt(np.mean(plain.mean ** 2))
    diff = np.sqrt(np.mean((cv.mean - plain.mean) ** 2)) / rms
    assert diff < 3.0 * np.hypot(cv.noise_rms_rel, plain.noise_rms_rel), (diff, cv.noise_rms_rel,
                                                                          plain.noise_rms_rel)
    a, b = ibl_reference.blinn_phong(env.radiance.astype(np.float64), N, E, s)
    brute = 0.04 * a + b
    err = np.sqrt(np.mean((cv.mean[:, 0] - brute[:, 0]) ** 2)) / np.sqrt(np.mean(brute[:, 0] ** 2))
    # the brute force reads each texel at its centre: a few tenths of a percent at these lobe widths
    assert err < 3.0 * cv.noise_rms_rel + 0.005, (err, cv.noise_rms_rel)
    if gain is not None:
        assert cv.noise_rms_rel < gain * plain.noise_rms_rel, (cv.noise_rms_rel, plain.noise_rms_rel)


@pytest.mark.gpu
def test_a_plan_keeps_common_random_numbers_between_configurations(gl_ctx):
    """A direct row integrated with its reference's beta and mixture (`plan=`) sees the same directions: their
    difference is far less noisy than either (the report's direct rows rely on it)."""
    from lookdev.reference.montecarlo import MonteCarlo, difference_noise, techniques_for

    N, E = _points(160)
    ref_cfg, p = _cfg("bp-lambert:debug_view=specular"), full_params({"shininess": 30.0})
    row_cfg = _cfg("bp-lambert:normalization=linear,debug_view=specular")
    mc = MonteCarlo(gl_ctx, _sky())
    try:
        tech = techniques_for(ref_cfg, p)
        ref, _ = mc.integrate_converged(ref_cfg, p, N, E, 0.0, 64, 4, 4, tech)
        row, _ = mc.integrate_converged(row_cfg, p, N, E, 0.0, 64, 4, 4, tech, plan=ref)
    finally:
        mc.release()
    assert row.weights is ref.weights and row.beta is ref.beta
    assert difference_noise(row, ref) < 0.3 * min(row.noise_rms_rel, ref.noise_rms_rel)


@pytest.mark.gpu
def test_a_plan_of_the_wrong_shape_or_without_a_cosine_share_is_refused(gl_ctx):
    from lookdev.environment.image import Environment
    from lookdev.reference.montecarlo import MonteCarlo

    N, E = _points(40)
    cfg, p = _cfg("bp-lambert:debug_view=specular"), full_params({"shininess": 30.0})
    mc = MonteCarlo(gl_ctx, Environment.constant(1.0, 16, 32))
    try:
        with pytest.raises(ValueError, match="beta must be"):
            mc.integrate(cfg, p, N, E, batches=2, per_batch=8, beta=np.zeros((len(N), 2)))
        with pytest.raises(ValueError, match="beta must be"):
            mc.integrate(cfg, p, N, E, batches=2, per_batch=8, beta=np.full((len(N), 3), np.nan))
        no_cosine = np.tile([0.5, 0.0, 0.5, 0.0], (len(N), 1))
        with pytest.raises(ValueError, match="positive cosine share"):
            mc.integrate(cfg, p, N, E, batches=2, per_batch=8, weights=no_cosine)
        ok = mc.integrate(cfg, p, N, E, batches=2, per_batch=8, weights=np.tile([0.2, 0.2, 0.6, 0.0], (len(N), 1)))
        assert np.all(np.isfinite(ok.mean))
    finally:
        mc.release()
