"""env_lights: the environment's brightest texels split off as exact lights (lookdev/environment/lights.py): the split is
exact, the GLSL sum matches its numpy twin for each lobe, and on a small sunny environment the split brings the
specular tiers to the brute force where they were far off without it."""

from dataclasses import replace

import moderngl
import numpy as np
import pytest

from lookdev.environment import lights as env_lights, latlong
from lookdev.registry.config import ShaderConfig, parse_config, used_param_decls
from lookdev.environment.image import Environment
from lookdev.errors import LookdevError
from lookdev.render.gpu_eval import eval_glsl
from lookdev.reference.ibl_measure import (
    Reference,
    Tier,
    measure,
    render,
    shading_points,
    sphere_renderer,
    sphere_scene,
)
from lookdev.registry.param import ParamValues
from lookdev.registry.config import twin_call
from lookdev.shading.env_lights import env_lights_specular
from lookdev.shading.model import _lobe_scope
from lookdev.registry.parameters import ALL as ALL_PARAMS

SUN = latlong.dir_from_uv(0.3, 0.42)


def sunny(h=64, w=128, sun=2.0e4, radius=0.05):
    """A sky brighter above, and a sun of a few texels (angular radius `radius`) near the horizon."""
    d = latlong.texel_directions(h, w)
    sky = 0.3 + 0.5 * np.maximum(d[..., 1:2], 0.0) + 0.1 * d[..., 0:1] * np.array([1.0, 0.6, 0.3])
    disc = (d @ SUN > np.cos(radius))[..., None] * sun * np.array([1.0, 0.9, 0.7])
    return (sky + disc).astype(np.float32)


def test_the_split_is_exact():
    rad = sunny()
    lights = env_lights.split(rad)
    h, w, _ = rad.shape
    omega = latlong.texel_solid_angles(h, w)[:, None, None]
    assert 0 < lights.count <= env_lights.MAX_LIGHTS
    # remainder + lights hold the environment's flux, texel by texel where a light sits
    flux = lights.remainder.astype(np.float64) * omega
    total = flux.reshape(-1, 3).sum(0) + lights.irradiance.sum(0)
    np.testing.assert_allclose(total, (rad * omega).reshape(-1, 3).sum(0), rtol=1e-5)
    np.testing.assert_allclose(lights.directions @ SUN, 1.0, atol=1 - np.cos(0.06))   # the sun's texels
    # the light texels are brought down to the lobe average, the others kept bit for bit
    mask = lights.mask
    assert np.array_equal(lights.remainder[~mask], rad[~mask])
    _, mean, _ = env_lights.light_texels(rad)
    np.testing.assert_allclose(lights.remainder[mask] @ env_lights.LUMINANCE, mean[mask], rtol=1e-4)
    # a few texels: one light each, no gathering
    assert lights.count == mask.sum()
    # a smooth sky has nothing that carries SHARE of the lobe; the remainder is the environment
    smooth = env_lights.split(sunny(sun=0.0))
    assert smooth.count == 0 and np.array_equal(smooth.remainder, sunny(sun=0.0))
    assert smooth.table().shape == (4, 1, 4)


def test_a_lamp_is_a_light_by_its_share_not_its_brightness():
    """A lamp of 3% of the environment's energy in 0.01% of its solid angle, beside a window band so bright that
    the lamp is below 16x the 99th-percentile luminance (the former rule): it carries most of the lobe centred
    on it, so its texels are lights; the dim sky's are not."""
    h, w = 128, 256
    d = latlong.texel_directions(h, w)
    omega = latlong.texel_solid_angles(h, w)[:, None]
    sky = np.full((h, w), 1.0)
    band = np.abs(d[..., 1]) < 0.06
    sky[band] = 80.0
    lamp_dir = latlong.dir_from_uv(0.3, 0.25)
    cap = d @ lamp_dir > np.cos(np.sqrt(1.0e-4 * 4.0 / 1.0))    # 0.01% of the sphere: 2 pi (1 - cos r) = 4 pi 1e-4
    energy = float((sky * omega).sum())
    sky[cap] = 0.03 * energy / float(omega.repeat(w, axis=1)[cap].sum())
    rad = np.repeat(sky[..., None], 3, axis=-1).astype(np.float32)
    lum = rad @ env_lights.LUMINANCE
    assert sky[cap].max() < 16.0 * np.quantile(lum, 0.99)      # the former rule would not have split it
    lights = env_lights.split(rad)
    assert lights.mask[cap].all()
    assert not lights.mask[~(band | cap)].any()
    omega3 = np.repeat(omega, w, axis=1)[..., None]
    np.testing.assert_allclose(lights.remainder.astype(np.float64).__mul__(omega3).sum((0, 1))
                               + lights.irradiance.sum(0), (rad * omega3).sum((0, 1)), rtol=1e-5)


