"""Property-based tests (hypothesis) of everything that parses user input: scene and preset tables, `--set`,
`--vary` and `--configs` (the sheet's suites of renders), configuration overrides, `eval`'s direction arrays and
the mesh loader on generated meshes. The property: a clean LookdevError, or a result that is finite (and
non-negative where it is radiance) and inside its declared ranges; never any other exception."""

from pathlib import Path

import numpy as np
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lookdev.registry.config import parse_config
from lookdev.errors import LookdevError
from lookdev.scene.scene import CAMERA_RANGES, Scene, apply_table
from lookdev.registry.parameters import ALL as ALL_PARAMS

FAST = settings(max_examples=60, deadline=None, database=None,     # no .hypothesis/ folder in the checkout
                suppress_health_check=[HealthCheck.too_slow])
PATH = Path("generated.toml")
PARAM_NAMES = [p.name for p in ALL_PARAMS]

numbers = st.one_of(st.integers(-10 ** 6, 10 ** 6), st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([0, 1, -1, 0.5, 1e308, -1e308, 5e-324]))
scalars = st.one_of(numbers, st.booleans(), st.text(max_size=6), st.sampled_from(["none", "64", "111", "studio"]))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                      st.dictionaries(st.text(max_size=5), inner, max_size=3)),
                      max_leaves=8)


def keyed(keys, value_strategy=values):
    return st.dictionaries(st.one_of(st.sampled_from(keys), st.text(max_size=4)), value_strategy, max_size=4)


tables = st.fixed_dictionaries({}, optional={
    "config": st.one_of(st.sampled_from(["bp-lambert", "layered-bp-lambert:absorption=linear", "nope",
                                         "bp-lambert:sh_bands=x"]), values),
    "params": st.one_of(keyed(PARAM_NAMES, st.one_of(numbers, st.lists(numbers, min_size=1, max_size=4),
                                                     scalars)), values),
    "camera": st.one_of(keyed(list(CAMERA_RANGES), numbers), values),
    "view": st.one_of(keyed(["tonemap", "background", "two_sided", "width", "height"]), values),
    "lights": st.one_of(st.lists(st.fixed_dictionaries({"direction": st.lists(numbers, min_size=0, max_size=4)},
                                                       optional={"weight": numbers}), max_size=3), values),
    "junk": values,
})


def check_scene(scene: Scene) -> None:
    for key, (lo, hi, _, _) in CAMERA_RANGES.items():
        assert lo <= getattr(scene.camera, key) <= hi
    for name, value in scene.params.values.items():
        decl = scene.params.decl(name)
        for v in np.atleast_1d(np.asarray(value, np.float64)):
            assert np.isfinite(v) and decl.lo <= v <= decl.hi
    for light in scene.lights:
        unit = light.unit()
        assert np.isfinite(unit).all() and abs(np.linalg.norm(unit) - 1.0) < 1e-12
        assert np.isfinite(light.weight) and light.weight >= 0.0
    assert 1 <= scene.width <= 8192 and 1 <= scene.height <= 8192
    assert parse_config(scene.config.text) == scene.config.cfg   # the text form reads back to the held value


@FAST
@given(tables)
def test_scene_and_preset_tables(data):
    try:
        scene = apply_table(Scene(), data, PATH)
    except LookdevError as exc:
        assert str(exc).startswith(str(PATH))
        return
    check_scene(scene)


@FAST
@given(st.sampled_from(PARAM_NAMES), st.one_of(st.text(max_size=12), st.lists(numbers, max_size=4).map(
    lambda xs: ",".join(str(x) for x in xs))))
def test_set_assignments(key, text):
    scene = Scene()
    try:
        scene.params.set_text(f"{key}={text}")
    except LookdevError:
        return
    check_scene(scene)


@FAST
@given(st.text(max_size=30), st.text(max_size=30))
def test_sheet_suites_and_config_overrides(vary, configs):
    from lookdev.batch.sheet import config_axis, param_axis

    for parse in (lambda: param_axis(Scene(), vary), lambda: config_axis(configs), lambda: parse_config(configs)):
        try:
            parse()
        except LookdevError:
            pass


@FAST
@given(st.sampled_from(PARAM_NAMES), st.lists(numbers, min_size=1, max_size=4))
def test_vary_values_are_validated(key, xs):
    from lookdev.batch.sheet import param_axis

    scene = Scene()
    try:
        axis = param_axis(scene, f"{key}=" + ",".join(":".join([str(x)] * 3) if scene.params.decl(key).kind == "color"
                                                     else str(x) for x in xs))
    except LookdevError:
        return
    for _, value in axis.steps:
        scene.params.set(key, value)
    check_scene(scene)


direction_arrays = st.one_of(
    st.integers(0, 4).flatmap(lambda n: st.lists(st.lists(st.lists(numbers, min_size=3, max_size=3), min_size=2,
                                                           max_size=2), min_size=n, max_size=n)).map(np.array),
    st.lists(numbers, max_size=7).map(np.array),
)


@FAST
@given(direction_arrays)
def test_eval_direction_arrays(data):
    from lookdev.registry.config import CONFIGS
    from lookdev.render.gpu_eval import check_dirs
    from lookdev.registry.param import ParamValues
    from lookdev.shading.model import direct

    try:
        dirs = check_dirs(np.asarray(data, dtype=np.float64))
    except (LookdevError,) as exc:
        assert str(exc)
        return
    values = ParamValues.defaults(ALL_PARAMS).as_arrays()
    n = np.tile([0.0, 0.0, 1.0], (len(dirs), 1))
    for name in ("bp-lambert", "layered-bp-oren-nayar"):
        with np.errstate(all="ignore"):
            out = direct(CONFIGS[name][0], values, n, dirs[:, 0], dirs[:, 1])
        assert np.isfinite(out).all() and (out >= 0).all()


coordinates = st.floats(-1e3, 1e3, allow_nan=False)
meshes = st.tuples(
    st.lists(st.tuples(coordinates, coordinates, coordinates), min_size=3, max_size=12),
    st.lists(st.tuples(st.integers(0, 11), st.integers(0, 11), st.integers(0, 11)), min_size=1, max_size=16),
    st.sampled_from([1e-30, 1e-6, 1.0, 1e6, 1e30]),
    st.sampled_from([0.0, 1e4, -1e8, 1e15]),
)


@FAST
@given(meshes, st.sampled_from([None, ".ply", ".obj", ".stl", ".glb"]))
def test_generated_meshes(tmp_path_factory, mesh, ext):
    from lookdev.mesh.load import from_trimesh, load_mesh

    vertices, faces, scale, offset = mesh
    v = np.asarray(vertices, np.float64) * scale + offset
    f = np.asarray(faces, np.int64) % len(v)
    tri = trimesh.Trimesh(v, f, process=False)
    try:
        if ext is None:
            data = from_trimesh(tri, "generated")
        else:                                   # through a file: the loader's own parsing and checks
            path = tmp_path_factory.mktemp("mesh") / f"generated{ext}"
            try:
                tri.export(path)
            except Exception:                  # trimesh cannot write every generated mesh; not the loader's concern
                return
            data = load_mesh(path)
    except LookdevError as exc:
        assert "generated" in str(exc)
        return
    assert np.isfinite(data.positions).all() and np.isfinite(data.normals).all()
    assert np.linalg.norm(data.positions, axis=1).max() <= 1.0 + 1e-5
    np.testing.assert_allclose(np.linalg.norm(data.normals, axis=1), 1.0, atol=1e-5)
    assert data.indices.max() < len(data.positions)
