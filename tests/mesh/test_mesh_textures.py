"""Textures are never dropped in silence: glTF images, UV sets and texture transforms, 16-bit and RGBA images,
singular nodes, sparse accessors, required extensions; MTL paths as Blender resolves them; OBJ without an MTL."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from gltf_builder import QUAD_FACES, QUAD_POSITIONS, QUAD_UV, Gltf, png_bytes, textured_quad
from lookdev.environment.image import srgb_to_linear
from lookdev.errors import AssetError
from lookdev.mesh.load import load_mesh
from lookdev.mesh.parts import mesh_notes

ROOT = Path(__file__).resolve().parents[2]
RED = np.full((2, 2, 3), (255, 0, 0), np.uint8)


def notes_of(mesh) -> str:
    return "\n".join(mesh_notes(mesh))


def base_texels(mesh):
    m = mesh.parts[0].material
    return m.images[str(m.maps["base_color"].path)].texels


def empty_png() -> bytes:
    import struct
    import zlib

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 0, 0, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(b"")) + chunk(b"IEND", b""))


# -- glTF images ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("embed", ["bufferView", "data"])
def test_an_embedded_image_becomes_the_base_colour_map(tmp_path, embed):
    mesh = load_mesh(textured_quad(tmp_path / "q.gltf", png_bytes(RED), embed=embed))
    np.testing.assert_allclose(base_texels(mesh)[0, 0], (1.0, 0.0, 0.0), atol=1e-6)
    assert not mesh_notes(mesh)


@pytest.mark.parametrize("make, expect", [
    (lambda p: textured_quad(p, uri="gone.png"), "no such file"),
    (lambda p: textured_quad(p, uri="data:image/png;base64,@@not base64@@"), "not valid base64"),
    (lambda p: textured_quad(p, b"\x89PNG\r\n\x1a\n" + b"\0" * 40), "image"),
    (lambda p: textured_quad(p, b"\xabKTX 20\xbb\r\n\x1a\n" + b"\0" * 64, mime="image/ktx2"), "KTX2"),
    (lambda p: textured_quad(p, b"", sampler_ext={"KHR_texture_basisu": {"source": 0}}), "KHR_texture_basisu"),
    (lambda p: textured_quad(p, empty_png()), "image 0 (embedded)"),          # a PNG claiming 0x0 pixels
])
def test_an_unusable_image_is_a_note_naming_file_texture_and_fallback(tmp_path, make, expect):
    path = make(tmp_path / "q.gltf")
    mesh = load_mesh(path)
    text = notes_of(mesh)
    assert str(path) in text and "baseColorTexture" in text and expect in text, text
    assert "baseColorFactor is used instead" in text
    assert "base_color" not in mesh.parts[0].material.maps


def test_a_16_bit_png_keeps_its_precision(tmp_path):
    texel = np.full((2, 2, 3), 40000, np.uint16)
    mesh = load_mesh(textured_quad(tmp_path / "q.glb", png_bytes(texel)))
    np.testing.assert_allclose(base_texels(mesh), srgb_to_linear(np.float32(40000 / 65535)), atol=1e-5)


def test_rgba_textures_do_not_multiply_alpha_in(tmp_path):
    rgba = np.zeros((2, 2, 4), np.uint8)
    rgba[..., :3] = (200, 100, 50)
    rgba[..., 3] = [[0, 64], [128, 255]]
    mesh = load_mesh(textured_quad(tmp_path / "q.glb", png_bytes(rgba)))
    np.testing.assert_allclose(base_texels(mesh), np.broadcast_to(srgb_to_linear(
        np.array([200, 100, 50], np.float32) / 255), (2, 2, 3)), atol=1e-5)
    (tmp_path / "m.png").write_bytes(png_bytes(rgba))
    from lookdev.maps.textures import load_texture

    np.testing.assert_allclose(load_texture(tmp_path / "m.png", "color").texels[0, 0],
                               srgb_to_linear(np.array([200, 100, 50], np.float32) / 255), atol=1e-5)


# -- texture coordinates ------------------------------------------------------------------------------------
def test_tex_coord_1_selects_the_second_uv_set(tmp_path):
    uv1 = QUAD_UV * 0.5 + 0.25
    mesh = load_mesh(textured_quad(tmp_path / "q.glb", png_bytes(RED), info={"texCoord": 1}, uv1=uv1))
    np.testing.assert_allclose(mesh.uvs, np.stack([uv1[:, 0], 1 - uv1[:, 1]], 1), atol=1e-6)
    mesh0 = load_mesh(textured_quad(tmp_path / "q0.glb", png_bytes(RED), uv1=uv1))
    np.testing.assert_allclose(mesh0.uvs, np.stack([QUAD_UV[:, 0], 1 - QUAD_UV[:, 1]], 1), atol=1e-6)


def test_a_missing_uv_set_drops_the_maps_with_a_note(tmp_path):
    mesh = load_mesh(textured_quad(tmp_path / "q.glb", png_bytes(RED), info={"texCoord": 1}))
    assert mesh.uvs is None and "no TEXCOORD_1" in notes_of(mesh) and not mesh.parts[0].material.maps


def test_khr_texture_transform_is_baked_into_the_uvs(tmp_path):
    offset, rotation, scale = (0.25, -0.5), math.pi / 2, (2.0, 3.0)
    ext = {"KHR_texture_transform": {"offset": list(offset), "rotation": rotation, "scale": list(scale)}}
    mesh = load_mesh(textured_quad(tmp_path / "q.glb", png_bytes(RED), info={"extensions": ext}))
    # the specification's matrix T R S applied to the glTF UVs: R(pi/2) maps (u, v) to (v, -u)
    u, v = QUAD_UV[:, 0] * scale[0], QUAD_UV[:, 1] * scale[1]
    expect_u, expect_v = v + offset[0], -u + offset[1]
    np.testing.assert_allclose(mesh.uvs, np.stack([expect_u, 1 - expect_v], 1), atol=1e-5)
    # the extension's texCoord overrides the slot's
    ext = {"KHR_texture_transform": {"texCoord": 1}}
    uv1 = QUAD_UV[::-1].copy()
    mesh = load_mesh(textured_quad(tmp_path / "r.glb", png_bytes(RED), info={"extensions": ext}, uv1=uv1))
    np.testing.assert_allclose(mesh.uvs, np.stack([uv1[:, 0], 1 - uv1[:, 1]], 1), atol=1e-6)


def test_the_transformed_texture_renders_where_the_transform_puts_it(tmp_path, gl_ctx):
    """A left-red right-blue texture flipped by scale -1 in u: the render shows blue on the left."""
    from lookdev.render.renderer import Renderer
    from lookdev.scene.scene import Light, Scene

    half = np.zeros((4, 8, 3), np.uint8)
    half[:, :4] = (255, 0, 0)
    half[:, 4:] = (0, 0, 255)
    ext = {"KHR_texture_transform": {"scale": [-1.0, 1.0]}}
    images = []
    for name, info in (("plain.glb", {}), ("flipped.glb", {"extensions": ext})):
        mesh = load_mesh(textured_quad(tmp_path / name, png_bytes(half), info=info))
        s = Scene(environment=None, width=64, height=64)
        s.set_lights([Light((0.0, 0.0, 1.0))])
        s.camera.pitch, s.camera.yaw = 0.0, 0.0
        r = Renderer(gl_ctx)
        r.set_mesh(mesh)
        r.set_environment(None)
        r.render_hdr(s, (64, 64))
        images.append(r.read_hdr((64, 64)))
    for img, left_red in zip(images, (True, False)):
        left, right = img[24:40, 16:28].mean(axis=(0, 1)), img[24:40, 36:48].mean(axis=(0, 1))
        assert np.isfinite(img).all()
        assert (left[0] > 4 * left[2]) == left_red and (right[2] > 4 * right[0]) == left_red


# -- structure --------------------------------------------------------------------------------------------
def test_an_unsupported_required_extension_is_an_error_naming_it(tmp_path):
    g = Gltf()
    g.node(g.mesh(QUAD_POSITIONS, QUAD_FACES))
    g.json["extensionsRequired"] = ["KHR_materials_pbrSpecularGlossiness"]
    g.json["extensionsUsed"] = ["KHR_materials_pbrSpecularGlossiness"]
    with pytest.raises(AssetError, match="KHR_materials_pbrSpecularGlossiness"):
        load_mesh(g.save(tmp_path / "q.gltf"))
    g.json["extensionsRequired"] = ["KHR_texture_transform"]
    assert load_mesh(g.save(tmp_path / "ok.gltf")).triangles == 2


def sparse_quad(tmp_path, with_base: bool):
    """A quad whose vertex 2 is moved to (3, 3, 0) by a sparse accessor (over a bufferView or over zeros)."""
    g = Gltf()
    mesh = g.mesh(QUAD_POSITIONS, QUAD_FACES)
    position = g.json["meshes"][mesh]["primitives"][0]["attributes"]["POSITION"]
    accessor = g.json["accessors"][position]
    rows = [2] if with_base else [0, 1, 2, 3]
    values = np.array([[3, 3, 0]] if with_base else [QUAD_POSITIONS[0], QUAD_POSITIONS[1], [3, 3, 0],
                                                      QUAD_POSITIONS[3]], np.float32)
    accessor["sparse"] = {"count": len(rows),
                          "indices": {"bufferView": g.view(np.array(rows, np.uint16).tobytes()), "componentType": 5123},
                          "values": {"bufferView": g.view(values.tobytes())}}
    accessor["max"] = [3.0, 3.0, 0.0]
    if not with_base:
        del accessor["bufferView"]
    g.node(mesh)
    return g.save(tmp_path / f"sparse{int(with_base)}.glb")


@pytest.mark.parametrize("with_base", [True, False])
def test_sparse_accessors_are_applied(tmp_path, with_base):
    mesh = load_mesh(sparse_quad(tmp_path, with_base))
    expect = QUAD_POSITIONS.astype(np.float64).copy()
    expect[2] = (3, 3, 0)
    np.testing.assert_allclose(mesh.file_positions(), expect, atol=1e-5)


def two_quads(tmp_path, scales):
    g = Gltf()
    mesh = g.mesh(QUAD_POSITIONS, QUAD_FACES, normals=np.tile([0, 0, 1.0], (4, 1)))
    for i, scale in enumerate(scales):
        g.node(mesh, name=f"quad{i}", scale=scale, translation=[3.0 * i, 0.0, 0.0])
    return g.save(tmp_path / "two.gltf")


def test_a_node_with_a_zero_scale_is_skipped_with_a_note(tmp_path):
    mesh = load_mesh(two_quads(tmp_path, [[1, 1, 1], [1, 0, 1]]))
    assert mesh.triangles == 2 and "quad1" in notes_of(mesh) and "singular" in notes_of(mesh)
    with pytest.raises(AssetError, match="no mesh is left to draw.*quad0.*singular"):
        load_mesh(two_quads(tmp_path, [[0, 0, 0], [1, 0, 1]]))


def test_a_zero_scale_node_renders_from_the_command_line_with_a_note(tmp_path):
    path = two_quads(tmp_path, [[1, 1, 1], [0, 1, 1]])
    out = tmp_path / "out.exr"
    run = subprocess.run([sys.executable, "-m", "lookdev", "render", "--mesh", str(path), "--out", str(out),
                          "--size", "64x48"], capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "Traceback" not in run.stderr and "quad1" in run.stderr and "singular" in run.stderr
    from lookdev.io.images import read_image

    assert "quad1" in read_image(out)[1]["lookdev:notes"]


# -- OBJ and MTL ------------------------------------------------------------------------------------------
OBJ = ("v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
       "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n")


def textured_obj(tmp_path, map_line: str, texture_at: str = "tex.png") -> Path:
    target = tmp_path / texture_at
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_bytes(png_bytes(RED))
    (tmp_path / "m.mtl").write_text(f"newmtl red\nKd 1 1 1\n{map_line}\n")
    (tmp_path / "m.obj").write_text("mtllib m.mtl\nusemtl red\n" + OBJ)
    return tmp_path / "m.obj"


@pytest.mark.parametrize("line, at", [
    ("map_Kd tex.png", "tex.png"),
    ("map_Kd .\\tex.png", "tex.png"),
    ("map_Kd textures\\tex.png", "textures/tex.png"),
    ("map_Kd C:\\Users\\someone\\art\\tex.png", "tex.png"),
    ("map_Kd -s 1 1 1 -bm 0.5 tex.png", "tex.png"),
    ("map_Kd ../shared/tex.png", "../shared/tex.png"),
])
def test_mtl_texture_paths_resolve_as_blender_does(tmp_path, line, at):
    folder = tmp_path / "obj"
    folder.mkdir()
    mesh = load_mesh(textured_obj(folder, line, at))
    np.testing.assert_allclose(base_texels(mesh)[0, 0], (1.0, 0.0, 0.0), atol=1e-6)
    assert not mesh_notes(mesh)


def test_a_texture_the_mtl_names_but_that_is_missing_is_a_note(tmp_path):
    path = textured_obj(tmp_path, "map_Kd nowhere\\gone.png\nmap_Bump bump.png")
    mesh = load_mesh(path)
    text = notes_of(mesh)
    assert str(path) in text and "gone.png" in text and "not found" in text and "Kd colour is used instead" in text
    assert "map_bump 'bump.png' is not read" in text
    assert "base_color" not in mesh.parts[0].material.maps


def test_a_missing_mtl_library_is_a_note_and_the_scene_material(tmp_path):
    (tmp_path / "m.obj").write_text("mtllib gone.mtl\nusemtl red\n" + OBJ)
    mesh = load_mesh(tmp_path / "m.obj")
    assert all(p.material is None for p in mesh.parts) and "gone.mtl' was not found" in notes_of(mesh)


def _render_mean(gl_ctx, mesh):
    from lookdev.render.renderer import Renderer
    from lookdev.scene.scene import Scene
    from lookdev.mesh.upaxis import oriented

    s = Scene(width=96, height=72)
    r = Renderer(gl_ctx)
    r.set_mesh(oriented(mesh, s.up))
    from lookdev.environment.image import load_environment

    r.set_environment(load_environment(s.environment_path()))
    r.render_hdr(s, (96, 72))
    img = r.read_hdr((96, 72))
    assert np.isfinite(img).all()
    return float(img.mean())


def test_an_obj_without_mtl_renders_like_the_same_mesh_as_ply(tmp_path, gl_ctx):
    """trimesh gives an OBJ with UVs and no MTL a placeholder material (grey 0.4, read as a metal: near black);
    lookdev gives it the scene's material, so it renders as the PLY of the same mesh does."""
    sphere = trimesh.creation.uv_sphere(radius=1.0, count=[24, 24])
    uv = np.random.default_rng(0).random((len(sphere.vertices), 2))
    lines = [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in sphere.vertices]
    lines += [f"vt {u:.7f} {v:.7f}" for u, v in uv]
    lines += [f"f {a + 1}/{a + 1} {b + 1}/{b + 1} {c + 1}/{c + 1}" for a, b, c in sphere.faces]
    (tmp_path / "ball.obj").write_text("\n".join(lines) + "\n")
    trimesh.Trimesh(sphere.vertices, sphere.faces, process=False).export(tmp_path / "ball.ply")
    obj = load_mesh(tmp_path / "ball.obj")
    assert obj.uvs is not None and all(p.material is None for p in obj.parts) and not mesh_notes(obj)
    obj_mean, ply_mean = _render_mean(gl_ctx, obj), _render_mean(gl_ctx, load_mesh(tmp_path / "ball.ply"))
    assert obj_mean == pytest.approx(ply_mean, rel=0.01)
    assert ply_mean > 0.05                                     # not dark: the default material, lit


