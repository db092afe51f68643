"""A loaded mesh in the user cache (lookdev/mesh/cache.py): a second load is the cache's and identical to the first,
a changed file is loaded afresh, --no-cache bypasses, a corrupt entry is rebuilt, a load that read other files
(an OBJ's MTL) is never stored, and a warm load needs no trimesh. Every test uses a cache folder of its own."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from lookdev.environment import cache as env_cache
from lookdev.mesh import cache as mesh_cache
from lookdev.mesh import load as mesh_load

ROOT = Path(__file__).resolve().parents[2]
TEAPOT = ROOT / "lookdev" / "assets" / "meshes" / "teapot.ply"


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    monkeypatch.delenv(env_cache.NO_CACHE_VARIABLE, raising=False)
    return tmp_path / "xdg" / "lookdev"


@pytest.fixture
def builds(monkeypatch):
    """The paths trimesh parsed (lookdev.mesh.load._load_trimesh calls)."""
    calls = []
    real = mesh_load._load_trimesh

    def counting(path, ext):
        calls.append(Path(path))
        return real(path, ext)

    monkeypatch.setattr(mesh_load, "_load_trimesh", counting)
    return calls


def mesh_entries(folder: Path) -> list[Path]:
    return sorted(folder.glob("mesh-*.bin")) if folder.is_dir() else []


def assert_same(a, b):
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if f.name == "parts":                        # Part compares by identity: compare what it holds
            x, y = ([(p.name, p.start, p.count, p.material) for p in v] for v in (x, y))
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            assert x is not None and y is not None, f.name
            assert x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y), f.name
        else:
            assert x == y, f.name


def box_ply(path: Path, extents=(1.0, 2.0, 3.0)) -> Path:
    trimesh.creation.box(extents=extents).export(path)
    return path


def test_a_second_load_comes_from_the_cache_and_is_identical(cache, builds, tmp_path):
    mesh = tmp_path / "teapot.ply"
    mesh.write_bytes(TEAPOT.read_bytes())
    first = mesh_load.load_mesh(mesh)
    second = mesh_load.load_mesh(mesh)
    assert builds == [mesh] and len(mesh_entries(cache)) == 1
    assert_same(first, second)
    assert second.parts and second.parts[0].count == len(second.positions)


def test_the_same_bytes_under_another_name_are_one_entry_named_by_the_caller(cache, builds, tmp_path):
    a, b = tmp_path / "a.ply", tmp_path / "b.ply"
    box_ply(a)
    b.write_bytes(a.read_bytes())
    mesh_load.load_mesh(a)
    other = mesh_load.load_mesh(b)
    assert builds == [a] and len(mesh_entries(cache)) == 1
    assert other.name == "b" and other.path == b


def test_a_changed_file_is_not_served_stale(cache, builds, tmp_path):
    path = box_ply(tmp_path / "box.ply")
    before = mesh_load.load_mesh(path)
    box_ply(path, extents=(3.0, 1.0, 1.0))
    after = mesh_load.load_mesh(path)
    assert len(builds) == 2
    assert not np.array_equal(before.positions, after.positions)
    os.environ[env_cache.NO_CACHE_VARIABLE] = "1"
    try:
        assert_same(after, mesh_load.load_mesh(path))               # what a load without the cache gives
    finally:
        del os.environ[env_cache.NO_CACHE_VARIABLE]


def test_no_cache_reads_and_writes_nothing(cache, builds, tmp_path, monkeypatch):
    path = box_ply(tmp_path / "box.stl")
    mesh_load.load_mesh(path)
    monkeypatch.setenv(env_cache.NO_CACHE_VARIABLE, "1")
    mesh_load.load_mesh(path)                                        # not read
    mesh_load.load_mesh(box_ply(tmp_path / "other.stl", (1.0, 1.0, 5.0)))
    assert len(builds) == 3 and len(mesh_entries(cache)) == 1       # not written


@pytest.mark.parametrize("damage", ["flip a byte", "truncate", "not a mesh"])
def test_a_corrupt_entry_is_rebuilt(cache, builds, tmp_path, damage):
    path = box_ply(tmp_path / "box.ply")
    first = mesh_load.load_mesh(path)
    (entry,) = mesh_entries(cache)
    if damage == "not a mesh":                       # a whole, checksummed entry whose payload holds no mesh
        env_cache.write_entry(entry, [b"PK\x03\x04 not an npz"])
    else:
        data = entry.read_bytes()
        entry.write_bytes(data[:-1] + bytes([data[-1] ^ 1]) if damage == "flip a byte" else data[:-3])
    again = mesh_load.load_mesh(path)
    assert len(builds) == 2
    assert_same(first, again)
    mesh_load.load_mesh(path)
    assert len(builds) == 2                          # the rebuilt entry serves the next load


def test_an_entry_with_inconsistent_arrays_is_rebuilt(cache, builds, tmp_path):
    path = box_ply(tmp_path / "box.ply")
    first = mesh_load.load_mesh(path)
    (entry,) = mesh_entries(cache)
    bad = dataclasses.replace(first, indices=first.indices + np.uint32(len(first.positions)))   # out of range
    env_cache.write_entry(entry, [mesh_cache.encode(bad)])
    assert_same(first, mesh_load.load_mesh(path))
    assert len(builds) == 2


def test_an_obj_that_reads_its_mtl_is_never_stored(cache, builds, tmp_path):
    (tmp_path / "m.mtl").write_text("newmtl red\nKd 0.8 0.1 0.1\n")
    obj = tmp_path / "m.obj"
    obj.write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n")
    first = mesh_load.load_mesh(obj)
    assert first.parts[0].material is not None
    (tmp_path / "m.mtl").write_text("newmtl red\nKd 0.1 0.8 0.1\n")
    second = mesh_load.load_mesh(obj)
    assert len(builds) == 2 and not mesh_entries(cache)
    assert first.parts[0].material.values != second.parts[0].material.values


def test_an_obj_that_reads_nothing_else_is_stored(cache, builds, tmp_path):
    obj = tmp_path / "plain.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    first = mesh_load.load_mesh(obj)
    assert_same(first, mesh_load.load_mesh(obj))
    assert len(builds) == 1 and len(mesh_entries(cache)) == 1


def test_a_warm_load_does_not_import_trimesh(cache, tmp_path):
    path = box_ply(tmp_path / "box.ply")
    code = ("import sys; from lookdev.mesh.load import load_mesh; m = load_mesh(sys.argv[1]); "
            "print(len(m.positions), 'trimesh' in sys.modules)")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    runs = [subprocess.run([sys.executable, "-c", code, str(path)], env=env, capture_output=True, text=True,
                           check=True).stdout.split() for _ in range(2)]
    assert runs[0][1] == "True" and runs[1] == [runs[0][0], "False"]


def test_a_mesh_whose_entry_would_pass_its_bound_is_not_stored(cache, builds, tmp_path, monkeypatch):
    monkeypatch.setattr(mesh_cache, "MAX_ENTRY", 100)
    path = box_ply(tmp_path / "box.ply")
    first = mesh_load.load_mesh(path)
    assert_same(first, mesh_load.load_mesh(path))
    assert len(builds) == 2 and not mesh_entries(cache)
