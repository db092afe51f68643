"""Reading materials back (`--material FILE`, `material = "FILE"`): the round trip export -> read -> export
reproduces the exported values, the read-back render reproduces the image where the mapping is exact; files
made by other tools load with notes; bad input is a clear error that changes nothing."""

import json
from pathlib import Path

import numpy as np
import pytest

from lookdev.cli import main
from lookdev.registry.config import CONFIGS
from lookdev.errors import LookdevError
from lookdev.interchange.export import plan, write
from lookdev.report.export_error import compare_scenes, read_back_scene
from lookdev.interchange.mapping import to_surface
from lookdev.interchange.readback import material_of_file
from lookdev.scene.presets import PRESET_DIR, load_preset
from lookdev.scene.scene import Scene, load_scene

MaterialX = pytest.importorskip("MaterialX")
pytest.importorskip("pxr")

PRESETS = sorted(p.stem for p in PRESET_DIR.glob("*.toml"))
# the record's values survive a round trip through each format to this relative tolerance: MaterialX and USD
# write 6 to 8 significant digits; glTF's JSON keeps doubles
VALUE_RTOL = 2e-5


def _case(name):
    return load_preset(name, Scene()) if name in PRESETS else Scene(config=name)


def _record(scene) -> dict:
    return {k: np.asarray(v, np.float64) for k, v in to_surface(scene).values().items()}


@pytest.mark.parametrize("target", [("mtlx", "openpbr"), ("mtlx", "standard_surface")])
@pytest.mark.parametrize("name", PRESETS + list(CONFIGS))
def test_round_trip_reproduces_the_exported_values(name, target, tmp_path):
    """export -> read back -> export gives the same OpenPBR record (a format that holds every field)."""
    scene = _case(name)
    fmt, model = target
    out = tmp_path / "a.mtlx"
    write(plan(scene, fmt, out, model), {})
    back, _ = read_back_scene(scene, out)
    first, second = _record(scene), _record(back)
    for key in ("base_color", "specular_roughness", "coat_weight", "coat_roughness", "coat_color", "specular_weight"):
        np.testing.assert_allclose(second[key], first[key], rtol=VALUE_RTOL, atol=1e-6, err_msg=key)
    if first["coat_weight"] > 0:
        np.testing.assert_allclose(second["coat_ior"], first["coat_ior"], rtol=VALUE_RTOL)
        np.testing.assert_allclose(second["specular_ior"], first["specular_ior"], rtol=VALUE_RTOL)
    else:       # single layer: lookdev's f0 itself
        np.testing.assert_allclose(back.params["f0"], scene.params["f0"], rtol=VALUE_RTOL, atol=1e-7)


def test_gltf_and_usd_round_trips_keep_what_they_hold(tmp_path):
    scene = load_preset("lacquer", Scene())
    scene.mesh = "teapot"
    for fmt, model in (("gltf", "openpbr"), ("usda", "usd_preview_surface")):
        out = tmp_path / f"a.{fmt}"
        write(plan(scene, fmt, out, model), {})
        back, _ = read_back_scene(scene, out)
        assert back.config.cfg.layered
        # lacquer's coat index is glTF's fixed 1.5; the bottom's reflectance (n2/n1) survives either way
        assert back.params["coat_ior"] == pytest.approx(1.5, rel=1e-6)
        f0b = ((1.5 - 1.7) / 3.2) ** 2
        n1, n2 = back.params["coat_ior"], back.params["base_ior"]
        assert ((n1 - n2) / (n1 + n2)) ** 2 == pytest.approx(f0b, rel=1e-4)
        assert back.params["coat_shininess"] == pytest.approx(3000.0, rel=1e-4)


def test_single_layer_blinn_phong_reads_back_as_its_fitted_ggx(tmp_path):
    from lookdev.interchange.bp_ggx_fit import roughness_of_shininess

    scene = Scene(config="bp-lambert")
    scene.params.set("shininess", 200.0)
    write(plan(scene, "mtlx", tmp_path / "a.mtlx"), {})
    back, notes = read_back_scene(scene, tmp_path / "a.mtlx")
    assert back.config.cfg.specular == "ggx"
    assert back.params["roughness"] == pytest.approx(float(roughness_of_shininess(200.0)), rel=1e-5)


EXACT = {"ggx + EON": ("bp-eon:specular=ggx", {"sigma": 0.3, "roughness": 0.35, "f0": (0.05, 0.04, 0.03)}),
         "lacquer": ("lacquer", {})}


@pytest.mark.parametrize("case", sorted(EXACT))
def test_exact_mappings_render_the_same_image(case, tmp_path, gl_ctx):
    """OpenPBR holds these exactly: the read-back render matches the original to 8-bit rounding."""
    config, values = EXACT[case]
    scene = load_preset(config, Scene()) if config in PRESETS else Scene(config=config)
    scene.params.update(values)
    scene.width, scene.height = 160, 120
    write(plan(scene, "mtlx", tmp_path / "a.mtlx"), {})
    back, _ = read_back_scene(scene, tmp_path / "a.mtlx")
    comparison = compare_scenes(scene, back)
    assert comparison.metrics["psnr"] >= 50.0, comparison.metrics


