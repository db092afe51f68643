"""The Eq 1 Blinn-Phong lobe's image-based-lighting operations (Gotanda 2010): the numpy twin of
shaders/material/bp_ibl.glsl (same names, same arguments), the `blinn_phong` value's `power`, `table`, `tap_a`,
`tap_b`, `fit`, `sample_h`, `pdf_h` and `weight` operations (lookdev/registry/models.py)."""

from __future__ import annotations

import numpy as np

from ..registry.choice import reads_config
from .ambient_brdf import ambient_brdf_lookup, norm_ratio, s_to_t, table_lookup
from .specular import bp_power


def _col(x) -> np.ndarray:
    return np.atleast_1d(np.asarray(x, np.float64))


def bp_prefilter_power(NE, s):
    """The chain's Phong power the lobe reads: s."""
    return np.broadcast_to(_col(s), _col(NE).shape) * 1.0


@reads_config
def bp_brdf(cfg, NE, s):
    """(A, B) under constant radiance in the configuration's normalisation, (n, 2)."""
    NE, s = np.broadcast_arrays(_col(NE), _col(s))
    return ambient_brdf_lookup(NE, s) * np.asarray(norm_ratio(cfg, s))[..., None]


def _taps(k: int, NE, s):
    from .lobe_taps import bp_taps

    NE, s = np.broadcast_arrays(_col(NE), _col(s))
    return table_lookup(bp_taps()[k], NE, s_to_t(s))


def bp_tap_a(NE, s):
    """The tapped split sum's (delta_1..3, q) of the A term (lookdev/shading/lobe_taps.py), (n, 4)."""
    return _taps(0, NE, s)


def bp_tap_b(NE, s):
    """The same of the B term, (n, 4)."""
    return _taps(1, NE, s)


def bp_fit(NE, s):
    """The fitted split sum's (delta_A, q_A, delta_B, q_B) (lookdev/shading/lobe_fit.py), (n, 4)."""
    from .lobe_fit import bp_fit_table

    NE, s = np.broadcast_arrays(_col(NE), _col(s))
    return table_lookup(bp_fit_table(), NE, s_to_t(s))


def bp_sample_h(u, s):
    """cos of the half vector: the inverse CDF of (s+1)(n·h)^s sin dθ (Colbert and Krivanek 2007)."""
    u, s = np.broadcast_arrays(_col(u), _col(s))
    return (1.0 - u) ** (1.0 / (s + 1.0))


def bp_pdf_h(cos_h, sin2_h, s):
    """p_h = (s+1)/(2π) (n·h)^s."""
    return (_col(s) + 1.0) / (2.0 * np.pi) * bp_power(_col(cos_h), s)


def bp_sample_weight(nl, ne, eh):
    """f N·L / p_L without Fresnel, up to a constant: N·L / max(N·L, N·E) E·h."""
    nl, ne, eh = (_col(v) for v in (nl, ne, eh))
    return nl / np.maximum(nl, ne) * eh
