"""diffuse_ibl = irradiance_map: the GPU table against its numpy twin, the lookup, and the rendered sphere against
the brute force."""

import numpy as np
import pytest

from lookdev.environment import latlong
from lookdev.environment.image import Environment
from lookdev.environment.irradiance import irradiance_table, lookup, table_source
from lookdev.render.env_maps import IrradianceMap
from lookdev.render.shaderlib import ProgramCache


def sky(h=64, w=128):
    d = latlong.texel_directions(h, w)
    sun = 200.0 * (np.sum((d - latlong.dir_from_uv(0.7, 0.3)) ** 2, axis=-1) < 0.01)[..., None]
    return (0.3 + 0.5 * np.maximum(d[..., 1:2], 0.0) + sun * np.array([1.0, 0.9, 0.7])).astype(np.float32)


def test_table_source_keeps_odd_environments_and_splits_small_ones():
    assert table_source(np.ones((512, 1024, 3), np.float32)).shape == (64, 128, 3)
    assert table_source(np.ones((75, 150, 3), np.float32)).shape == (75, 150, 3)     # odd: summed as it is
    assert table_source(np.ones((8, 16, 3), np.float32)).shape == (64, 128, 3)      # small: 8 x 8 sub-texels
    assert table_source(np.ones((15, 30, 3), np.float32)).shape == (75, 150, 3)     # k = ceil(128 / 30)
    rad = np.random.default_rng(2).uniform(0.0, 5.0, (4, 8, 3)).astype(np.float32)
    src = table_source(rad)
    np.testing.assert_array_equal(src[::16, ::16], rad)        # each texel's radiance on each of its sub-texels
    flux = lambda r: np.sum(r * np.repeat(latlong.texel_solid_angles(*r.shape[:2]), r.shape[1])
                            .reshape(r.shape[:2])[..., None], axis=(0, 1))
    np.testing.assert_allclose(flux(src), flux(rad), rtol=1e-6)


def test_numpy_table_of_a_constant_environment_is_pi():
    np.testing.assert_allclose(irradiance_table(np.full((16, 32, 3), 2.0)), 2.0 * np.pi, rtol=2e-2)
    # at the texel centres alone a 45-degree texel misses the clamped cosine by 5%; split, by under 0.1%
    for h, w in ((4, 8), (5, 10), (15, 30)):
        table = irradiance_table(table_source(np.full((h, w, 3), 2.0, np.float32)))
        np.testing.assert_allclose(table, 2.0 * np.pi, rtol=1e-3, err_msg=f"{w}x{h}")


@pytest.mark.parametrize("shape", [(64, 128), (8, 16)])
def test_gpu_table_matches_numpy(gl_ctx, shape):
    rad = sky(*shape)
    irr = IrradianceMap(gl_ctx, ProgramCache(gl_ctx), rad)
    try:
        gpu = irr.read()
    finally:
        irr.release()
    ref = irradiance_table(table_source(rad))
    assert np.all(np.isfinite(gpu))
    np.testing.assert_allclose(gpu, ref, rtol=2e-4, atol=1e-4 * ref.max())


def test_lookup_rotation_follows_the_environment():
    table = irradiance_table(sky())
    n = latlong.dir_from_uv(np.array([0.2, 0.7]), np.array([0.4, 0.6]))
    rotated = lookup(table, n @ latlong.rotation_y(30.0).T, rotation_deg=30.0)
    np.testing.assert_allclose(rotated, lookup(table, n), rtol=1e-9)


def test_sphere_matches_the_brute_force(gl_ctx):
    from lookdev.reference.ibl_measure import (
        Reference,
        Tier,
        measure,
        render,
        shading_points,
        sphere_renderer,
        sphere_scene,
    )

    env = Environment.from_array(sky(), "sky")
    r = sphere_renderer(env, gl_ctx, subdivisions=4)
    size = (48, 48)
    render(r, sphere_scene("bp-lambert", {}), size)
    ref = Reference(env.radiance, shading_points(r, sphere_scene("bp-lambert", {}), size))
    table = measure(r, ref, Tier("irradiance_map", "diffuse", "bp-lambert:diffuse_ibl=irradiance_map"), {}, size)
    sh3 = measure(r, ref, Tier("sh3", "diffuse", "bp-lambert"), {}, size)
    assert table["all"] < 0.02 and table["dark"] < 0.03
    assert sh3["all"] > 3 * table["all"]