def test_textured_round_trip_renders_within_tolerance(tmp_path, gl_ctx):
    """Maps go out as 8-bit PNGs and come back as maps: the image stays within 40 dB PSNR (8-bit quantisation of
    the re-encoded textures; measured about 55 dB)."""
    from test_interchange_export import _textured_scene

    scene = _textured_scene(tmp_path)
    scene.width, scene.height = 160, 120
    (tmp_path / "out").mkdir()
    write(plan(scene, "mtlx", tmp_path / "out" / "a.mtlx"), {})
    back, _ = read_back_scene(scene, tmp_path / "out" / "a.mtlx")
    assert set(back.maps) == {"base_color", "roughness", "normal"}
    comparison = compare_scenes(scene, back)
    assert comparison.metrics["psnr"] >= 40.0, comparison.metrics


def _default_openpbr_document(path: Path) -> None:
    """The OpenPBR default material, made with MaterialX's own API and its node definition's defaults."""
    doc = MaterialX.createDocument()
    shader = doc.addNode("open_pbr_surface", "open_pbr_default", "surfaceshader")
    doc.addMaterialNode("Default", shader)
    MaterialX.writeToXmlFile(doc, str(path))


def test_a_materialx_document_made_by_materialx_renders(tmp_path, gl_ctx, capsys):
    path = tmp_path / "open_pbr_default.mtlx"
    _default_openpbr_document(path)
    text, values, maps, notes = material_of_file(path)
    assert text == "bp-lambert:specular=ggx"          # no diffuse roughness, no coat: Lambert + GGX
    lib = MaterialX.createDocument()
    MaterialX.loadLibraries(MaterialX.getDefaultDataLibraryFolders(), MaterialX.getDefaultDataSearchPath(), lib)
    nodedef = lib.getNodeDef("ND_open_pbr_surface_surfaceshader")
    assert values["roughness"] == pytest.approx(nodedef.getActiveInput("specular_roughness").getValue())
    assert values["f0"] == pytest.approx((0.04,) * 3)
    out = tmp_path / "render.png"
    assert main(["render", "--material", str(path), "--size", "96x64", "--out", str(out)]) == 0
    assert out.is_file()


def test_an_older_standard_surface_document_with_a_node_graph_loads_with_notes(tmp_path):
    """A MaterialX 1.38 document (upgraded on load by the library) whose roughness comes from a node graph's
    tiled image and whose emission lookdev cannot shade."""
    from lookdev.io.images import write_png_atomic

    write_png_atomic(tmp_path / "rough.png", np.full((4, 4, 1), 128, np.uint8))
    (tmp_path / "old.mtlx").write_text("""<?xml version="1.0"?>
<materialx version="1.38">
  <nodegraph name="NG">
    <tiledimage name="rough_image" type="float">
      <input name="file" type="filename" value="rough.png" />
    </tiledimage>
    <multiply name="rough_scaled" type="float">
      <input name="in1" type="float" nodename="rough_image" />
      <input name="in2" type="float" value="0.5" />
    </multiply>
    <output name="out_rough" type="float" nodename="rough_image" />
    <output name="out_scaled" type="float" nodename="rough_scaled" />
  </nodegraph>
  <standard_surface name="SS" type="surfaceshader">
    <input name="base_color" type="color3" value="0.6, 0.2, 0.1" />
    <input name="diffuse_roughness" type="float" value="0.25" />
    <input name="specular_roughness" type="float" nodegraph="NG" output="out_rough" />
    <input name="coat_roughness" type="float" nodegraph="NG" output="out_scaled" />
    <input name="emission" type="float" value="0.5" />
  </standard_surface>
  <surfacematerial name="M" type="material">
    <input name="surfaceshader" type="surfaceshader" nodename="SS" />
  </surfacematerial>
</materialx>
""")
    text, values, maps, notes = material_of_file(tmp_path / "old.mtlx")
    assert "diffuse=on_qualitative" in text and values["sigma"] == pytest.approx(0.25)
    assert maps["roughness"].path == tmp_path / "rough.png"
    assert any("emission" in n for n in notes)
    assert any("coat_roughness" in n and "node graph" in n for n in notes)


def test_a_gltf_made_by_trimesh_reads_back(tmp_path):
    import trimesh

    box = trimesh.creation.box()
    box.visual = trimesh.visual.TextureVisuals(material=trimesh.visual.material.PBRMaterial(
        baseColorFactor=[0.2, 0.5, 0.7, 1.0], metallicFactor=0.0, roughnessFactor=0.6))
    path = tmp_path / "box.gltf"
    box.export(path)
    text, values, maps, notes = material_of_file(path)
    assert text == "bp-lambert:specular=ggx"
    assert values["base_color"] == pytest.approx((0.2, 0.5, 0.7), abs=1.0 / 255.0)     # trimesh keeps 8 bits

    assert values["roughness"] == pytest.approx(0.6, abs=1.0 / 255.0)


