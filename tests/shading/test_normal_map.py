"""Tangent-space normal maps: tangent frames, the mapped normal and its N.E < 0 fix (numpy), and the done-when
test: a flat square with a constant normal map encoding a 30 degree tilt shades like the square tilted by 30
degrees, under a directional light and under an environment, on the GPU and in numpy."""

import math

import numpy as np
import pytest
import trimesh

from lookdev.maps.spec import MapSpec, map_from_table
from lookdev.mesh.parts import tangents
from lookdev.shading import normal_map
from tests.maps.test_maps import flat_square, render

TILT = math.radians(30.0)
N_TILTED = np.array([math.sin(TILT), 0.0, math.cos(TILT)])      # the square's +Z normal turned 30 deg about +Y


def constant_normal_map(path, n, directx=False, size=8):
    from lookdev.io.images import write_exr_atomic

    texel = normal_map.encode(n) * (np.array([1.0, -1.0, 1.0]) if directx else 1.0) + ([0, 1, 0] if directx else 0)
    write_exr_atomic(path, np.ascontiguousarray(np.broadcast_to(texel, (size, size, 3)), np.float32))


def square(tilted=False, w=2.0, h=2.0):
    from lookdev.mesh.load import from_trimesh

    v = np.array([[-w / 2, -h / 2, 0], [w / 2, -h / 2, 0], [w / 2, h / 2, 0], [-w / 2, h / 2, 0]], np.float64)
    if tilted:
        c, s = math.cos(TILT), math.sin(TILT)
        v = v @ np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])   # rotate about +Y: +Z goes to N_TILTED
    m = trimesh.Trimesh(vertices=v, faces=[[0, 1, 2], [0, 2, 3]], process=False)
    m.visual = trimesh.visual.TextureVisuals(uv=np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]]))
    return from_trimesh(m, "tilted" if tilted else "square")


def far_scene(**kw):
    """A distant camera on +Z with a narrow field of view: the view vector is +Z within 0.1 degree everywhere,
    so the tilted square and the mapped flat one see the same E."""
    from lookdev.scene.scene import Light, Scene

    scene = Scene(width=48, height=48, **kw)
    scene.camera.yaw = scene.camera.pitch = 0.0
    scene.camera.distance, scene.camera.fov_y = 400.0, 0.1
    scene.set_lights([Light((0.5, 0.3, 1.0))])
    return scene


# -- numpy -----------------------------------------------------------------------------------------------------
def test_tangents_follow_increasing_u_with_the_handedness_of_v():
    m = flat_square()
    frame = tangents(m.positions, m.normals, m.uvs, m.indices)
    np.testing.assert_allclose(frame, np.tile([1.0, 0.0, 0.0, 1.0], (4, 1)), atol=1e-6)
    mirrored = tangents(m.positions, m.normals, m.uvs * [1.0, -1.0], m.indices)      # v flipped: B = -Y
    np.testing.assert_allclose(mirrored[:, 3], -1.0)


def test_tangents_of_a_sphere_are_unit_and_orthogonal_to_the_normal():
    ico = trimesh.creation.uv_sphere(count=[16, 16])
    uv = np.asarray(ico.visual.uv) if hasattr(ico.visual, "uv") else None
    p = np.asarray(ico.vertices)
    n = p / np.linalg.norm(p, axis=1, keepdims=True)
    if uv is None:
        uv = np.c_[np.arctan2(p[:, 0], p[:, 2]) / (2 * np.pi) + 0.5, np.arccos(np.clip(n[:, 1], -1, 1)) / np.pi]
    frame = tangents(p, n, uv, np.asarray(ico.faces))
    np.testing.assert_allclose(np.linalg.norm(frame[:, :3], axis=1), 1.0, atol=1e-5)
    assert np.abs((frame[:, :3] * n).sum(1)).max() < 1e-5
    assert np.isfinite(frame).all() and set(np.unique(frame[:, 3])) <= {-1.0, 1.0}