@pytest.mark.parametrize("most", [10, 3])
def test_many_bright_texels_gather_into_at_most_max_lights(most):
    rng = np.random.default_rng(4)
    rad = np.full((32, 64, 3), 0.1, np.float32)
    rad.reshape(-1, 3)[rng.choice(32 * 64, 15, replace=False)] = rng.uniform(1e3, 1e4, (15, 1))  # 15 bright texels
    lights = env_lights.split(rad, most=most)
    assert lights.count == most
    omega = latlong.texel_solid_angles(32, 64)[:, None, None]
    total = (lights.remainder.astype(np.float64) * omega).reshape(-1, 3).sum(0) + lights.irradiance.sum(0)
    np.testing.assert_allclose(total, (rad * omega).reshape(-1, 3).sum(0), rtol=1e-5)   # still exact in flux
    np.testing.assert_allclose(np.linalg.norm(lights.directions, axis=1), 1.0, rtol=1e-12)
    # gathered into 8x8 blocks, still more than `most`: the brightest blocks are lights, the rest stays whole
    left = np.sum(lights.remainder @ env_lights.LUMINANCE >= 1e3)
    assert 0 < left < 15


def gpu_lights(ctx, cfg, lights, N, E, values):
    """The GLSL env_lights_specular of cfg at each (N, E) under the lights' table (gpu_eval.eval_glsl)."""
    table = lights.table()
    tex = ctx.texture((table.shape[1], table.shape[0]), 4, table.tobytes(), dtype="f4")
    tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
    try:
        tex.use(0)
        return eval_glsl(["material/material.glsl"], "env_lights_specular(N, E)", {"N": N, "E": E}, cfg.defines(),
                         uniforms={"t_env_lights": 0, "u_env_light_count": lights.count},
                         params=(used_param_decls(cfg), values), ctx=ctx)
    finally:
        tex.release()


