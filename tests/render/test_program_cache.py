"""Values never recompile; a structural change selects a cached program, compiling it once."""

import numpy as np
import pytest

from lookdev.environment.image import Environment
from lookdev.mesh.load import sphere
from lookdev.scene.scene import Light, Scene

pytestmark = pytest.mark.gpu
SIZE = (32, 32)


def test_value_changes_never_recompile(gl_ctx):
    from lookdev.render.renderer import Renderer

    r = Renderer(gl_ctx)
    r.set_mesh(sphere(2))
    r.set_environment(Environment.constant(0.5))
    scene = Scene(config="layered-bp-oren-nayar", lights=[Light((0, 1, 1))], width=SIZE[0], height=SIZE[1])
    r.render_hdr(scene, SIZE)
    compiled = r.programs.compile_count
    for name, value in [("shininess", 500.0), ("base_color", (0.1, 0.9, 0.2)), ("coat_ior", 1.33),
                        ("coat_absorption", (0.3, 0.1, 0.0)), ("env_rotation", 45.0), ("exposure", 2.0),
                        ("light_intensity", 10.0), ("background_blur", 0.5)]:
        scene.params.set(name, value)
        r.render_hdr(scene, SIZE)
    assert r.programs.compile_count == compiled

    scene.config = "layered-bp-oren-nayar:absorption=linear"
    r.render_hdr(scene, SIZE)
    assert r.programs.compile_count == compiled + 1
    scene.config = "layered-bp-oren-nayar"
    r.render_hdr(scene, SIZE)
    assert r.programs.compile_count == compiled + 1     # back to a cached program


def test_scene_without_environment_does_no_environment_work(gl_ctx):
    from lookdev.render.renderer import Renderer

    r = Renderer(gl_ctx)
    r.set_mesh(sphere(2))
    r.set_environment(None)
    scene = Scene(environment=None, lights=[Light((0, 1, 1))], width=SIZE[0], height=SIZE[1])
    r.render_hdr(scene, SIZE)
    cfg = r.frame_config(scene.shader_config(), scene)
    assert not cfg.has_env and "env_rotation" not in cfg.used_params()
    assert r._tables == {}                  # no pre-integrated table (AmbientBRDF) was built or uploaded


def test_environment_work_is_done_once(gl_ctx):
    from lookdev.render.renderer import Renderer

    r = Renderer(gl_ctx)
    r.set_mesh(sphere(2))
    r.set_environment(Environment.constant(0.5))
    scene = Scene(width=SIZE[0], height=SIZE[1])
    assert not r.env.is_prefiltered and r.env.sh_projections == 0   # nothing before the first frame needs it
    for rotation in (0.0, 10.0, 20.0):
        scene.params.set("env_rotation", rotation)
        r.render_hdr(scene, SIZE)
    assert r.env.sh_projections == 1 and r.env.is_prefiltered


def test_gbuffer_reuse_matches_a_fresh_render(gl_ctx):
    from lookdev.render.renderer import Renderer

    def fresh(scene):
        r = Renderer(gl_ctx)
        r.set_mesh(sphere(3))
        r.set_environment(Environment.constant(0.5))
        r.render_hdr(scene, SIZE)
        return r.read_hdr(SIZE)

    r = Renderer(gl_ctx)
    r.set_mesh(sphere(3))
    r.set_environment(Environment.constant(0.5))
    scene = Scene(lights=[Light((0, 1, 1))], width=SIZE[0], height=SIZE[1])
    r.render_hdr(scene, SIZE)
    scene.params.set("base_color", (0.2, 0.4, 0.9))   # a value change: the G-buffer is reused
    r.render_hdr(scene, SIZE)
    np.testing.assert_array_equal(r.read_hdr(SIZE), fresh(scene))
    scene.camera.yaw, scene.camera.distance = 40.0, 2.5   # a camera change: the G-buffer is redrawn
    r.render_hdr(scene, SIZE)
    np.testing.assert_array_equal(r.read_hdr(SIZE), fresh(scene))
