"""Hostile input, round three: one rule for outputs (lookdev/io/paths.py). Every command collects every file it reads
(scene, preset, mesh and the files the mesh references, maps, environments, suites, goldens, compare inputs) and
refuses, before any work, an output that is one of them, another output or a path inside another output file.
Each case ends in `lookdev: error: ...` naming both paths, exit 2, no traceback, the input byte-identical and
nothing written. Also: bundled names resolve to regular files only, and paths too long or folders where files
are expected get their own messages."""

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
import trimesh
from PIL import Image

from lookdev import HDRI_DIR
from lookdev.io.images import write_exr_atomic, write_png_atomic
from lookdev.mesh.files import referenced_files
from lookdev.io.paths import refuse_overwriting_inputs
from lookdev.errors import LookdevError

from tests.cli.test_hostile_input import assert_refused, digest, run

LONG = "n" * 300                     # one path component over the 255 bytes file systems allow
QUAD_OBJ = """mtllib quad.mtl
v -1 -1 0
v 1 -1 0
v 1 1 0
v -1 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 1
usemtl painted
f 1/1/1 2/2/1 3/3/1
f 1/1/1 3/3/1 4/4/1
"""


def png(path: Path, colour=(200, 100, 50)) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    write_png_atomic(path, np.full((4, 4, 3), colour, np.uint8))
    return path


def textured_gltf(folder: Path) -> Path:
    """A box glTF with its buffers in .bin files and its base colour texture in tex.png."""
    box = trimesh.creation.box()
    img = Image.fromarray(np.full((8, 8, 3), 128, np.uint8))
    box.visual = trimesh.visual.TextureVisuals(uv=np.random.default_rng(0).random((len(box.vertices), 2)),
                                               material=trimesh.visual.material.PBRMaterial(baseColorTexture=img))
    files = trimesh.Scene([box]).export(file_type="gltf")
    header = json.loads(files.pop("model.gltf"))
    header["images"] = [{"uri": "tex%20image.png"}]          # percent-encoded, as glTF URIs are
    for name, data in files.items():
        (folder / name).write_bytes(data)
    png(folder / "tex image.png")
    (folder / "box.gltf").write_text(json.dumps(header))
    return folder / "box.gltf"


def textured_obj(folder: Path) -> Path:
    """A quad OBJ whose MTL names its texture with a Windows path (`map_Kd -s 1 1 1 tex\\albedo.png`)."""
    (folder / "quad.obj").write_text(QUAD_OBJ)
    (folder / "quad.mtl").write_text("newmtl painted\nKd 0.8 0.8 0.8\nmap_Kd -s 1 1 1 tex\\albedo.png\n")
    png(folder / "tex" / "albedo.png")
    return folder / "quad.obj"


def env_copy(folder: Path, name: str = "env.exr") -> Path:
    shutil.copy(HDRI_DIR / "studio.exr", folder / name)
    return folder / name


def refused_unchanged(capsys, args, message, *inputs):
    before = [digest(p) for p in inputs]
    assert_refused(capsys, args, message)
    assert [digest(p) for p in inputs] == before


# -- what a mesh references ----------------------------------------------------------------------------------
def test_referenced_files_of_gltf_and_obj(tmp_path):
    gltf = textured_gltf(tmp_path)
    names = {p.name for _, p in referenced_files(gltf)}
    assert names == {"gltf_buffer_0.bin", "gltf_buffer_1.bin", "gltf_buffer_2.bin", "gltf_buffer_3.bin",
                     "tex image.png"}
    obj = textured_obj(tmp_path)
    found = {(label.split(" of ")[0], p.resolve()) for label, p in referenced_files(obj)}
    assert found == {("MTL file", (tmp_path / "quad.mtl").resolve()),
                     ("MTL texture (map_Kd)", (tmp_path / "tex" / "albedo.png").resolve())}
    (tmp_path / "bad.gltf").write_text("{not json")
    assert referenced_files(tmp_path / "bad.gltf") == []


def test_the_rule_compares_files_not_strings(tmp_path):
    a = png(tmp_path / "a.png")
    (tmp_path / "sub").mkdir()
    with pytest.raises(LookdevError, match="is the map"):
        refuse_overwriting_inputs([("--out", tmp_path / "sub" / ".." / "a.png")], [("map", a)])
    os.link(a, tmp_path / "hard.png")
    with pytest.raises(LookdevError, match="is the map"):
        refuse_overwriting_inputs([("--out", tmp_path / "hard.png")], [("map", a)])
    with pytest.raises(LookdevError, match="are the same file"):       # two outputs, neither existing yet
        refuse_overwriting_inputs([("--out", tmp_path / "n.png"), ("--timings", tmp_path / "sub/../n.png")], [])
    with pytest.raises(LookdevError, match="inside --report file"):
        refuse_overwriting_inputs([("--report file", tmp_path / "r.md"), ("image", tmp_path / "r.md" / "x.png")],
                                  [])
    refuse_overwriting_inputs([("--out", tmp_path / "b.png")], [("map", a)])     # no collision: no error


