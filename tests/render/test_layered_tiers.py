"""A layered configuration with the specular IBL tiers and env_lights at every front door: `render` (and its Monte
Carlo `--reference`), a contact sheet's configuration row, a `lookdev test` suite; a value's companion comes with it
(refracted brings sh_diffuse=bent for an Oren-Nayar bottom) and reads back; bad combinations are clear errors."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lookdev.errors import LookdevError
from lookdev.registry.config import parse_config
from lookdev.registry.named_config import NamedConfig

ROOT = Path(__file__).resolve().parents[2]
BEST = "layered-bp-lambert:specular_ibl=importance,env_lights=true,diffuse_ibl=irradiance_map,layered_ibl=refracted"


def lookdev(*args):
    return subprocess.run([sys.executable, "-m", "lookdev", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=300)


def test_the_tiers_apply_to_layered_configurations():
    cfg = parse_config(BEST)
    assert cfg.applies("specular_ibl") and cfg.applies("env_lights") and "ibl_samples" in cfg.used_params()
    assert cfg.defines()["ENV_LIGHTS"] == "1"
    for mode in ("split_sum", "split_sum_fitted", "split_sum_dominant", "importance"):
        assert parse_config(f"layered-bp-oren-nayar:specular_ibl={mode}").specular_ibl == mode


def test_refracted_brings_the_bent_normal_for_an_oren_nayar_bottom():
    assert parse_config("layered-bp-oren-nayar:layered_ibl=refracted").sh_diffuse == "bent"
    # said in the same text, the user's choice stands
    assert parse_config("layered-bp-oren-nayar:layered_ibl=refracted,sh_diffuse=eq28_29").sh_diffuse == "eq28_29"
    # a Lambert bottom has no SH adaptation: nothing comes with it
    assert parse_config("layered-bp-lambert:layered_ibl=refracted").layered_ibl == "refracted"
    # the text written to files reads back to the same configuration, with or without the companion
    for text in ("layered-bp-oren-nayar:layered_ibl=refracted",
                 "layered-bp-oren-nayar:layered_ibl=refracted,sh_diffuse=eq28_29", BEST):
        named = NamedConfig.parse(text)
        assert NamedConfig.parse(named.text) == named


def test_a_viewer_lane_gets_the_companion_too():
    from lookdev.viewer.state import Lane

    from lookdev.registry.param import ParamValues
    from lookdev.registry.parameters import ALL as ALL_PARAMS

    lane = Lane.from_config("layered-bp-oren-nayar", ParamValues.defaults(ALL_PARAMS))
    lane.set_choice("layered_ibl", "refracted")
    assert lane.cfg.sh_diffuse == "bent"
    lane.set_choice("sh_diffuse", "eq28_29")              # and the user can still take it back
    assert lane.cfg.sh_diffuse == "eq28_29" and lane.cfg.layered_ibl == "refracted"


@pytest.mark.parametrize("text,message", [
    ("layered-bp-lambert:sh_diffuse=bent", "'sh_diffuse' does not apply"),
    ("layered-bp-lambert:specular=ggx", "'specular' does not apply"),
    ("layered-bp-lambert:env_lights=sun", "env_lights"),
    ("layered-bp-lambert:specular_ibl=taps", "specular_ibl"),
    ("layered-bp-lambert:specular_ibl=importance,specular_ibl=split_sum", "given twice"),
])
def test_bad_combinations_are_errors_that_name_them(text, message):
    with pytest.raises(LookdevError, match=message):
        parse_config(text)


@pytest.mark.parametrize("args,message", [
    (["--config", BEST, "--env", "none"], "need an environment"),
    (["--config", BEST, "--set", "ibl_samples=0"], "ibl_samples"),
    (["--config", "layered-bp-oren-nayar:layered_ibl=refracted,sh_diffuse=bent,sh_diffuse=exact"], "given twice"),
    (["--preset", "lacquer", "--config", "layered-bp-lambert:env_lights=maybe"], "env_lights"),
])
def test_bad_layered_tiers_on_the_command_line(tmp_path, args, message):
    out = tmp_path / "x.png"
    proc = lookdev("render", *args, "--size", "32x32", "--out", str(out))
    assert proc.returncode == 2 and "lookdev: error:" in proc.stderr and message in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr and not out.exists()


@pytest.mark.gpu
def test_render_and_its_reference(tmp_path):
    """`render` with the best tiers and `render --reference` of the same layered scene: finite images, close."""
    from lookdev.io.images import read_image

    out, ref = tmp_path / "rt.exr", tmp_path / "mc.exr"
    common = ["--preset", "lacquer", "--config", BEST, "--env", "sunset", "--size", "48x48", "--no-background"]
    proc = lookdev("render", *common, "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    proc = lookdev("render", *common, "--reference", "--noise", "0.03", "--out", str(ref))
    assert proc.returncode == 0, proc.stderr
    a, meta = read_image(out)
    b, _ = read_image(ref)
    assert np.all(np.isfinite(a)) and a.max() > 0.0 and "env_lights=true" in meta["lookdev:config"]
    covered = b.max(axis=-1) > 0.0
    rel = np.sqrt(np.sum((a[covered] - b[covered]) ** 2) / np.sum(b[covered] ** 2))
    assert rel < 0.15, rel


@pytest.mark.gpu
def test_a_sheet_row_and_a_suite(tmp_path):
    from lookdev.io.images import read_image

    sheet = tmp_path / "sheet.png"
    proc = lookdev("sheet", "--mesh", "bunny", "--env", "studio", "--size", "48x32", "--no-labels", "--configs",
                   f"layered-bp-lambert;{BEST};layered-bp-oren-nayar:layered_ibl=refracted,specular_ibl=split_sum",
                   "--out", str(sheet))
    assert proc.returncode == 0, proc.stderr
    image, _ = read_image(sheet)
    assert image.shape[:2] == (3 * 32, 48)                    # one row per configuration
    tiles = [image[32 * k:32 * (k + 1)] for k in range(3)]
    assert all(t.max() > 0 for t in tiles) and not np.array_equal(tiles[0], tiles[1])
    suite = tmp_path / "suite.toml"
    suite.write_text('golden_dir = "golden"\n[defaults]\nsize = "48x32"\ntolerance = { flip_mean = 0.004 }\n'
                     '[[case]]\nname = "lacquer_tiers"\nmesh = "bunny"\nenvironment = "studio"\n'
                     f'config = "{BEST}"\npreset = "lacquer"\n')
    proc = lookdev("test", str(suite), "--update")
    assert proc.returncode == 0, proc.stderr
    proc = lookdev("test", str(suite))
    assert proc.returncode == 0, proc.stdout + proc.stderr