def test_a_scene_file_takes_material_and_refines_it(tmp_path):
    write(plan(load_preset("lacquer", Scene()), "mtlx", tmp_path / "lacquer.mtlx"), {})
    (tmp_path / "s.toml").write_text('material = "lacquer.mtlx"\n[params]\ncoat_ior = 1.6\n')
    scene = load_scene(tmp_path / "s.toml")
    assert scene.config.cfg.layered
    assert scene.params["coat_ior"] == 1.6
    assert scene.params["base_color"] == pytest.approx((0.55, 0.06, 0.04), rel=1e-5)
    # exporting that scene over the material file it reads is refused
    before = (tmp_path / "lacquer.mtlx").read_bytes()
    assert main(["export", str(tmp_path / "s.toml"), "--to", "mtlx", "--out", str(tmp_path / "lacquer.mtlx")]) == 2
    assert (tmp_path / "lacquer.mtlx").read_bytes() == before


BAD = {
    "unknown node type": ("x.mtlx", """<?xml version="1.0"?>
<materialx version="1.39">
  <disney_principled name="D" type="surfaceshader" />
  <surfacematerial name="M" type="material">
    <input name="surfaceshader" type="surfaceshader" nodename="D" />
  </surfacematerial>
</materialx>
""", "is a 'disney_principled' node; supported"),
    "made-up node type": ("x.mtlx", """<?xml version="1.0"?>
<materialx version="1.39">
  <my_studio_surface name="D" type="surfaceshader" />
  <surfacematerial name="M" type="material">
    <input name="surfaceshader" type="surfaceshader" nodename="D" />
  </surfacematerial>
</materialx>
""", "is a 'my_studio_surface' node; supported"),
    "missing image": ("x.mtlx", """<?xml version="1.0"?>
<materialx version="1.39">
  <image name="I" type="color3"><input name="file" type="filename" value="nowhere.png" /></image>
  <open_pbr_surface name="S" type="surfaceshader">
    <input name="base_color" type="color3" nodename="I" />
  </open_pbr_surface>
  <surfacematerial name="M" type="material">
    <input name="surfaceshader" type="surfaceshader" nodename="S" />
  </surfacematerial>
</materialx>
""", "image 'nowhere.png' of input 'base_color' not found"),
    "unsupported MaterialX version": ("x.mtlx", '<?xml version="1.0"?>\n<materialx version="9.0">\n</materialx>\n',
                                      "MaterialX version 9.0 is newer than the supported 1.39"),
    "no material": ("x.mtlx", '<?xml version="1.0"?>\n<materialx version="1.39">\n</materialx>\n',
                    "no surfacematerial node"),
    "not XML": ("x.mtlx", "this is not xml", "not a readable MaterialX document"),
    "unsupported glTF version": ("x.gltf", json.dumps({"asset": {"version": "1.0"}, "materials": [{}]}),
                                 "glTF version '1.0' is not supported"),
    "required extension": ("x.gltf", json.dumps({"asset": {"version": "2.0"}, "materials": [{}],
                                                 "extensionsRequired": ["KHR_materials_volume_scatter"]}),
                           "requires unsupported extension(s) KHR_materials_volume_scatter"),
    "missing glTF image": ("x.gltf", json.dumps({"asset": {"version": "2.0"}, "images": [{"uri": "none.png"}],
                                                 "textures": [{"source": 0}], "materials": [
                                                     {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]}),
                           "image 'none.png' not found"),
    "USD shader that is not UsdPreviewSurface": ("x.usda", """#usda 1.0
def Material "M"
{
    token outputs:surface.connect = </M/S.outputs:surface>
    def Shader "S"
    {
        uniform token info:id = "ND_standard_surface_surfaceshader"
        token outputs:surface
    }
}
""", "is a 'ND_standard_surface_surfaceshader' shader; supported: UsdPreviewSurface"),
    "USD missing texture": ("x.usda", """#usda 1.0
def Material "M"
{
    token outputs:surface.connect = </M/S.outputs:surface>
    def Shader "S"
    {
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor.connect = </M/T.outputs:rgb>
        token outputs:surface
    }
    def Shader "T"
    {
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @gone.png@
        float3 outputs:rgb
    }
}
""", "texture 'gone.png' of input 'diffuseColor' not found"),
    "unknown file type": ("x.mat", "whatever", "unknown material file type '.mat'"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_material_files_are_clear_errors_and_write_nothing(case, tmp_path, capsys):
    name, text, message = BAD[case]
    (tmp_path / name).write_text(text)
    with pytest.raises(LookdevError, match=None) as info:
        material_of_file(tmp_path / name)
    assert message in str(info.value)
    out = tmp_path / "out.png"
    assert main(["render", "--material", str(tmp_path / name), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not out.exists()
