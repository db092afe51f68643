"""specular_aa = geometric (shaders/material/specular_aa.glsl, twin lookdev/shading/specular_aa.py): the published
constants, the GLSL against the twin, the Blinn-Phong and microfacet widenings agreeing through the equivalent
roughness, a flat surface shading exactly as without it, and a normal-mapped one at one sample moving towards
its supersampled image, under a light and under an environment."""

import math

import numpy as np
import pytest

from lookdev.cli import main
from lookdev.errors import LookdevError
from lookdev.registry.config import ShaderConfig, parse_config
from lookdev.shading import specular_aa as aa
from tests.shading.test_normal_map import far_scene, square


def test_the_constants_and_what_they_give():
    """kappa = 0.18 (Tokuyoshi and Kaplanyan 2019); sigma^2 = the variance of lookdev's pixel filter, a box one
    pixel wide: 1/12. The kernel is 2 sigma^2 x the summed squared derivatives, so a normal turning 0.3 per pixel
    along x adds 0.015 to alpha^2 (the paper's 0.25 would give 0.045, a missing factor 2 0.0075), and a
    discontinuity adds kappa, never more."""
    from lookdev.scene.supersample import FILTER, FILTER_WIDTH_PX

    assert FILTER == "box" and aa.SCREEN_VARIANCE == FILTER_WIDTH_PX ** 2 / 12.0 and aa.KAPPA == 0.18
    defines = ShaderConfig(specular_aa="geometric").defines()
    assert float(defines["SPECULAR_AA_SCREEN_VARIANCE"]) == aa.SCREEN_VARIANCE
    assert float(defines["SPECULAR_AA_KAPPA"]) == 0.18
    zero = np.zeros(3)
    assert aa.specular_aa_kernel2([0.3, 0.0, 0.0], zero) == pytest.approx(0.015, abs=1e-15)
    assert aa.specular_aa_kernel2([0.3, 0.0, 0.0], [0.0, 0.3, 0.3]) == pytest.approx(0.045, abs=1e-15)
    assert aa.specular_aa_kernel2([2.0, 0.0, 0.0], [0.0, 2.0, 0.0]) == 0.18
    assert aa.specular_aa_kernel2(zero, zero) == 0.0
    # s = 2048: alpha^2 = 2/2050; + 0.02 -> s' = 2 / (2/2050 + 0.02) - 2; r = 0.5: alpha^2 = 0.5^4
    assert aa.bp_widen_shininess(2048.0, 0.02) == pytest.approx(2.0 / (2.0 / 2050.0 + 0.02) - 2.0, rel=1e-12)
    assert aa.alpha_widen_roughness(0.5, 0.02) == pytest.approx((0.5 ** 4 + 0.02) ** 0.25, rel=1e-12)
    assert aa.bp_widen_shininess(2048.0, 0.0) == 2048.0 and aa.alpha_widen_roughness(0.3, 0.0) == 0.3
    assert aa.bp_widen_shininess(1e5, 1.0) == 0.0 and aa.alpha_widen_roughness(0.1, 1.0) == 1.0


def test_blinn_phong_and_microfacet_widen_the_same_equivalent_roughness():
    """Eq 1 goes through alpha^2 = 2/(s+2) (Walter et al. 2007): a power and a roughness of the same alpha stay of
    the same alpha after the widening, for every kernel."""
    s = np.geomspace(1.0, 1e4, 9)[:, None]
    r = (2.0 / (s + 2.0)) ** 0.25
    k2 = np.linspace(0.0, aa.KAPPA, 7)[None, :]
    s2, r2 = aa.bp_widen_shininess(s, k2), aa.alpha_widen_roughness(r, k2)
    np.testing.assert_allclose(2.0 / (s2 + 2.0), r2 ** 4, rtol=1e-12)
    assert np.all(np.diff(s2, axis=1) < 0)           # a wider kernel, a lower power


