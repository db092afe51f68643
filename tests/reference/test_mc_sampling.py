"""The Monte Carlo ground truth's direction samplers (shaders/reference/mc_sampling.glsl) against their pdfs: a
chi-square goodness-of-fit test of GPU samples over equal-solid-angle bins of the sphere (expected counts from the
pdf integrated per bin), as Mitsuba's ChiSquareTest checks its BSDF samplers; and the GLSL pdf against the pdf
written here from its formula. An estimator whose sampler and pdf disagree is biased; this catches it."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

pytestmark = pytest.mark.gpu

N_SAMPLES = 200_000
Z_BINS, PHI_BINS = 20, 40
INCLUDE = ["reference/mc_sampling.glsl"]


def lobe_pdf(L, E, s):
    """Solid-angle pdf of the normalised Blinn-Phong half-vector lobe around N = +z: p_h = (s+1)/(2 pi) (n.h)^s,
    p_L = p_h / (4 E.h) with h = (L + E)/|L + E| (0 where n.h <= 0 or E.h <= 0)."""
    h = L + E
    h = h / np.maximum(np.linalg.norm(h, axis=-1, keepdims=True), 1e-300)
    nh, eh = h[..., 2], np.sum(E * h, axis=-1)
    ok = (nh > 0.0) & (eh > 0.0)
    return np.where(ok, (s + 1.0) / (2.0 * np.pi) * np.maximum(nh, 0.0) ** s / (4.0 * np.where(ok, eh, 1.0)), 0.0)


def ggx_pdf(L, E, a):
    """Solid-angle pdf of the GGX half vectors around N = +z: p_h = D(h) n.h with D = a^2/(pi ((n.h)^2 (a^2 - 1)
    + 1)^2) (Walter et al. 2007 Eq 33), p_L = p_h / (4 E.h)."""
    h = L + E
    h = h / np.maximum(np.linalg.norm(h, axis=-1, keepdims=True), 1e-300)
    nh, eh = h[..., 2], np.sum(E * h, axis=-1)
    ok = (nh > 0.0) & (eh > 0.0)
    d = a * a / (np.pi * (nh * nh * (a * a - 1.0) + 1.0) ** 2)
    return np.where(ok, d * nh / (4.0 * np.where(ok, eh, 1.0)), 0.0)


def beckmann_pdf(L, E, a):
    """Solid-angle pdf of the Beckmann half vectors around N = +z: p_h = D(h) n.h with D = exp(-tan^2 / a^2) /
    (pi a^2 cos^4) (Walter et al. 2007 Eq 25), p_L = p_h / (4 E.h)."""
    h = L + E
    h = h / np.maximum(np.linalg.norm(h, axis=-1, keepdims=True), 1e-300)
    nh, eh = h[..., 2], np.sum(E * h, axis=-1)
    ok = (nh > 0.0) & (eh > 0.0)
    c2 = np.where(ok, nh * nh, 1.0)
    d = np.exp(-(1.0 - c2) / (c2 * a * a)) / (np.pi * a * a * c2 * c2)
    return np.where(ok, d * nh / (4.0 * np.where(ok, eh, 1.0)), 0.0)


# the pdf, written here from its formula, of each declared lobe's half-vector sampler (lookdev/registry/models.py
# SPECULAR sample_h / pdf_h, drawn through mc_sample_declared), as a function of the lobe's parameter
DECLARED_PDF = {"blinn_phong": lambda L, E, s: lobe_pdf(L, E, s),
                "ggx": lambda L, E, r: ggx_pdf(L, E, r * r),          # alpha = roughness^2
                "beckmann": lambda L, E, r: beckmann_pdf(L, E, r * r)}


def test_every_declared_lobe_has_a_pdf_here():
    from lookdev.registry.config import CHOICES

    assert set(DECLARED_PDF) == set(CHOICES["specular"])


def _declared(lobe: str, value: float, call: str, inputs: dict, ctx, out_components: int = 3):
    """eval_glsl of `call` in a program with the material's macros for the single-layer lobe `lobe` at its
    parameter `value` (mc_sample_declared / mc_pdf_declared read LOBE_SAMPLE_H / LOBE_PDF_H)."""
    from lookdev.registry.config import ShaderConfig, used_param_decls
    from lookdev.render.gpu_eval import eval_glsl

    cfg = ShaderConfig(has_env=True, light_count=0, specular=lobe)
    values = {cfg.variant("specular").roughness: value}
    return eval_glsl(["material/material.glsl"] + INCLUDE, call, inputs, cfg.defines(), ctx=ctx,
                     params=(used_param_decls(cfg), values), out_components=out_components)


def _draw(sampler: str, E, u, s, ctx):
    """Directions from `sampler`: a GLSL expression of E, u, s, or "declared:LOBE" (the lobe's own sampler)."""
    from lookdev.render.gpu_eval import eval_glsl

    n = len(u)
    if sampler.startswith("declared:"):
        return _declared(sampler.split(":")[1], s, "mc_sample_declared(vec3(0.0, 0.0, 1.0), E, u)",
                         {"E": np.tile(E, (n, 1)), "u": u}, ctx)
    return eval_glsl(INCLUDE, sampler, {"E": np.tile(E, (n, 1)), "u": u, "s": np.full(n, s)}, ctx=ctx)


def cosine_pdf(L, E, s):
    return np.maximum(L[..., 2], 0.0) / np.pi


def _bin_probabilities(pdf, E, s, sub=32):
    """The pdf integrated over each (z, phi) bin (equal solid angle: d omega = dz dphi), midpoint rule."""
    z = -1.0 + (np.arange(Z_BINS * sub) + 0.5) * 2.0 / (Z_BINS * sub)
    phi = (np.arange(PHI_BINS * sub) + 0.5) * 2.0 * np.pi / (PHI_BINS * sub)
    zz, pp = np.meshgrid(z, phi, indexing="ij")
    r = np.sqrt(1.0 - zz * zz)
    L = np.stack([r * np.cos(pp), r * np.sin(pp), zz], -1)
    dens = pdf(L, np.broadcast_to(E, L.shape), s) * (2.0 / (Z_BINS * sub)) * (2.0 * np.pi / (PHI_BINS * sub))
    return dens.reshape(Z_BINS, sub, PHI_BINS, sub).sum(axis=(1, 3))


def _histogram(L):
    z = np.clip(L[:, 2] / np.linalg.norm(L, axis=1), -1.0, 1.0 - 1e-12)
    phi = np.mod(np.arctan2(L[:, 1], L[:, 0]), 2.0 * np.pi)
    zi = np.minimum(((z + 1.0) * 0.5 * Z_BINS).astype(int), Z_BINS - 1)
    pi = np.minimum((phi / (2.0 * np.pi) * PHI_BINS).astype(int), PHI_BINS - 1)
    return np.bincount(zi * PHI_BINS + pi, minlength=Z_BINS * PHI_BINS).reshape(Z_BINS, PHI_BINS)


def _chi_square_p(observed, expected):
    """Pool the bins expecting fewer than 5 samples into one, then the chi-square p-value."""
    small = expected < 5.0
    obs = np.append(observed[~small], observed[small].sum())
    exp = np.append(expected[~small], expected[small].sum())
    keep = exp > 0.0
    assert np.all(obs[~keep] == 0), "samples where the pdf is zero"
    obs, exp = obs[keep], exp[keep]
    chi2 = np.sum((obs - exp) ** 2 / exp)
    return stats.chi2.sf(chi2, len(obs) - 1)


def _directions(theta_deg):
    t = np.radians(theta_deg)
    return np.array([np.sin(t), 0.0, np.cos(t)])


CASES = [("mc_sample_cos(vec3(0.0, 0.0, 1.0), u)", cosine_pdf, 1.0, 30.0)] + [
    ("mc_sample_lobe(vec3(0.0, 0.0, 1.0), E, u, s)", lobe_pdf, s, theta)
    for s in (2.0, 10.0, 60.0) for theta in (0.0, 40.0, 70.0)] + [
    (f"declared:{lobe}", DECLARED_PDF[lobe], x, theta)       # x: the lobe's parameter (shininess, roughness)
    for lobe, values in (("blinn_phong", (10.0, 60.0)), ("ggx", (0.45, 0.9)), ("beckmann", (0.45, 0.9)))
    for x in values for theta in (0.0, 40.0, 70.0)]          # roughness 0.45: alpha 0.2, the width of s = 48


@pytest.mark.parametrize("expr, pdf, s, theta", CASES,
                         ids=[f"{c[0].split(':')[1] if ':' in c[0] else c[1].__name__}-s{c[2]:g}-E{c[3]:g}"
                              for c in CASES])
def test_samples_follow_their_pdf(expr, pdf, s, theta, gl_ctx):
    rng = np.random.default_rng(int(s * 100 + theta))
    E = _directions(theta)
    u = rng.random((N_SAMPLES, 2))
    L = _draw(expr, E, u, s, gl_ctx)
    probabilities = _bin_probabilities(pdf, E, s).ravel()
    # a half vector facing away from E (E.h <= 0) reflects E below the horizon, where every BRDF is 0: the sampler
    # returns it and the pdf gives it 0 (a sub-probability density), so those samples form one more bin, expected
    # to hold the pdf's missing mass
    lost = pdf(L, np.broadcast_to(E, L.shape), s) == 0.0
    assert probabilities.sum() <= 1.0 + 2e-3
    assert np.all(L[lost, 2] <= 1e-6), "a sample the pdf misses above the horizon"
    observed = np.append(_histogram(L[~lost]).ravel(), lost.sum())
    expected = N_SAMPLES * np.append(probabilities, max(1.0 - probabilities.sum(), 0.0))
    p = _chi_square_p(observed, expected)
    assert p > 1e-3 / len(CASES), f"chi-square p = {p:.2e}"


@pytest.mark.parametrize("expr, pdf, drawn, tested", [
    ("mc_sample_lobe(vec3(0.0, 0.0, 1.0), E, u, s)", lobe_pdf, 10.0, 8.0),
    ("declared:ggx", DECLARED_PDF["ggx"], 0.4 ** 0.5, 0.44 ** 0.5),
    ("declared:beckmann", DECLARED_PDF["beckmann"], 0.4 ** 0.5, 0.44 ** 0.5)],
    ids=["blinn_phong", "ggx", "beckmann"])
def test_a_wrong_pdf_is_rejected(gl_ctx, expr, pdf, drawn, tested):
    """The test has power: the lobe's samples against the pdf of a lobe 10-20% wider fail."""
    rng = np.random.default_rng(1)
    E = _directions(40.0)
    u = rng.random((N_SAMPLES, 2))
    L = _draw(expr, E, u, drawn, gl_ctx)
    lost = pdf(L, np.broadcast_to(E, L.shape), tested) == 0.0
    probabilities = _bin_probabilities(pdf, E, tested).ravel()
    observed = np.append(_histogram(L[~lost]).ravel(), lost.sum())
    expected = N_SAMPLES * np.append(probabilities, max(1.0 - probabilities.sum(), 0.0))
    assert _chi_square_p(observed, expected) < 1e-6


@pytest.mark.parametrize("fn, pdf, s", [("mc_pdf_lobe", lobe_pdf, 2.0), ("mc_pdf_lobe", lobe_pdf, 60.0)] + [
    (f"declared:{lobe}", DECLARED_PDF[lobe], x) for lobe, values in (
        ("blinn_phong", (60.0,)), ("ggx", (0.1 ** 0.5, 0.6 ** 0.5)), ("beckmann", (0.1 ** 0.5, 0.6 ** 0.5)))
    for x in values])
def test_glsl_pdf_matches_its_formula(fn, pdf, s, gl_ctx):
    from lookdev.render.gpu_eval import eval_glsl

    rng = np.random.default_rng(2)
    n = 4096
    L = rng.normal(size=(n, 3))
    L /= np.linalg.norm(L, axis=1, keepdims=True)
    E = np.tile(_directions(40.0), (n, 1))
    L32 = L.astype(np.float32).astype(np.float64)
    if fn.startswith("declared:"):
        gpu = _declared(fn.split(":")[1], s, "mc_pdf_declared(vec3(0.0, 0.0, 1.0), E, L)", {"E": E, "L": L32},
                        gl_ctx, out_components=1)[:, 0]
    else:
        gpu = eval_glsl(INCLUDE, f"{fn}(vec3(0.0, 0.0, 1.0), E, L, s)", {"E": E, "L": L32, "s": np.full(n, s)},
                        out_components=1, ctx=gl_ctx)[:, 0]
    ref = pdf(L32, E.astype(np.float32).astype(np.float64), s)
    floor = 1e-3 * ref.max()
    assert np.max(np.abs(gpu - ref) / np.maximum(ref, floor)) < 1e-4


def _sunny_environment(h=64, w=128, sky=0.5, sun=2.0e4):
    """A uniform sky with a sun of two texels 45 degrees up (docs/conventions.md latlong: row h/4)."""
    from lookdev.environment.image import Environment

    rad = np.full((h, w, 3), sky, np.float32)
    rad[h // 4, w // 3: w // 3 + 2] = sun
    return Environment.from_array(rad, name="sunny test sky")


def test_bright_texels_are_the_sun_and_only_it():
    from lookdev.environment.latlong import texel_solid_angles
    from lookdev.reference.montecarlo import bright_texels

    env = _sunny_environment()
    lum = env.radiance @ np.array([0.2126, 0.7152, 0.0722])
    omega = texel_solid_angles(*lum.shape)[:, None]
    assert sorted(map(tuple, bright_texels(lum, omega))) == [(16, 42), (16, 43)]
    assert len(bright_texels(np.ones((32, 64)), texel_solid_angles(32, 64)[:, None])) == 0   # no compact source
    assert len(bright_texels(lum, omega, 1)) == 1 and len(bright_texels(lum, omega, 0)) == 0
    for bad in (-1, 2.5, True, "8"):
        with pytest.raises(ValueError, match="bright texels"):
            bright_texels(lum, omega, bad)


def _specular_points(n=300, seed=5):
    rng = np.random.default_rng(seed)
    N = rng.normal(size=(n, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    E = N + 0.8 * rng.normal(size=(n, 3))
    E /= np.linalg.norm(E, axis=1, keepdims=True)
    keep = np.sum(N * E, axis=1) > 0.2
    return N[keep], E[keep]


def test_summing_the_sun_is_unbiased_and_cuts_the_noise(gl_ctx, monkeypatch):
    """The Monte Carlo of the Eq 1 specular under a sunny sky against the independent brute-force texel sum
    (lookdev/reference/brute_force.py): within its noise with the sun summed texel by texel, and with a third of the
    noise of the same samples without the split (measured 1.0% against 3.1%; the sun left to sampling)."""
    from dataclasses import replace

    from lookdev.reference import brute_force as ibl_reference
    from lookdev.registry.config import parse_config
    from lookdev.reference import montecarlo
    from lookdev.report.errors import full_params

    env = _sunny_environment()
    N, E = _specular_points()
    s = 16.0
    p = full_params({"shininess": s, "f0": (0.04, 0.04, 0.04)})
    cfg = replace(parse_config("bp-lambert"), debug_view="specular", has_env=False, light_count=1)
    a, b = ibl_reference.blinn_phong(env.radiance.astype(np.float64), N, E, s)
    brute = 0.04 * a + b
    results = {}
    for split in (True, False):
        if not split:
            monkeypatch.setattr(montecarlo, "SUN_TEXELS", 0)
        mc = montecarlo.MonteCarlo(gl_ctx, env)
        try:
            assert len(mc.sampler.bright) == (2 if split else 0)
            results[split] = mc.integrate(cfg, p, N, E, batches=8, per_batch=64)
        finally:
            mc.release()
    split = results[True]
    err = np.sqrt(np.mean((split.mean - brute) ** 2)) / np.sqrt(np.mean(brute ** 2))
    # the brute force reads each texel at its centre: about 0.5% from the texel-wide sun at this lobe width
    assert err < 3.0 * split.noise_rms_rel + 0.01, (err, split.noise_rms_rel)
    assert results[False].noise_rms_rel > 2.0 * split.noise_rms_rel, (results[False].noise_rms_rel,
                                                                      split.noise_rms_rel)


def test_lobe_power_comes_from_the_lobe_declaration():
    from dataclasses import replace

    from lookdev.registry.config import parse_config
    from lookdev.report.errors import full_params
    from lookdev.reference.montecarlo import lobe_power, techniques_for
    from lookdev.shading.ggx import ggx_bp_power

    p = full_params({"shininess": 200.0, "roughness": 0.3})
    assert lobe_power(parse_config("bp-lambert"), p) == 200.0
    assert lobe_power(parse_config("bp-lambert:specular=ggx"), p) == pytest.approx(float(ggx_bp_power(0.3)))
    t = techniques_for(replace(parse_config("bp-lambert:specular=ggx"), has_env=False), p)
    assert t.lobe_s == pytest.approx(float(ggx_bp_power(0.3))) and t.lobe > t.env > t.cosine > 0.0
    assert techniques_for(replace(parse_config("bp-lambert"), debug_view="diffuse"), p).lobe == 0.0


class _Synthetic:
    """Stands in for MonteCarlo.integrate: batches of unit mean and per-batch spread `sigma` at 100 points."""

    def __init__(self, sigma):
        self.sigma = sigma
        self.calls = []

    def integrate(self, cfg, params, normals, eyes, techniques, batches, per_batch, seed, **plan):
        from lookdev.reference.montecarlo import MCResult

        self.calls.append(batches)
        rng = np.random.default_rng(seed)
        stack = 1.0 + self.sigma * rng.standard_normal((batches, 100, 3))
        return MCResult(stack.mean(axis=0), stack, batches * per_batch, 0.0, "synthetic")


@pytest.mark.parametrize("sigma, target, expect", [
    (0.04, 0.01, "stretched"),     # 16 batches needed, cap 12, stretch 24: converges past the cap
    (0.20, 0.01, "capped"),        # about 400 needed: stops at the cap
    (0.04, 0.0, "capped"),         # target 0 (common random numbers: exactly max_batches)
    (0.01, 0.01, "min"),           # converged at min_batches
])
def test_batch_cap_stretches_only_where_the_target_is_in_reach(sigma, target, expect):
    from lookdev.reference.montecarlo import MonteCarlo

    mc = MonteCarlo.__new__(MonteCarlo)
    fake = _Synthetic(sigma)
    mc.integrate = fake.integrate
    result, ok = MonteCarlo.integrate_converged(mc, None, {}, None, None, target, 16, 4, 12, stretch=2.0)
    batches = len(result.batches)
    if expect == "stretched":
        assert ok and 12 < batches <= 24
    elif expect == "capped":
        assert not ok and batches == 12 and result.projected_samples > 24 * 16
    else:
        assert ok and batches == 4 and result.projected_samples == 4 * 16


def test_the_integrator_samples_the_configuration_lobe():
    """A single-layer configuration's lobe technique is its lobe's declared sampler; the layered lobes are sampled
    as Blinn-Phong at their powers."""
    from lookdev.registry.config import parse_config
    from lookdev.reference.montecarlo import techniques_for

    for lobe, label in (("ggx", "GGX"), ("beckmann", "Beckmann"), ("blinn_phong", "Blinn-Phong")):
        t = techniques_for(parse_config(f"bp-lambert:specular={lobe}"), {"roughness": 0.3, "shininess": 64.0})
        assert t.lobe_declared == lobe and t.lobe > 0.0 and f"{label} sampler" in t.describe()
    assert techniques_for(parse_config("layered-bp-lambert"), {}).lobe_declared == ""


# the noise of the declared sampler over that of the Blinn-Phong lobe of the same width in its place, at most:
# GGX's tails (angle^-4) starve the Blinn-Phong sampler; Beckmann is nearly that Blinn-Phong lobe (Walter et al.
# 2007 section 5.2), measured 0.99
NOISE_RATIO = {"ggx": 0.8, "beckmann": 1.1}


@pytest.mark.parametrize("lobe", sorted(NOISE_RATIO))
def test_declared_sampling_converges_to_the_white_furnace(gl_ctx, lobe):
    """Under constant radiance the specular is the lobe's pre-integrated table (its `ambient` operation; the
    tables are checked against quadratures in tests/shading/test_ggx.py and test_beckmann.py): the integrator,
    drawing from the lobe's declared sampler, meets it within its own noise, and is no noisier than with the
    Blinn-Phong lobe of the same width in its place (NOISE_RATIO)."""
    from dataclasses import replace

    from lookdev.registry.config import parse_config, twin_call, uniform_scope
    from lookdev.environment.image import Environment
    from lookdev.report.errors import full_params
    from lookdev.reference.montecarlo import MonteCarlo, lobe_power, techniques_for
    from lookdev.shading.model import uniforms

    rng = np.random.default_rng(6)
    n = rng.normal(size=(600, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    e = n + 0.6 * rng.normal(size=(600, 3))
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    front = np.sum(n * e, axis=1) > 0.1
    n, e = n[front], e[front]
    cfg = replace(parse_config(f"bp-lambert:specular={lobe}"), debug_view="specular")
    p = full_params({"roughness": 0.2, "f0": (1.0, 1.0, 1.0)})
    mc = MonteCarlo(gl_ctx, Environment.constant(1.0, 64, 128))
    try:
        # the plain estimator (control_variate=False): with the albedo control variate a constant environment
        # has no variance left to compare the samplers by (test_albedo_control_variate_*)
        own = mc.integrate(cfg, p, n, e, batches=8, per_batch=64, control_variate=False)
        mu = np.sum(n * e, axis=1)
        with uniform_scope(uniforms(cfg, p)):
            table = np.asarray(twin_call(cfg, "specular", "ambient", NE=mu, f0=np.ones(3)))
        expected = p["specular_scale"] * table[:, 0]
        err = np.sqrt(np.mean((own.mean[:, 0] - expected) ** 2)) / np.sqrt(np.mean(expected ** 2))
        assert err < 3.0 * own.noise_rms_rel + 2e-3, (err, own.noise_rms_rel)
        bp = replace(techniques_for(cfg, p), lobe_declared="", lobe_s=lobe_power(cfg, p))
        other = mc.integrate(cfg, p, n, e, techniques=bp, batches=8, per_batch=64, control_variate=False)
        assert own.noise_rms_rel < NOISE_RATIO[lobe] * other.noise_rms_rel, (own.noise_rms_rel, other.noise_rms_rel)
    finally:
        mc.release()
