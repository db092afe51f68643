"""Constants GLSL and numpy share are written once (lookdev/registry/constants.py); shaders read the generated include."""

from __future__ import annotations

import re

import numpy as np
import pytest

from lookdev import SHADER_DIR
from lookdev.registry import constants
from lookdev.render.shaderlib import preprocess
from lookdev.shading import ambient_brdf, diffuse, specular
from lookdev.registry.parameters import BY_NAME as PARAMS


def test_numpy_reads_the_shared_values():
    assert diffuse.EPS == specular.EPS == constants.EPS
    assert ambient_brdf.S_MAX == constants.S_MAX == PARAMS["shininess"].hi


def test_no_shader_repeats_a_shared_value():
    repeated = re.compile(r"const\s+float\s+\w+\s*=\s*(3\.14159\d*|1\.?0?e-?0?4|1\.?0?e\+?0?5)\s*;")
    for path in list(SHADER_DIR.rglob("*.glsl")) + list(SHADER_DIR.rglob("*.frag")):
        assert not repeated.search(path.read_text()), path.relative_to(SHADER_DIR)


def test_the_generated_include_is_served_like_a_file():
    src = preprocess("environment/prefilter.frag")
    assert "constants.glsl" in src.files
    values = dict(re.findall(r"const float LOOKDEV_(\w+) = ([-+0-9.e]+);", src.text))
    assert float(values["PI"]) == pytest.approx(np.pi, rel=1e-15) and float(values["EPS"]) == constants.EPS
