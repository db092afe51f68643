"""Per-part materials in the deferred renderer: which shading passes a frame draws.

A mesh whose file carries materials (glTF primitives, OBJ/MTL groups: lookdev.mesh.parts) is shaded once per
part: the geometry pass stores each pixel's part index (the position target's w), and each part's shading pass
discards the pixels of the other parts (PART_SELECT in surface.frag). A part's scene is the frame's scene with
the part's converted values and maps (lookdev.mesh.gltf_material) in place of the material's, except that the
scene's own maps (`--map`, `[maps]`: always an explicit choice) apply to every part; a part listed in
`scene.part_overrides`, or one without a material, takes the scene's own material (the viewer's "override with
the current material"). Without part materials (or with `scene.mesh_materials` off) there is one pass, the
plain program, and no part index is read.
"""

from __future__ import annotations

from dataclasses import replace


def part_scenes(scene, mesh) -> list | None:
    """[(part index, scene of the part)] when the mesh's parts carry materials the scene uses, else None; the
    index is None for a single part (nothing to select)."""
    parts = getattr(mesh, "parts", ()) if mesh is not None else ()
    if not getattr(scene, "mesh_materials", True) or not any(p.material is not None for p in parts):
        return None
    overrides = getattr(scene, "part_overrides", set())
    out = []
    for index, part in enumerate(parts):
        if part.material is None or index in overrides:
            out.append((index, scene))
            continue
        params = scene.params.copy()
        params.update(part.material.values)
        out.append((index, replace(scene, params=params, maps={**part.material.maps, **scene.maps})))
    return [(None, out[0][1])] if len(out) == 1 else out      # one part: its material, no part selection


def part_index_buffer(mesh):
    """float32 per-vertex part index (the geometry pass writes it to the position target's w)."""
    import numpy as np

    index = np.zeros(len(mesh.positions), np.float32)
    for i, part in enumerate(mesh.parts):
        index[part.start: part.start + part.count] = i
    return index
