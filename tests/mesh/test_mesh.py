"""lookdev.mesh.load: bundled meshes, formats written by trimesh, normals, framing and bad inputs."""

import numpy as np
import pytest
import trimesh

from conftest import SHARED_DATA
from lookdev import ASSET_DIR
from lookdev.errors import AssetError
from lookdev.mesh.load import SUPPORTED, from_trimesh, load_mesh, smooth_normals, sphere

MESHES = ASSET_DIR / "meshes"
TRIANGLES = {"shaderball": 55742, "bunny": 3674, "teapot": 992, "suzanne": 15744}


def mesh_file(name):
    """Bundled meshes live in lookdev/assets/meshes; suzanne (no stated licence) only in ../shared/data."""
    bundled = MESHES / f"{name}.ply"
    if bundled.exists():
        return bundled
    shared = SHARED_DATA / "meshes" / f"{name}.ply"
    if not shared.exists():
        pytest.skip(f"{name}.ply is not bundled and ../shared/data is not present")
    return shared


def check_mesh(m):
    assert m.positions.dtype == np.float32 and m.positions.ndim == 2 and m.positions.shape[1] == 3
    assert m.normals.dtype == np.float32 and m.normals.shape == m.positions.shape
    assert m.indices.dtype == np.uint32 and m.indices.shape == (m.triangles, 3)
    assert m.indices.max() < len(m.positions)
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0, atol=1e-6)
    for a in (m.positions, m.normals, m.indices):
        assert a.flags.c_contiguous


def radial_alignment(m, centre):
    r = m.file_positions() - centre
    return np.einsum("ij,ij->i", m.normals, r / np.linalg.norm(r, axis=1, keepdims=True))


def outward_winding(m, centre):
    p = m.file_positions()
    f = m.indices.astype(np.int64)
    n = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
    return np.einsum("ij,ij->i", n, p[f].mean(axis=1) - centre)


@pytest.mark.parametrize("name", sorted(TRIANGLES))
def test_bundled_meshes(name):
    m = load_mesh(mesh_file(name))
    check_mesh(m)
    assert m.triangles == TRIANGLES[name] and m.name == name
    assert m.normals_source == "computed"
    framed = m.framed()
    np.testing.assert_allclose(framed.center, 0.0, atol=1e-6)
    assert framed.radius == pytest.approx(1.0, abs=1e-6)
    assert np.linalg.norm(framed.positions, axis=1).max() <= 1.0 + 1e-6
    np.testing.assert_array_equal(framed.normals, m.normals)


def test_licenses_are_bundled():
    text = (MESHES / "LICENSES.md").read_text(encoding="utf-8")
    assert '"material ball", Copyright (c) 2016 Allegorithmic' in text and "CC-BY-4.0" in text
    for path in MESHES.glob("*.ply"):
        assert f"{path.name} |" in text


def test_computed_normals_are_smooth_across_split_vertices(tmp_path):
    # an STL has no shared vertices: the normals still follow the sphere because positions are welded
    ball = trimesh.creation.icosphere(subdivisions=2)
    path = tmp_path / "ball.stl"
    ball.export(path)
    m = load_mesh(path)
    check_mesh(m)
    assert len(m.positions) == 3 * m.triangles == 3 * len(ball.faces)   # vertex order kept (process=False)
    assert m.normals_source == "computed"
    assert radial_alignment(m, 0.0).min() > 0.995


def test_obj_with_normals(tmp_path):
    ball = trimesh.creation.icosphere(subdivisions=2)
    path = tmp_path / "ball.obj"
    ball.export(path, include_normals=True)
    m = load_mesh(path)
    check_mesh(m)
    assert m.triangles == len(ball.faces) and m.normals_source == "file"
    assert radial_alignment(m, 0.0).min() > 0.999


def test_obj_without_normals_and_quads(tmp_path):
    path = tmp_path / "quad.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    m = load_mesh(path)
    check_mesh(m)
    assert m.triangles == 2 and m.normals_source == "computed"
    np.testing.assert_allclose(m.normals, np.tile([0.0, 0.0, 1.0], (4, 1)), atol=1e-7)


def test_glb_node_transforms_are_applied(tmp_path):
    ball = trimesh.creation.icosphere(subdivisions=2)
    ball.vertex_normals                      # cached normals are written to the file
    scene = trimesh.Scene()
    move = trimesh.transformations.translation_matrix([3.0, -1.0, 0.5])
    stretch = np.diag([2.0, 1.0, 1.0, 1.0])
    scene.add_geometry(ball, node_name="moved", geom_name="ball", transform=move)
    scene.add_geometry(ball, node_name="stretched", geom_name="ball", transform=stretch @ np.eye(4))
    path = tmp_path / "scene.glb"
    scene.export(path)
    m = load_mesh(path)
    check_mesh(m)
    assert m.triangles == 2 * len(ball.faces)
    assert m.normals_source == "file"
    # bounds: the moved ball spans [2, 4] in x and the stretched one [-2, 2]
    q = m.file_positions()
    np.testing.assert_allclose(q.min(axis=0), [-2.0, -2.0, -1.0], atol=1e-5)
    np.testing.assert_allclose(q.max(axis=0), [4.0, 1.0, 1.5], atol=1e-5)
    moved = q[:, 0] > 2.0 + 1e-3
    np.testing.assert_allclose(np.linalg.norm(q[moved] - [3.0, -1.0, 0.5], axis=1), 1.0, atol=1e-5)
    # normals of the stretched ball follow the inverse transpose: the ellipsoid gradient (x/4, y, z)
    part = np.abs((q * [0.5, 1.0, 1.0]) ** 2 @ [1.0, 1.0, 1.0] - 1.0) < 1e-4   # on the stretched ball
    assert part.sum() == len(ball.vertices)
    p = q[part]
    grad = p * [0.25, 1.0, 1.0]
    grad /= np.linalg.norm(grad, axis=1, keepdims=True)
    assert np.einsum("ij,ij->i", m.normals[part], grad).min() > 0.995


