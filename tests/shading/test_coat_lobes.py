"""The specular IBL tiers and env_lights at a layered material's lobes (shaders/material/coat_lobes.glsl,
coat_lights.glsl; numpy twin lookdev/shading/coat_lobes.py): the paper's split sum is the code it generalises, bit
for bit in numpy; every tier is the split sum under a constant environment; the GLSL matches its twin for every
tier, with and without env_lights, per layer; a wrong transmission factor on the lights is caught."""

from __future__ import annotations

from dataclasses import replace

import moderngl
import numpy as np
import pytest

from lookdev.environment import latlong
from lookdev.environment import lights as env_lights
from lookdev.errors import LookdevError
from lookdev.registry.config import CHOICES, CONFIGS, parse_config, used_param_decls
from lookdev.registry.param import ParamValues
from lookdev.registry.parameters import ALL as ALL_PARAMS
from lookdev.render.env_maps import PrefilteredEnvironment
from lookdev.render.gpu_eval import eval_glsl
from lookdev.render.shaderlib import ProgramCache
from lookdev.shading import layered as ly
from lookdev.shading import model
from lookdev.shading.specular_ibl import chain_sample, lod_for_phong

LAYERED = replace(CONFIGS["layered-bp-lambert"][0], has_env=True, light_count=0)
SUN = latlong.dir_from_uv(0.3, 0.42)
PARAMS = {"base_ior": 1.9, "coat_absorption": (0.05, 0.3, 1.0), "coat_shininess": 300.0, "shininess": 40.0,
          "ibl_samples": 16}


def _values(**extra):
    values = ParamValues.defaults(ALL_PARAMS)
    values.update({**PARAMS, **extra})
    return {k: np.asarray(v, np.float64) for k, v in values.values.items()}


def sunny(h=64, w=128, sun=2.0e4):
    """A sky brighter above and a sun of a few texels (tests/environment/test_env_lights.py's)."""
    d = latlong.texel_directions(h, w)
    sky = 0.3 + 0.5 * np.maximum(d[..., 1:2], 0.0) + 0.1 * d[..., 0:1] * np.array([1.0, 0.6, 0.3])
    disc = (d @ SUN > np.cos(0.05))[..., None] * sun * np.array([1.0, 0.9, 0.7])
    return (sky + disc).astype(np.float32)


def _random_chain(levels=6, h=32, w=64, seed=3):
    rng = np.random.default_rng(seed)
    return [rng.uniform(0.1, 3.0, (max(h >> k, 1), max(w >> k, 1), 3)) for k in range(levels)]


