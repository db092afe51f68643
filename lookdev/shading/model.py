"""The material dispatchers: numpy twins of `material_direct` and `material_ibl` in shaders/material/material.glsl.

    direct(cfg, p, N, L, E)                                  -> (n, 3)  f_r N.L of one directional light, E0 = 1
    ibl(cfg, p, N, E, irradiance_bands, env_specular)        -> (n, 3)  outgoing radiance from the environment

p maps parameter names (lookdev/registry/parameters.py) to float64 arrays: floats of shape () or (n,), colours (3,) or
(n, 3); a missing parameter takes its declared default, exactly as lookdev/render/uniforms.py writes the uniforms. Only
the parameters of `cfg.used_params()` are read (reading another is an error), so the twin cannot depend on a
uniform its GLSL program does not declare.

Single layer (Eq 1, Gotanda 2010):
    Lr = (1 - k F0) diffuse_radiance(N, L, E, rho, sigma, s_d) + k specular_radiance(N, L, E, F0, s)
k = specular_scale. The Eq 1 diffuse weight (1 - F0) is scaled with the specular, (1 - k F0), so that compiling
the specular out (HAS_SPECULAR = 0, chosen by `ShaderConfig.specialise` when k = 0 or F0 = 0) gives the same
image as the continuous parameters. Layered: lookdev/shading/layered.py.

IBL: diffuse via diffuse_ibl; specular = AmbientBRDF R(N.E, s, F0) x env_specular(reflect(-E, N), s)
(Gotanda 2010, equations.md section 1).

Diffuse roughness pair (sigma, s_d) passed to the diffuse models (they read the one their ROUGHNESS_FROM_MODE
selects): roughness from shininess, s_d = shininess and sigma = sqrt(2/s_d) (Eq 21, the diffuse module's
floor); from sigma, sigma and s_d = 2/max(sigma^2, 2/S_MAX) (Eq 21 inverted, within the shininess range);
a model that does not declare the pair (roughness != "sigma": Lambert, or one with its own roughness parameter,
which its templates read as the uniform u_<param>) reads neither: sigma = 0, s_d = S_MAX.

Every parameter the configuration reads is in scope as its uniform `u_<param>` for every template (the one
`uniform_scope` of `direct` and `ibl`), as every GLSL function of the program sees the uniforms it declares.

Inputs: N, L, E are normalised here (a zero vector stays zero and shades to 0); N.L <= 0 gives exactly 0;
N.E <= 0 is clamped (see lookdev/shading/specular.py). DEBUG_MODE diffuse / specular keep only that part.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..registry.config import twin_call, uniform_scope
from ..errors import LookdevError
from ..registry.models import BY_NAME as CHOICE_DECLS
from . import diffuse as diffuse_models
from . import diffuse_ibl
from .ambient_brdf import S_MAX
from .layered import combine_layers, layered_direct_terms, layered_ibl_terms
from ..registry.parameters import BY_NAME as PARAMS
from .specular import EPS, dot, safe_normalize


def param(cfg, p: dict, name: str) -> np.ndarray:
    """The value of a parameter the configuration's program declares, as float64 (default when absent)."""
    if name not in cfg.used_params():
        raise LookdevError(f"parameter '{name}' is not declared by this configuration ({cfg.label()})")
    return np.asarray(p.get(name, PARAMS[name].default), dtype=np.float64)


def diffuse_roughness(cfg, p: dict) -> tuple[np.ndarray, np.ndarray]:
    """(sigma, shininess) handed to the diffuse models (module docstring; Eq 21 sigma^2 = 2/s)."""
    if not cfg.reads_sigma:
        return np.zeros(()), np.asarray(S_MAX)
    if cfg.roughness_source == "shininess":
        s = param(cfg, p, "shininess")
        return diffuse_models.sigma_from_shininess(s), s
    sigma = param(cfg, p, "sigma")
    return sigma, 2.0 / np.maximum(sigma * sigma, 2.0 / S_MAX)


def _frame(N, *vectors):
    N = safe_normalize(N)
    out = [safe_normalize(v) for v in vectors]
    return np.broadcast_arrays(N, *out)


def _view(cfg, diffuse: np.ndarray, specular: np.ndarray) -> np.ndarray:
    """debug_view: the diffuse part, the specular part, or their sum (lookdev/registry/models.py)."""
    return twin_call(cfg, "debug_view", "view", diffuse_part=diffuse, specular_part=specular)


