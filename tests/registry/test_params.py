"""Parameter declarations: validation, parsing, and that every declaration is self-consistent."""

import pytest

from lookdev.errors import ParamError
from lookdev.registry.param import Param, ParamValues
from lookdev.registry.parameters import ALL


def test_every_declared_default_is_in_range_and_documented():
    names = [p.name for p in ALL]
    assert len(names) == len(set(names))
    for p in ALL:
        assert p.doc and p.validate(p.default) == p.default


@pytest.mark.parametrize("p", ALL, ids=lambda p: p.name)
def test_out_of_range_values_name_the_parameter_and_range(p):
    values = ParamValues.defaults(ALL)
    if p.kind == "bool":
        return
    with pytest.raises(ParamError, match=rf"'{p.name}' = .* out of its range \[{p.lo:g}, {p.hi:g}\]"):
        values.set_text(f"{p.name}={p.hi * 2 + 1}")
    with pytest.raises(ParamError, match=p.name):
        values.set_text(f"{p.name}=nan")
    with pytest.raises(ParamError, match=p.name):
        values.set_text(f"{p.name}=abc")


def test_parsing_forms():
    values = ParamValues.defaults(ALL)
    values.set_text("base_color=0.5")
    assert values["base_color"] == (0.5, 0.5, 0.5)
    values.set_text("base_color=0.1,0.2,0.3")
    assert values["base_color"] == (0.1, 0.2, 0.3)
    values.set_text("shininess=1e3")
    assert values["shininess"] == 1000.0
    with pytest.raises(ParamError, match="base_color.*RGB triple"):
        values.set_text("base_color=0.1,0.2")
    with pytest.raises(ParamError, match="unknown parameter 'shinyness'"):
        values.set_text("shinyness=3")
    with pytest.raises(ParamError, match="KEY=VALUE"):
        values.set_text("shininess")
    with pytest.raises(ParamError, match="takes one number"):
        values.set_text("shininess=1,2")


def test_bool_and_int_kinds():
    b = Param("flag", "bool", False, 0, 1, "a flag")
    assert b.parse("on") is True and b.parse("0") is False
    with pytest.raises(ParamError):
        b.parse("maybe")
    i = Param("count", "int", 1, 0, 4, "a count")
    assert i.parse("3") == 3
    with pytest.raises(ParamError, match="integer"):
        i.parse("2.5")
