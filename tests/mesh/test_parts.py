"""Per-part materials: the glTF metallic-roughness conversion, a multi-part glTF built here with trimesh whose
parts each render with their own material, the per-part override, and OBJ/MTL materials."""

import numpy as np
import pytest
import trimesh
from PIL import Image

from lookdev.mesh.gltf_material import DIELECTRIC_F0, convert
from lookdev.maps.spec import remap

W, H = 96, 48


def pbr(**kw):
    return trimesh.visual.material.PBRMaterial(**kw)


def two_part_glb(path, materials):
    """Two unit boxes side by side along x, each its own glTF primitive with its own material."""
    boxes = []
    for i, material in enumerate(materials):
        box = trimesh.creation.box()
        box.apply_translation([1.6 * i, 0.0, 0.0])
        box.visual = trimesh.visual.TextureVisuals(uv=np.random.default_rng(i).random((len(box.vertices), 2)),
                                                   material=material)
        boxes.append(box)
    trimesh.Scene(boxes).export(path)
    return path


def scene():
    from lookdev.scene.scene import Light, Scene

    s = Scene(environment=None, width=W, height=H)
    s.set_lights([Light((0.2, 0.4, 1.0))])
    s.camera.pitch = 0.0
    return s


def render(gl_ctx, s, mesh):
    from lookdev.render.renderer import Renderer

    r = Renderer(gl_ctx)
    r.set_mesh(mesh)
    r.set_environment(None)
    r.render_hdr(s, (W, H))
    part = np.frombuffer(r.gbuffer((W, H))[1].read(), np.float32).reshape(H, W, 4)[::-1, :, 3]
    depth_mask = np.frombuffer(r.gbuffer((W, H))[0].read(), np.float32).reshape(H, W, 4)[::-1, :, 3] > 0
    return r.read_hdr((W, H)), part, depth_mask


# -- the conversion --------------------------------------------------------------------------------------------
def test_metallic_roughness_conversion():
    m = convert(pbr(baseColorFactor=[0.8, 0.4, 0.2, 1.0], metallicFactor=0.25, roughnessFactor=0.5), "k")
    c = np.array([0.8, 0.4, 0.2])
    np.testing.assert_allclose(m.values["base_color"], c * 0.75, atol=3e-3)         # factors stored as uint8
    np.testing.assert_allclose(m.values["f0"], DIELECTRIC_F0 * 0.75 + c * 0.25, atol=3e-3)
    assert m.values["shininess"] == pytest.approx(2.0 / 0.5 ** 4 - 2.0)             # alpha = r^2, s = 2/alpha^2 - 2
    metal = convert(pbr(baseColorFactor=[1.0, 0.8, 0.3, 1.0], metallicFactor=1.0, roughnessFactor=1.0), "k")
    assert metal.values["base_color"] == (0.0, 0.0, 0.0) and metal.values["shininess"] == 0.0


def test_textures_become_maps_exact_per_texel():
    img = Image.fromarray(np.full((4, 4, 3), (200, 100, 50), np.uint8))
    m = convert(pbr(baseColorFactor=[1.0, 1.0, 1.0, 1.0], baseColorTexture=img, metallicFactor=0.5,
                    roughnessFactor=0.4, metallicRoughnessTexture=Image.fromarray(
                        np.dstack([np.zeros((4, 4)), np.full((4, 4), 255), np.full((4, 4), 255)]).astype(np.uint8))),
                "k")
    t = m.images[str(m.maps["base_color"].path)].texels[0, 0]                   # sRGB decoded texel
    np.testing.assert_allclose(remap(m.maps["base_color"], t), t * 0.5, atol=1e-6)          # c (1 - m)
    np.testing.assert_allclose(remap(m.maps["f0"], t), 0.04 * 0.5 + t * 0.5, atol=1e-6)      # 0.04 (1 - m) + c m
    rough = m.images[str(m.maps["shininess"].path)].texels[0, 0]
    assert remap(m.maps["shininess"], rough)[0] == pytest.approx(2.0 / 0.4 ** 4 - 2.0)        # G = 1 x factor 0.4