def test_the_mapped_normal_of_an_encoded_tilt_is_the_tilt():
    texel = normal_map.encode(N_TILTED)
    N, T = np.array([[0.0, 0.0, 1.0]]), np.array([[1.0, 0.0, 0.0]])
    np.testing.assert_allclose(normal_map.mapped_normal(N, T, np.array([1.0]), texel[None])[0], N_TILTED, atol=1e-12)
    dx = normal_map.encode([0.0, -0.5, 1.0]) * [1, -1, 1] + [0, 1, 0]          # DirectX stores -Y in green
    np.testing.assert_allclose(normal_map.mapped_normal(N, T, np.array([1.0]), dx[None], green_sign=-1.0)[0],
                               normal_map.mapped_normal(N, T, np.array([1.0]), normal_map.encode([0, -0.5, 1])[None])[0])
    flat = normal_map.mapped_normal(N, T, np.array([1.0]), texel[None], strength=0.0)[0]
    np.testing.assert_allclose(flat, [0.0, 0.0, 1.0], atol=1e-12)


def test_a_normal_facing_away_is_turned_towards_the_viewer():
    E = np.array([[0.0, 0.0, 1.0]])
    N = np.array([[0.6, 0.0, -0.8]])
    fixed = normal_map.face_viewer(N, E)
    assert abs((fixed * E).sum() - normal_map.MIN_N_DOT_E) < 1e-12 and abs(np.linalg.norm(fixed) - 1) < 1e-12
    assert fixed[0, 0] > 0.99 and fixed[0, 1] == 0.0                     # azimuth kept
    np.testing.assert_allclose(normal_map.face_viewer(-E, E), E)
    assert np.all(normal_map.face_viewer(E, E) == E)


def test_normal_map_entries(tmp_path):
    spec = map_from_table("normal", {"file": "n.png", "directx": True}, tmp_path)
    assert spec.kind == "normal" and spec.remap_uniform()[0] == -1.0
    with pytest.raises(Exception, match="do not apply to a normal map"):
        map_from_table("normal", {"file": "n.png", "scale": 2.0}, tmp_path)
    with pytest.raises(Exception, match="'directx' applies to the normal map only"):
        map_from_table("base_color", {"file": "n.png", "directx": True}, tmp_path)


