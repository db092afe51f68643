"""Geometric specular anti-aliasing, the numpy twin of shaders/material/specular_aa.glsl (same names, same order).

Tokuyoshi and Kaplanyan 2019, "Improved Geometric Specular Antialiasing" (I3D 2019), after Kaplanyan, Hill, Patney
and Lefohn 2016, "Filtering Distributions of Normals for Shading Antialiasing" (HPG 2016): the normal's variation
over the pixel, from its screen-space derivatives, is a Gaussian kernel in the lobe's slope space (the pixel
filter's variance sigma^2 times the Jacobian of the normal's slope over the screen); its roughness^2 adds to the
lobe's alpha^2 (exact for Beckmann, whose slopes are Gaussian; the papers' approximation for GGX),
clamped by kappa. The Eq 1 Blinn-Phong lobe is widened through its equivalent roughness alpha^2 = 2 / (s + 2)
(Walter et al. 2007, section 5.2). The surface pass takes the derivatives of the normal-mapped shading normal.
"""

from __future__ import annotations

import numpy as np

# sigma^2, the variance of the pixel filter per screen axis, pixels^2: the filter the kernel stands for is the one
# lookdev's supersampling reconstructs with (a box one pixel wide: width^2 / 12), so that a one-sample image with the
# widening approaches the supersampled one; kappa, the clamp (Tokuyoshi and Kaplanyan 2019, their listing)
from ..registry.constants import SPECULAR_AA_KAPPA as KAPPA
from ..registry.constants import SPECULAR_AA_SCREEN_VARIANCE as SCREEN_VARIANCE


def _dot(a, b):
    return np.sum(np.asarray(a, np.float64) * np.asarray(b, np.float64), axis=-1)


def specular_aa_kernel2(dndx, dndy):
    """The kernel's roughness^2, min(2 sigma^2 (|dN/dx|^2 + |dN/dy|^2), kappa) (Tokuyoshi and Kaplanyan 2019,
    their isotropic listing). dndx, dndy: (..., 3) screen-space derivatives of the unit shading normal per pixel."""
    variance = SCREEN_VARIANCE * (_dot(dndx, dndx) + _dot(dndy, dndy))
    return np.minimum(2.0 * variance, KAPPA)


def specular_aa_alpha2(alpha2, k2):
    """alpha^2 widened by the kernel's roughness^2, saturated at 1 (Tokuyoshi and Kaplanyan 2019, their listing)."""
    return np.minimum(np.asarray(alpha2, np.float64) + k2, 1.0)


def alpha_widen_roughness(roughness, k2):
    """The GGX / Beckmann roughness r (alpha = r^2) widened on alpha^2 = r^4 (Tokuyoshi and Kaplanyan 2019,
    their listing); r itself where k2 = 0."""
    r = np.asarray(roughness, np.float64)
    k2 = np.asarray(k2, np.float64)
    widened = specular_aa_alpha2(r ** 4, k2) ** 0.25
    return np.where(k2 <= 0.0, r, widened)


def bp_widen_shininess(shininess, k2):
    """The Eq 1 Blinn-Phong power widened through its equivalent roughness alpha^2 = 2 / (s + 2) (Walter et al.
    2007, section 5.2): s' = 2 / (alpha^2 + k2) - 2 (Tokuyoshi and Kaplanyan 2019, their listing); s where k2 = 0."""
    s = np.asarray(shininess, np.float64)
    k2 = np.asarray(k2, np.float64)
    alpha2 = specular_aa_alpha2(2.0 / (np.maximum(s, 0.0) + 2.0), k2)
    return np.where(k2 <= 0.0, s, np.maximum(2.0 / alpha2 - 2.0, 0.0))
