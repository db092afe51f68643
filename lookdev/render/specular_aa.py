"""The surface pass's prelude for specular_aa = geometric (shaders/material/specular_aa.glsl; the choice is declared
in lookdev/registry/models.py).

The widening must reach every read of the lobe's roughness parameter (its direct radiance, every specular IBL
tier's operations, env_lights), all of which read it as `u_<param>` through the lobe's call templates. As a mapped
parameter is read (lookdev/maps/spec.py), the prelude makes `u_<param>` a per-pixel value, `specular_aa_lobe`, which
render/surface.frag assigns before any material code runs: first the material's own value (`SPECULAR_AA_SOURCE`:
the uniform, or its map's value at the pixel), then the lobe's `widen` operation of it (LOBE_WIDEN, which reads
`u_<param>`, i.e. that value). Only the surface pass has screen-space derivatives: `lookdev eval`, the Monte Carlo
reference and the numpy model evaluate the lobe unwidened (the kernel is 0 there).
"""

from __future__ import annotations


def glsl_declarations(cfg) -> list[str]:
    """Prelude lines of the surface program for `cfg` (a specialised lookdev.registry.config.ShaderConfig): none
    unless its specular_aa is geometric (which applies to a single-layer lobe only)."""
    cfg = cfg.canonical()
    if cfg.specular_aa != "geometric":
        return []
    name = cfg.variant("specular").roughness          # the parameter the lobe's templates read: shininess, roughness
    lines = [f"float specular_aa_source() {{ return u_{name}; }}   // the material's {name}: uniform or map value",
             f"float specular_aa_lobe;   // the lobe's {name} at this pixel, widened (render/surface.frag)",
             f"#undef u_{name}",
             f"#define u_{name} specular_aa_lobe",
             "#define SPECULAR_AA_SOURCE specular_aa_source()"]
    if name == "shininess":     # an Oren-Nayar diffuse with roughness from the shininess reads the material's own
        lines.append("#define SPECULAR_AA_SOURCE_SHININESS specular_aa_source()")
    return lines
