"""The environment size budget (lookdev/environment/reduce.py): environments wider than the working width are reduced on
load by the exact area average, streamed in bands of scanlines; the integral over the sphere is kept exactly and
the SH are projected from the full-resolution file. The budget is tested with a lowered working width."""

import numpy as np
import pytest

from lookdev import HDRI_DIR
from lookdev.environment import sh
from lookdev.environment.reduce import StreamReducer, column_filter, reduce_array, reduced_size, row_weights
from lookdev.environment.image import load_environment
from lookdev.io.images import write_exr_atomic


def test_reduced_size():
    assert reduced_size(2048, 1024) is None
    assert reduced_size(16384, 8192) == (2048, 1024)
    assert reduced_size(1000, 500, working_width=256) == (256, 128)


def test_column_filter_keeps_row_integrals():
    rng = np.random.default_rng(0)
    rows = rng.random((3, 1000, 3))
    for out_w in (256, 250, 999):
        out = column_filter(rows, out_w)
        np.testing.assert_allclose(out.sum(axis=1) * (1000 / out_w), rows.sum(axis=1), rtol=1e-12)


def test_row_weights_are_exact_solid_angle_pieces():
    h, out_h = 500, 128
    total = np.zeros(out_h)
    for y in range(0, h, 37):
        w, first = row_weights(y, min(y + 37, h), h, out_h)
        total[first:first + w.shape[1]] += w.sum(axis=0)
        np.testing.assert_allclose(w.sum(axis=1), np.cos(np.pi * np.arange(y, min(y + 37, h)) / h)
                                   - np.cos(np.pi * (np.arange(y, min(y + 37, h)) + 1) / h), rtol=1e-12, atol=1e-15)
    j = np.arange(out_h + 1) * h / out_h
    np.testing.assert_allclose(total, np.cos(np.pi * j[:-1] / h) - np.cos(np.pi * j[1:] / h), rtol=1e-10)


@pytest.mark.parametrize("shape, target", [((512, 1024), (128, 256)), ((500, 1000), (128, 256)),
                                           ((512, 1024), (100, 200))])
def test_reduction_keeps_the_integral_and_changes_sh_little(shape, target):
    rng = np.random.default_rng(1)
    img = (rng.random(shape + (3,)) ** 4 * 10).astype(np.float32)
    red = reduce_array(img, *target, band_rows=37)
    a, b = sh.project(img, 5), sh.project(red, 5)
    np.testing.assert_allclose(b[0], a[0], rtol=1e-8)                       # the integral over the sphere
    assert (np.abs(a - b) / np.abs(a[0])).max() < 1e-3
    # a constant stays exactly constant
    const = reduce_array(np.full(shape + (3,), 0.7, np.float32), *target)
    np.testing.assert_allclose(const, 0.7, rtol=1e-6)


def test_stream_reducer_needs_every_row():
    r = StreamReducer(8, 16, 4, 8)
    r.add(np.ones((4, 16, 3)))
    with pytest.raises(ValueError, match="4 of 8 rows"):
        r.result()


def test_project_rows_sums_to_project():
    rng = np.random.default_rng(4)
    img = rng.random((64, 128, 3))
    parts = sum(sh.project_rows(img[y:y + 10], y, 64, 4) for y in range(0, 64, 10))
    np.testing.assert_allclose(parts, sh.project(img, 4), rtol=1e-10, atol=1e-13)


def test_load_above_the_working_width_is_reduced_and_keeps_full_resolution_sh(tmp_path):
    full = load_environment(HDRI_DIR / "studio.exr")
    env = load_environment(HDRI_DIR / "studio.exr", working_width=full.width // 4)
    assert env.reduced_from == (full.width, full.height)
    assert (env.width, env.height) == (full.width // 4, full.height // 4)
    assert "reduced to" in env.reduction_note() and full.reduction_note() is None
    # float32 sums over each full-resolution row: agreement to float32 accumulation
    l00 = np.abs(sh.project(full.radiance, 1)).max()
    np.testing.assert_allclose(env.sh_coefficients(3), sh.project(full.radiance, 3), rtol=0, atol=2e-6 * l00)
    assert env.mean == pytest.approx(full.mean, rel=1e-6)
    # the reduced image itself changes the SH by < 1e-3 of L00 (so the renderer's prefiltered chain agrees)
    a, b = sh.project(full.radiance, 3), sh.project(env.radiance, 3)
    assert (np.abs(a - b) / np.abs(a[0])).max() < 1e-3


def test_reduced_load_applies_the_bad_texel_policy(tmp_path):
    rng = np.random.default_rng(2)
    img = (rng.random((256, 512, 3)) * 5).astype(np.float32)
    img[5, 5, 0], img[7, 7, 1], img[9, 9, 2] = np.nan, np.inf, -1.0
    img[11, 11] = 1e38
    write_exr_atomic(tmp_path / "bad.exr", img)
    env = load_environment(tmp_path / "bad.exr", working_width=128)
    assert env.fixed == {"nan": 1, "neg_inf": 0, "pos_inf": 1, "negative": 1, "over_half": 3}
    assert np.isfinite(env.radiance).all() and env.radiance.min() >= 0.0
    assert np.isfinite(env.sh_coefficients(5)).all()


@pytest.mark.gpu
def test_render_says_it_reduced_the_environment(tmp_path, capsys, monkeypatch):
    import lookdev.environment.image as environment
    from lookdev.cli import main

    monkeypatch.setattr(environment, "WORKING_WIDTH", 64)
    monkeypatch.setattr(environment.load_environment, "__defaults__", (64,))
    rc = main(["render", "--env", "studio", "--size", "48x32", "--out", str(tmp_path / "a.png")])
    err = capsys.readouterr().err
    assert rc == 0, err
    assert "reduced to 64x32 on load" in err
