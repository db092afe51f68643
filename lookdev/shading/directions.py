"""Direction grids in the local shading frame N = +z (docs/conventions.md), for BRDF tests and plots."""

from __future__ import annotations

import numpy as np

GRAZING_COSINES = (1e-6, 0.0)   # added polar cosines with include_grazing: nearly and exactly at the horizon


def polar_cosines(n_theta: int, include_grazing: bool = True) -> np.ndarray:
    """cos theta of theta_k = (k/n_theta)(pi/2), k = 0 .. n_theta-1 (normal incidence included, the horizon
    excluded), followed by GRAZING_COSINES when include_grazing."""
    if n_theta < 1:
        raise ValueError(f"n_theta must be >= 1, got {n_theta}")
    cosines = np.cos(np.arange(n_theta) / n_theta * (0.5 * np.pi))
    if include_grazing:
        cosines = np.concatenate([cosines, GRAZING_COSINES])
    return cosines


def direction(cos_theta, phi) -> np.ndarray:
    """Unit vector(s) at polar cosine cos_theta and azimuth phi around +z -> (..., 3)."""
    c = np.asarray(cos_theta, dtype=np.float64)
    s = np.sqrt(np.maximum(1.0 - c * c, 0.0))
    phi = np.asarray(phi, dtype=np.float64)
    return np.stack(np.broadcast_arrays(s * np.cos(phi), s * np.sin(phi), c), axis=-1)


def direction_grid(n_theta: int, n_phi: int, include_grazing: bool = True) -> np.ndarray:
    """Every (L, E) pair with L at azimuth 0 and E at relative azimuth dphi_k = 2 pi k/n_phi (k = 0 .. n_phi-1;
    an even n_phi includes the retro-reflection dphi = 0 and the mirror plane dphi = pi), both polar angles from
    `polar_cosines`. With include_grazing the grid holds N.L, N.E = 1e-6 and 0 and the pair L = -E at the horizon.
    Returns float64 (n, 2, 3): [:, 0] is L, [:, 1] is E; n = m^2 n_phi with m polar angles."""
    if n_phi < 1:
        raise ValueError(f"n_phi must be >= 1, got {n_phi}")
    cosines = polar_cosines(n_theta, include_grazing)
    dphi = 2.0 * np.pi * np.arange(n_phi) / n_phi
    cl, ce, ph = np.meshgrid(cosines, cosines, dphi, indexing="ij")
    L = direction(cl, np.zeros_like(ph))
    E = direction(ce, ph)
    return np.stack([L.reshape(-1, 3), E.reshape(-1, 3)], axis=1)