def _layer_params(cfg, p: dict) -> dict:
    names = ("coat_ior", "base_ior", "coat_shininess")
    out = {name: param(cfg, p, name) for name in names}
    out["alpha"] = param(cfg, p, "coat_absorption") if cfg.absorption != "none" else np.zeros(3)
    return out


def _specular_params(cfg, p: dict) -> tuple[np.ndarray, np.ndarray]:
    """(specular_scale, shininess of the layered bottom lobe); scale 0 when the configuration has no specular, and
    shininess 0 for a single layer, whose lobe reads its own parameters (material_specular_params)."""
    if not cfg.has_specular:
        return np.zeros(()), np.zeros(())
    return param(cfg, p, "specular_scale"), param(cfg, p, "shininess") if cfg.layered else np.zeros(())


def _lobe_scope(cfg, p: dict, shape: tuple | None = None, env_specular: Callable | None = None) -> dict:
    """What the specular lobe's templates read besides their arguments (lookdev/registry/models.py): the uniforms
    `u_<param>` of its parameters (broadcast to `shape`) and the environment lookup env_specular(R, s)."""
    lobe = CHOICE_DECLS["specular"].variant(cfg.canonical().specular)
    scope = {f"u_{name}": param(cfg, p, name) for name in lobe.params}
    if shape is not None:
        scope = {k: np.broadcast_to(v, shape) for k, v in scope.items()}
    if env_specular is not None:
        scope["env_specular"] = env_specular
    return scope


def _single_layer(cfg, p: dict, k, diffuse: np.ndarray, specular: Callable) -> tuple[np.ndarray, np.ndarray]:
    """Eq 1 single layer (Gotanda 2010): ((1 - k F0) diffuse, k specular(F0)); without a specular term the diffuse
    alone. `specular(f0)` gives the direct lobe or its image-based counterpart."""
    if not cfg.has_specular:
        return diffuse, np.zeros_like(diffuse)
    f0 = param(cfg, p, "f0")
    return (1.0 - k[..., None] * f0) * diffuse, k[..., None] * specular(f0)


def uniforms(cfg, p: dict) -> dict:
    """`u_<param>` -> value of every parameter the configuration's program declares (cfg.used_params())."""
    return {f"u_{name}": np.asarray(p.get(name, PARAMS[name].default), dtype=np.float64)
            for name in cfg.used_params()}


def direct(cfg, p: dict, N, L, E) -> np.ndarray:
    """material_direct: outgoing radiance per unit irradiance (f_r N.L) of one directional light. Eq 1 single
    layer (Gotanda 2010) or the section 2 layered assembly (equations.md). N, L, E (n, 3) or (3,) -> (n, 3)."""
    with uniform_scope(uniforms(cfg, p)):
        return _direct(cfg, p, N, L, E)


def _direct(cfg, p: dict, N, L, E) -> np.ndarray:
    N, L, E = _frame(N, L, E)
    N, L, E = (np.atleast_2d(v) for v in (N, L, E))
    rho = param(cfg, p, "base_color")
    sigma, s_d = diffuse_roughness(cfg, p)
    k, s = _specular_params(cfg, p)
    diffuse = diffuse_models.diffuse_radiance(cfg, N, L, E, rho, sigma, s_d)
    if cfg.layered:
        lp = _layer_params(cfg, p)
        terms = layered_direct_terms(cfg, N, L, E, diffuse, s, k, lp["coat_ior"], lp["base_ior"],
                                     lp["coat_shininess"], lp["alpha"])
        diffuse_part, specular_part = combine_layers(cfg, *terms)
    else:
        diffuse_part, specular_part = _single_layer(
            cfg, p, k, diffuse, lambda f0: twin_call(cfg, "specular", "radiance", _lobe_scope(cfg, p), N=N, L=L, E=E,
                                                     f0=f0))
    out = _view(cfg, diffuse_part, specular_part)
    return np.where((dot(N, L) > 0.0)[..., None], out, 0.0)


def _coat_shape(cfg, p: dict, N, irradiance_bands: Callable, sh_bands: Callable | None):
    """The refracted layered IBL's shape factor (coat_ibl.shape_factor), or None where the configuration has none
    (another layered_ibl, fewer than 3 SH bands)."""
    cfg = cfg.canonical()
    if not (cfg.layered and cfg.layered_ibl == "refracted" and cfg.sh_bands > 2):
        return None
    from .coat_ibl import shape_factor

    bands = np.asarray((sh_bands or irradiance_bands)(N), np.float64)
    if len(bands) < 3:
        raise LookdevError("the refracted layered IBL reads SH bands 1 and 2: with the exact irradiance table as "
                           "irradiance_bands, pass the SH bands as sh_bands")
    irradiance = np.maximum(np.sum(np.asarray(irradiance_bands(N), np.float64), axis=0), 0.0)
    lp = _layer_params(cfg, p)
    return shape_factor(lp["alpha"], lp["coat_ior"], irradiance, bands[1], bands[2])