# -- render ----------------------------------------------------------------------------------------------------
def test_render_refuses_outputs_onto_what_the_mesh_references(tmp_path, capsys):
    gltf = textured_gltf(tmp_path)
    tex, buf = tmp_path / "tex image.png", tmp_path / "gltf_buffer_0.bin"
    refused_unchanged(capsys, ["render", "--mesh", gltf, "--out", tex], "is the glTF image of the mesh 'box.gltf'",
                      tex)
    refused_unchanged(capsys, ["render", "--mesh", gltf, "--timings", buf, "--out", tmp_path / "o.png"],
                      "is the glTF buffer", buf)
    obj = textured_obj(tmp_path)
    albedo, mtl = tmp_path / "tex" / "albedo.png", tmp_path / "quad.mtl"
    refused_unchanged(capsys, ["render", "--mesh", obj, "--out", albedo], "is the MTL texture (map_Kd)", albedo)
    refused_unchanged(capsys, ["render", "--mesh", obj, "--out", tmp_path / "o.png", "--timings", mtl],
                      "is the MTL file", mtl)
    assert not (tmp_path / "o.png").exists()


def test_render_refuses_outputs_onto_maps(tmp_path, capsys):
    albedo = png(tmp_path / "albedo.png")
    refused_unchanged(capsys, ["render", "--map", f"base_color={albedo}", "--out", albedo],
                      "is the map for 'base_color'", albedo)
    scene = tmp_path / "s.toml"
    scene.write_text('[maps]\nbase_color = "albedo.png"\n')
    refused_unchanged(capsys, ["render", scene, "--out", tmp_path / "o.png", "--timings", albedo],
                      "--timings", albedo, scene)
    preset = tmp_path / "p.toml"
    preset.write_text('[params]\nbase_color = [0.5, 0.5, 0.5]\n')
    refused_unchanged(capsys, ["render", "--preset", preset, "--out", tmp_path / "o.png", "--timings", preset],
                      "is the preset file", preset)
    refused_unchanged(capsys, ["render", "--out", tmp_path], "is a folder", albedo)
    assert not (tmp_path / "o.png").exists()


# -- sheet -----------------------------------------------------------------------------------------------------
def test_sheet_refuses_its_out_onto_a_map_or_the_mesh_texture(tmp_path, capsys):
    albedo = png(tmp_path / "albedo.png")
    refused_unchanged(capsys, ["sheet", "--map", f"base_color={albedo}", "--vary", "f0=0.02,0.04", "--out", albedo],
                      "is the map for 'base_color'", albedo)
    obj = textured_obj(tmp_path)
    tex = tmp_path / "tex" / "albedo.png"
    refused_unchanged(capsys, ["sheet", "--mesh", obj, "--vary", "f0=0.02,0.04", "--out", tex], "MTL texture", tex)


# -- compare ---------------------------------------------------------------------------------------------------
def test_compare_refuses_its_heatmap_onto_an_input(tmp_path, capsys):
    a, b = png(tmp_path / "a.png"), png(tmp_path / "b.png", (10, 20, 30))
    refused_unchanged(capsys, ["compare", a, b, "--heatmap", a], "is the reference image", a, b)
    (tmp_path / "link.png").symlink_to(b)
    refused_unchanged(capsys, ["compare", a, b, "--heatmap", tmp_path / "link.png"], "is the test image", a, b)


# -- test (suites) -----------------------------------------------------------------------------------------------
def suite_with(tmp_path, text: str) -> Path:
    path = tmp_path / "suite.toml"
    path.write_text(text)
    return path


CASE = ('[defaults]\nsize = "32x18"\ntolerance = { flip_mean = 0.05 }\n'
        '[[case]]\nname = "{name}"\nenvironment = "{env}"\n')


