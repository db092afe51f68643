"""Hypothesis-driven mutations of glTF JSON and MTL libraries (seeded, few examples): each file gives a clear
AssetError or a mesh that renders finite, with notes for what was not honoured; never a traceback, a NaN pixel or
a black image from a material that is not black."""

import copy
import json
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from gltf_builder import QUAD_FACES, QUAD_POSITIONS, QUAD_UV, Gltf, png_bytes
from lookdev.errors import AssetError
from lookdev.mesh.load import load_mesh
from lookdev.mesh.parts import mesh_notes

SETTINGS = settings(max_examples=40, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
W, H = 32, 24


def base_gltf() -> dict:
    """A two-node scene with a textured, normal-mapped, transformed material and a second UV set."""
    g = Gltf()
    color = g.image(png_bytes(np.full((2, 2, 3), (220, 120, 40), np.uint8)))
    mr = g.image(png_bytes(np.full((2, 2, 3), (0, 128, 0), np.uint8)))
    normal = g.image(png_bytes(np.full((2, 2, 3), (128, 128, 255), np.uint8)), embed="data")
    moved = {"KHR_texture_transform": {"offset": [0.1, 0.2], "rotation": 0.3, "scale": [2.0, 2.0]}}
    material = g.material(baseColorTexture={"index": color, "extensions": moved}, metallicFactor=0.0,
                          roughnessFactor=0.5, metallicRoughnessTexture={"index": mr, "extensions": moved},
                          normalTexture={"index": normal, "extensions": moved}, name="painted")
    mesh = g.mesh(QUAD_POSITIONS, QUAD_FACES, normals=np.tile([0, 0, 1.0], (4, 1)), uv0=QUAD_UV, uv1=QUAD_UV[::-1],
                  material=material)
    child = g.node(mesh, root=False, name="child", translation=[2.5, 0.0, 0.0])
    g.node(mesh, name="parent", scale=[1.0, 2.0, 1.0], children=[child])
    g.json["extensionsUsed"] = ["KHR_texture_transform"]
    uri = "data:application/octet-stream;base64,"
    import base64

    return {**g.json, "buffers": [{"byteLength": len(g.blob), "uri": uri + base64.b64encode(bytes(g.blob)).decode()}]}


BASE = base_gltf()


def paths(tree, prefix=()):
    """Every (container path, key) of the JSON tree, the buffers' data URI excluded (its bytes are not JSON)."""
    out = []
    items = tree.items() if isinstance(tree, dict) else enumerate(tree) if isinstance(tree, list) else ()
    for key, value in items:
        if key == "uri" and isinstance(value, str) and value.startswith("data:application"):
            continue
        out.append((prefix, key))
        out.extend(paths(value, prefix + (key,)))
    return out


PATHS = paths(BASE)
json_values = st.recursive(st.none() | st.booleans() | st.integers(-3, 2 ** 33) | st.text(max_size=6)
                           | st.floats(allow_nan=True, allow_infinity=True),
                           lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=4), inner,
                                                                                        max_size=3), max_leaves=6)
mutation = st.tuples(st.sampled_from(range(len(PATHS))), st.sampled_from(["delete", "replace"]), json_values)


def mutate(tree: dict, steps) -> dict:
    tree = copy.deepcopy(tree)
    for index, action, value in steps:
        prefix, key = PATHS[index]
        container = tree
        try:
            for part in prefix:
                container = container[part]
            if action == "delete":
                del container[key]
            else:
                container[key] = value
        except (KeyError, IndexError, TypeError):
            continue            # an earlier mutation removed or replaced this path
    return tree


def render_checked(renderer, mesh):
    """The mesh renders finite; black only where every part's own material is black."""
    from lookdev.scene.scene import Light, Scene

    s = Scene(environment=None, width=W, height=H)
    s.set_lights([Light((0.2, 0.4, 1.0))])
    renderer.set_mesh(mesh)
    renderer.render_hdr(s, (W, H))
    img = renderer.read_hdr((W, H))
    assert np.isfinite(img).all()
    black_materials = all(p.material is not None and not any(p.material.values.get("base_color", (1,)))
                          and not any(p.material.values.get("f0", (1,))) for p in mesh.parts)
    assert img.max() > 0 or black_materials


@pytest.fixture(scope="module")
def renderer(gl_ctx):
    from lookdev.render.renderer import Renderer

    r = Renderer(gl_ctx)
    r.set_environment(None)
    return r


def test_the_unmutated_file_loads_without_notes(renderer):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "base.gltf"
        path.write_text(json.dumps(BASE))
        mesh = load_mesh(path)
    assert mesh.triangles == 4 and not mesh_notes(mesh)
    assert sorted(mesh.parts[0].material.maps) == ["base_color", "normal", "roughness", "shininess"]
    render_checked(renderer, mesh)


@seed(19)
@SETTINGS
@given(st.lists(mutation, min_size=1, max_size=3), st.booleans())
def test_gltf_json_mutations_give_an_error_or_a_render(renderer, steps, binary):
    tree = mutate(BASE, steps)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "mutated.gltf"
        path.write_text(json.dumps(tree))
        if binary:                                  # the same JSON in a GLB container (its buffer stays a URI)
            from gltf_builder import struct_glb

            path = struct_glb(path)
        try:
            mesh = load_mesh(path)
        except AssetError as exc:
            assert str(path) in str(exc)
            return
    assert np.isfinite(mesh.positions).all() and np.isfinite(mesh.normals).all()
    assert mesh.uvs is None or np.isfinite(mesh.uvs).all()
    render_checked(renderer, mesh)


