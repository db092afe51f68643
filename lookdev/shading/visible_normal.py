"""The shading normal of a visible pixel (numpy twin of shaders/render/visible_normal.glsl, which the surface pass runs
once per pixel before any shading model).

An interpolated vertex normal on a visible triangle can face away from the eye (N.E <= 0) on silhouettes and on
the ring edges of the shader ball. The layered model evaluates its view-dependent factors (the coat's
transmittance T(N.E), the absorption along the view path, the AmbientBRDF at N.E) at max(N.E, EPS) there, where
they all vanish, so those pixels turned near-black beside neighbours at N.E ~ 0.1 (about 200-400 isolated pixels
on the shader ball at 1280x720, tests/shading/test_dark_pixels.py). Where N.E < VISIBLE_MIN_NE the normal is moved along
E until N.E = VISIBLE_MIN_NE, then normalised:

    N' = normalize(N + (VISIBLE_MIN_NE - N.E) E)     (then N'.E = VISIBLE_MIN_NE / |N + (c - N.E) E| > 0)

This is the shading-normal adaptation of Keller et al. 2017, "The Iray Light Transport Simulation and Rendering
System" (section A.3), with the view direction in place of the reflected one. Normals already facing the eye by
at least VISIBLE_MIN_NE (cos 84.3 degrees) are unchanged, so the BRDF tests on direction grids (which take N as
given) are unaffected.
"""

from __future__ import annotations

import numpy as np

VISIBLE_MIN_NE = 0.1


def visible_normal(N: np.ndarray, E: np.ndarray) -> np.ndarray:
    """Unit normals N (n, 3) and unit eye directions E (n, 3) -> the shading normals of the module docstring."""
    N = np.asarray(N, dtype=np.float64)
    E = np.asarray(E, dtype=np.float64)
    n_dot_e = (N * E).sum(axis=-1, keepdims=True)
    bent = N + (VISIBLE_MIN_NE - n_dot_e) * E
    bent /= np.linalg.norm(bent, axis=-1, keepdims=True)
    return np.where(n_dot_e >= VISIBLE_MIN_NE, N, bent)