@pytest.mark.gpu
def test_gpu_matches_the_twin(gl_ctx):
    from lookdev.render.gpu_eval import eval_glsl

    rng = np.random.default_rng(3)
    n = 600
    scale = np.concatenate([np.zeros(4), rng.uniform(0.0, 1.5, n - 4)])[:, None]
    dndx = rng.normal(size=(n, 3)) * scale
    dndy = rng.normal(size=(n, 3)) * scale
    s = np.concatenate([[0.0, 2048.0, 1e5, 1.0], np.exp(rng.uniform(0.0, np.log(1e5), n - 4))])
    r = np.concatenate([[0.0, 1.0, 0.5, 1e-3], rng.uniform(0.0, 1.0, n - 4)])
    gpu = eval_glsl(["material/specular_aa.glsl"],
                    "vec3(specular_aa_kernel2(dndx, dndy), bp_widen_shininess(s, specular_aa_kernel2(dndx, dndy)), "
                    "alpha_widen_roughness(rough, specular_aa_kernel2(dndx, dndy)))",
                    {"dndx": dndx, "dndy": dndy, "s": s, "rough": r}, ShaderConfig(specular_aa="geometric").defines(),
                    ctx=gl_ctx)
    f32 = lambda x: np.asarray(x, np.float32).astype(np.float64)      # noqa: E731
    k2 = aa.specular_aa_kernel2(f32(dndx), f32(dndy))
    np.testing.assert_allclose(gpu[:, 0], k2, rtol=2e-6, atol=1e-12)
    np.testing.assert_allclose(gpu[:, 1], aa.bp_widen_shininess(f32(s), k2), rtol=2e-5, atol=1e-6)
    np.testing.assert_allclose(gpu[:, 2], aa.alpha_widen_roughness(f32(r), k2), rtol=2e-6, atol=1e-7)
    assert np.all(gpu[:4, 0] == 0.0) and np.all(gpu[:4, 1] == f32(s[:4]))    # no derivative: the value itself


def _render(gl_ctx, scene, mesh, cfg, env=None, samples=1):
    from lookdev.render.renderer import Renderer

    r = Renderer(gl_ctx)
    r.set_mesh(mesh)
    r.set_environment(env)
    size = (scene.width, scene.height)
    r.render_samples(scene, size, cfg, samples)
    return r.read_hdr(size)


