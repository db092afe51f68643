"""How good an environment's SH irradiance is: its minimum (negative where a sun rings) and its error against the
exact irradiance of the irradiance table (lookdev/environment/irradiance.py), printed by `lookdev sh`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import latlong, sh
from .image import LUMINANCE
from .irradiance import irradiance_table, table_source

GRID_W, GRID_H = 64, 32


@dataclass(frozen=True)
class Quality:
    min_luminance: float        # minimum SH irradiance luminance over the sphere (negative: ringing)
    min_direction: tuple        # the normal where it is reached
    exact_min_luminance: float  # the exact irradiance's minimum
    rms_rel: float              # solid-angle-weighted RMS of (SH - exact) / RMS(exact), RGB


def quality(radiance: np.ndarray, coeffs: np.ndarray) -> Quality:
    """SH irradiance (coefficients of `radiance`, unclamped) against the exact irradiance on a GRID_W x GRID_H grid of
    normals (texel centres, weighted by their solid angles)."""
    exact = irradiance_table(table_source(radiance), GRID_H, GRID_W).reshape(-1, 3)
    normals = latlong.texel_directions(GRID_H, GRID_W).reshape(-1, 3)
    approx = sh.irradiance(coeffs, normals)
    omega = np.repeat(latlong.texel_solid_angles(GRID_H, GRID_W), GRID_W)[:, None]
    lum = approx @ LUMINANCE
    i = int(np.argmin(lum))
    err, energy = float(np.sum(omega * (approx - exact) ** 2)), float(np.sum(omega * exact ** 2))
    # a black environment: SH and exact are both zero, the same image (no 0/0 NaN in the text or the JSON)
    rms = float(np.sqrt(err / energy)) if energy > 0.0 else 0.0 if err == 0.0 else float("inf")
    return Quality(float(lum[i]), tuple(float(c) for c in normals[i]), float((exact @ LUMINANCE).min()), rms)