def test_an_mtl_kd_colour_is_a_dielectric_not_a_metal(tmp_path):
    (tmp_path / "m.mtl").write_text("newmtl green\nKd 0.1 0.8 0.1\n")
    (tmp_path / "m.obj").write_text("mtllib m.mtl\nusemtl green\n" + OBJ)
    values = load_mesh(tmp_path / "m.obj").parts[0].material.values
    np.testing.assert_allclose(values["base_color"], (0.1, 0.8, 0.1), atol=3e-3)
    np.testing.assert_allclose(values["f0"], (0.04, 0.04, 0.04), atol=1e-6)


# -- normal maps and the texture limit --------------------------------------------------------------------
def test_normal_texels_without_direction_are_the_unperturbed_normal(tmp_path):
    from lookdev.io.images import write_png_atomic
    from lookdev.maps.textures import load_texture

    px = np.full((2, 2, 3), 128, np.uint8)
    px[0, 0] = (200, 128, 230)
    write_png_atomic(tmp_path / "n.png", px)
    tex = load_texture(tmp_path / "n.png", "normal", "map for 'normal'")
    np.testing.assert_allclose(tex.texels[1, 1], (0.5, 0.5, 1.0), atol=1e-6)
    np.testing.assert_allclose(tex.texels[0, 0], np.array([200, 128, 230]) / 255, atol=1e-6)
    assert "3 texels encode no direction" in "\n".join(tex.notes)


