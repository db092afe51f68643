"""The Blinn-Phong to GGX lobe fit (lookdev/interchange/bp_ggx_fit.py): the shipped table is what the fit
computes, it beats Walter's width match on its own measure, and its inverse is its inverse."""

import numpy as np
import pytest

from lookdev.interchange import bp_ggx_fit as fit


@pytest.mark.parametrize("row", [0, 20, 64])
def test_the_shipped_table_is_the_fit(row):
    shipped = fit.table()["exact"][row]
    fresh = fit.fit_row(shipped["shininess"], "exact")
    assert fresh["roughness"] == pytest.approx(shipped["roughness"], abs=1e-6)
    assert fresh["err_fit"] == pytest.approx(shipped["err_fit"], rel=1e-6)


def test_the_fit_is_closer_to_the_lobe_than_walters_match():
    for normalization in fit.NORMALIZATIONS:
        for row in fit.table()[normalization]:
            assert row["err_fit"] <= row["err_walter"] * (1.0 + 1e-6), row


def test_fitted_roughness_decreases_with_shininess_and_inverts():
    s = np.geomspace(0.5, 9e4, 40)
    r = fit.roughness_of_shininess(s)
    assert np.all(np.diff(r) < 0.0)
    assert np.allclose(fit.shininess_of_roughness(r), s, rtol=1e-9)
    assert 0.0 < r.min() and r.max() <= 1.0


def test_the_fit_minimises_its_error():
    """A roughness either side of the fitted one is further from the lobe."""
    row = fit.fit_row(64.0)
    q = fit._Quadrature(64.0)
    g = q.bp(64.0, "exact")
    for dr in (-0.02, 0.02):
        assert q.error(g, row["roughness"] + dr) > row["err_fit"]
