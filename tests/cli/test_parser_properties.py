"""Property-based tests (hypothesis, derandomized: the same examples every run) of the scene and suite parsers
and the output rule on what they collect: suite tables with hostile names, paths and values, and valid scene and
suite files with their text mutated. The property: a clean LookdevError (a message, no traceback) or a valid
result; and for a valid suite, collecting its inputs and outputs and applying the output rule (lookdev/io/paths.py)
raises nothing but a LookdevError."""

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lookdev.errors import LookdevError
from lookdev.io.paths import refuse_overwriting_inputs
from lookdev.scene.inputs import scene_inputs
from lookdev.scene.scene import Scene, load_scene
from lookdev.testing.suite import NAME_RE, _build_suite, load_suite

SEEDED = settings(max_examples=150, deadline=None, database=None, derandomize=True,
                  suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
LONG = "x" * 300

# names a user might give: bundled ones, a folder named like a bundled one, files that exist, hostile text
HOSTILE_NAMES = ["studio", "sunset", "bunny", "shaderball", "none", "", "studio/", "env.exr", "quad.obj",
                 "suite.toml", "golden", LONG, f"{LONG}.exr", f"{LONG}/a.exr", "a\0b", "../..", "/", "~", ".", "skin"]
PATH_KEYS = ["mesh", "environment", "scene", "preset", "golden_dir", "maps"]
asset_names = st.one_of(st.sampled_from(HOSTILE_NAMES), st.text(max_size=8))
case_names = st.one_of(st.sampled_from(["ball", "report.md", "env", "a.b", "-x", "", "ball"]), st.text(max_size=6))
scalars = st.one_of(st.integers(-3, 10 ** 4), st.floats(allow_nan=True), st.booleans(), asset_names)
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                      st.dictionaries(st.text(max_size=4), inner, max_size=2)),
                      max_leaves=5)
tolerances = st.one_of(st.fixed_dictionaries({}, optional={"flip_mean": st.floats(), "psnr": scalars,
                                                            "nope": scalars}), values)
case_tables = st.fixed_dictionaries({"name": case_names}, optional={
    "mesh": asset_names, "environment": asset_names, "scene": asset_names, "preset": asset_names,
    "size": st.one_of(st.sampled_from(["32x18", "0x5", "9000x2", "axb", [4, 4], [True, 1]]), values),
    "tolerance": tolerances, "flip_threshold": scalars, "params": values, "config": values, "junk": values})
