"""The report's specular anti-aliasing section (lookdev/report/specular_aa.py), at a small size: its figures are
finite and consistent, and the section states them."""

import math

import pytest


@pytest.mark.gpu
def test_the_section_measures_and_states_the_figures(gl_ctx):
    from lookdev.report import specular_aa

    result = specular_aa.measure(gl_ctx, (160, 90), frames=2, map_size=128)   # the quick report's size
    t, b = result["turntable"], result["bias"]
    assert t["highlight_pixels_mean"] > 0
    for name in ("none", "geometric", "geometric_sigma2_0.25", "reference_64"):
        assert math.isfinite(t[f"flicker_{name}"]) and t[f"flicker_{name}"] >= 0.0
    assert t["excess_none"] == pytest.approx(t["flicker_none"] - t["flicker_reference_64"])
    assert t["excess_ratio_geometric_to_none"] == pytest.approx(abs(t["excess_geometric"]) / t["excess_none"])
    assert b["square"]["geometric"]["mean_relative_difference"] == 0.0       # flat: no derivative, no widening
    assert 0.0 < b["sphere"]["geometric"]["mean_relative_difference"] < 0.01
    text = "\n".join(specular_aa.markdown(result))
    assert "## Specular anti-aliasing" in text and "160x90 turntable of 2 frames" in text
    assert f"{t['flicker_geometric']:.4f}" in text and f"{t['excess_ratio_geometric_to_none']:.2f}" in text
