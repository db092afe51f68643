"""Memory budgets (lookdev/io/memory_budget.py): a job that would pass its limit is refused before it starts, with a
message naming the estimate and the limit; the largest image size fits its budget by the same estimate."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lookdev.io import memory_budget
from lookdev.errors import LookdevError

ROOT = Path(__file__).resolve().parents[2]


def lookdev(*args, limit="300M"):
    env = {**os.environ, memory_budget.LIMIT_VARIABLE: limit}
    return subprocess.run([sys.executable, "-m", "lookdev", *args], capture_output=True, text=True, cwd=ROOT,
                          env=env, timeout=300)


@pytest.mark.parametrize("text, value", [("2G", 2 << 30), ("1500M", 1500 << 20), ("512k", 512 << 10),
                                         ("1073741824", 1 << 30), ("1.5GiB", int(1.5 * (1 << 30)))])
def test_limit_sizes(text, value):
    assert memory_budget.parse_size(text) == value


@pytest.mark.parametrize("text", ["", "x", "-1G", "0", "nan", "inf", "2Q"])
def test_bad_limit_is_a_clear_error(text):
    with pytest.raises(LookdevError, match=memory_budget.LIMIT_VARIABLE):
        memory_budget.parse_size(text)


def test_a_reference_over_the_limit_is_refused_before_it_starts(tmp_path):
    out = tmp_path / "gt.exr"
    run = lookdev("render", "--reference", "--size", "1920x1080", "--out", str(out))
    assert run.returncode == 2, run.stderr
    assert "--reference at 1920x1080 would need about" in run.stderr and "nothing was started" in run.stderr
    assert "Traceback" not in run.stderr and not out.exists()


def test_a_compare_over_the_limit_is_refused(tmp_path):
    from lookdev.io.images import write_png_atomic

    for name in ("a.png", "b.png"):
        write_png_atomic(tmp_path / name, np.zeros((8, 8, 3), np.uint8))
    run = lookdev("compare", str(tmp_path / "a.png"), str(tmp_path / "b.png"), limit="10M")
    assert run.returncode == 2 and "comparing two 8x8 images would need about" in run.stderr, run.stderr


def test_within_the_limit_nothing_is_refused(monkeypatch):
    monkeypatch.setenv(memory_budget.LIMIT_VARIABLE, "2G")
    memory_budget.check_render(1920, 1080, reference=True)          # the budget for --reference
    memory_budget.check_compare(8192, 8192)
    monkeypatch.setenv(memory_budget.LIMIT_VARIABLE, "1G")
    with pytest.raises(LookdevError, match="would need about"):
        memory_budget.check_render(4096, 4096, maps=True)


def test_the_largest_image_fits_three_gigabytes_and_larger_ones_are_refused():
    from lookdev.scene.scene import MAX_PIXELS, check_size

    assert memory_budget.render_estimate(4096, 4096, maps=True) <= 3 << 30
    assert 4096 * 4096 <= MAX_PIXELS
    check_size(8192, 2048)
    with pytest.raises(LookdevError, match="at most 16777216 pixels"):
        check_size(8192, 8192)