suite_tables = st.fixed_dictionaries({"case": st.one_of(st.lists(case_tables, max_size=3), values)}, optional={
    "golden_dir": st.one_of(asset_names, values), "defaults": st.one_of(
        st.fixed_dictionaries({}, optional={"tolerance": tolerances, "size": st.just("32x18"),
                                            "environment": asset_names}), values),
    "renderer_tolerance": tolerances})


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A suite folder holding what the names above may hit: an environment, a mesh with its MTL, a scene file,
    a folder named like a bundled environment, and a goldens folder."""
    import shutil

    from lookdev import HDRI_DIR

    root = tmp_path_factory.mktemp("suite")
    shutil.copy(HDRI_DIR / "studio.exr", root / "env.exr")
    (root / "quad.obj").write_text("mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (root / "quad.mtl").write_text("newmtl m\nmap_Kd env.exr\n")
    (root / "scene.toml").write_text('environment = "env.exr"\n')
    (root / "studio").mkdir()
    (root / "golden").mkdir()
    return root


def check_suite(suite, folder: Path) -> None:
    from lookdev.testing.cli import suite_inputs, suite_outputs

    names = [c.name for c in suite.cases]
    assert len(set(names)) == len(names) and all(NAME_RE.match(n) for n in names)
    for case in suite.cases:
        assert case.tolerance and suite.golden_path(case).parent == suite.golden_dir
        for _, path in scene_inputs(case.scene):
            assert isinstance(path, Path)

    class Args:
        update, junit, report = False, str(folder / "junit.xml"), str(folder / "report")

    for update in (False, True):
        Args.update = update
        try:
            refuse_overwriting_inputs(suite_outputs(suite, suite.cases, Args),
                                      suite_inputs(suite, suite.cases, update))
        except LookdevError as exc:
            assert str(exc)


@SEEDED
@given(suite_tables)
def test_suite_tables(folder, data):
    path = folder / "suite.toml"
    try:
        suite = _build_suite(path, data)
    except LookdevError as exc:
        assert str(exc)
        return
    check_suite(suite, folder)


@pytest.mark.parametrize("key", PATH_KEYS)
def test_suite_path_values(folder, key):
    """One path-bearing key at a time, in an otherwise valid suite: every hostile name meets its parser."""
    for value in HOSTILE_NAMES:
        for name in ("ball", "report.md", "env"):
            suite_with_path(folder, key, value, name)


@SEEDED
@given(st.sampled_from(PATH_KEYS), st.text(max_size=12), st.sampled_from(["ball", "report.md", "env"]))
def test_suite_path_texts(folder, key, value, name):
    suite_with_path(folder, key, value, name)


def suite_with_path(folder, key, value, name):
    case = {"name": name, "tolerance": {"flip_mean": 0.01}, "size": "32x18"}
    data = {"case": [case]}
    if key == "golden_dir":
        data["golden_dir"] = value
    elif key == "maps":
        case["scene"] = "maps_scene.toml"
        (folder / "maps_scene.toml").write_text(f"[maps]\nbase_color = {json.dumps(value)}\n")
    else:
        case[key] = value
    try:
        suite = _build_suite(folder / "suite.toml", data)
    except LookdevError as exc:
        assert str(exc)
        return
    check_suite(suite, folder)


VALID_SCENE = """mesh = "quad.obj"
environment = "env.exr"
config = "bp-lambert"
[params]
base_color = [0.8, 0.3, 0.2]
shininess = 64.0
[maps]
base_color = { file = "env.exr", scale = 0.5 }
[camera]
yaw = 30.0
pitch = 10.0
[view]
tonemap = "aces"
width = 64
height = 36
[[lights]]
direction = [0, 1, 1]
weight = 2.0
"""
VALID_SUITE = """golden_dir = "golden"
renderer_tolerance = { flip_mean = 0.05 }
[defaults]
size = "32x18"
tolerance = { flip_mean = 0.01 }
[[case]]
name = "ball"
mesh = "shaderball"
environment = "studio"
params = { base_color = [0.8, 0.1, 0.1] }
[[case]]
name = "quad"
scene = "scene.toml"
preset = "skin"
"""
SNIPPETS = ["", "=", '"', "[", "]", "{", "}", "\n", "[[case]]\n", "[maps]\n", "0", "-1e400", "nan", "true",
            '"studio"', '"../.."', f'"{LONG}"', '"\\u0000"', "name = ", "'", "#", "[camera]\n", ",", "."]
edits = st.lists(st.tuples(st.floats(0, 1), st.integers(0, 8), st.sampled_from(SNIPPETS)), min_size=1, max_size=4)


def mutate(text: str, changes) -> str:
    """Each change deletes up to `n` characters at a relative position and inserts a snippet there."""
    for where, n, snippet in changes:
        i = int(where * len(text))
        text = text[:i] + snippet + text[i + n:]
    return text


@SEEDED
@given(edits)
def test_mutated_scene_files(folder, changes):
    path = folder / "mutated_scene.toml"
    path.write_text(mutate(VALID_SCENE, changes))
    try:
        scene = load_scene(path)
        inputs = scene_inputs(scene)
        refuse_overwriting_inputs([("--out", folder / "out.png")], inputs)
    except LookdevError as exc:
        assert str(exc)
        return
    assert isinstance(scene, Scene) and 1 <= scene.width <= 8192


@SEEDED
@given(edits)
def test_mutated_suite_files(folder, changes):
    path = folder / "mutated_suite.toml"
    path.write_text(mutate(VALID_SUITE, changes))
    try:
        suite = load_suite(path)
    except LookdevError as exc:
        assert str(exc)
        return
    check_suite(suite, folder)


def test_the_valid_files_are_valid(folder):
    (folder / "valid.toml").write_text(VALID_SCENE)
    scene = load_scene(folder / "valid.toml")
    labels = {label.split(" of ")[0] for label, _ in scene_inputs(scene)}
    assert {"scene file", "mesh", "MTL file", "MTL texture (map_Kd)", "environment", "map for 'base_color'"} <= labels
    (folder / "valid_suite.toml").write_text(VALID_SUITE)
    check_suite(load_suite(folder / "valid_suite.toml"), folder)
