"""The neutral record every format is written from and read into: the inputs of an OpenPBR Surface (Andersson
et al., "OpenPBR Surface Specification" v1.1, Academy Software Foundation, 2024), the superset of what lookdev's
models and the three formats share. Each format module (gltf.py, mtlx.py, usd.py) states how its own inputs
relate to these; lookdev/interchange/mapping.py how lookdev's parameters do.

A field is a constant (float or RGB triple, linear) and may also have a texture: a float array (h, w, 3) of the
field's values per texel (colours linear, scalars repeated over the three channels), v = 0 at the bottom row as
lookdev's maps (lookdev/mesh/parts.py). `normal` is a tangent-space normal map's encoded texels (OpenGL, +Y
green) when there is one.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

COLOR_FIELDS = ("base_color", "specular_color", "coat_color")


@dataclass
class Surface:
    base_weight: float = 1.0
    base_color: tuple = (0.8, 0.8, 0.8)
    base_diffuse_roughness: float = 0.0
    base_metalness: float = 0.0
    specular_weight: float = 1.0
    specular_color: tuple = (1.0, 1.0, 1.0)
    specular_roughness: float = 0.3
    specular_ior: float = 1.5
    coat_weight: float = 0.0
    coat_color: tuple = (1.0, 1.0, 1.0)
    coat_roughness: float = 0.0
    coat_ior: float = 1.6
    # which model base_diffuse_roughness is the roughness of: "eon" (OpenPBR), "on_qualitative" (Standard
    # Surface's Oren-Nayar) or "lambert" (no roughness: UsdPreviewSurface, glTF)
    diffuse_model: str = "eon"
    textures: dict = field(default_factory=dict)        # field name -> (h, w, 3) float array
    normal: np.ndarray | None = None                      # (h, w, 3) encoded tangent-space normal texels
    texture_files: dict = field(default_factory=dict)     # field name -> (file, channel) when read from a file
    normal_file: str | None = None
    notes: list = field(default_factory=list)

    @staticmethod
    def value_fields() -> tuple[str, ...]:
        return tuple(f.name for f in fields(Surface) if f.name not in
                     ("diffuse_model", "textures", "normal", "texture_files", "normal_file", "notes"))

    def values(self) -> dict:
        return {name: getattr(self, name) for name in self.value_fields()}

    def note(self, text: str) -> None:
        if text not in self.notes:
            self.notes.append(text)
