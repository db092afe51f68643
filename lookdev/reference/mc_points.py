"""The shading points of a rendered image for the Monte Carlo ground truth (lookdev/reference/montecarlo.py)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np


def surface_points(renderer, scene, size: tuple[int, int]):
    """The shader ball's shading points as the renderer shades them: (mask (h, w), N (P, 3), E (P, 3)), top row
    first.

    Deferred renderer (`Renderer.gbuffer`): N and the position are read back from its float32 G-buffer after a
    frame, and E = normalize(camera - position), exactly as shaders/render/surface.frag computes them; a pixel belongs
    to the mesh where the G-buffer was written (alpha 1). Otherwise N is read back from the surface pass in
    DEBUG_NORMAL mode and E = -(camera ray through the pixel centre). N is then the surface pass's visible normal
    (bent towards E where N.E < 0.1), so the ground truth shades the normal the renderer shades."""
    from .oracle import camera_rays
    from ..shading.visible_normal import visible_normal

    cfg = replace(scene.shader_config(), debug_view="normal")
    renderer.render_hdr(scene, size, cfg)
    w, h = size
    if hasattr(renderer, "gbuffer"):
        _, _, fbo = renderer.gbuffer(size)

        def read(attachment):
            data = np.frombuffer(fbo.read(components=4, attachment=attachment, dtype="f4"), np.float32)
            return data.reshape(h, w, 4)[::-1].astype(np.float64)

        normal, position = read(0), read(1)
        mask = normal[..., 3] > 0.5
        normals = normal[mask][:, :3]
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        eyes = scene.camera.eye()[None, :] - position[mask][:, :3]
        eyes /= np.linalg.norm(eyes, axis=1, keepdims=True)
        # the normal the surface pass shades with (shaders/render/visible_normal.glsl: bent towards E where N.E < 0.1)
        return mask, visible_normal(normals, eyes), eyes
    img = renderer.read_hdr(size).astype(np.float64)
    n = 2.0 * img - 1.0
    length = np.linalg.norm(n, axis=-1)
    mask = np.abs(length - 1.0) < 1e-3
    _, dirs = camera_rays(scene.camera, size)
    normals = n[mask] / length[mask][:, None]
    return mask, visible_normal(normals, -dirs[mask]), -dirs[mask]