@pytest.mark.parametrize("lobe,params", [("blinn_phong", {"shininess": 300.0}), ("ggx", {"roughness": 0.3})])
def test_gpu_matches_numpy(gl_ctx, lobe, params):
    lights = env_lights.split(sunny())
    rng = np.random.default_rng(2)
    N = rng.normal(size=(256, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    # eyes near the mirror direction of the sun, so that the lobes see it
    to_world = latlong.rotation_y(30.0)
    sun = to_world @ SUN
    E = 2.0 * (N @ sun)[:, None] * N - sun + rng.normal(size=(256, 3)) * 0.1
    E /= np.linalg.norm(E, axis=1, keepdims=True)
    cfg = ShaderConfig(specular=lobe, env_lights=True, has_env=True, light_count=0)
    values = ParamValues.defaults(ALL_PARAMS)
    values.update(dict(params, f0=(0.04, 0.5, 1.0), env_rotation=30.0, env_intensity=0.5))
    gpu = gpu_lights(gl_ctx, cfg, lights, N, E, values.values)
    ref = env_lights_specular(cfg, values.values, N, E, lights)
    assert np.all(np.isfinite(gpu)) and ref.max() > 1.0
    err = np.sqrt(np.mean((gpu - ref) ** 2) / np.mean(ref ** 2))
    assert err < 2e-3, err
    # a wrong rotation is a different image
    wrong = env_lights_specular(cfg, dict(values.values, env_rotation=31.0), N, E, lights)
    assert np.sqrt(np.mean((wrong - gpu) ** 2) / np.mean(ref ** 2)) > 20 * err


@pytest.mark.parametrize("lobe,params", [("blinn_phong", {"shininess": 512.0}), ("ggx", {"roughness": 0.1})])
def test_gpu_matches_numpy_over_gathered_blocks_under_a_narrow_lobe(gl_ctx, lobe, params):
    """Lights gathered into blocks (at most 3 lights: 2x2 or wider) and lobes narrower than a texel at grazing:
    the GLSL integrates each block texel by texel in sub-cells as its twin does (and that is not the point of the
    block's flux: the extent changes the image)."""
    lights = env_lights.split(sunny(sun=2.0e3, radius=0.12), most=3)
    assert lights.block >= 2 and lights.count == 3
    rng = np.random.default_rng(5)
    N = rng.normal(size=(256, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    to_world = latlong.rotation_y(30.0)
    sun = to_world @ SUN
    E = 2.0 * (N @ sun)[:, None] * N - sun + rng.normal(size=(256, 3)) * 0.03
    E /= np.linalg.norm(E, axis=1, keepdims=True)
    cfg = ShaderConfig(specular=lobe, env_lights=True, has_env=True, light_count=0)
    values = ParamValues.defaults(ALL_PARAMS)
    values.update(dict(params, f0=(0.04, 0.5, 1.0), env_rotation=30.0, env_intensity=0.5))
    gpu = gpu_lights(gl_ctx, cfg, lights, N, E, values.values)
    ref = env_lights_specular(cfg, values.values, N, E, lights)
    assert np.all(np.isfinite(gpu)) and ref.max() > 1.0
    err = np.sqrt(np.mean((gpu - ref) ** 2) / np.mean(ref ** 2))
    assert err < 2e-3, err
    point = sum(twin_call(cfg, "specular", "radiance", _lobe_scope(cfg, values.values, (len(N),)), N=N,
                          L=np.broadcast_to(to_world @ d, N.shape), E=E, f0=values.values["f0"]) * irr
                for d, irr in zip(lights.directions, lights.irradiance)) * 0.5
    assert np.sqrt(np.mean((point - ref) ** 2) / np.mean(ref ** 2)) > 20 * err


def test_env_lights_is_a_choice_of_an_environment_and_a_specular_lobe():
    cfg = parse_config("bp-lambert:env_lights=true")
    assert cfg.env_lights and cfg.defines()["ENV_LIGHTS"] == "1"
    assert not replace(cfg, has_env=False).canonical().env_lights
    # a layered material's lights are shaded through its coat (tests/shading/test_coat_lobes.py)
    assert parse_config("layered-bp-lambert:env_lights=true").canonical().env_lights
    with pytest.raises(LookdevError, match="env_lights"):
        parse_config("bp-lambert:env_lights=sun")


SIZE = (40, 40)


@pytest.fixture(scope="module")
def sunny_sphere(gl_ctx):
    env = Environment.from_array(sunny(), "sunny")
    r = sphere_renderer(env, gl_ctx, subdivisions=4)
    render(r, sphere_scene("bp-lambert", {}), SIZE)
    points = shading_points(r, sphere_scene("bp-lambert", {}), SIZE)
    return r, Reference(env.radiance, points)


def test_with_nothing_split_the_tier_is_the_image_without_it(gl_ctx):
    """A smooth sky has no light texel: env_lights = true renders the same image as without it, for importance
    sampling and the split sum (the chain is the environment's, the lights' loop runs zero times)."""
    rad = sunny(sun=0.0)
    assert env_lights.split(rad).count == 0
    r = sphere_renderer(Environment.from_array(rad, "smooth"), gl_ctx, subdivisions=3)
    for tier in ("bp-lambert:specular_ibl=importance", "bp-lambert:specular_ibl=split_sum",
                 "bp-lambert:specular=ggx,specular_ibl=importance"):
        params = {"shininess": 200.0, "ibl_samples": 32}
        off = render(r, sphere_scene(tier + ",debug_view=specular", params), SIZE)
        on = render(r, sphere_scene(tier + ",env_lights=true,debug_view=specular", params), SIZE)
        assert off.max() > 0.0
        np.testing.assert_array_equal(on, off)


@pytest.mark.parametrize("s,f0", [(16.0, 0.04), (512.0, 0.04), (64.0, 1.0)])
def test_the_split_meets_the_brute_force_under_a_sun(sunny_sphere, s, f0):
    """Importance sampling of the remainder plus the exact sun is within 5% of the brute force where, without the
    split, it is several times further off."""
    r, ref = sunny_sphere
    params = {"shininess": s, "f0": (f0, f0, f0)}
    tier = "bp-lambert:specular_ibl=importance"
    split = measure(r, ref, Tier("split", "specular", tier + ",env_lights=true", (("ibl_samples", 64),)),
                    params, SIZE)
    whole = measure(r, ref, Tier("whole", "specular", tier, (("ibl_samples", 64),)), params, SIZE)
    assert split["all"] < 0.05, split
    assert whole["all"] > 3 * split["all"], (whole, split)
