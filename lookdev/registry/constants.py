"""Constants shared by GLSL and numpy, written once here. The GLSL side reads them from the generated include
"constants.glsl" (`glsl_constants`; lookdev.render.shaderlib serves it, no file on disk), so no shader repeats a value.

    LOOKDEV_PI     pi
    LOOKDEV_EPS    the fp32 epsilon of equations.md section 7: floor of N.E, of max(N.L, N.E), denominator guard
    LOOKDEV_S_MAX  top of the Blinn-Phong shininess range (the `shininess` declaration, lookdev/registry/parameters.py)
"""

from __future__ import annotations

import math

from .parameters import BY_NAME as _PARAMS

PI = math.pi
EPS = 1.0e-4
S_MAX = float(_PARAMS["shininess"].hi)


def glsl_constants() -> str:
    """The text of the generated include "constants.glsl"."""
    lines = ["// generated from lookdev/registry/constants.py: the constants GLSL and numpy share"]
    lines += [f"const float LOOKDEV_{name} = {value!r};" for name, value in (("PI", PI), ("EPS", EPS),
                                                                              ("S_MAX", S_MAX))]
    return "\n".join(lines) + "\n"
