"""`lookdev export`: every bundled preset and every configuration to glTF, MaterialX (OpenPBR, Standard Surface)
and USD, checked by the formats' own tools; the notes; the refusals (an output that is an input, a wrong
extension, a missing folder) that write nothing."""

import json
from pathlib import Path

import numpy as np
import pytest

from lookdev.cli import main
from lookdev.registry.config import CONFIGS
from lookdev.errors import LookdevError
from lookdev.io.images import write_png_atomic
from lookdev.interchange import validate
from lookdev.interchange.export import plan, write
from lookdev.scene.presets import PRESET_DIR, load_preset
from lookdev.scene.scene import Scene

pytest.importorskip("MaterialX")
pytest.importorskip("pxr")

PRESETS = sorted(p.stem for p in PRESET_DIR.glob("*.toml"))
TARGETS = [("mtlx", "openpbr"), ("mtlx", "standard_surface"), ("usda", "usd_preview_surface"), ("gltf", "openpbr")]


def _case(name: str) -> Scene:
    scene = load_preset(name, Scene()) if name in PRESETS else Scene(config=name)
    scene.mesh = "teapot"          # small: the glTF carries the mesh
    return scene


def _export(scene, fmt, model, folder: Path) -> Path:
    out = folder / {"mtlx": f"m_{model}.mtlx", "usda": "m.usda", "gltf": "m.gltf"}[fmt]
    write(plan(scene, fmt, out, model), {})
    return out


@pytest.mark.parametrize("name", PRESETS + list(CONFIGS))
def test_every_preset_and_configuration_passes_the_validators(name, tmp_path):
    scene = _case(name)
    gltf_files = []
    for fmt, model in TARGETS:
        out = _export(scene, fmt, model, tmp_path)
        if fmt == "mtlx":
            validate.validate_mtlx(out)
        elif fmt == "usda":
            values = validate.validate_usd(out)
            assert values["useSpecularWorkflow"] == 1
        else:
            doc = json.loads(out.read_text())
            assert doc["asset"]["version"] == "2.0"
            assert (tmp_path / "m.bin").stat().st_size == doc["buffers"][0]["byteLength"]
            gltf_files.append(out)
    reason = validate.gltf_validator_status()
    if reason is not None:
        pytest.skip(f"MaterialX and USD validated; the glTF is not: {reason}")
    for out in gltf_files:
        report = validate.validate_gltf(out)
        assert report["errors"] == 0


