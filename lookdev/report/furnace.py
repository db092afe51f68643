"""White-furnace deviation: a sphere of albedo 1 under a constant white environment, rendered by the GPU through
the configuration's own image-based lighting, against the configuration's exact directional albedo (Eq 26 for the
diffuse term; the integral of the whole BRDF, f_r cos, over the hemisphere) at each pixel's N.E.

The exact albedo is the numpy twin `model.direct` integrated over incident directions by Gauss-Legendre in cos
theta and uniform azimuth (48 x 96 nodes, tabulated on 33 view angles and interpolated). The deviation is what
the IBL approximations (SH adaptations Eq 28-29, the AmbientBRDF table, the layered IBL terms Eq 6-9) cost against
the model they approximate; a model that gains energy (albedo above 1) shows it as a maximum above 1.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

FURNACE_SIZE = (96, 96)
_MU_NODES = np.linspace(0.02, 1.0, 33)


def exact_albedo(cfg, params: dict, mu: np.ndarray, n_theta: int = 48, n_phi: int = 96) -> np.ndarray:
    """Eq 26 for the whole BRDF: the integral of f_r cos over L for the view with N.E = mu, (len(mu), 3)."""
    from ..shading.model import direct

    x, w = np.polynomial.legendre.leggauss(n_theta)
    cos_t = 0.5 * (x + 1.0)
    w_t = 0.5 * w
    phi = (np.arange(n_phi) + 0.5) * (2.0 * np.pi / n_phi)
    ct, ph = np.meshgrid(cos_t, phi, indexing="ij")
    st = np.sqrt(1.0 - ct * ct)
    L = np.stack([st * np.cos(ph), st * np.sin(ph), ct], -1).reshape(-1, 3)
    weights = (w_t[:, None] * np.full(n_phi, 2.0 * np.pi / n_phi)[None, :]).reshape(-1)
    p = {k: np.asarray(v, np.float64) for k, v in params.items()}
    out = []
    direct_cfg = replace(cfg, has_env=False, light_count=1)
    for m in np.atleast_1d(mu):
        E = np.tile([np.sqrt(max(0.0, 1.0 - m * m)), 0.0, m], (len(L), 1))
        N = np.tile([0.0, 0.0, 1.0], (len(L), 1))
        out.append((direct(direct_cfg, p, N, L, E) * weights[:, None]).sum(axis=0))
    return np.asarray(out)


def furnace_deviation(cfg_text: str, ctx=None, size=FURNACE_SIZE) -> dict:
    """Render the white furnace of `cfg_text` and compare each covered pixel with the exact albedo."""
    from ..environment.image import Environment
    from ..render.context import headless_context
    from ..mesh.load import sphere
    from ..reference.oracle import camera_rays, sphere_hits
    from ..render.renderer import Renderer
    from ..scene.scene import Scene

    ctx = ctx or headless_context()
    renderer = Renderer(ctx)
    renderer.set_mesh(sphere(5))
    renderer.set_environment(Environment.constant(1.0, 32, 64))
    scene = Scene(config=cfg_text, environment="constant", background=False, width=size[0], height=size[1])
    scene.params.set("base_color", (1.0, 1.0, 1.0))
    renderer.render_hdr(scene, size)
    image = renderer.read_hdr(size).astype(np.float64)
    cfg = renderer.frame_config(scene.shader_config(), scene)
    origin, dirs = camera_rays(scene.camera, size)
    mask, points = sphere_hits(origin, dirs)
    inner = mask.copy()
    for axis in (0, 1):
        for shift in (-2, 2):
            inner &= np.roll(mask, shift, axis=axis)
    eye = origin[None, :] - points
    mu_all = np.einsum("ij,ij->i", points, eye / np.linalg.norm(eye, axis=1, keepdims=True))
    mu = mu_all[inner[mask]]
    table = exact_albedo(cfg, scene.params.values, _MU_NODES)
    expected = np.stack([np.interp(np.clip(mu, _MU_NODES[0], 1.0), _MU_NODES, table[:, c]) for c in range(3)], -1)
    got = image[inner]
    dev = got - expected
    worst = int(np.abs(dev).max(axis=1).argmax())
    return {"config": cfg_text, "pixels": int(inner.sum()),
            "mean_deviation": float(dev.mean()), "rms_deviation": float(np.sqrt((dev ** 2).mean())),
            "max_abs_deviation": float(np.abs(dev).max()), "worst_n_dot_e": float(mu[worst]),
            "expected_range": [float(expected.min()), float(expected.max())],
            "rendered_max": float(got.max()),
            "method": "sphere, albedo 1, constant environment 1, GPU IBL vs numpy exact albedo at each pixel's N.E "
                      "(rim pixels left out)"}
