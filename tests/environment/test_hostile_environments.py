"""Hostile environments for every image-based lighting tier (issue 9): too small, not latlong, the smallest and
odd-sized ones (the irradiance table and the Monte Carlo reference sum them on sub-texels), NaN, Inf, negative
and past-half-float texels with a huge sun, and `lookdev sh` on black and tiny environments. A refused one ends
in `lookdev: error: ...`, exit 2 and nothing written; an accepted one in a finite image that is right."""

import numpy as np
import pytest

from lookdev.cli import main
from tests.reference.test_hostile_ibl import SMALL, assert_refused, env_file, run

# -- environments ---------------------------------------------------------------------------------------------
TIERS = ("bp-lambert", "bp-lambert:diffuse_ibl=irradiance_map", "bp-lambert:specular_ibl=importance",
         "bp-lambert:specular_ibl=split_sum_fitted", "bp-lambert:specular_ibl=split_sum_dominant",
         "bp-lambert:env_lights=true", "bp-lambert:specular_ibl=importance,env_lights=true", "layered-bp-lambert")


@pytest.mark.gpu
@pytest.mark.parametrize("shape, message", [
    ((1, 1), "1x1 is too small for an environment (at least 8x4)"),
    ((1, 2), "2x1 is too small for an environment"),
    ((2, 3), "3x2 is too small for an environment"),
    ((37, 75), "75x37 is not 2:1"),
    ((64, 8), "8x64 is not 2:1"),
])
def test_environments_too_small_or_not_latlong_are_refused_by_every_tier(tmp_path, capsys, shape, message):
    env = env_file(tmp_path, "env", np.full(shape + (3,), 0.7))
    for config in TIERS:
        assert_refused(capsys, tmp_path, ["render", "--size", SMALL, "--env", env, "--config", config, "--out",
                                          tmp_path / "a.exr"], message)
    assert_refused(capsys, tmp_path, ["render", "--size", SMALL, "--env", env, "--reference", "--spp", "128",
                                      "--light", "0,1,0,0", "--out", tmp_path / "a.exr"], message)


def _render(capsys, tmp_path, env, config, *extra):
    from lookdev.io.images import read_image

    out = tmp_path / "out.exr"
    rc, err = run(capsys, "render", "--size", SMALL, "--env", env, "--config", config, "--light", "0,1,0,0",
                  "--no-background", *extra, "--out", out)
    assert rc == 0, err
    image = read_image(out)[0]
    out.unlink()
    return image, err


@pytest.mark.gpu
@pytest.mark.parametrize("h, w", [(4, 8), (5, 10), (15, 30)])
def test_the_smallest_and_odd_sized_constant_environments_light_every_tier_alike(tmp_path, capsys, h, w):
    """A constant environment L: the diffuse of white Lambert is L at every pixel in every diffuse tier and in the
    Monte Carlo reference (both sum a small environment on sub-texels), and every specular tier (prefiltered
    chain, lobe samples, env_lights' split) gives the split sum's AmbientBRDF x L."""
    env = env_file(tmp_path, "const", np.full((h, w, 3), 0.7))
    diffuse = ("--set", "base_color=1,1,1", "--set", "specular_scale=0", "--tonemap", "linear")
    for config in ("bp-lambert", "bp-lambert:diffuse_ibl=irradiance_map"):
        image, _ = _render(capsys, tmp_path, env, config, *diffuse)
        mesh = np.abs(image - 0.18).max(axis=-1) > 1e-3         # the no-environment grey is not behind it
        assert mesh.sum() > 300
        np.testing.assert_allclose(image[mesh], 0.7, rtol=2e-3, err_msg=config)   # half floats: 4.9e-4
    # the ground truth too: its control variate sums the split texels (reference_render.integration_environment)
    ref, _ = _render(capsys, tmp_path, env, "bp-lambert", *diffuse, "--reference", "--spp", "256")
    np.testing.assert_allclose(ref[mesh], 0.7, rtol=3e-3)
    base, _ = _render(capsys, tmp_path, env, "bp-lambert:debug_view=specular")
    mesh = base.max(axis=-1) > 0
    assert mesh.sum() > 300
    for config in TIERS[2:7]:
        image, _ = _render(capsys, tmp_path, env, config + ",debug_view=specular")
        assert np.isfinite(image).all()
        np.testing.assert_allclose(image[mesh], base[mesh], rtol=1e-2, atol=1e-3, err_msg=config)


@pytest.mark.gpu
def test_non_finite_negative_and_huge_texels_give_finite_images_in_every_tier(tmp_path, capsys):
    rgb = np.full((32, 64, 3), 0.5)
    rgb[3, 5], rgb[10, 40], rgb[12, 41], rgb[20, 20] = np.nan, np.inf, -np.inf, -4.0
    rgb[6:8, 30:32] = 1e30                                    # a sun past half floats: clamped to 65504
    env = env_file(tmp_path, "hostile", rgb)
    means = {}
    for config in TIERS:
        image, err = _render(capsys, tmp_path, env, config)
        for fixed in ("3 nan", "3 neg_inf", "3 pos_inf", "3 negative", "over_half"):   # counted, and said
            assert fixed in err, err
        assert np.isfinite(image).all() and image.max() > 0.0, config
        means[config] = float(image.mean())
    ref, err = _render(capsys, tmp_path, env, "bp-lambert", "--reference", "--spp", "256")
    assert np.isfinite(ref).all() and "Monte Carlo" not in err
    # the same energy as the ground truth to within the tiers' error under a sun (measured 0.96-1.17x here; the
    # report measures them): a clamped sun that leaked 1e30, or a table that lost it, is off by orders
    for config, mean in means.items():
        if not config.startswith("layered"):
            assert mean == pytest.approx(ref.mean(), rel=0.25), (config, mean, ref.mean())




# -- lookdev sh ----------------------------------------------------------------------------------------------------
def _strict_json(text):
    import json

    def refuse(constant):
        raise AssertionError(f"{constant} in the JSON")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize("shape", [(32, 64), (4, 8)])
def test_sh_quality_of_black_and_tiny_environments_is_a_number(tmp_path, capsys, shape):
    """A black environment's SH irradiance is exactly its (zero) irradiance: error 0, not 0/0; the smallest
    constant one is exact too."""
    for name, value in (("black", 0.0), ("constant", 0.7)):
        env = env_file(tmp_path, name, np.full(shape + (3,), value))
        rc = main(["sh", str(env), "--json", "--window", "auto"])
        out = capsys.readouterr()
        assert rc == 0, out.err
        assert "RuntimeWarning" not in out.err
        result = _strict_json(out.out)
        for part in ("irradiance", "window"):
            assert result[part]["rms_rel"] == pytest.approx(0.0, abs=2e-4)
            assert result[part]["min_luminance"] == pytest.approx(np.pi * value, rel=1e-3)
    for bad, message in (("6", "--bands must be in [1, 5], got 6"), ("0", "--bands must be in [1, 5], got 0")):
        assert_refused(capsys, tmp_path, ["sh", env, "--bands", bad], message)
    for bad in ("-1", "nan", "inf", "1e9", "0"):
        assert_refused(capsys, tmp_path, ["sh", env, "--window", bad], f"--window {bad} is out of range")