# -- GPU against the tilted square and numpy ------------------------------------------------------------------
def _centre(img):
    h, w, _ = img.shape
    return img[h // 4: 3 * h // 4, w // 4: 3 * w // 4]


@pytest.mark.parametrize("directx", [False, True])
def test_mapped_tilt_shades_like_the_tilted_square_under_a_light(tmp_path, gl_ctx, directx):
    from lookdev.shading import model

    constant_normal_map(tmp_path / "n.exr", N_TILTED, directx)
    scene = far_scene(environment=None)
    _, tilted = render(gl_ctx, scene, square(tilted=True))
    scene.maps = {"normal": MapSpec("normal", tmp_path / "n.exr", directx=directx)}
    r, mapped = render(gl_ctx, scene, square())
    cfg = r.frame_config(scene.shader_config(), scene)
    np.testing.assert_allclose(_centre(mapped), _centre(tilted), rtol=3e-3, atol=1e-4)
    # numpy: the material at N_TILTED, E = +Z
    p = {k: np.asarray(v) for k, v in scene.params.values.items() if k in cfg.used_params()}
    f = model.direct(cfg, p, N_TILTED, scene.lights[0].unit(), np.array([0.0, 0.0, 1.0]))
    expected = f * scene.params["light_intensity"] * np.asarray(scene.params["light_color"])
    np.testing.assert_allclose(_centre(mapped).reshape(-1, 3).mean(0), expected.reshape(3), rtol=3e-3)


def test_mapped_tilt_shades_like_the_tilted_square_under_an_environment(tmp_path, gl_ctx):
    from lookdev.environment.image import Environment
    from lookdev.render.renderer import Renderer

    constant_normal_map(tmp_path / "n.exr", N_TILTED)
    scene = far_scene()
    scene.lights = []
    images = []
    for mesh, maps in ((square(tilted=True), {}), (square(), {"normal": MapSpec("normal", tmp_path / "n.exr")})):
        scene.maps = maps
        r = Renderer(gl_ctx)
        r.set_mesh(mesh)
        r.set_environment(Environment.synthetic_axes())
        r.render_hdr(scene, (scene.width, scene.height))
        images.append(_centre(r.read_hdr((scene.width, scene.height))))
    assert images[0].mean() > 0.01
    np.testing.assert_allclose(images[1], images[0], rtol=5e-3, atol=1e-4)


def test_normal_strength_zero_is_the_mesh_normal_and_never_recompiles(tmp_path, gl_ctx):
    from lookdev.render.renderer import Renderer

    constant_normal_map(tmp_path / "n.exr", N_TILTED)
    scene = far_scene(environment=None)
    _, plain = render(gl_ctx, scene, square())
    scene.maps = {"normal": MapSpec("normal", tmp_path / "n.exr")}
    r = Renderer(gl_ctx)
    r.set_mesh(square())
    r.set_environment(None)
    r.render_hdr(scene, (48, 48))
    count = r.programs.compile_count
    scene.params.set("normal_strength", 0.0)
    r.render_hdr(scene, (48, 48))
    assert r.programs.compile_count == count
    np.testing.assert_allclose(r.read_hdr((48, 48)), plain, rtol=2e-3, atol=1e-5)


def test_a_normal_map_facing_away_gives_no_nan_and_no_black(tmp_path, gl_ctx):
    """A map tilting the normal 100 degrees: N.E < 0 on every pixel before the fix, so a light along the view
    would leave the square black; after it N.L = N.E = 0.01 and the light shades it, under an environment too."""
    from lookdev.environment.image import Environment
    from lookdev.render.renderer import Renderer
    from lookdev.scene.scene import Light

    a = math.radians(100.0)
    constant_normal_map(tmp_path / "n.exr", [math.sin(a), 0.0, math.cos(a)])
    for env in (None, Environment.synthetic_axes()):
        scene = far_scene()
        scene.set_lights([Light((0.0, 0.0, 1.0))])
        scene.maps = {"normal": MapSpec("normal", tmp_path / "n.exr")}
        r = Renderer(gl_ctx)
        r.set_mesh(square())
        r.set_environment(env)
        r.render_hdr(scene, (48, 48))
        img = _centre(r.read_hdr((48, 48)))
        assert np.isfinite(img).all() and (img.sum(-1) > 0).all() and (img >= 0).all()


def test_debug_views_show_uv_tangent_and_mapped_normal(tmp_path, gl_ctx):
    from lookdev.registry.config import parse_config

    constant_normal_map(tmp_path / "n.exr", N_TILTED)
    scene = far_scene(environment=None)
    scene.maps = {"normal": MapSpec("normal", tmp_path / "n.exr")}
    views = {}
    for view in ("uv", "tangent", "normal"):
        _, img = render(gl_ctx, scene, square(), parse_config(f"bp-lambert:debug_view={view}"))
        views[view] = _centre(img)
    np.testing.assert_allclose(views["tangent"], np.broadcast_to([1.0, 0.5, 0.5], views["tangent"].shape), atol=2e-3)
    np.testing.assert_allclose(views["normal"], np.broadcast_to(N_TILTED * 0.5 + 0.5, views["normal"].shape),
                               atol=2e-3)
    u = views["uv"][..., 0]
    assert np.all(np.diff(u, axis=1) > 0) and abs(u.mean() - 0.5) < 0.02 and np.all(views["uv"][..., 2] == 0)


def test_a_mapped_vector_without_direction_is_the_mesh_normal(tmp_path, gl_ctx):
    """A texel in the tangent plane at normal_strength 0 leaves n = 0: the mesh normal, not a NaN pixel (GLSL and
    its numpy twin)."""
    from lookdev.render.renderer import Renderer
    from lookdev.shading.normal_map import mapped_normal

    np.testing.assert_allclose(mapped_normal([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], 1.0, [1.0, 0.5, 0.5], 1.0, 0.0),
                               [0.0, 0.0, 1.0])
    constant_normal_map(tmp_path / "n.exr", [1.0, 0.0, 0.0])
    scene = far_scene(environment=None)
    _, plain = render(gl_ctx, scene, square())
    scene.maps = {"normal": MapSpec("normal", tmp_path / "n.exr")}
    scene.params.set("normal_strength", 0.0)
    r = Renderer(gl_ctx)
    r.set_mesh(square())
    r.set_environment(None)
    r.render_hdr(scene, (48, 48))
    img = r.read_hdr((48, 48))
    assert np.isfinite(img).all()
    np.testing.assert_allclose(img, plain, rtol=2e-3, atol=1e-5)
