"""Declarations of the material, light and view parameters (values, never structure).

Each is declared once here; `lookdev.registry.config.ShaderConfig.used_params` says which of them a configuration reads.
"""

from __future__ import annotations

from .models import model_params
from .param import Param

MATERIAL = (
    Param("base_color", "color", (0.8, 0.8, 0.8), 0.0, 1.0,
          "diffuse albedo rho (linear RGB); in a layered material, the bottom layer's albedo"),
    Param("f0", "color", (0.04, 0.04, 0.04), 0.0, 1.0,
          "specular reflectance at normal incidence (Schlick F0) of the single-layer specular, Eq 1"),
    Param("shininess", "float", 64.0, 0.0, 1.0e5,
          "Blinn-Phong specular power s (Eq 1); in a layered material, the bottom layer's", log=True),
    Param("sigma", "float", 0.5, 0.0, 10.0,
          "Oren-Nayar roughness: standard deviation of the facet slope angle, radians", unit="rad"),
    Param("roughness", "float", 0.5, 0.0, 1.0,
          "microfacet roughness r of the single-layer specular (specular = ggx or beckmann): alpha = r^2, glTF / "
          "Filament convention"),
    Param("specular_scale", "float", 1.0, 0.0, 1.0,
          "artist weight of the single-layer or bottom-layer specular term (0 compiles it out)"),
    Param("normal_strength", "float", 1.0, 0.0, 8.0,
          "scale of the normal map's tangent-space slope (x, y); 0 gives the mesh normal (read with a normal map)"),
) + model_params()   # the parameters a model declares beside itself (lookdev/registry/models.py, Variant.declares)

COAT = (
    Param("coat_ior", "float", 1.5, 0.5, 3.0, "refractive index n1 of the top (coat) layer", group="coat",
          stress=(1.0,)),   # index-matched coat: no top reflection, Fresnel terms at their limits
    Param("base_ior", "float", 1.8, 1.0, 3.0,
          "refractive index n2 of the bottom layer (bottom Fresnel, Eq 4-5)", group="coat"),
    Param("coat_shininess", "float", 1000.0, 0.0, 1.0e5,
          "Blinn-Phong specular power of the top layer", log=True, group="coat"),
    Param("coat_absorption", "color", (0.05, 0.05, 0.05), 0.0, 10.0,
          "absorption of the top layer, alpha*d (Eq 2) = alpha' (Eq 3), per channel", group="coat"),
)

LIGHT = (
    Param("light_intensity", "float", 3.0, 0.0, 1.0e4,
          "irradiance E0 of each directional light at normal incidence", group="light", log=True),
    Param("light_color", "color", (1.0, 1.0, 1.0), 0.0, 1.0, "colour of the directional lights", group="light"),
)

ENVIRONMENT = (
    Param("env_rotation", "float", 0.0, -360.0, 360.0,
          "rotation of the environment about the up axis (lighting and background together)",
          group="environment", unit="deg"),
    Param("env_intensity", "float", 1.0, 0.0, 1.0e3, "multiplier on the environment radiance",
          group="environment", log=True),
    Param("ibl_samples", "int", 32, 1, 256,
          "lobe samples per pixel of importance-sampled specular IBL (specular_ibl=importance)", group="environment"),
    Param("sh_window", "float", 0.0, 0.0, 64.0,
          "SH deringing window width W in bands (Sloan 2017 sinc^4, lookdev/environment/sh_window.py; diffuse_ibl=sh): "
          "0 no window, smaller rings less and blurs more, below 1 acts as 1 (the DC band alone)",
          group="environment"),
)

VIEW = (
    Param("exposure", "float", 0.0, -20.0, 20.0, "exposure in EV applied before tone mapping",
          group="view", unit="EV"),
    Param("background_blur", "float", 0.0, 0.0, 1.0,
          "background blur: 0 sharp, 1 the widest prefiltered level", group="view"),
)

ALL = MATERIAL + COAT + LIGHT + ENVIRONMENT + VIEW
BY_NAME = {p.name: p for p in ALL}
