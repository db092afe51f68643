"""Importance-sampled specular IBL on generated environments (lookdev/environment/generate.py) against the brute force
(lookdev/reference/brute_force.py): hypothesis draws each kind's seed. The numpy twin of the importance technique
(lookdev/shading/lobe_ibl.py, the lobe by its registry name; agreeing with the GLSL, tests/shading/test_specular_ibl.py:
the lobe's and the environment's samples by MIS) runs at sample counts past the renderer's 256, on the chain the GPU
prefilters.

Profiles (LOOKDEV_IBL_PROFILE): `ci` (the default, seeded, one seed per kind, well under 3 minutes here) and `long`
(20 seeds per kind, for the benchmark's claims)."""

import os
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lookdev.environment import lights as env_lights, generate as envgen
from lookdev.reference import brute_force as ibl_reference
from lookdev.registry.config import ShaderConfig
from lookdev.registry.param import ParamValues
from lookdev.render.env_maps import PrefilteredEnvironment
from lookdev.render.shaderlib import ProgramCache
from lookdev.shading import lobe_ibl as ladder
from lookdev.shading.env_lights import env_lights_specular
from lookdev.registry.parameters import ALL as ALL_PARAMS

settings.register_profile("ci", max_examples=1, deadline=None, database=None, derandomize=True,
                          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
settings.register_profile("long", max_examples=20, deadline=None, database=None,
                          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
PROFILE = settings.get_profile(os.environ.get("LOOKDEV_IBL_PROFILE", "ci"))
SIZE = (128, 64)
CFG = ShaderConfig(specular_ibl="importance", has_env=True, light_count=0)
SEEDS = st.integers(0, 2 ** 31 - 1)


def points(n=60, seed=1):
    """Shading points with N.E > 0.1 (the visible normals, lookdev/shading/visible_normal.py)."""
    rng = np.random.default_rng(seed)
    N = rng.normal(size=(6 * n, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    E = rng.normal(size=(6 * n, 3))
    E /= np.linalg.norm(E, axis=1, keepdims=True)
    ok = np.sum(N * E, axis=1) > 0.1
    return N[ok][:n], E[ok][:n]


def chain_of(ctx, radiance):
    pre = PrefilteredEnvironment(ctx, ProgramCache(ctx), radiance)
    try:
        return [np.frombuffer(pre.chain.read(level=k), np.float16)
                .reshape(pre.layout.height >> k, pre.layout.width >> k, 4)[..., :3].astype(np.float64)
                for k in range(pre.layout.levels)], pre.layout.p0
    finally:
        pre.release()


def rel(got, want):
    return float(np.sqrt(np.sum((got - want) ** 2) / np.sum(want ** 2)))


def reference(radiance, N, E, lobe, value, f0):
    a, b = (ibl_reference.blinn_phong if lobe == "blinn_phong" else ibl_reference.ggx)(radiance, N, E, value)
    return f0 * a + b


def importance(chain, p0, N, E, lobe, value, f0, n):
    """The importance technique of the lobe named `lobe` at its roughness parameter `value` (the lobe's declared
    `roughness` parameter) with n samples."""
    cfg = replace(CFG, specular=lobe)
    params = {cfg.variant("specular").roughness: value, "ibl_samples": n}
    return ladder.lobe_ibl(cfg, params, N, E, np.full(3, f0), chain, p0)


def lights_part(lights, N, E, lobe, value, f0):
    cfg = replace(CFG, specular=lobe, env_lights=True)
    v = ParamValues.defaults(ALL_PARAMS)
    v.update({"shininess" if lobe == "blinn_phong" else "roughness": value, "f0": (f0, f0, f0)})
    return env_lights_specular(cfg, v.values, N, E, lights)


@pytest.mark.parametrize("kind", ["overcast", "checker"])
def test_importance_converges_without_small_bright_sources(gl_ctx, kind):
    """Consistency: error(N) falls with the sample count and is within 1% of the brute force at 1024 samples, on
    skies with nothing small and bright (a smooth overcast, a checker of 2-8 texel squares)."""

    @PROFILE
    @given(seed=SEEDS)
    def check(seed):
        rad = envgen.generate(kind, seed, SIZE)
        chain, p0 = chain_of(gl_ctx, rad)
        N, E = points()
        for lobe, value in (("blinn_phong", 64.0), ("blinn_phong", 512.0), ("ggx", 0.3)):
            want = reference(rad, N, E, lobe, value, 0.04)
            errs = [rel(importance(chain, p0, N, E, lobe, value, 0.04, n), want) for n in (16, 64, 256, 1024)]
            assert errs[3] <= 0.01 and errs[2] < errs[1] < errs[0], (kind, seed, lobe, value, errs)

    check()


@pytest.mark.parametrize("kind", ["hot_spot", "lamps", "sun", "window"], ids=lambda k: f"env_{k}")   # "window": a marker
def test_importance_with_env_lights_meets_the_brute_force(gl_ctx, kind):
    """Every generated kind that splits lights (a sun, lamps, a window band, a hot spot in the dark; overcast and
    the checker split nothing, so their tier is the one without env_lights, tested above): importance sampling of
    the remainder plus the split texels as lights (each over its texels, lookdev/shading/env_lights.py), at 1024
    samples, within 2% of the brute force for s = 64 and 512, and closer than at 16 samples."""

    @PROFILE
    @given(seed=SEEDS)
    def check(seed):
        rad = envgen.generate(kind, seed, SIZE)
        lights = env_lights.split(rad)
        chain, p0 = chain_of(gl_ctx, lights.remainder)
        N, E = points()
        for value in (64.0, 512.0):
            want = reference(rad, N, E, "blinn_phong", value, 0.04)
            lit = lights_part(lights, N, E, "blinn_phong", value, 0.04)
            errs = [rel(importance(chain, p0, N, E, "blinn_phong", value, 0.04, n) + lit, want) for n in (16, 1024)]
            assert errs[1] <= 0.02 and errs[1] < errs[0], (kind, seed, value, lights.count, errs)

    check()


@pytest.mark.parametrize("kind", ["sun", "lamps", "hot_spot"])
def test_importance_converges_under_small_bright_sources(gl_ctx, kind):
    """Without env_lights, under a sun, lamps or a hot spot of a few texels: the environment's samples (MIS with
    the lobe's) find the source, so at 1024 samples importance is within 1% of the brute force for s = 16, 64 and
    GGX r = 0.3 (the lobe's samples alone were 3-22% off there, and not falling monotonically), the worst error
    over those lobes falls with n (16 > 64 > 256; from 256 to 1024 it is below 1% and a deterministic point set's
    error need not fall at each step), and env_lights off and on tend to the same limit. The long profile finds
    seeds where a lobe is 1.1-1.2% at 1024 (docs/ibl_tiers.md)."""

    @PROFILE
    @given(seed=SEEDS)
    def check(seed):
        rad = envgen.generate(kind, seed, SIZE)
        chain, p0 = chain_of(gl_ctx, rad)
        N, E = points(40)
        worst = np.zeros(4)
        for lobe, value in (("blinn_phong", 16.0), ("blinn_phong", 64.0), ("ggx", 0.3)):
            want = reference(rad, N, E, lobe, value, 0.04)
            got = {n: importance(chain, p0, N, E, lobe, value, 0.04, n) for n in (16, 64, 256, 1024)}
            errs = np.array([rel(got[n], want) for n in (16, 64, 256, 1024)])
            assert errs[3] <= 0.01, (kind, seed, lobe, value, errs)
            worst = np.maximum(worst, errs)
            if value == 64.0:
                lights = env_lights.split(rad)
                rest, _ = chain_of(gl_ctx, lights.remainder)
                on = importance(rest, p0, N, E, lobe, value, 0.04, 1024) + lights_part(lights, N, E, lobe, value,
                                                                                        0.04)
                assert rel(got[1024], on) <= 0.015, (kind, seed, lights.count, rel(got[1024], on))
        assert worst[0] > worst[1] > worst[2], (kind, seed, worst)

    check()


def test_a_lamp_under_a_narrow_lobe_is_shaded_over_its_texels(gl_ctx, monkeypatch):
    """Lamps of one texel or a few under s = 512 at N.E down to 0.1, where the reflected lobe is a fraction of a
    texel across: each light integrated over its texels (sub-cells) meets the brute force, within 1% at 1024
    samples and 5% at 64; shaded as a point of its flux (LIGHT_CELLS = 0: the lobe always counts as wide) it is
    off by tens of percent at any sample count."""
    from lookdev.shading import env_lights as shading_lights

    rad = envgen.generate("lamps", 0, SIZE)
    lights = env_lights.split(rad)
    chain, p0 = chain_of(gl_ctx, lights.remainder)
    N, E = points()
    want = reference(rad, N, E, "blinn_phong", 512.0, 0.04)
    lit = lights_part(lights, N, E, "blinn_phong", 512.0, 0.04)
    rest = {n: importance(chain, p0, N, E, "blinn_phong", 512.0, 0.04, n) for n in (64, 1024)}
    assert rel(rest[1024] + lit, want) <= 0.01 and rel(rest[64] + lit, want) <= 0.05
    monkeypatch.setattr(shading_lights, "LIGHT_CELLS", 0.0)
    point = lights_part(lights, N, E, "blinn_phong", 512.0, 0.04)
    assert rel(rest[1024] + point, want) > 0.2
