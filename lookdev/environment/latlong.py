"""The latitude-longitude (equirectangular) mapping of docs/conventions.md, numpy only.

Pixel column i of W, row j of H (row 0 is the top row of the file):
    u = (i + 0.5) / W,  phi = 2 pi (u - 0.5);   v = (j + 0.5) / H,  theta = pi v   (polar angle from +Y)
    d = (sin(theta) sin(phi), cos(theta), -sin(theta) cos(phi))
The top row looks up (+Y), the image centre towards -Z, u = 0.75 towards +X, u = 0.25 towards -X and the
left/right edges towards +Z. `shaders/environment/latlong.glsl` is the GLSL twin.
"""

from __future__ import annotations

import numpy as np


def dir_from_uv(u, v) -> np.ndarray:
    """Unit direction (..., 3) for latlong coordinates u, v in [0, 1] (broadcast together)."""
    # docs/conventions.md "Latitude-longitude": phi = 2 pi (u - 0.5), theta = pi v
    phi = 2.0 * np.pi * (np.asarray(u, dtype=np.float64) - 0.5)
    theta = np.pi * np.asarray(v, dtype=np.float64)
    phi, theta = np.broadcast_arrays(phi, theta)
    s = np.sin(theta)
    return np.stack([s * np.sin(phi), np.cos(theta), -s * np.cos(phi)], axis=-1)


def uv_from_dir(d) -> tuple[np.ndarray, np.ndarray]:
    """Latlong (u, v) of directions (..., 3); u in [0, 1), v in [0, 1]. Directions need not be unit length.

    At the poles (x = z = 0) u is 0.5; any u is equally right there.
    """
    # docs/conventions.md: u = atan2(d.x, -d.z) / (2 pi) + 0.5,  v = acos(d.y) / pi; v is computed as
    # atan2(hypot(d.x, d.z), d.y) / pi, the same angle without normalising d and accurate near the poles
    d = np.asarray(d, dtype=np.float64)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    u = np.arctan2(x, -z + 0.0) / (2.0 * np.pi) + 0.5
    u = np.where(u >= 1.0, u - 1.0, u)
    v = np.arctan2(np.hypot(x, z), y) / np.pi
    return u, v


def texel_uv(h: int, w: int) -> tuple[np.ndarray, np.ndarray]:
    """Texel-centre coordinates: u of shape (w,) and v of shape (h,)."""
    return (np.arange(w) + 0.5) / w, (np.arange(h) + 0.5) / h


def texel_directions(h: int, w: int) -> np.ndarray:
    """Unit direction of every texel centre, (h, w, 3) float64."""
    u, v = texel_uv(h, w)
    return dir_from_uv(u[None, :], v[:, None])


def texel_solid_angles(h: int, w: int) -> np.ndarray:
    """Exact solid angle of one texel of each row, (h,) float64; times w summed over rows it is 4 pi."""
    # docs/conventions.md: (2 pi / W) (cos(theta_top) - cos(theta_bottom)), theta_top = pi j / H
    cos_edges = np.cos(np.pi * np.arange(h + 1) / h)
    return (2.0 * np.pi / w) * (cos_edges[:-1] - cos_edges[1:])


def rotation_y(degrees: float) -> np.ndarray:
    """R_y(r): rotation by r degrees about +Y, counter-clockwise seen from above (right-hand rule), 3x3.

    R_y(90) takes +Z to +X and +X to -Z. An environment rotated by r has radiance L'(d) = L(R_y(-r) d).
    """
    # docs/conventions.md "Environment rotation": right-hand rule about +Y
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def sample_bilinear(img: np.ndarray, d) -> np.ndarray:
    """Bilinear lookup of a latlong image (h, w, c) or (h, w) in directions (..., 3) -> (..., c) float64.

    Texel centres sit at (i + 0.5) / w, (j + 0.5) / h; u wraps around the seam, v clamps at the poles.
    """
    img = np.asarray(img)
    if img.ndim == 2:
        return sample_bilinear(img[..., None], d)[..., 0]
    h, w = img.shape[:2]
    u, v = uv_from_dir(d)
    x = u * w - 0.5
    y = np.clip(v * h - 0.5, 0.0, h - 1.0)
    x0 = np.floor(x)
    y0 = np.floor(y)
    fx = (x - x0)[..., None]
    fy = (y - y0)[..., None]
    i0 = x0.astype(np.int64) % w
    i1 = (i0 + 1) % w
    j0 = y0.astype(np.int64)
    j1 = np.minimum(j0 + 1, h - 1)
    top = img[j0, i0] * (1.0 - fx) + img[j0, i1] * fx
    bottom = img[j1, i0] * (1.0 - fx) + img[j1, i1] * fx
    return top * (1.0 - fy) + bottom * fy


def downsample(radiance: np.ndarray, factor: int) -> np.ndarray:
    """Box-downsample a latlong image by an integer factor, each output texel the solid-angle-weighted mean of the
    factor x factor texels it covers (so sum L Omega, the flux, is unchanged). factor 1 returns the input."""
    if factor == 1:
        return np.asarray(radiance, np.float64)
    h, w, c = radiance.shape
    if h % factor or w % factor:
        raise ValueError(f"a {w}x{h} environment cannot be downsampled by {factor}")
    omega = texel_solid_angles(h, w)[:, None, None]
    weighted = (np.asarray(radiance, np.float64) * omega).reshape(h // factor, factor, w // factor, factor, c)
    weights = np.broadcast_to(omega, (h, w, 1)).reshape(h // factor, factor, w // factor, factor, 1)
    return weighted.sum(axis=(1, 3)) / weights.sum(axis=(1, 3))