def test_fallbacks_are_reported_as_notes():
    img = Image.fromarray(np.full((2, 2, 3), 128, np.uint8))
    mr = Image.fromarray(np.dstack([np.zeros((2, 2)), np.zeros((2, 2)), [[0, 255], [0, 255]]]).astype(np.uint8))
    m = convert(pbr(baseColorFactor=[1.0, 0.0, 0.0, 1.0], baseColorTexture=img, metallicRoughnessTexture=mr,
                    occlusionTexture=img, emissiveFactor=[1.0, 0.0, 0.0]), "engine.glb#part")
    text = "\n".join(m.notes)
    assert "its mean" in text and "metallic texture replaced by its mean 0.5" in text
    assert "occlusionTexture is not shaded" in text and "emissiveFactor is not shaded" in text


# -- rendering -------------------------------------------------------------------------------------------------
def test_each_part_renders_with_its_own_material(tmp_path, gl_ctx):
    from lookdev.mesh.load import load_mesh

    red = pbr(baseColorFactor=[1.0, 0.0, 0.0, 1.0], metallicFactor=0.0, roughnessFactor=0.6)
    blue = pbr(baseColorFactor=[0.0, 0.2, 1.0, 1.0], metallicFactor=1.0, roughnessFactor=0.3)
    mesh = load_mesh(two_part_glb(tmp_path / "two.glb", [red, blue]))
    assert len(mesh.parts) == 2
    img, part, covered = render(gl_ctx, scene(), mesh)
    for index, p in enumerate(mesh.parts):
        # the same mesh with that part's converted material as the scene's material, file materials off
        s = scene()
        s.mesh_materials = False
        s.params.update(p.material.values)
        alone, _, _ = render(gl_ctx, s, mesh)
        mask = covered & (part == index)
        assert mask.sum() > 100
        np.testing.assert_allclose(img[mask], alone[mask], atol=1e-6)
        other = covered & (part != index)
        assert np.abs(img[other] - alone[other]).max() > 0.05          # the other part looks different
    # the override: part 1 shaded with the scene's material, part 0 keeps its own
    s = scene()
    s.part_overrides = {1}
    over, _, _ = render(gl_ctx, s, mesh)
    plain = scene()
    plain.mesh_materials = False
    reference, _, _ = render(gl_ctx, plain, mesh)
    np.testing.assert_allclose(over[covered & (part == 1)], reference[covered & (part == 1)], atol=1e-6)
    np.testing.assert_allclose(over[covered & (part == 0)], img[covered & (part == 0)], atol=1e-6)


def test_a_part_with_a_base_colour_texture(tmp_path, gl_ctx):
    from lookdev.mesh.load import load_mesh

    img = Image.fromarray(np.full((4, 4, 3), (255, 255, 0), np.uint8))
    textured = pbr(baseColorFactor=[1.0, 1.0, 1.0, 1.0], baseColorTexture=img, metallicFactor=0.0, roughnessFactor=1.0)
    grey = pbr(baseColorFactor=[0.5, 0.5, 0.5, 1.0], metallicFactor=0.0, roughnessFactor=1.0)
    mesh = load_mesh(two_part_glb(tmp_path / "tex.glb", [textured, grey]))
    out, part, covered = render(gl_ctx, scene(), mesh)
    t = next(i for i, p in enumerate(mesh.parts) if "base_color" in p.material.maps)
    yellow = out[covered & (part == t)]
    assert np.isfinite(out).all() and yellow[:, 0].mean() > 5 * yellow[:, 2].mean()     # the map's yellow
    g = out[covered & (part == 1 - t)]
    np.testing.assert_allclose(g[:, 0], g[:, 2], rtol=1e-3)                             # grey stays grey