def _directions(n=256, seed=2, towards=None):
    rng = np.random.default_rng(seed)
    N = rng.normal(size=(n, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    if towards is None:
        E = N + 0.8 * rng.normal(size=(n, 3))
    else:   # eyes near the mirror direction of `towards`, so that the lobes see it
        E = 2.0 * (N @ towards)[:, None] * N - towards + 0.15 * rng.normal(size=(n, 3))
    E /= np.linalg.norm(E, axis=1, keepdims=True)
    return N, E


def _no_sh(n):
    return np.zeros((9,) + np.shape(n)[:-1] + (3,))


def _chain_lookup(chain, p0):
    def env_specular(R, s):
        s = np.broadcast_to(np.asarray(s, np.float64), (len(R),))
        return chain_sample(chain, R, lod_for_phong(0.25 * s, p0, float(len(chain) - 1)))
    return env_specular


def _specular(cfg, p, N, E, chain=None, lights=None, env_specular=None):
    cfg = replace(cfg, debug_view="specular")
    return model.ibl(cfg, p, N, E, _no_sh, env_specular, chain=chain, lights=lights)


@pytest.mark.parametrize("solo", CHOICES["layer_solo"])
def test_the_paper_split_sum_is_the_code_it_generalises(solo):
    """split_sum_classic through the ladder is the layered IBL it replaced (ambient x env_specular per lobe)."""
    cfg = replace(LAYERED, layer_solo=solo)
    N, E = _directions()
    chain, p0, p = _random_chain(), 2000.0, _values()
    got = _specular(cfg, p, N, E, chain=(chain, p0))
    want = _specular(cfg, p, N, E, env_specular=_chain_lookup(chain, p0))
    assert np.max(np.abs(want)) > 0.0
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("mode", CHOICES["specular_ibl"])
@pytest.mark.parametrize("config", ["layered-bp-lambert", "layered-bp-oren-nayar"])
def test_every_tier_is_the_split_sum_under_a_constant_environment(mode, config):
    """Under a constant environment the chain is constant and every tier integrates each lobe exactly: the
    coat's R(N.E, s_c, F0(n1)) c and the bottom's through the coat k Ab F_b R(N.E, s, 1) c."""
    cfg = replace(CONFIGS[config][0], has_env=True, light_count=0, specular_ibl=mode)
    c = np.array([0.7, 1.1, 1.6])
    chain = [np.broadcast_to(c, (max(32 >> k, 1), max(64 >> k, 1), 3)).copy() for k in range(6)]
    N, E = _directions()
    p = _values(ibl_samples=8)
    got = _specular(cfg, p, N, E, chain=(chain, 2000.0))
    want = _specular(replace(cfg, specular_ibl="split_sum_classic"), p, N, E,
                     env_specular=lambda R, s: np.broadcast_to(c, R.shape))
    np.testing.assert_allclose(got, want, rtol=2e-3, atol=1e-7)


def gpu_material_ibl(ctx, cfg, radiance, N, E, values, split=False, extra=None):
    """The GLSL material_ibl of cfg at each (N, E): on radiance's prefiltered chain, or with split = True on the
    chain of env_lights' remainder beside the lights' table; returns the output, the chain read back (its levels,
    p0) and the EnvLights (or None)."""
    lights = env_lights.split(radiance) if split else None
    pre = PrefilteredEnvironment(ctx, ProgramCache(ctx), lights.remainder if split else radiance)
    table = (lights or env_lights.split(np.ones((8, 16, 3), np.float32))).table()
    tex = ctx.texture((table.shape[1], table.shape[0]), 4, table.tobytes(), dtype="f4")
    tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
    try:
        pre.chain.use(0)
        tex.use(1)
        pre.env_samples.use(2)          # importance's luminance samples of the chain's level 0
        out = eval_glsl(["material/material.glsl"], "material_ibl(N, E)", {"N": N, "E": E}, cfg.defines(),
                        uniforms={"t_env_prefiltered": 0, "u_env_p0": pre.layout.p0,
                                  "u_env_max_lod": pre.layout.max_lod, "t_env_lights": 1,
                                  "u_env_light_count": lights.count if split else 0, "t_env_samples": 2,
                                  **(extra or {})},
                        params=(used_param_decls(cfg), {k: v.tolist() for k, v in values.items()}), ctx=ctx,
                        tables=True)
        chain = [np.frombuffer(pre.chain.read(level=k), np.float16)
                 .reshape(pre.layout.height >> k, pre.layout.width >> k, 4)[..., :3].astype(np.float64)
                 for k in range(pre.layout.levels)]
        return out, (chain, pre.layout.p0), lights
    finally:
        tex.release()
        pre.release()


def _rel(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2) / np.mean(b ** 2)))


@pytest.mark.gpu
@pytest.mark.parametrize("lights", [False, True])
@pytest.mark.parametrize("mode", CHOICES["specular_ibl"])
def test_gpu_matches_numpy_for_every_tier(gl_ctx, mode, lights):
    cfg = replace(LAYERED, specular_ibl=mode, env_lights=lights, debug_view="specular")
    N, E = _directions(towards=SUN)
    p = _values()
    gpu, chain, split = gpu_material_ibl(gl_ctx, cfg, sunny(), N, E, p, split=lights)
    ref = _specular(cfg, p, N, E, chain=chain, lights=split)
    assert np.all(np.isfinite(gpu)) and np.all(gpu >= 0.0) and ref.max() > 0.0
    err = _rel(gpu, ref)
    assert err < 3e-3, err
    if lights:
        # the lights carry the sun: without them the image is far off
        without = _specular(replace(cfg, env_lights=False), p, N, E, chain=chain)
        assert _rel(without, gpu) > 20 * err