def test_a_signed_normal_exr_is_read_as_signed(tmp_path):
    from lookdev.io.images import write_exr_atomic
    from lookdev.maps.textures import load_texture

    n = np.array([-0.6, 0.0, 0.8], np.float32)
    write_exr_atomic(tmp_path / "n.exr", np.ascontiguousarray(np.broadcast_to(n, (2, 2, 3))))
    tex = load_texture(tmp_path / "n.exr", "normal", "map for 'normal'")
    np.testing.assert_allclose(2 * tex.texels[0, 0] - 1, n, atol=1e-6)          # the shader's decode gives n
    assert "signed" in "\n".join(tex.notes)


def test_reduce_to_limit_is_an_area_average():
    from lookdev.maps.textures import reduce_to_limit

    texels = np.arange(5 * 7 * 1, dtype=np.float32).reshape(5, 7, 1)
    out, k = reduce_to_limit(texels, 3)
    assert k == 3 and out.shape == (2, 3, 1)
    assert out[0, 0, 0] == pytest.approx(texels[:3, :3].mean())
    assert out[1, 2, 0] == pytest.approx(texels[3:, 6:].mean())                   # the partial edge block
    assert reduce_to_limit(texels, 7)[1] == 1


def test_a_map_over_the_driver_limit_is_reduced_with_a_note_not_black():
    from lookdev.maps.textures import Texture
    from lookdev.render.map_textures import upload

    class Ctx:                                   # a driver whose limit is 8 texels
        info = {"GL_MAX_TEXTURE_SIZE": 8}

        def texture(self, size, components, data, dtype):
            self.size, self.data = size, np.frombuffer(data, np.float16 if dtype == "f2" else np.float32)

            class Tex:
                def build_mipmaps(self):
                    pass
            return Tex()

    ctx = Ctx()
    tex = Texture(np.full((4, 20, 3), 0.25, np.float32), "color", Path("wide.png"), False)
    upload(ctx, tex)
    assert ctx.size == (7, 2) and np.allclose(ctx.data, 0.25)
    assert "over the driver's texture limit 8: reduced 3x" in tex.notes[0]