def fake_golden(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    write_exr_atomic(path, np.zeros((18, 32, 3), np.float32))
    return path


def test_test_refuses_junit_onto_the_suite_or_a_golden(tmp_path, capsys):
    env_copy(tmp_path)
    suite = suite_with(tmp_path, CASE.replace("{name}", "ball").replace("{env}", "env.exr"))
    golden = fake_golden(tmp_path / "golden" / "ball.exr")
    refused_unchanged(capsys, ["test", suite, "--junit", suite], "is the suite file", suite)
    refused_unchanged(capsys, ["test", suite, "--junit", golden], "is the golden of case 'ball'", golden)
    refused_unchanged(capsys, ["test", suite, "--junit", tmp_path / "env.exr"],
                      "is the environment of case 'ball'", tmp_path / "env.exr")
    report = tmp_path / "out"
    (tmp_path / "out").mkdir()
    os.symlink(tmp_path / "env.exr", report / "report.md")
    refused_unchanged(capsys, ["test", suite, "--report", report], "--report file", tmp_path / "env.exr")


def test_test_update_with_golden_dir_dot_refuses_to_write_over_an_environment(tmp_path, capsys):
    env = env_copy(tmp_path)
    suite = suite_with(tmp_path, 'golden_dir = "."\n' + CASE.replace("{name}", "env").replace("{env}", "env.exr"))
    refused_unchanged(capsys, ["test", suite, "--update"], "golden of case 'env'", env, suite)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["env.exr", "suite.toml"]


def test_a_case_named_report_md_with_report_is_refused_before_any_work(tmp_path, capsys):
    suite = suite_with(tmp_path, CASE.replace("{name}", "report.md").replace("{env}", "studio"))
    fake_golden(tmp_path / "golden" / "report.md.exr")
    assert_refused(capsys, ["test", suite, "--report", tmp_path / "rep"], "would be written inside --report file")
    assert not (tmp_path / "rep").exists()


def test_a_golden_path_that_is_a_folder(tmp_path, capsys):
    suite = suite_with(tmp_path, CASE.replace("{name}", "ball").replace("{env}", "studio"))
    (tmp_path / "golden" / "ball.exr").mkdir(parents=True)
    assert_refused(capsys, ["test", suite], "is a folder or device, not an EXR file")
    assert_refused(capsys, ["test", suite, "--update"], "ball.exr' is a folder")


# -- bundled names and paths -----------------------------------------------------------------------------------
def test_a_folder_named_like_a_bundled_environment_does_not_hide_it(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "studio").mkdir()
    (tmp_path / "shaderball").mkdir()
    (tmp_path / "skin").mkdir()
    rc, err = run(capsys, "render", "--size", "32x18", "--preset", "skin", "--out", "skin.png")
    assert rc == 0, err
    rc, err = run(capsys, "render", "--size", "32x18", "--out", "x.png")
    assert rc == 0, err
    assert (tmp_path / "x.png").is_file()
    assert_refused(capsys, ["render", "--env", "studio/", "--out", "y.png"], "is a folder, not an environment")


@pytest.mark.parametrize("args", [
    ["render", "--out", f"{{tmp}}/{LONG}.png"],
    ["render", "--out", "{tmp}/o.png", "--timings", f"{{tmp}}/{LONG}.json"],
    ["render", "--map", f"base_color={{tmp}}/{LONG}.png", "--out", "{tmp}/o.png"],
    ["render", "--mesh", f"{{tmp}}/{LONG}.obj", "--out", "{tmp}/o.png"],
    ["render", "--env", f"{{tmp}}/{LONG}.exr", "--out", "{tmp}/o.png"],
    ["sheet", "--vary", "f0=0.02,0.04", "--out", f"{{tmp}}/{LONG}/s.png"],
    ["compare", f"{{tmp}}/{LONG}.png", "{tmp}/a.png"],
    ["compare", "{tmp}/a.png", "{tmp}/a.png", "--heatmap", f"{{tmp}}/{LONG}.png"],
    ["test", "{tmp}/suite.toml", "--junit", f"{{tmp}}/{LONG}.xml"],
    ["test", "{tmp}/suite.toml", "--report", f"{{tmp}}/{LONG}"],
    ["test", f"{{tmp}}/{LONG}.toml"],
    ["render", f"{{tmp}}/{LONG}.toml", "--out", "{tmp}/o.png"],
    ["render", "--preset", f"{{tmp}}/{LONG}.toml", "--out", "{tmp}/o.png"],
    ["render", "--preset", LONG, "--out", "{tmp}/o.png"],
    ["sh", LONG],
    ["eval", "bp-lambert", "--dirs", f"{{tmp}}/{LONG}.npy", "--out", "{tmp}/o.npy"],
    ["view", "--shader-root", f"{{tmp}}/{LONG}"],
    ["report", "--out", f"{{tmp}}/{LONG}"],
    ["stress", "--out", f"{{tmp}}/{LONG}"],
])
def test_path_components_too_long_get_a_clear_error(tmp_path, capsys, args):
    png(tmp_path / "a.png")
    suite_with(tmp_path, CASE.replace("{name}", "ball").replace("{env}", "studio"))
    fake_golden(tmp_path / "golden" / "ball.exr")
    assert_refused(capsys, [a.replace("{tmp}", str(tmp_path)) for a in args], "bytes long")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "golden", "suite.toml"]


def test_folders_where_files_are_expected(tmp_path, capsys):
    (tmp_path / "m.png").mkdir()
    png(tmp_path / "a.png")
    rc, err = run(capsys, "render", "--map", f"base_color={tmp_path / 'm.png'}", "--size", "32x18",
                  "--out", tmp_path / "o.png")
    assert rc == 2 and "lookdev: error: map for 'base_color'" in err and "Traceback" not in err, err
    assert "m.png: is a folder, not an image file" in err, err
    assert_refused(capsys, ["compare", tmp_path / "m.png", tmp_path / "a.png"], "is a folder, not an image file")
    assert_refused(capsys, ["compare", tmp_path / "a.png", tmp_path / "m.png"], "is a folder, not an image file")
    assert not (tmp_path / "o.png").exists()
