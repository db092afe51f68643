"""The bundled material presets (lookdev/presets/*.toml) load, validate and select the paper's configurations."""

import pytest

from lookdev.errors import LookdevError
from lookdev.scene.presets import PRESET_DIR, load_preset
from lookdev.scene.scene import Scene

BUNDLED = sorted(p.stem for p in PRESET_DIR.glob("*.toml"))


def test_the_paper_presets_are_bundled():
    assert {"lacquer", "skin"} <= set(BUNDLED)


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_preset_loads(name):
    scene = load_preset(name, Scene())
    cfg = scene.shader_config()
    assert cfg.layered
    assert scene.params["coat_ior"] != scene.params["base_ior"]   # not index matched: the bottom specular shows


def test_skin_is_a_shiny_film_over_a_matte_oren_nayar_bottom():
    scene = load_preset("skin", Scene())
    assert scene.shader_config().is_oren_nayar
    assert scene.params["coat_shininess"] > 10 * scene.params["shininess"]


def test_unknown_preset_and_bad_preset(tmp_path):
    with pytest.raises(LookdevError, match="preset 'velvet' not found.*lacquer"):
        load_preset("velvet", Scene())
    bad = tmp_path / "bad.toml"
    bad.write_text("[params]\ncoat_ior = 9.0\n")
    with pytest.raises(LookdevError, match="coat_ior"):
        load_preset(str(bad), Scene())