@pytest.mark.gpu
@pytest.mark.parametrize("config", ["layered-bp-lambert", "layered-bp-oren-nayar"])
def test_gpu_whole_material_with_the_best_tiers(gl_ctx, config):
    """The whole material (diffuse included, SH of a sky) with importance sampling and env_lights."""
    from lookdev.environment import sh

    cfg = replace(parse_config(config + ":specular_ibl=importance,env_lights=true,layered_ibl=refracted"),
                  has_env=True, light_count=0)
    N, E = _directions(towards=SUN)
    p = _values()
    coeffs = np.zeros((9, 3))
    coeffs[0], coeffs[2], coeffs[4] = (150.0, 140.0, 120.0), 40.0, 20.0   # a sky as bright as the glints
    u_sh = [tuple(float(c) for c in row) for row in sh.prescaled(coeffs)]
    gpu, chain, split = gpu_material_ibl(gl_ctx, cfg, sunny(), N, E, p, split=True, extra={"u_sh": u_sh})
    ref = model.ibl(cfg, p, N, E, lambda n: sh.irradiance_bands(coeffs, n), None, chain=chain, lights=split)
    assert split.count > 0 and ref.max() > 0.0
    assert _rel(gpu, ref) < 3e-3
    # the diffuse matters here: without the SH the image is far off
    dark = model.ibl(cfg, p, N, E, _no_sh, None, chain=chain, lights=split)
    assert _rel(dark, gpu) > 0.05


@pytest.mark.gpu
@pytest.mark.parametrize("solo", ["top", "bottom"])
def test_a_wrong_transmission_on_the_lights_is_caught(gl_ctx, solo, monkeypatch):
    """Each layer's lights on their own against the twin; the twin with the top interface crossed once instead of
    twice (T(N.E) left out of the bottom's lights), or the coat's absorption left out, is far from the GPU."""
    cfg = replace(LAYERED, env_lights=True, layer_solo=solo, debug_view="specular")
    N, E = _directions(towards=SUN)
    p = _values()
    gpu, chain, split = gpu_material_ibl(gl_ctx, cfg, sunny(), N, E, p, split=True)
    ref = _specular(cfg, p, N, E, chain=chain, lights=split)
    err = _rel(gpu, ref)
    assert err < 3e-3, err
    if solo == "bottom":
        once = ly.top_transmission_exact
        monkeypatch.setattr(ly, "top_transmission_exact",
                            lambda n1, nl, ne: once(n1, nl, ne) / ly.top_transmittance(np.maximum(ne, 1e-4), n1))
        monkeypatch.setattr(ly, "bottom_fresnel_exact",
                            lambda n1, n2, nl, ne, lh: ly.top_transmittance(nl, n1) * ly.fresnel_dielectric(
                                ly.refracted_cos(lh, n1), n2 / n1))
        wrong = _specular(cfg, p, N, E, chain=chain, lights=split)
        assert _rel(wrong, gpu) > 10 * err
        monkeypatch.undo()
        wrong = _specular(cfg, dict(p, coat_absorption=np.zeros(3)), N, E, chain=chain, lights=split)
        assert _rel(wrong, gpu) > 10 * err


SIZE = (40, 40)


@pytest.mark.gpu
def test_layered_lights_with_nothing_split_are_the_image_without_them(gl_ctx):
    """A smooth sky has no light texel: a layered material with env_lights renders the image without it (the
    remainder is the environment, its SH and irradiance table the environment's, the loop runs zero times)."""
    from lookdev.environment.image import Environment
    from lookdev.reference.ibl_measure import render, sphere_renderer, sphere_scene

    rad = sunny(sun=0.0)
    assert env_lights.split(rad).count == 0
    r = sphere_renderer(Environment.from_array(rad, "smooth"), gl_ctx, subdivisions=3)
    for tier in ("layered-bp-lambert:specular_ibl=importance", "layered-bp-oren-nayar:specular_ibl=split_sum,"
                 "diffuse_ibl=irradiance_map,layered_ibl=refracted,sh_diffuse=bent"):
        off = render(r, sphere_scene(tier, {"ibl_samples": 32}), SIZE)
        on = render(r, sphere_scene(tier + ",env_lights=true", {"ibl_samples": 32}), SIZE)
        assert off.max() > 0.0
        np.testing.assert_array_equal(on, off)