def _textured_scene(folder: Path) -> Scene:
    y, x = np.mgrid[0:32, 0:32]
    checker = ((x // 4 + y // 4) % 2).astype(np.float64)
    albedo = np.stack([0.2 + 0.6 * checker, 0.3 + 0.2 * checker, 0.1 + 0.0 * checker], -1)
    write_png_atomic(folder / "albedo.png", np.round(albedo * 255).astype(np.uint8))
    write_png_atomic(folder / "rough.png", np.round((0.2 + 0.6 * x / 31.0)[..., None] * 255).astype(np.uint8))
    normal = np.stack([0.5 + 0.2 * np.sin(x / 3.0), np.full(x.shape, 0.5), np.full(x.shape, 0.9)], -1)
    write_png_atomic(folder / "normal.png", np.round(normal * 255).astype(np.uint8))
    (folder / "scene.toml").write_text(
        'config = "bp-eon:specular=ggx"\n[params]\nbase_color = [0.7, 0.4, 0.2]\nsigma = 0.4\n'
        '[maps]\nbase_color = "albedo.png"\nroughness = { file = "rough.png" }\nnormal = "normal.png"\n')
    from lookdev.scene.scene import load_scene

    return load_scene(folder / "scene.toml")


def test_maps_become_textures_beside_the_file_and_validate(tmp_path):
    scene = _textured_scene(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    for fmt, model in TARGETS:
        _export(scene, fmt, model, out)
    for name in ("m_base_color.png", "m_specular_roughness.png", "m_normal.png"):
        assert (out / name).is_file()
    validate.validate_mtlx(out / "m_openpbr.mtlx")
    values = validate.validate_usd(out / "m.usda")
    assert values["diffuseColor"] == "m_base_color.png" and values["normal"] == "m_normal.png"
    doc = json.loads((out / "m.gltf").read_text())
    material = doc["materials"][0]
    assert "baseColorTexture" in material["pbrMetallicRoughness"] and "normalTexture" in material
    if validate.gltf_validator_status() is None:
        assert validate.validate_gltf(out / "m.gltf")["errors"] == 0


def test_notes_go_to_stderr_and_the_files_metadata(tmp_path, capsys):
    out = tmp_path / "skin.gltf"
    assert main(["export", "skin", "--to", "gltf", "--out", str(out), "--mesh", "teapot"]) == 0
    err = capsys.readouterr().err
    assert "note: KHR_materials_clearcoat fixes the coat's index at 1.5" in err
    assert "Blinn-Phong lobe is carried as the GGX roughness fitted" in err
    notes = json.loads(out.read_text())["asset"]["extras"]["lookdev_notes"]
    assert any("coat's index" in n for n in notes)
    mtlx = tmp_path / "skin.mtlx"
    assert main(["export", "skin", "--to", "mtlx", "--out", str(mtlx)]) == 0
    assert "coat absorption" in mtlx.read_text()
    usda = tmp_path / "skin.usda"
    assert main(["export", "skin", "--to", "usda", "--out", str(usda)]) == 0
    assert "lookdev:notes" in usda.read_text()


def test_ggx_eon_to_openpbr_is_exact_and_says_nothing_is_lost(tmp_path, capsys):
    out = tmp_path / "m.mtlx"
    assert main(["export", "--config", "bp-eon:specular=ggx", "--set", "sigma=0.35", "--set", "roughness=0.42",
                 "--set", "f0=0.05,0.04,0.03", "--to", "mtlx", "--out", str(out)]) == 0
    assert "note:" not in capsys.readouterr().err
    text = out.read_text()
    assert 'name="base_diffuse_roughness" type="float" value="0.35"' in text
    assert 'name="specular_roughness" type="float" value="0.42"' in text


def test_an_output_that_is_an_input_is_refused_and_nothing_is_written(tmp_path, capsys):
    scene = _textured_scene(tmp_path)
    del scene
    # the base colour texture of --out albedo_x.gltf would be albedo_x_base_color.png: make that an input
    (tmp_path / "scene.toml").write_text((tmp_path / "scene.toml").read_text().replace(
        '"albedo.png"', '"x_base_color.png"'))
    (tmp_path / "x_base_color.png").write_bytes((tmp_path / "albedo.png").read_bytes())
    before = (tmp_path / "x_base_color.png").read_bytes()
    code = main(["export", str(tmp_path / "scene.toml"), "--to", "gltf", "--out", str(tmp_path / "x.gltf")])
    assert code == 2
    assert "refusing to overwrite an input" in capsys.readouterr().err
    assert (tmp_path / "x_base_color.png").read_bytes() == before
    assert not (tmp_path / "x.gltf").exists() and not (tmp_path / "x.bin").exists()
    assert not (tmp_path / "x_normal.png").exists()
    # the material file read with --material as the output
    material = tmp_path / "in.mtlx"
    assert main(["export", "lacquer", "--to", "mtlx", "--out", str(material)]) == 0
    before = material.read_bytes()
    assert main(["export", "--material", str(material), "--to", "mtlx", "--out", str(material)]) == 2
    assert material.read_bytes() == before


@pytest.mark.parametrize("args, message", [
    (["--to", "gltf", "--out", "{d}/x.mtlx"], "must end in .gltf"),
    (["--to", "mtlx", "--out", "{d}/missing/x.mtlx"], "does not exist"),
    (["--to", "usda", "--model", "standard_surface", "--out", "{d}/x.usda"], "--model applies to --to mtlx"),
])
def test_bad_export_arguments_are_clear_errors(tmp_path, capsys, args, message):
    args = [a.format(d=tmp_path) for a in args]
    assert main(["export", "lacquer"] + args) == 2
    assert message in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir() if p.is_file()) == []


def test_a_missing_optional_library_names_the_extra(monkeypatch):
    import importlib

    from lookdev.interchange import require

    real = importlib.import_module

    def fake(name, *a, **k):
        if name.startswith("MaterialX"):
            raise ImportError(name)
        return real(name, *a, **k)

    monkeypatch.setattr(importlib, "import_module", fake)
    with pytest.raises(LookdevError, match=r"pip install 'lookdev\[interchange\]'"):
        require("MaterialX")