OBJ = ("mtllib {mtl}\nusemtl {use}\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
       "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n")
names = st.sampled_from(["red", "blue", "material_0", "", "a b"])
texture_names = st.sampled_from(["tex.png", ".\\tex.png", "sub\\tex.png", "C:\\art\\tex.png", "-s 1 1 1 tex.png",
                                 "-bm", "gone.png", "../tex.png", "empty.png", "bad.png", "tex.PNG", "sub/tex.png"])
numbers = st.sampled_from(["1", "0.5", "-1", "nan", "inf", "1e40", "x", "", "-2", "0"])
mtl_lines = st.one_of(
    st.builds(lambda n: f"newmtl {n}", names),
    st.builds(lambda k, a, b, c: f"{k} {a} {b} {c}", st.sampled_from(["Kd", "Ks", "Ka"]), numbers, numbers, numbers),
    st.builds(lambda k, a: f"{k} {a}", st.sampled_from(["Kd", "Ns", "d", "Tr", "illum", "Ni"]), numbers),
    st.builds(lambda k, t: f"{k} {t}", st.sampled_from(["map_Kd", "map_Bump", "norm", "map_Ks", "bump", "map_d"]),
              texture_names),
    st.text(max_size=12))


@seed(19)
@SETTINGS
@given(st.lists(mtl_lines, max_size=8), names, st.sampled_from(["m.mtl", "M.MTL", "sub\\m.mtl", "gone.mtl"]))
def test_mtl_mutations_give_a_render_with_notes(renderer, lines, use, mtl):
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "obj"
        (folder / "sub").mkdir(parents=True)
        red = png_bytes(np.full((2, 2, 3), (255, 0, 0), np.uint8))
        for where in (folder / "tex.png", folder / "sub" / "tex.png", Path(tmp) / "tex.png"):
            where.write_bytes(red)
        (folder / "empty.png").write_bytes(b"")
        (folder / "bad.png").write_bytes(b"\x89PNG\r\n\x1a\nnot a png")
        text = "\n".join(["newmtl red", "Kd 1 0 0"] + lines)
        (folder / "m.mtl").write_text(text)
        (folder / "obj.obj").write_text(OBJ.format(mtl=mtl, use=use or "red"))
        mesh = load_mesh(folder / "obj.obj")
    assert mesh.triangles == 2
    for note in mesh_notes(mesh):
        assert "obj.obj" in note
    render_checked(renderer, mesh)


def test_one_reader_of_a_glb_json_chunk_for_the_header_and_the_whole_file(tmp_path):
    """lookdev.mesh.gltf_file.read_header reads a GLB's JSON chunk and nothing after it, the same chunk
    read_gltf's container reader parses; the output rule's list of referenced files reads it through it."""
    import json
    import struct

    from lookdev.errors import AssetError
    from lookdev.mesh import files, gltf_file

    header = {"asset": {"version": "2.0"}, "buffers": [{"uri": "data.bin", "byteLength": 4}],
              "images": [{"uri": "tex%20one.png"}]}
    text = json.dumps(header).encode()
    text += b" " * (-len(text) % 4)
    binary = b"\0" * 4

    def glb(path, json_chunk, tail=b""):
        body = struct.pack("<II", len(json_chunk), 0x4E4F534A) + json_chunk + tail
        path.write_bytes(b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body)
        return path

    path = glb(tmp_path / "a.glb", text, struct.pack("<II", 4, 0x004E4942) + binary)
    (tmp_path / "data.bin").write_bytes(b"\0" * 4)
    (tmp_path / "tex one.png").write_bytes(b"png")
    assert gltf_file.read_header(path) == header
    assert gltf_file._glb(path.read_bytes(), path) == (header, binary)
    assert [p.name for _, p in files.referenced_files(path)] == ["data.bin", "tex one.png"]
    # the header alone is read: a binary chunk cut short does not matter to it, the whole-file reader refuses it
    cut = glb(tmp_path / "cut.glb", text, struct.pack("<II", 4096, 0x004E4942) + binary)
    assert gltf_file.read_header(cut) == header
    with pytest.raises(AssetError, match="a chunk runs past the end"):
        gltf_file._glb(cut.read_bytes(), cut)
    # both refuse the same bad JSON chunk with the same message
    bad = glb(tmp_path / "bad.glb", b"{not json")
    for read in (gltf_file.read_header, gltf_file.read_gltf):
        with pytest.raises(AssetError, match="its JSON does not parse"):
            read(bad)
    assert files.referenced_files(bad) == []
    with pytest.raises(AssetError, match="larger than 8 bytes"):
        gltf_file.read_header(path, max_bytes=8)
    gltf = tmp_path / "b.gltf"
    gltf.write_text(json.dumps(header))
    assert gltf_file.read_header(gltf) == header and len(files.referenced_files(gltf)) == 2