def ibl(cfg, p: dict, N, E, irradiance_bands: Callable, env_specular: Callable,
        sh_bands: Callable | None = None, chain=None, lights=None) -> np.ndarray:
    """material_ibl: outgoing radiance from the environment. irradiance_bands(N) -> (bands, n, 3) (SH irradiance
    per band, see diffuse_ibl); env_specular(R, s) -> (n, 3), the prefiltered radiance along R for the
    Blinn-Phong lobe of power s (s of shape (n,)). Single layer: diffuse_ibl + AmbientBRDF x env_specular
    (Gotanda 2010); layered: Eq 6-9 / exponential / refracted forms (layered.layered_ibl_terms). sh_bands(N): the
    SH irradiance bands where irradiance_bands is the exact table (diffuse_ibl = irradiance_map; the refracted
    form's shape factor reads bands 1 and 2), default irradiance_bands. chain: (levels, p0), the prefiltered chain
    (a list of (h_k, w_k, 3) levels) and its level-0 Phong power: the specular lobes then go through the specular
    IBL ladder of cfg's specular_ibl (lookdev/shading/lobe_ibl.py; a layered material's coat and bottom lobes by
    lookdev/shading/coat_lobes.py) instead of the split sum on env_specular; lights: the EnvLights of env_lights
    (the chain then the remainder's, and for a layered material irradiance_bands too: its lights reach every
    term through the coat). -> (n, 3)"""
    if not cfg.has_env:
        raise LookdevError("material_ibl exists only in configurations with an environment (HAS_ENV)")
    if lights is not None and not cfg.canonical().env_lights:
        raise LookdevError("material_ibl: lights given to a configuration without env_lights")
    with uniform_scope(uniforms(cfg, p)):
        return _ibl(cfg, p, N, E, irradiance_bands, env_specular, sh_bands, chain, lights)


def _ibl(cfg, p: dict, N, E, irradiance_bands: Callable, env_specular: Callable,
         sh_bands: Callable | None = None, chain=None, lights=None) -> np.ndarray:
    N, E = _frame(N, E)
    N, E = (np.atleast_2d(v) for v in (N, E))
    rho = param(cfg, p, "base_color")
    sigma, s_d = diffuse_roughness(cfg, p)
    k, s = _specular_params(cfg, p)
    diffuse = diffuse_ibl.diffuse_ibl(cfg, N, E, rho, sigma, s_d, irradiance_bands, sh_bands)
    if cfg.layered:
        lp = _layer_params(cfg, p)
        from .coat_lobes import coat_env_lights, coat_lobe

        ladder = coat_lobe(cfg, p, N, E, *chain) if chain is not None else None
        layer = (lp["coat_ior"], lp["base_ior"], lp["coat_shininess"], lp["alpha"])
        terms = layered_ibl_terms(cfg, N, E, diffuse, env_specular, s, k, *layer,
                                  _coat_shape(cfg, p, N, irradiance_bands, sh_bands), lobe=ladder)
        if lights is not None:     # the split texels through the coat, every term (irradiance_bands: the remainder's)
            more = coat_env_lights(cfg, p, N, E, lights, rho, (sigma, s_d), s, k, *layer)
            terms = tuple(a + b if a is not None else None for a, b in zip(terms, more))
        diffuse_part, specular_part = combine_layers(cfg, *terms)
    elif chain is not None:
        from .env_lights import env_lights_specular
        from .lobe_ibl import lobe_ibl

        def ladder(f0):
            out = lobe_ibl(cfg, p, N, E, f0, *chain)
            return out if lights is None else out + env_lights_specular(cfg, p, N, E, lights)

        diffuse_part, specular_part = _single_layer(cfg, p, k, diffuse, ladder)
    else:
        def lobe(f0):
            n_dot_e = dot(N, E)
            R = 2.0 * n_dot_e[..., None] * N - E
            scope = _lobe_scope(cfg, p, n_dot_e.shape, env_specular)
            return (twin_call(cfg, "specular", "ambient", scope, NE=np.maximum(n_dot_e, EPS), f0=f0)
                    * twin_call(cfg, "specular", "env", scope, R=R))

        diffuse_part, specular_part = _single_layer(cfg, p, k, diffuse, lobe)
    return _view(cfg, diffuse_part, specular_part)
