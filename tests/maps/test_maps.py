"""Texture maps for declared parameters: loading (OpenImageIO), the remap, bad maps, and GPU against numpy on a
flat square seen at exactly one texel per pixel."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from lookdev.registry.config import parse_config
from lookdev.errors import AssetError, LookdevError
from lookdev.io.images import write_exr_atomic, write_png_atomic
from lookdev.maps.spec import MapSpec, check_range, map_from_table, parse_map_arg, remap
from lookdev.maps.textures import load_texture, sample_bilinear

ROOT = Path(__file__).resolve().parents[2]
W, H = 64, 32


def checker_png(path, w=W, h=H, a=(255, 128, 0), b=(0, 64, 255)):
    yy, xx = np.mgrid[0:h, 0:w]
    tex = np.empty((h, w, 3), np.uint8)
    tex[:] = b
    tex[(xx + yy) % 2 == 0] = a
    write_png_atomic(path, tex)
    return tex


def gradient_exr(path, w=W, h=H):
    """A float gloss map rising from 0 on the left to 1 on the right (texel centres)."""
    t = ((np.arange(w) + 0.5) / w).astype(np.float32)
    write_exr_atomic(path, np.ascontiguousarray(np.broadcast_to(t[None, :, None], (h, w, 1))))
    return t


def flat_square(w=W, h=H, with_uv=True):
    """A w x h square in the z = 0 plane facing +Z, UVs spanning [0, 1]^2 (v up)."""
    from lookdev.mesh.load import from_trimesh

    m = trimesh.Trimesh(vertices=[[-w / 2, -h / 2, 0], [w / 2, -h / 2, 0], [w / 2, h / 2, 0], [-w / 2, h / 2, 0]],
                        faces=[[0, 1, 2], [0, 2, 3]], process=False)
    if with_uv:
        m.visual = trimesh.visual.TextureVisuals(uv=np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]]))
    return from_trimesh(m, "square")


def square_scene(w=W, h=H):
    """The camera on +Z looking at the framed square, which fills the w x h image exactly (1 texel per pixel of
    a w x h map); one light along +Z, no environment, the specular compiled out: radiance = rho/pi E0."""
    from lookdev.scene.scene import Light, Scene

    scene = Scene(environment=None, width=w, height=h)
    scene.set_lights([Light((0.0, 0.0, 1.0))])
    scene.params.set("specular_scale", 0.0)
    scene.params.set("base_color", (1.0, 1.0, 1.0))
    scene.params.set("light_intensity", math.pi)
    radius = math.hypot(w / 2, h / 2)
    scene.camera.yaw = scene.camera.pitch = 0.0
    scene.camera.distance = (h / 2 / radius) / math.tan(math.radians(scene.camera.fov_y) / 2)
    return scene


def render(gl_ctx, scene, mesh, cfg=None):
    from lookdev.render.renderer import Renderer

    r = Renderer(gl_ctx)
    r.set_mesh(mesh)
    r.set_environment(None)
    size = (scene.width, scene.height)
    r.render_hdr(scene, size, cfg)
    return r, r.read_hdr(size)


# -- loading ---------------------------------------------------------------------------------------------------
def test_colour_png_is_srgb_decoded_and_float_exr_is_not(tmp_path):
    from lookdev.environment.image import srgb_to_linear

    tex = checker_png(tmp_path / "c.png")
    t = load_texture(tmp_path / "c.png", "color")
    assert t.srgb_decoded and t.texels.shape == (H, W, 3)
    np.testing.assert_allclose(t.texels, srgb_to_linear(tex / 255.0), atol=1e-6)
    assert abs(t.texels[0, 0, 1] - 0.2158605) < 1e-5              # sRGB 128 -> linear 0.2159, not 0.502
    write_exr_atomic(tmp_path / "c.exr", np.full((4, 4, 3), 0.5, np.float32))
    e = load_texture(tmp_path / "c.exr", "color")
    assert not e.srgb_decoded and np.all(e.texels == 0.5)


def test_scalar_maps_are_linear_even_in_png(tmp_path):
    write_png_atomic(tmp_path / "g.png", np.full((2, 2, 1), 128, np.uint8))
    t = load_texture(tmp_path / "g.png", "scalar")
    assert t.texels.shape == (2, 2, 1) and abs(t.texels[0, 0, 0] - 128 / 255) < 1e-6


@pytest.mark.parametrize("make, kind, channel, message", [
    (lambda p: None, "color", None, "no such file"),
    (lambda p: p.write_bytes(b"not an image"), "color", None, "cannot open image"),
    (lambda p: write_png_atomic(p, np.zeros((2, 2, 3), np.uint8)), "scalar", None, "needs one channel, the file has 3"),
    (lambda p: write_png_atomic(p, np.zeros((2, 2, 3), np.uint8)), "scalar", 3, "channel 3 asked for"),
    (lambda p: write_exr_atomic(p, np.zeros((2, 2, 2), np.float32)) if False else
     write_png_atomic(p, np.zeros((2, 2, 1), np.uint8)), "normal", None, "needs 3 or 4 channels, the file has 1"),
])
def test_bad_map_files_name_the_use_and_the_file(tmp_path, make, kind, channel, message):
    path = tmp_path / ("m.png" if "channel" in message or "needs" in message else "m.exr")
    make(path)
    with pytest.raises(AssetError) as err:
        load_texture(path, kind, "map for 'shininess'", channel)
    assert message in str(err.value) and "map for 'shininess'" in str(err.value) and str(path) in str(err.value)


def test_non_finite_texels_are_an_error(tmp_path):
    pixels = np.ones((4, 4, 3), np.float32)
    pixels[1, 2, 0] = np.nan
    pixels[3, 3, 1] = np.inf
    write_exr_atomic(tmp_path / "bad.exr", pixels)
    with pytest.raises(AssetError, match="2 texels are NaN or Inf"):
        load_texture(tmp_path / "bad.exr", "color", "map for 'base_color'")


def test_empty_image_is_an_error(tmp_path):
    import OpenImageIO as oiio

    from lookdev.maps.textures import _check_spec

    with pytest.raises(AssetError, match=r"0x0 \(empty\)"):
        _check_spec(tmp_path / "e.exr", "map for 'f0'")(oiio.ImageSpec(0, 0, 3, "float"))


def test_sample_bilinear_reads_texel_centres_exactly():
    texels = np.arange(12, dtype=np.float64).reshape(3, 4, 1)         # top row first
    uv = np.array([[0.5 / 4, 0.5 / 3], [3.5 / 4, 2.5 / 3]])           # bottom-left, top-right texel centres
    np.testing.assert_allclose(sample_bilinear(texels, uv)[:, 0], [8.0, 3.0])
    np.testing.assert_allclose(sample_bilinear(texels, [[1.0 / 4, 0.5 / 3]])[:, 0], [8.5])   # halfway


# -- the remap and the [maps] table ----------------------------------------------------------------------------
def test_log_range_remap_spans_the_range(tmp_path):
    spec = map_from_table("shininess", {"file": "g.exr", "range": [1.0, 1e4], "log": True}, tmp_path)
    assert spec.path == tmp_path / "g.exr"
    np.testing.assert_allclose(remap(spec, np.array([0.0, 0.5, 1.0])), [1.0, 100.0, 1e4], rtol=1e-12)
    lin = map_from_table("sigma", {"file": "s.png", "range": [0.2, 1.2]}, tmp_path)
    np.testing.assert_allclose(remap(lin, np.array([0.0, 0.5, 1.0])), [0.2, 0.7, 1.2])


def test_command_line_map_options_match_the_table(tmp_path):
    a = parse_map_arg("shininess=g.exr;range=1,1e4;log=true;gain=0.5", tmp_path)
    b = map_from_table("shininess", {"file": "g.exr", "range": [1, 1e4], "log": True, "gain": 0.5}, tmp_path)
    assert a == b


@pytest.mark.parametrize("name, entry, message", [
    ("nope", "a.png", "map for 'nope': no such parameter"),
    ("exposure", "a.png", "not a surface property"),
    ("shininess", 3, "must be a file name or a table"),
    ("shininess", {"file": "a.png", "range": [0, 10], "log": True}, "log range needs lo > 0"),
    ("shininess", {"file": "a.png", "range": [1, 10], "scale": 2}, "either 'range' or 'scale'"),
    ("shininess", {"file": "a.png", "colour": 1}, "unknown key(s) colour"),
    ("shininess", {"file": "a.png", "scale": float("nan")}, "scale must be a finite number"),
    ("f0", {"file": "a.png", "channel": 7}, "'channel' must be an integer 0-3"),
])
def test_bad_map_entries(tmp_path, name, entry, message):
    with pytest.raises(LookdevError) as err:
        map_from_table(name, entry, tmp_path)
    assert message in str(err.value)


def test_remap_outside_the_declared_range_is_an_error(tmp_path):
    spec = map_from_table("f0", {"file": "spec.png", "scale": 2.0}, tmp_path)
    with pytest.raises(LookdevError, match=r"span \[0, 2\], outside the range \[0, 1\] of 'f0'"):
        check_range(spec, np.array([[0.0], [1.0]]))


def test_scene_and_preset_paths_are_relative_to_their_file(tmp_path):
    from lookdev.scene.presets import load_preset, save_preset
    from lookdev.scene.scene import Scene, load_scene

    (tmp_path / "tex").mkdir()
    (tmp_path / "scene.toml").write_text('[maps]\nbase_color = "tex/albedo.png"\n'
                                         'shininess = { file = "tex/g.exr", range = [1.0, 1e4], log = true }\n')
    scene = load_scene(tmp_path / "scene.toml")
    assert scene.maps["base_color"].path == tmp_path / "tex" / "albedo.png"
    (tmp_path / "presets").mkdir()
    saved = save_preset(scene, tmp_path / "presets" / "look.toml")
    assert 'file = "../tex/albedo.png"' in saved.read_text()
    again = load_preset(str(saved), Scene())
    assert again.maps["base_color"].path.resolve() == (tmp_path / "tex" / "albedo.png").resolve()
    np.testing.assert_allclose(remap(again.maps["shininess"], np.array([0.0, 1.0])), [1.0, 1e4], rtol=1e-12)


# -- GPU against numpy -----------------------------------------------------------------------------------------
def test_checker_albedo_at_one_texel_per_pixel_reads_back_the_decoded_map(tmp_path, gl_ctx):
    checker_png(tmp_path / "checker.png")
    scene = square_scene()
    scene.maps = {"base_color": MapSpec("base_color", tmp_path / "checker.png")}
    _, img = render(gl_ctx, scene, flat_square())
    expected = load_texture(tmp_path / "checker.png", "color").texels     # sRGB decoded, top row first
    # E0 = pi and N.L = 1: radiance = rho. A half-texel shift would blend neighbours to about 0.5 everywhere.
    np.testing.assert_allclose(img, expected, atol=2e-3)
    assert abs(img[0, 0, 1] - 0.2159) < 2e-3                            # not 128/255 (no sRGB decode)


def test_gradient_gloss_map_gives_shininess_within_one_percent_of_the_remap(tmp_path, gl_ctx):
    t = gradient_exr(tmp_path / "gloss.exr")
    scene = square_scene()
    scene.params.set("specular_scale", 1.0)
    scene.maps = {"shininess": parse_map_arg("shininess=gloss.exr;range=1,1e4;log=true", tmp_path)}
    cfg = parse_config("bp-lambert:debug_view=mapped_value")
    _, img = render(gl_ctx, scene, flat_square(), cfg)
    expected = 1.0 * (1e4 / 1.0) ** t                                     # the log remap of the module docstring
    np.testing.assert_allclose(img[:, :, 0], np.broadcast_to(expected, (H, W)), rtol=0.01)
    np.testing.assert_allclose(remap(scene.maps["shininess"], t), expected, rtol=1e-6)


def test_mapped_shininess_shades_like_the_numpy_twin(tmp_path, gl_ctx):
    """The whole Eq 1 material with a per-pixel shininess: GPU against lookdev.shading.model on every pixel."""
    from lookdev.shading import model

    t = gradient_exr(tmp_path / "gloss.exr")
    scene = square_scene()
    scene.params.set("specular_scale", 1.0)
    scene.set_lights([type(scene.lights[0])((0.3, 0.2, 1.0))])
    scene.maps = {"shininess": parse_map_arg("shininess=gloss.exr;range=1,1000;log=true", tmp_path)}
    r, img = render(gl_ctx, scene, flat_square())
    cfg = r.frame_config(scene.shader_config(), scene)
    position = np.frombuffer(r.gbuffer((W, H))[1].read(), np.float32).reshape(H, W, 4)[::-1, :, :3]
    E = scene.camera.eye()[None, None, :] - position
    s = np.broadcast_to(remap(scene.maps["shininess"], t), (H, W)).reshape(-1)
    p = {"base_color": np.array(scene.params["base_color"]), "shininess": s}
    L = scene.lights[0].unit()
    f = model.direct(cfg, p, np.array([0.0, 0.0, 1.0]), L, E.reshape(-1, 3)).reshape(H, W, 3)
    np.testing.assert_allclose(img, f * math.pi, rtol=5e-3, atol=1e-4)


def test_maps_compile_out_when_absent_and_value_edits_do_not_recompile(tmp_path, gl_ctx):
    from lookdev.render.renderer import Renderer

    checker_png(tmp_path / "checker.png")
    scene = square_scene()
    r = Renderer(gl_ctx)
    r.set_mesh(flat_square())
    r.set_environment(None)
    plain = r.surface_program(r.frame_config(scene.shader_config(), scene))
    assert not any(name.startswith("t_map_") for name in plain)
    scene.maps = {"base_color": MapSpec("base_color", tmp_path / "checker.png")}
    r.render_hdr(scene, (W, H))
    mapped = r.surface_program(r.frame_config(scene.shader_config(), scene))
    assert "t_map_base_color" in mapped and "u_base_color" not in mapped
    count = r.programs.compile_count
    scene.maps["base_color"] = scene.maps["base_color"].with_gain(0.5)
    r.render_hdr(scene, (W, H))
    assert r.programs.compile_count == count
    np.testing.assert_allclose(r.read_hdr((W, H)), 0.5 * load_texture(tmp_path / "checker.png", "color").texels,
                               atol=2e-3)


def test_map_on_a_mesh_without_uvs_is_an_error(tmp_path, gl_ctx):
    checker_png(tmp_path / "checker.png")
    scene = square_scene()
    scene.maps = {"base_color": MapSpec("base_color", tmp_path / "checker.png")}
    with pytest.raises(LookdevError, match=r"map for 'base_color' \(.*checker.png\): the mesh 'square' has no "
                                           "texture coordinates"):
        render(gl_ctx, scene, flat_square(with_uv=False))


# -- the command line ------------------------------------------------------------------------------------------
def lookdev(*args, cwd):
    return subprocess.run([sys.executable, "-m", "lookdev", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=300)


def square_glb(path):
    m = trimesh.Trimesh(vertices=[[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], faces=[[0, 1, 2], [0, 2, 3]],
                        process=False)
    m.visual = trimesh.visual.TextureVisuals(uv=np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]]))
    m.export(path)


@pytest.mark.parametrize("map_arg, message", [
    ("base_color=missing.png", "missing.png: no such file"),
    ("coat_ior=checker.png", "does not read 'coat_ior'"),
    ("shininess=checker.png", "a scalar map needs one channel, the file has 3"),
    ("base_color=checker.png;scale=3", "outside the range [0, 1] of 'base_color'"),
])
def test_bad_maps_on_the_command_line(tmp_path, map_arg, message):
    checker_png(tmp_path / "checker.png")
    square_glb(tmp_path / "square.glb")
    result = lookdev("render", "--mesh", "square.glb", "--env", "none", "--light", "0,0,1", "--size", "32x16",
                     "--map", map_arg, "--out", "out.png", cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr and message in result.stderr, result.stderr
    assert f"map for '{map_arg.split('=')[0]}'" in result.stderr
    assert not (tmp_path / "out.png").exists()


def test_map_on_the_command_line_renders(tmp_path):
    checker_png(tmp_path / "checker.png")
    square_glb(tmp_path / "square.glb")
    result = lookdev("render", "--mesh", "square.glb", "--env", "none", "--light", "0,0,1", "--size", "32x16",
                     "--map", "base_color=checker.png", "--out", "out.exr", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    from lookdev.io.images import read_image

    pixels, meta = read_image(tmp_path / "out.exr")
    assert np.isfinite(pixels).all() and pixels.max() > 0 and '"maps"' in meta["lookdev:settings"]


def test_roughness_maps_convert_to_shininess_on_the_gpu(tmp_path, gl_ctx):
    from lookdev.maps.spec import R_MIN, shininess_from_roughness

    t = gradient_exr(tmp_path / "rough.exr")
    scene = square_scene()
    scene.params.set("specular_scale", 1.0)
    scene.maps = {"shininess": parse_map_arg("shininess=rough.exr;roughness=true;scale=0.8;bias=0.2", tmp_path)}
    _, img = render(gl_ctx, scene, flat_square(), parse_config("bp-lambert:debug_view=mapped_value"))
    expected = 2.0 / (0.8 * t + 0.2) ** 4 - 2.0
    np.testing.assert_allclose(img[:, :, 0], np.broadcast_to(expected, (H, W)), rtol=0.01)
    assert shininess_from_roughness(0.0) == pytest.approx(1e5) and shininess_from_roughness(1.0) == 0.0
    assert R_MIN ** 4 * (1e5 + 2) == pytest.approx(2.0)
    with pytest.raises(LookdevError, match="'roughness' converts to a shininess"):
        parse_map_arg("f0=rough.exr;roughness=true", tmp_path)


def test_sheet_with_a_mapped_material(tmp_path):
    checker_png(tmp_path / "checker.png")
    square_glb(tmp_path / "square.glb")
    result = lookdev("sheet", "--mesh", "square.glb", "--env", "none", "--light", "0,0,1", "--size", "32x16",
                     "--map", "base_color=checker.png", "--vary", "base_color=0.2,1", "--out", "sheet.png",
                     cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    from lookdev.io.images import read_image

    pixels, _ = read_image(tmp_path / "sheet.png")
    assert pixels.max() > 0.5


def test_viewer_lanes_carry_the_maps(tmp_path):
    from lookdev.scene.scene import Scene
    from lookdev.viewer.state import ViewerState

    scene = Scene(environment=None)
    scene.maps = {"base_color": MapSpec("base_color", tmp_path / "checker.png")}
    state = ViewerState.from_scene(scene)
    state.add_lane("bp-oren-nayar")
    assert all(state.lane_scene(i).maps is scene.maps for i in range(len(state.lanes)))