def test_glb_mirroring_transform_keeps_outward_winding(tmp_path):
    ball = trimesh.creation.icosphere(subdivisions=1)
    scene = trimesh.Scene()
    scene.add_geometry(ball, node_name="mirror", transform=np.diag([-1.0, 1.0, 1.0, 1.0]))
    path = tmp_path / "mirror.glb"
    scene.export(path)
    m = load_mesh(path)
    assert outward_winding(m, 0.0).min() > 0.0
    assert radial_alignment(m, 0.0).min() > 0.99


def test_ply_point_cloud_and_isolated_vertex(tmp_path):
    # a PLY keeps an unreferenced vertex: its normal is degenerate, replaced by a unit vector and counted
    path = tmp_path / "extra.ply"
    mesh = trimesh.Trimesh(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]], faces=[[0, 1, 2]], process=False)
    mesh.export(path)
    m = load_mesh(path)
    check_mesh(m)
    assert len(m.positions) == 4 and m.fixed_normals == 1
    np.testing.assert_allclose(m.normals[:3], np.tile([0.0, 0.0, 1.0], (3, 1)), atol=1e-7)
    assert "1 degenerate normals replaced" in m.summary()


def test_degenerate_file_normal_is_replaced(tmp_path):
    path = tmp_path / "zero_normal.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 0\nvn 0 0 1\nf 1//1 2//2 3//3\n")
    m = load_mesh(path)
    check_mesh(m)
    assert m.normals_source == "file" and m.fixed_normals == 1


def test_framing():
    ball = trimesh.creation.icosphere(subdivisions=2, radius=3.0)
    ball.apply_translation([10.0, -4.0, 2.0])
    assert sphere(2).radius == pytest.approx(1.0, abs=1e-6)
    m = from_trimesh(ball, "ball")
    np.testing.assert_allclose(m.center, [10.0, -4.0, 2.0], atol=1e-5)
    assert m.radius == pytest.approx(3.0, rel=1e-6)
    f = m.framed()
    assert np.linalg.norm(f.positions, axis=1).max() == pytest.approx(1.0, abs=1e-6)
    np.testing.assert_allclose(f.center, 0.0, atol=1e-6)


def test_sphere():
    s = sphere(3)
    check_mesh(s)
    assert s.triangles == 20 * 4**3 and s.normals_source == "analytic"
    np.testing.assert_allclose(s.normals, s.positions, atol=1e-6)
    assert outward_winding(s, 0.0).min() > 0.0


def test_smooth_normals_are_area_weighted():
    # vertex 0 is shared by a big triangle facing +z and a small one facing +x
    p = np.array([[0, 0, 0], [4, 0, 0], [0, 4, 0], [0, 0, 1], [0, 1, 0]], np.float32)
    f = np.array([[0, 1, 2], [0, 4, 3]])
    n, ok = smooth_normals(p, f)
    assert ok.all()
    expect = np.array([1.0, 0.0, 16.0]) / np.hypot(1.0, 16.0)      # areas 8 and 0.5
    np.testing.assert_allclose(n[0], expect, atol=1e-12)


# -- bad inputs --------------------------------------------------------------------------------------------
def test_missing_file(tmp_path):
    with pytest.raises(AssetError, match="nothing.obj: no such file"):
        load_mesh(tmp_path / "nothing.obj")


def test_unsupported_extension(tmp_path):
    path = tmp_path / "mesh.fbx"
    path.write_text("x")
    with pytest.raises(AssetError, match=r"mesh.fbx: unsupported mesh format '.fbx'; supported: .obj, .ply"):
        load_mesh(path)
    assert SUPPORTED == (".obj", ".ply", ".stl", ".gltf", ".glb")


@pytest.mark.parametrize("name,text", [
    ("broken.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n"),
    ("broken.gltf", "{not json"),
    ("broken.glb", "glTF but not really"),
    ("indices.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n"),
])
def test_unparseable_files(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(AssetError, match=name):
        load_mesh(path)


@pytest.mark.parametrize("name,text", [("empty.obj", "# nothing here\n"), ("empty.stl", "solid x\nendsolid x\n")])
def test_empty_files(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(AssetError, match=f"{name}: contains no mesh data"):
        load_mesh(path)


def test_mesh_without_faces(tmp_path):
    path = tmp_path / "nofaces.ply"
    path.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face 0\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n")
    with pytest.raises(AssetError, match="nofaces.ply: has 3 vertices but no faces"):
        load_mesh(path)


def test_point_cloud(tmp_path):
    path = tmp_path / "cloud.ply"
    trimesh.PointCloud(np.random.default_rng(0).random((10, 3))).export(path)
    with pytest.raises(AssetError, match="cloud.ply: has 10 vertices but no faces .a point cloud."):
        load_mesh(path)


def test_non_finite_positions(tmp_path):
    path = tmp_path / "nan.obj"
    path.write_text("v 0 0 nan\nv 1 0 0\nv 0 1 inf\nf 1 2 3\n")
    with pytest.raises(AssetError, match="nan.obj: 2 vertex positions are NaN or Inf"):
        load_mesh(path)


def test_zero_area_mesh(tmp_path):
    path = tmp_path / "flat.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    with pytest.raises(AssetError, match="flat.obj: every triangle has zero area"):
        load_mesh(path)
