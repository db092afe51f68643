"""SH bands whose transfer vanishes are left out of the program (lookdev/registry/models.py `_drop_vanishing_bands`)."""

import numpy as np
import pytest

from lookdev.environment import sh
from lookdev.registry.config import parse_config


@pytest.mark.parametrize("config", ["bp-lambert", "bp-oren-nayar", "layered-bp-oren-nayar", "bp-eon"])
@pytest.mark.parametrize("asked,compiled", [(2, 2), (3, 3), (4, 3), (5, 5)])
def test_a_vanishing_last_band_is_dropped(config, asked, compiled):
    cfg = parse_config(f"{config}:sh_bands={asked}").specialise(has_env=True, light_count=0, params={})
    assert cfg.sh_bands == compiled


def test_the_dropped_band_carries_nothing():
    """The rule rests on A_3 = 0: the prescaled band-3 coefficients of any environment are zero."""
    coeffs = np.random.default_rng(0).normal(size=(16, 3))
    assert np.all(sh.prescaled(coeffs)[9:16] == 0.0) and np.any(sh.prescaled(coeffs)[4:9] != 0.0)
