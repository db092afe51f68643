"""docs/registry.md's worked example, run as the doc says: a copy of the tree gets the doc's three code blocks (the
GLSL file, the numpy module, the Variant inserted FIRST in DIFFUSE_MODELS, so no test may depend on the order), and
then the model renders, evaluates on the GPU and with `--reference` (they agree), gets its report catalogue row in
its own family with numpy direction-grid errors, and passes the registry's harness (tests/registry/test_registry.py)."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "registry.md"


def _example_blocks() -> tuple[str, str, str]:
    """The GLSL, Python and Variant blocks of the worked example, dedented."""
    text = DOC.read_text()
    section = text[text.index("## Adding a diffuse model: a worked example"):text.index("## Adding a specular lobe")]
    blocks = re.findall(r"```(glsl|python)\n(.*?)```", section, re.S)
    assert [lang for lang, _ in blocks] == ["glsl", "python", "python"], "the worked example has three blocks"
    return tuple("\n".join(line[3:] if line.startswith("   ") else line for line in body.splitlines()) + "\n"
                 for _, body in blocks)


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    """A copy of lookdev/, shaders/ and the registry tests with the doc's model added as the doc says."""
    glsl, twin, variant = _example_blocks()
    out = tmp_path_factory.mktemp("tree")
    for name in ("lookdev", "shaders", "hdri"):
        if (ROOT / name).exists():
            shutil.copytree(ROOT / name, out / name, ignore=shutil.ignore_patterns("__pycache__"))
    (out / "tests" / "registry").mkdir(parents=True)
    for name in ("conftest.py", "registry/test_registry.py"):
        shutil.copy(ROOT / "tests" / name, out / "tests" / name)
    (out / "shaders" / "material" / "wrap.glsl").write_text(glsl)
    (out / "lookdev" / "shading" / "wrap.py").write_text(twin)
    models = out / "lookdev" / "registry" / "models.py"
    text = models.read_text()
    anchor = "DIFFUSE_MODELS = (\n"
    assert anchor in text
    entry = "".join("    " + line + "\n" if line.strip() else "\n" for line in variant.strip().splitlines())
    models.write_text(text.replace(anchor, anchor + entry, 1))
    return out


def _run(tree: Path, *args, timeout=600):
    env = dict(os.environ, PYTHONPATH=str(tree))
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, cwd=tree, env=env,
                          timeout=timeout)


@pytest.mark.gpu
def test_the_doc_example_renders_and_evaluates(tree):
    r = _run(tree, "-m", "lookdev", "render", "--config", "bp-lambert:diffuse=wrap", "--set", "wrap=0.5",
             "--size", "96x64", "--out", "wrap.png")
    assert r.returncode == 0, r.stderr
    assert (tree / "wrap.png").stat().st_size > 0
    rng = np.random.default_rng(1)
    dirs = rng.normal(size=(64, 2, 3))
    dirs[:, :, 2] = np.abs(dirs[:, :, 2])
    np.save(tree / "dirs.npy", dirs / np.linalg.norm(dirs, axis=-1, keepdims=True))
    for flag, name in (("--reference", "ref.npy"), (None, "gpu.npy")):
        r = _run(tree, "-m", "lookdev", "eval", "bp-lambert:diffuse=wrap", "--dirs", "dirs.npy", "--out", name,
                 "--set", "wrap=0.5", "--set", "specular_scale=0", *([flag] if flag else []))
        assert r.returncode == 0, r.stderr
    ref, gpu = np.load(tree / "ref.npy"), np.load(tree / "gpu.npy")
    nl = np.maximum(dirs[:, 0, 2] / np.linalg.norm(dirs[:, 0], axis=-1), 0.0)
    want = 0.8 / np.pi * np.where(nl > 0, (nl + 0.5) / 2.25, 0.0)        # Fd_Wrap, base colour 0.8
    np.testing.assert_allclose(ref[:, 0], want, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(gpu, ref, rtol=2e-4, atol=1e-6)
    r = _run(tree, "-m", "lookdev", "params", "bp-lambert:diffuse=wrap", "--json")
    names = [p["name"] for p in json.loads(r.stdout)]
    assert "wrap" in names and "sigma" not in names


def test_the_doc_example_gets_its_report_rows(tree):
    code = ("from lookdev.report import catalogue, errors\n"
            "rows = [a for a in catalogue.DIRECT if a.key == 'wrap']\n"
            "assert len(rows) == 1 and rows[0].family == 'Wrapped Lambert (direct)', rows\n"
            "assert rows[0].grid_params == (((\'wrap\', 0.25),), ((\'wrap\', 0.5),), ((\'wrap\', 1.0),))\n"
            "res = errors.grid_errors(rows, 4, 6, gpu=False)\n"
            "print(res['rows'][0]['key'])\n")
    r = _run(tree, "-c", code)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "wrap"


@pytest.mark.gpu
@pytest.mark.full      # a pytest session of the registry harness in the copied tree: a minute and a half
def test_the_doc_example_passes_the_registry_harness(tree):
    r = _run(tree, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/registry/test_registry.py", "-k",
             "wrap or every_variant", timeout=900)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert re.search(r"\b3 passed\b", r.stdout), r.stdout[-500:]
