"""The sliders and uniforms follow the specular lobe (lookdev/registry/models.py): GGX reads `roughness`, Blinn-Phong
`shininess`; the layered bottom lobe stays Blinn-Phong; a diffuse roughness taken from the shininess keeps it."""

import numpy as np
import pytest

from lookdev.registry.config import parse_config
from lookdev.errors import LookdevError
from lookdev.scene.scene import Light, Scene


@pytest.mark.parametrize("text, shown, hidden", [
    ("bp-lambert", {"shininess", "f0"}, {"roughness"}),
    ("bp-lambert:specular=ggx", {"roughness", "f0"}, {"shininess"}),
    ("bp-oren-nayar:specular=ggx", {"roughness", "shininess"}, set()),   # Eq 21: sigma from the shininess
    ("bp-on-full:specular=ggx", {"roughness", "sigma"}, {"shininess"}),
    ("layered-bp-lambert", {"shininess", "coat_shininess"}, {"roughness", "f0"}),
])
def test_used_params_follow_the_lobe(text, shown, hidden):
    used = set(parse_config(text).used_params())
    assert shown <= used and not hidden & used, used


def test_ggx_does_not_apply_to_layered_configurations():
    with pytest.raises(LookdevError, match="'specular' does not apply"):
        parse_config("layered-bp-lambert:specular=ggx")


def test_ggx_shininess_is_not_a_parameter_of_the_numpy_twin():
    from lookdev.shading.model import direct
    cfg = parse_config("bp-lambert:specular=ggx")
    N = np.array([[0.0, 0.0, 1.0]])
    L = E = np.array([[0.0, 0.6, 0.8]])
    a = direct(cfg, {"roughness": 0.3, "shininess": 4.0}, N, L, E)
    b = direct(cfg, {"roughness": 0.3, "shininess": 4000.0}, N, L, E)
    assert np.array_equal(a, b) and np.all(a > 0)


@pytest.mark.gpu
def test_ggx_program_declares_no_shininess_and_renders(tmp_path, gl_ctx):
    from lookdev.render.headless import render_to_file
    from lookdev.io.images import read_image

    # a program that read u_shininess without declaring it would not compile; a black image is refused
    scene = Scene(config="bp-lambert:specular=ggx", lights=[Light((0.0, 1.0, 1.0))], width=64, height=48)
    scene.params.set("roughness", 0.4)
    render_to_file(scene, tmp_path / "ggx.exr")
    img, meta = read_image(tmp_path / "ggx.exr")
    assert np.isfinite(img).all() and img.max() > 0 and "specular=ggx" in meta["lookdev:settings"]