def test_map_notes_reach_stderr_and_the_metadata(tmp_path):
    from lookdev.io.images import read_image, write_png_atomic

    write_png_atomic(tmp_path / "n.png", np.full((4, 4, 3), 128, np.uint8))
    out = tmp_path / "out.exr"
    run = subprocess.run([sys.executable, "-m", "lookdev", "render", "--map", f"normal={tmp_path / 'n.png'}",
                          "--out", str(out), "--size", "64x48"], capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "encode no direction" in run.stderr and "encode no direction" in read_image(out)[1]["lookdev:notes"]


def test_gltf_json_written_by_trimesh_still_loads(tmp_path):
    """Files from another writer (trimesh's exporter) go through the same reader."""
    box = trimesh.creation.box()
    box.visual = trimesh.visual.TextureVisuals(uv=np.zeros((len(box.vertices), 2)))
    trimesh.Scene([box]).export(tmp_path / "box.gltf")
    header = json.loads((tmp_path / "box.gltf").read_text())
    assert "buffers" in header and load_mesh(tmp_path / "box.gltf").triangles == 12


def test_a_map_wider_than_the_driver_limit_renders_reduced_on_the_real_driver(tmp_path, gl_ctx):
    """A 1-texel-tall map wider than GL_MAX_TEXTURE_SIZE (16384 on llvmpipe): small in memory, black before. The
    load already reduces a map longer than 4096 texels (lookdev/maps/reduce.py), so it reaches the GPU within its
    limit; the upload's own reduction (the test above) is the guard behind it."""
    from lookdev.io.images import write_png_atomic

    limit = gl_ctx.info["GL_MAX_TEXTURE_SIZE"]
    write_png_atomic(tmp_path / "wide.png", np.full((2, limit + 8, 3), (255, 128, 0), np.uint8))
    out = tmp_path / "out.exr"
    run = subprocess.run([sys.executable, "-m", "lookdev", "render", "--map", f"base_color={tmp_path / 'wide.png'}",
                          "--out", str(out), "--size", "64x48"], capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert f"reduced on load from {limit + 8}x2" in run.stderr
    from lookdev.io.images import read_image

    img = read_image(out)[0]
    lit = img[img[..., :3].sum(-1) > 0]
    assert len(lit) > 100 and lit[:, 0].mean() > 2 * lit[:, 2].mean()          # the map's orange, not black


def test_rgba_png_round_trips_unassociated(tmp_path):
    """The PNG writer stores the pixels it is given (OpenImageIO would divide colour by alpha otherwise) and the
    reader returns them (it would multiply alpha in)."""
    from lookdev.io.images import read_pixels, write_png_atomic

    rgba = np.zeros((2, 2, 4), np.uint8)
    rgba[..., :3] = (200, 100, 50)
    rgba[..., 3] = [[0, 64], [128, 255]]
    write_png_atomic(tmp_path / "a.png", rgba)
    np.testing.assert_array_equal(np.round(read_pixels(tmp_path / "a.png")[0] * 255).astype(np.uint8), rgba)


def test_a_node_at_a_tiny_scale_is_not_singular(tmp_path):
    mesh = load_mesh(two_quads(tmp_path, [[1e-120, 1e-120, 1e-120]]))
    assert mesh.triangles == 2 and not mesh_notes(mesh)
    np.testing.assert_allclose(mesh.file_positions(), QUAD_POSITIONS.astype(np.float64) * 1e-120, rtol=1e-5)


def test_a_mesh_lists_the_files_it_read(tmp_path):
    """MeshData.sources: the mesh file and every file it references that was read (for the output rule)."""
    obj = textured_obj(tmp_path, "map_Kd textures\\tex.png", "textures/tex.png")
    assert set(load_mesh(obj).sources) == {obj, (tmp_path / "m.mtl").resolve(),
                                            (tmp_path / "textures" / "tex.png").resolve()}
    g = Gltf()
    g.image(uri="albedo.png")
    g.json["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    g.node(g.mesh(QUAD_POSITIONS, QUAD_FACES, uv0=QUAD_UV, material=0))
    (tmp_path / "albedo.png").write_bytes(png_bytes(RED))
    (tmp_path / "quad.bin").write_bytes(bytes(g.blob))
    path = tmp_path / "quad.gltf"
    path.write_text(json.dumps({**g.json, "buffers": [{"byteLength": len(g.blob), "uri": "quad.bin"}]}))
    assert set(load_mesh(path).sources) == {path, tmp_path / "quad.bin", tmp_path / "albedo.png"}


def test_the_normal_texture_scale_is_the_parts_normal_strength(tmp_path):
    g = Gltf()
    texture = g.image(png_bytes(np.full((2, 2, 3), (128, 128, 255), np.uint8)))
    g.material(normalTexture={"index": texture, "scale": 0.25}, metallicFactor=0.0)
    g.node(g.mesh(QUAD_POSITIONS, QUAD_FACES, uv0=QUAD_UV, material=0))
    material = load_mesh(g.save(tmp_path / "n.glb")).parts[0].material
    assert material.values["normal_strength"] == 0.25 and "normal" in material.maps