def bumps(path, size=256, period=3.0, slope=0.6):
    """A normal map of a height field h = sin(2 pi x / period) sin(2 pi y / period) (texels) of the given peak
    slope: bumps about a pixel wide under the far camera, the sparkle specular_aa is for."""
    from lookdev.io.images import write_exr_atomic
    from lookdev.shading.normal_map import encode

    k = 2.0 * math.pi / period
    y, x = np.mgrid[0:size, 0:size] + 0.5
    gx = slope * np.cos(k * x) * np.sin(k * y)
    gy = slope * np.sin(k * x) * np.cos(k * y)
    n = np.stack([-gx, -gy, np.ones_like(gx)], -1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    write_exr_atomic(path, np.ascontiguousarray(encode(n.reshape(-1, 3)).reshape(size, size, 3), np.float32))


@pytest.mark.gpu
@pytest.mark.parametrize("lobe", ["blinn_phong", "ggx"])
def test_a_flat_surface_shades_as_without_it(gl_ctx, lobe):
    """Constant normals have no screen-space derivative: geometric is none, to float rounding, with a light and
    with an environment."""
    from lookdev.environment.image import Environment

    for env in (None, Environment.synthetic_axes()):
        scene = far_scene(environment=None if env is None else "axes")
        scene.params.set("shininess", 2048.0)
        scene.params.set("roughness", 0.15)
        images = [_render(gl_ctx, scene, square(), parse_config(f"bp-lambert:specular={lobe},specular_aa={m}"), env)
                  for m in ("none", "geometric")]
        assert images[0].max() > 0.0
        np.testing.assert_allclose(images[1], images[0], rtol=1e-6, atol=1e-7)


@pytest.mark.gpu
@pytest.mark.parametrize("lobe", ["blinn_phong", "ggx", "beckmann"])
def test_a_normal_mapped_highlight_at_one_sample_moves_towards_its_supersampled_image(gl_ctx, tmp_path, lobe):
    """Bumps about 6 pixels apart at s = 2048 (roughness 0.15) under a light: the one-sample image with the
    widening is within half the error of the one without it against the 64-sample image (without it; measured
    0.31, 0.29 and 0.27 of it for Eq 1, GGX and Beckmann on llvmpipe). Under an environment alone the specular
    IBL reads the widened lobe too: the image changes, its mean by under 1% (the environment is smooth: there is
    little aliasing to remove there)."""
    from lookdev.environment.image import Environment
    from lookdev.maps.spec import MapSpec

    bumps(tmp_path / "bumps.exr", size=64)
    for env in (None, Environment.synthetic_axes()):
        scene = far_scene(environment=None if env is None else "axes")
        if env is not None:
            scene.lights = []
        scene.maps = {"normal": MapSpec("normal", tmp_path / "bumps.exr")}
        scene.params.set("shininess", 2048.0)
        scene.params.set("roughness", 0.15)
        cfg = {m: parse_config(f"bp-lambert:specular={lobe},specular_aa={m}") for m in ("none", "geometric")}
        one = {m: _render(gl_ctx, scene, square(), c, env) for m, c in cfg.items()}
        if env is None:
            ref = _render(gl_ctx, scene, square(), cfg["none"], env, samples=64)
            err = {m: float(np.sqrt(np.mean((img - ref) ** 2))) for m, img in one.items()}
            assert err["geometric"] < 0.5 * err["none"], (lobe, err)
        else:
            assert np.abs(one["geometric"] - one["none"]).max() > 1e-3
            assert one["geometric"].mean() == pytest.approx(one["none"].mean(), rel=0.01)


@pytest.mark.gpu
@pytest.mark.parametrize("lobe", ["blinn_phong", "ggx"])
def test_every_specular_ibl_tier_and_env_lights_read_the_widened_lobe(gl_ctx, tmp_path, lobe):
    """Under an environment alone, each declared specular_ibl tier (and env_lights) shades the bumpy square
    differently with the widening: each reads the lobe through its operations, which read the widened value."""
    from lookdev.environment.image import Environment
    from lookdev.maps.spec import MapSpec
    from lookdev.registry.models import BY_NAME

    bumps(tmp_path / "bumps.exr", size=64)
    env = Environment.synthetic_axes()
    scene = far_scene(environment="axes")
    scene.lights = []
    scene.maps = {"normal": MapSpec("normal", tmp_path / "bumps.exr")}
    scene.params.set("shininess", 2048.0)
    scene.params.set("roughness", 0.15)
    from lookdev.render.renderer import Renderer

    r = Renderer(gl_ctx)            # one renderer: the environment's chains are built once
    r.set_mesh(square())
    r.set_environment(env)
    size = (scene.width, scene.height)
    tiers = [f"specular_ibl={v}" for v in BY_NAME["specular_ibl"].names] + ["env_lights=true"]
    for tier in tiers:
        images = []
        for m in ("none", "geometric"):
            r.render_hdr(scene, size, parse_config(f"bp-lambert:specular={lobe},{tier},specular_aa={m}"))
            images.append(r.read_hdr(size))
        assert np.isfinite(images[1]).all() and np.abs(images[1] - images[0]).max() > 1e-3, tier


@pytest.mark.gpu
def test_an_oren_nayar_diffuse_keeps_the_material_shininess(gl_ctx, tmp_path):
    """With roughness from the shininess (Eq 21) the diffuse reads the material's s, not the lobe's widened one:
    the diffuse part of a bumpy square is the same with and without the widening."""
    from lookdev.maps.spec import MapSpec

    bumps(tmp_path / "bumps.exr", size=64)
    scene = far_scene(environment=None)
    scene.maps = {"normal": MapSpec("normal", tmp_path / "bumps.exr")}
    scene.params.set("shininess", 8.0)
    images = [_render(gl_ctx, scene, square(), parse_config(f"bp-oren-nayar:debug_view=diffuse,specular_aa={m}"))
              for m in ("none", "geometric")]
    assert images[0].max() > 0.0 and np.array_equal(images[0], images[1])


def test_a_bad_value_is_a_clear_error(capsys):
    with pytest.raises(LookdevError, match=r"specular_aa='toksvig' is not one of none, geometric"):
        parse_config("bp-lambert:specular_aa=toksvig")
    with pytest.raises(LookdevError, match="'specular_aa' does not apply .* single-layer"):
        parse_config("layered-bp-lambert:specular_aa=geometric")
    rc = main(["render", "--config", "bp-lambert:specular_aa=2", "--out", "never.png"])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("lookdev: error: ") and "none, geometric" in err and "Traceback" not in err
