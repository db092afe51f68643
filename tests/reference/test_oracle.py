"""A sphere rendered by the GPU against the numpy oracle render (lookdev/reference/oracle.py) of the same scene.

The GPU draws a subdivided icosphere with interpolated normals; the oracle intersects the exact sphere. Pixels
within two pixels of the silhouette are left out; elsewhere the relative difference must stay under 2e-3
(tessellation and normal interpolation of a 40,962-vertex sphere account for about 1e-4 of it).
"""

import numpy as np
import pytest

from lookdev import HDRI_DIR
from lookdev.environment import sh
from lookdev.environment.image import Environment, load_environment
from lookdev.mesh.load import sphere
from lookdev.reference.oracle import render_sphere
from lookdev.scene.scene import Light, Scene

pytestmark = pytest.mark.gpu
SIZE = (96, 96)
LIGHTS = [Light((0.6, 0.8, 0.4)), Light((-0.7, 0.1, 0.5), 0.5)]


@pytest.fixture(scope="module")
def renderer(gl_ctx):
    from lookdev.render.renderer import Renderer

    r = Renderer(gl_ctx)
    r.set_mesh(sphere(6))
    return r


def gpu_render(renderer, scene):
    renderer.render_hdr(scene, SIZE)
    return renderer.read_hdr(SIZE).astype(np.float64)


def interior(mask):
    inner = mask.copy()
    for axis in (0, 1):
        for shift in (-2, -1, 1, 2):
            inner &= np.roll(mask, shift, axis=axis)
    return inner


def compare(gpu, ref, mask, rtol=2e-3):
    inner = interior(mask)
    scale = np.maximum(np.abs(ref[inner]), 1e-3 * np.abs(ref[inner]).max())
    rel = np.abs(gpu[inner] - ref[inner]) / scale
    assert inner.sum() > 2000
    assert rel.max() < rtol, f"max relative difference {rel.max():.2e} at {np.unravel_index(rel.argmax(), rel.shape)}"


def make_scene(config, env, lights, **params):
    scene = Scene(config=config, environment=env, lights=lights, background=False, width=SIZE[0], height=SIZE[1])
    scene.params.update(params)
    return scene


@pytest.mark.parametrize("config", ["bp-lambert", "bp-oren-nayar", "layered-bp-lambert", "layered-bp-oren-nayar",
                                    "bp-on-full:sh_diffuse=exact", "bp-eon"])
def test_lights_and_constant_environment(renderer, config):
    env = Environment.constant(0.25)
    renderer.set_environment(env)
    # moderate lobes: a sharp lobe magnifies the 1e-5 normal error of the tessellated sphere
    scene = make_scene(config, "const", LIGHTS, shininess=40.0, coat_shininess=150.0, sigma=0.6,
                       base_color=(0.7, 0.5, 0.3))
    gpu = gpu_render(renderer, scene)
    cfg = renderer.frame_config(scene.shader_config(), scene)
    coeffs = sh.project(env.radiance, cfg.sh_bands)
    ref, mask = render_sphere(cfg, scene.params.values, scene.camera, LIGHTS, SIZE,
                              irradiance_bands=lambda n: sh.irradiance_bands(coeffs, n),
                              env_specular=lambda r, s: np.full(r.shape, 0.25))
    compare(gpu, ref, mask)


@pytest.mark.parametrize("config", ["bp-lambert", "bp-oren-nayar:sh_diffuse=eq28_29", "bp-fon:sh_diffuse=exact"])
def test_real_environment_sh_lighting_with_rotation(renderer, config):
    env = load_environment(HDRI_DIR / "courtyard.exr")
    renderer.set_environment(env)
    scene = make_scene(config, "courtyard", [], specular_scale=0.0, env_rotation=30.0, env_intensity=0.5)
    gpu = gpu_render(renderer, scene)
    cfg = renderer.frame_config(scene.shader_config(), scene)
    assert not cfg.has_specular and cfg.light_count == 0
    coeffs = sh.rotate_y(sh.project(env.radiance, cfg.sh_bands), 30.0) * 0.5
    ref, mask = render_sphere(cfg, scene.params.values, scene.camera, [], SIZE,
                              irradiance_bands=lambda n: sh.irradiance_bands(coeffs, n), env_specular=None)
    compare(gpu, ref, mask)
