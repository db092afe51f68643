"""`lookdev shader`: the printed program is the one the renderer compiles, every generated define says which
declaration it comes from, and what it prints compiles on its own (the EGL context), for every configuration."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from lookdev.registry.config import CONFIGS, parse_config
from lookdev.registry.models import ALL_CHOICES

ROOT = Path(__file__).resolve().parents[2]


def _lookdev(*args):
    return subprocess.run([sys.executable, "-m", "lookdev", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=300)


def _compile(ctx, vertex: str, fragment: str) -> None:
    ctx.program(vertex_shader=vertex, fragment_shader=fragment).release()


@pytest.mark.gpu
def test_bp_lambert_prints_a_program_that_compiles(gl_ctx):
    frag = _lookdev("shader", "bp-lambert")
    vert = _lookdev("shader", "bp-lambert", "--stage", "vert")
    assert frag.returncode == 0 and vert.returncode == 0, frag.stderr + vert.stderr
    assert frag.stdout.startswith("#version") and "void main()" in frag.stdout
    _compile(gl_ctx, vert.stdout, frag.stdout)
    defines = [line for line in frag.stdout.splitlines() if line.startswith("#define")]
    # every define the configuration generates names its declaration; the dispatch macros their variant and cite
    generated = set(parse_config("bp-lambert").defines())
    for line in defines:
        name = re.match(r"#define (\w+(\([^)]*\))?)", line).group(1)
        if name in generated:
            assert "   // " in line, line
    lobe = next(line for line in defines if line.startswith("#define LOBE_RADIANCE("))
    assert "specular=blinn_phong, operation radiance" in lobe and "Gotanda 2010, Eq 1" in lobe


def _variants():
    """Every named configuration, and every value of every enumerated user choice on bp-lambert or the layered
    configuration where it applies."""
    texts = list(CONFIGS)
    for choice in ALL_CHOICES:
        if choice.kind != "enum" or choice.derived:
            continue
        for v in choice.names:
            for base in ("bp-lambert", "bp-oren-nayar", "layered-bp-lambert"):
                text = f"{base}:{choice.name}={v}"
                try:
                    parse_config(text)
                except Exception:
                    continue
                texts.append(text)
                break
    return list(dict.fromkeys(texts))


@pytest.mark.gpu
@pytest.mark.parametrize("text", _variants())
def test_every_configuration_prints_a_program_that_compiles(text, gl_ctx):
    from lookdev.render.shader_source import assembled_source

    cfg = parse_config(text)
    _compile(gl_ctx, assembled_source(cfg, "vert"), assembled_source(cfg, "frag"))


@pytest.mark.gpu
def test_other_entries_and_bad_input():
    from lookdev.render.shader_source import assembled_source

    text = assembled_source(parse_config("bp-lambert:diffuse=burley"), entry="eval/direct.frag")
    assert "burley(N, L, E, rho, u_diffuse_roughness)" in text and "uniform float u_diffuse_roughness;" in text
    bad = _lookdev("shader", "bp-lambert", "--entry", "nope.frag")
    assert bad.returncode == 2 and "no such shader" in bad.stderr and "Traceback" not in bad.stderr
    bad = _lookdev("shader", "nope")
    assert bad.returncode == 2 and "unknown configuration" in bad.stderr
