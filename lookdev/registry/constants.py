"""Constants shared by GLSL and numpy, written once here. The GLSL side reads them from the generated include
"constants.glsl" (`glsl_constants`; lookdev.render.shaderlib serves it, no file on disk), so no shader repeats a value.

    LOOKDEV_PI     pi
    LOOKDEV_EPS    the fp32 epsilon of equations.md section 7: floor of N.E, of max(N.L, N.E), denominator guard
    LOOKDEV_S_MAX  top of the Blinn-Phong shininess range (the `shininess` declaration, lookdev/registry/parameters.py)
    LOOKDEV_LIGHT_CELLS        env_lights over their extent: cells across the reflected lobe's narrow axis
    LOOKDEV_LIGHT_MAX_SUBCELLS sub-cells per texel side at most (lookdev/shading/env_lights.py)
    LOOKDEV_LIGHT_NEAR         the lobe's fraction of its peak beyond which a light is shaded as a point

The specular_aa filter's constants reach GLSL as defines of that choice (lookdev/registry/models.py), so that a
program's key holds them:

    SPECULAR_AA_SCREEN_VARIANCE  sigma^2, the pixel filter's variance per screen axis (pixels^2): the box one pixel
                                 wide of lookdev's supersampling (lookdev/scene/supersample.py), width^2 / 12
    SPECULAR_AA_KAPPA            the clamp of the kernel's roughness^2 (Tokuyoshi and Kaplanyan 2019)
"""

from __future__ import annotations

import math

from .parameters import BY_NAME as _PARAMS

PI = math.pi
EPS = 1.0e-4
S_MAX = float(_PARAMS["shininess"].hi)
# Tokuyoshi and Kaplanyan's listing uses sigma^2 = 0.25 (a wider filter: more stable in motion, blurrier;
# docs/antialiasing.md measures both)
SPECULAR_AA_SCREEN_VARIANCE = 1.0 / 12.0
SPECULAR_AA_KAPPA = 0.18
LIGHT_CELLS = 6.0
LIGHT_MAX_SUBCELLS = 8.0
LIGHT_NEAR = 1.0e-3


def glsl_constants() -> str:
    """The text of the generated include "constants.glsl"."""
    lines = ["// generated from lookdev/registry/constants.py: the constants GLSL and numpy share"]
    lines += [f"const float LOOKDEV_{name} = {value!r};" for name, value in (
        ("PI", PI), ("EPS", EPS), ("S_MAX", S_MAX), ("LIGHT_CELLS", LIGHT_CELLS),
        ("LIGHT_MAX_SUBCELLS", LIGHT_MAX_SUBCELLS), ("LIGHT_NEAR", LIGHT_NEAR))]
    return "\n".join(lines) + "\n"
