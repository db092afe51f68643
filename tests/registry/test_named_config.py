"""The configuration travels as one typed value: parsed once at the edge, its text derived from it."""

import pytest

from lookdev.registry.config import CONFIGS, USER_CHOICES, parse_config
from lookdev.errors import LookdevError
from lookdev.registry.named_config import NamedConfig
from lookdev.scene.scene import Scene


def test_scene_holds_the_parsed_value_and_never_parses_again(monkeypatch):
    scene = Scene(config="layered-bp-lambert:absorption=linear")
    assert isinstance(scene.config, NamedConfig)
    assert scene.config.base == "layered-bp-lambert" and scene.config.cfg.absorption == "linear"
    import lookdev.registry.named_config as nc

    def no_parse(text):
        raise AssertionError("configuration text parsed again")

    monkeypatch.setattr(nc, "parse_config", no_parse)
    assert scene.shader_config().absorption == "linear"
    assert scene.settings()["config"] == "layered-bp-lambert:absorption=linear"


def test_text_reads_back_to_the_same_value_for_every_choice_value():
    for name, (base_cfg, _) in CONFIGS.items():
        assert NamedConfig.named(name).text == name
        for choice in USER_CHOICES:
            values = choice.names if choice.kind == "enum" else \
                (True, False) if choice.kind == "bool" else range(choice.lo, choice.hi + 1)
            for value in values:
                from dataclasses import replace
                value_cfg = replace(base_cfg, **{choice.name: value})
                held = NamedConfig(name, value_cfg)
                assert NamedConfig.parse(held.text) == held, held.text
                assert parse_config(held.text).canonical() == value_cfg.canonical()


@pytest.mark.parametrize("bad", ["nope", "bp-lambert:", "bp-lambert:absorption=linear",
                                 "layered-bp-lambert:layered=maybe", 3])
def test_bad_configuration_is_an_error_at_the_edge(bad):
    with pytest.raises(LookdevError):
        Scene(config=bad)
    scene = Scene()
    with pytest.raises(LookdevError):
        scene.config = bad
    assert scene.config == NamedConfig.named("bp-lambert")   # nothing half-set


def test_equal_values_compile_the_same_program():
    # a choice that does not apply is held at its default, so the two are one value (one cache key)
    from dataclasses import replace
    a = NamedConfig("bp-lambert", replace(CONFIGS["bp-lambert"][0], absorption="linear"))
    assert a == NamedConfig.named("bp-lambert") and a.text == "bp-lambert"
