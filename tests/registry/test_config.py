"""Shader configurations: parsing, defines, and what the scene leaves out."""

import pytest

from lookdev.registry.config import CHOICES, CONFIGS, ShaderConfig, parse_config
from lookdev.errors import LookdevError


def test_named_configs_cover_figure_14():
    for name in ("bp-lambert", "bp-oren-nayar", "layered-bp-lambert", "layered-bp-oren-nayar"):
        assert name in CONFIGS
    assert CONFIGS["layered-bp-oren-nayar"][0].layered and CONFIGS["bp-oren-nayar"][0].is_oren_nayar


def test_overrides_and_bad_overrides():
    cfg = parse_config("layered-bp-lambert:absorption=linear,bottom_fresnel=constant,sh_bands=4")
    assert (cfg.absorption, cfg.bottom_fresnel, cfg.sh_bands) == ("linear", "constant", 4)
    with pytest.raises(LookdevError, match="unknown configuration 'nope'"):
        parse_config("nope")
    with pytest.raises(LookdevError, match="absorption='quadratic' is not one of"):
        parse_config("layered-bp-lambert:absorption=quadratic")
    with pytest.raises(LookdevError, match="must be CHOICE=VALUE"):
        parse_config("bp-lambert:colour=red")
    with pytest.raises(LookdevError, match=r"sh_bands=9 is not in \[2, 5\]"):
        parse_config("bp-lambert:sh_bands=9")


def test_defines_number_every_choice_once():
    d = ShaderConfig(diffuse="eon").defines()
    for choice, values in CHOICES.items():
        assert len({d[k] for k in d if k.endswith(tuple(v.upper() for v in values))}) >= len(values) - 1
    assert d["DIFFUSE_MODE"] == d["DIFFUSE_EON"]


def test_scene_features_are_compiled_out():
    base = ShaderConfig(diffuse="on_full")
    assert base.specialise(has_env=False, light_count=0, params={}).has_env is False
    assert base.specialise(has_env=True, light_count=2, params={}).light_count == 2
    assert base.specialise(has_env=True, light_count=1, params={"sigma": 0.0}).diffuse == "lambert"
    assert base.specialise(has_env=True, light_count=1, params={"specular_scale": 0.0}).has_specular is False
    layered = ShaderConfig(layered=True)
    assert layered.specialise(has_env=True, light_count=1,
                              params={"coat_absorption": (0.0, 0.0, 0.0)}).absorption == "none"
    # value changes that are not no-ops keep the configuration, so they never select another program
    a = base.specialise(has_env=True, light_count=1, params={"sigma": 0.3})
    b = base.specialise(has_env=True, light_count=1, params={"sigma": 0.9})
    assert a.key() == b.key()


def test_used_params_follow_structure():
    assert "coat_ior" not in ShaderConfig().used_params()
    assert "coat_ior" in ShaderConfig(layered=True).used_params()
    assert "env_rotation" not in ShaderConfig(has_env=False).used_params()
    assert "light_color" not in ShaderConfig(light_count=0).used_params()