@pytest.mark.gpu
@pytest.mark.parametrize("preset", ["lacquer", "skin"])
def test_a_sun_through_the_coat_meets_the_monte_carlo_reference(gl_ctx, preset):
    """The whole preset material under a small sunny environment: the best tiers (importance + env_lights +
    refracted on the irradiance table, bent for the Oren-Nayar bottom) near the Monte Carlo reference of its
    BRDF, the paper's tiers far off."""
    import tomllib

    from lookdev.environment.image import Environment
    from lookdev.reference.ibl_measure import render, shading_points, sphere_renderer, sphere_scene
    from lookdev.reference.mc_techniques import techniques_for
    from lookdev.reference.montecarlo import MonteCarlo
    from lookdev.report.errors import full_params
    from lookdev.scene.presets import preset_path

    data = tomllib.loads(preset_path(preset).read_text())
    config, params = data["config"], dict(data["params"])
    env = Environment.from_array(sunny(h=256, w=512, sun=3.0e3), "sunny")
    r = sphere_renderer(env, gl_ctx, subdivisions=4)
    render(r, sphere_scene("bp-lambert", {}), SIZE)
    points = shading_points(r, sphere_scene("bp-lambert", {}), SIZE)
    p = full_params(tuple(params.items()))
    mc_cfg = parse_config(config).specialise(has_env=False, light_count=1, params=p)
    mc = MonteCarlo(gl_ctx, env, r.programs, bright=512)
    try:
        ref, _ = mc.integrate_converged(mc_cfg, p, points.normals, points.eyes, 0.01, 64, 4, 64,
                                        techniques_for(mc_cfg, p))
    finally:
        mc.release()
    best = (config + ":specular_ibl=importance,env_lights=true,diffuse_ibl=irradiance_map,layered_ibl=refracted"
            + (",sh_diffuse=bent" if parse_config(config).is_oren_nayar else ""))
    errors = {}
    for name, tier in (("best", best), ("paper", config)):
        got = render(r, sphere_scene(tier, {**params, "ibl_samples": 64}), SIZE)[points.mask]
        errors[name] = _rel(got, ref.mean)
    # measured 2.6% (lacquer) and 4.6% (skin: the Oren-Nayar bottom's own diffuse IBL) against 37% and 37%
    assert errors["best"] < 0.06 and errors["paper"] > 5 * errors["best"], errors


def test_the_single_layer_twin_takes_the_ladder_and_the_lights_too():
    """model.ibl with a chain: the single layer's k x (the ladder + env_lights_specular), as material_ibl sums."""
    from lookdev.shading.env_lights import env_lights_specular
    from lookdev.shading.lobe_ibl import lobe_ibl

    cfg = replace(CONFIGS["bp-lambert"][0], has_env=True, light_count=0, specular_ibl="split_sum",
                  env_lights=True, debug_view="specular")
    N, E = _directions(towards=SUN)
    chain, p0 = _random_chain(), 2000.0
    lights = env_lights.split(sunny())
    p = _values(specular_scale=0.7, f0=(0.04, 0.5, 1.0))
    got = model.ibl(cfg, p, N, E, _no_sh, None, chain=(chain, p0), lights=lights)
    f0 = np.array([0.04, 0.5, 1.0])
    want = 0.7 * (lobe_ibl(cfg, p, N, E, f0, chain, p0) + env_lights_specular(cfg, p, N, E, lights))
    np.testing.assert_allclose(got, want, rtol=1e-12)
    with pytest.raises(LookdevError, match="without env_lights"):
        model.ibl(replace(cfg, env_lights=False), p, N, E, _no_sh, None, chain=(chain, p0), lights=lights)