def test_obj_with_mtl_materials_load_per_part(tmp_path, gl_ctx):
    from lookdev.mesh.load import load_mesh

    box = trimesh.creation.box()
    box.visual = trimesh.visual.TextureVisuals(
        uv=np.random.default_rng(0).random((len(box.vertices), 2)),
        material=trimesh.visual.material.SimpleMaterial(diffuse=[0, 200, 0, 255]))
    box.export(tmp_path / "box.obj")
    mesh = load_mesh(tmp_path / "box.obj")
    assert mesh.parts and mesh.parts[0].material is not None
    out, _, covered = render(gl_ctx, scene(), mesh)
    green = out[covered]
    assert green[:, 1].mean() > 5 * max(green[:, 0].mean(), green[:, 2].mean())


def test_ply_parts_take_the_scene_material(tmp_path):
    from lookdev.mesh.load import load_mesh

    trimesh.creation.box().export(tmp_path / "box.ply")
    mesh = load_mesh(tmp_path / "box.ply")
    assert all(p.material is None for p in mesh.parts)


def test_a_textured_part_on_a_mesh_without_uvs_keeps_its_factors(tmp_path, gl_ctx):
    """A file whose primitives do not all carry TEXCOORD_0 (as other tools write them): the render goes on with
    the parts' factors and says the textures were ignored."""
    from lookdev.mesh.load import load_mesh

    img = Image.fromarray(np.full((4, 4, 3), (255, 255, 0), np.uint8))
    textured = trimesh.creation.box()
    textured.visual = trimesh.visual.TextureVisuals(
        uv=np.random.default_rng(0).random((len(textured.vertices), 2)),
        material=pbr(baseColorFactor=[0.0, 1.0, 0.0, 1.0], baseColorTexture=img, metallicFactor=0.0))
    plain = trimesh.creation.icosphere(2)
    plain.apply_translation([2.0, 0.0, 0.0])
    trimesh.Scene([textured, plain]).export(tmp_path / "mixed.glb")
    mesh = load_mesh(tmp_path / "mixed.glb")
    assert mesh.uvs is None
    part = next(p for p in mesh.parts if p.material is not None and p.material.notes)
    assert "textures ignored" in part.material.notes[-1] and not part.material.maps
    out, _, covered = render(gl_ctx, scene(), mesh)
    assert np.isfinite(out).all() and out[covered].max() > 0


def test_a_ggx_configuration_reads_the_parts_roughness_itself(tmp_path, gl_ctx):
    from lookdev.registry.config import parse_config
    from lookdev.mesh.load import load_mesh
    from lookdev.render.renderer import Renderer

    mesh = load_mesh(two_part_glb(tmp_path / "two.glb", [pbr(baseColorFactor=[0.9, 0.9, 0.9, 1.0], roughnessFactor=0.3,
                                                              metallicFactor=0.0),
                                                          pbr(baseColorFactor=[0.9, 0.9, 0.9, 1.0], roughnessFactor=0.8,
                                                              metallicFactor=0.0)]))
    cfg = parse_config("bp-lambert:specular=ggx")
    np.testing.assert_allclose(sorted(p.material.values["roughness"] for p in mesh.parts), [0.3, 0.8])
    r = Renderer(gl_ctx)
    r.set_mesh(mesh)
    r.set_environment(None)
    s = scene()
    r.render_hdr(s, (W, H), cfg)
    img = r.read_hdr((W, H))
    part = np.frombuffer(r.gbuffer((W, H))[1].read(), np.float32).reshape(H, W, 4)[::-1, :, 3]
    covered = np.frombuffer(r.gbuffer((W, H))[0].read(), np.float32).reshape(H, W, 4)[::-1, :, 3] > 0
    for index, p in enumerate(mesh.parts):
        alone = scene()
        alone.mesh_materials = False
        alone.params.update(p.material.values)
        r.render_hdr(alone, (W, H), cfg)
        mask = covered & (part == index)
        np.testing.assert_allclose(img[mask], r.read_hdr((W, H))[mask], atol=1e-6)
