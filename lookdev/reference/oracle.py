"""A numpy oracle render: the unit sphere seen by the scene camera, shaded with the numpy twins of the GLSL
models. The GPU render of a finely tessellated sphere must agree with it inside the silhouette."""

from __future__ import annotations

import numpy as np

from ..registry.config import ShaderConfig
from ..shading.visible_normal import visible_normal


def camera_rays(camera, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Ray origin (3,) and unit directions (h, w, 3) through pixel centres, top row first."""
    w, h = size
    inv = np.linalg.inv(camera.view_proj(w / h))
    x = (np.arange(w) + 0.5) / w * 2 - 1
    y = 1 - (np.arange(h) + 0.5) / h * 2
    X, Y = np.meshgrid(x, y)
    def unproject(z):
        p = np.stack([X, Y, np.full_like(X, z), np.ones_like(X)], -1) @ inv.T
        return p[..., :3] / p[..., 3:]
    d = unproject(1.0) - unproject(-1.0)
    return camera.eye(), d / np.linalg.norm(d, axis=-1, keepdims=True)


def sphere_hits(origin: np.ndarray, dirs: np.ndarray):
    """Intersections with the unit sphere: (mask (h, w), points (k, 3)) for the pixels that hit."""
    b = dirs @ origin
    c = origin @ origin - 1.0
    disc = b * b - c
    mask = disc > 0
    t = -b[mask] - np.sqrt(disc[mask])
    return mask, origin + t[:, None] * dirs[mask]


def render_sphere(cfg: ShaderConfig, params: dict, camera, lights, size, irradiance_bands=None,
                  env_specular=None) -> tuple[np.ndarray, np.ndarray]:
    """Linear radiance (h, w, 3) of the unit sphere (0 where the ray misses) and the hit mask.

    irradiance_bands(n) -> (bands, n, 3) and env_specular(R, s) -> (n, 3) include the environment intensity."""
    from ..shading.model import direct, ibl

    origin, dirs = camera_rays(camera, size)
    mask, points = sphere_hits(origin, dirs)
    eye = origin[None, :] - points
    eye /= np.linalg.norm(eye, axis=1, keepdims=True)
    normals = visible_normal(points, eye)      # as the surface pass does (shaders/render/visible_normal.glsl)
    radiance = np.zeros_like(points)
    p = {k: np.asarray(v, np.float64) for k, v in params.items()}
    for light in lights:
        l = np.broadcast_to(light.unit(), points.shape)
        scale = p["light_intensity"] * light.weight * p["light_color"]
        radiance += direct(cfg, p, normals, l, eye) * scale
    if cfg.has_env:
        radiance += ibl(cfg, p, normals, eye, irradiance_bands, env_specular)
    image = np.zeros(dirs.shape)
    image[mask] = radiance
    return image, mask
