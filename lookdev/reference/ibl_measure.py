"""How far each image-based lighting tier is from the brute force (lookdev/reference/brute_force.py), on a sphere.

A unit sphere (analytic normals) under the default orbit camera, no direct light, no background, drawn by the
project's `Renderer`; the shading points are read back from its G-buffer, so the brute force evaluates exactly the
normals and eye vectors the GPU shaded. Two kinds of tier:

  * diffuse: the configuration with specular_scale = 0 renders (rho/pi) E(N); the reference is
    (rho/pi) sum_t L_t max(0, N.w_t) Omega_t;
  * specular: the configuration in debug_view = specular renders k (F0 A + B) (Eq 1 integrated under the
    environment, Gotanda 2010); the reference is the Blinn-Phong brute force (kind "ggx": a specular = ggx
    configuration against the GGX brute force; kind "lobe": any single-layer configuration against the brute
    force of its declared lobe, brute_force.lobe).

Error: the energy-relative RMS  sqrt(sum |gpu - ref|^2 / sum |ref|^2)  over sphere pixels and RGB channels,
overall and per band of N.E (grazing < 0.6 <= middle < 0.8 <= head-on), and for diffuse also over the darkest
quarter of the reference (the side facing away from the bright part of the sky).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import brute_force as ibl_reference
from ..render.renderer import Renderer
from ..scene.scene import Scene
from ..shading.visible_normal import visible_normal

NE_BANDS = (("grazing", 0.0, 0.6), ("middle", 0.6, 0.8), ("head-on", 0.8, 1.01))


@dataclass(frozen=True)
class Tier:
    """One real-time configuration measured against the brute force."""

    name: str
    kind: str            # "diffuse", "specular" (the Eq 1 lobe), "ggx" (a specular=ggx configuration) or "lobe"
    config: str          # NAME[:choice=value,...]
    params: tuple = ()   # (name, value) pairs the tier sets (e.g. ibl_samples)


@dataclass
class Points:
    """The shaded sphere pixels: mask (h, w), normals and eye vectors (n, 3)."""

    mask: np.ndarray
    normals: np.ndarray
    eyes: np.ndarray


def sphere_renderer(env, ctx=None, subdivisions: int = 5) -> Renderer:
    from ..mesh.load import sphere

    r = Renderer(ctx)
    r.set_mesh(sphere(subdivisions))
    r.set_environment(env)
    return r


def sphere_scene(config: str, params: dict) -> Scene:
    scene = Scene(config=config)
    scene.background = False
    scene.lights = []
    scene.params.update(params)
    return scene


def render(renderer: Renderer, scene: Scene, size: tuple[int, int]) -> np.ndarray:
    """Linear HDR image (h, w, 3) float64, top row first."""
    renderer.render_hdr(scene, size, scene.shader_config())
    return renderer.read_hdr(size).astype(np.float64)


def shading_points(renderer: Renderer, scene: Scene, size: tuple[int, int]) -> Points:
    """Shading normals and eye vectors of the covered pixels of the last frame's G-buffer: the stored normals
    bent towards the eye as the surface pass bends them (lookdev/shading/visible_normal.py)."""
    w, h = size
    normal_tex, position_tex, _ = renderer.gbuffer(size)
    normal = np.frombuffer(normal_tex.read(), np.float32).reshape(h, w, 4)[::-1].astype(np.float64)
    position = np.frombuffer(position_tex.read(), np.float32).reshape(h, w, 4)[::-1].astype(np.float64)
    mask = position[..., 3] > 0.5
    n = normal[mask, :3]
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    e = scene.camera.eye()[None, :] - position[mask, :3]
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    return Points(mask, visible_normal(n, e), e)     # the normals the surface pass shades (visible_normal.glsl)


def relative_rms(gpu: np.ndarray, ref: np.ndarray) -> float:
    den = float(np.sum(ref ** 2))
    return float(np.sqrt(np.sum((gpu - ref) ** 2) / den)) if den > 0 else float("nan")


def band_errors(gpu: np.ndarray, ref: np.ndarray, points: Points, kind: str) -> dict[str, float]:
    """Overall, per-N.E-band and (diffuse) darkest-quarter relative RMS of per-point values (n, 3)."""
    ne = np.sum(points.normals * points.eyes, axis=1)
    out = {"all": relative_rms(gpu, ref)}
    for name, lo, hi in NE_BANDS:
        sel = (ne >= lo) & (ne < hi)
        out[name] = relative_rms(gpu[sel], ref[sel]) if sel.any() else float("nan")
    if kind == "diffuse":
        lum = ref.mean(axis=1)
        dark = lum <= np.quantile(lum, 0.25)
        out["dark"] = relative_rms(gpu[dark], ref[dark])
    return out


class Reference:
    """Brute-force values of one environment at one set of shading points, computed once per lobe."""

    def __init__(self, radiance: np.ndarray, points: Points):
        self.radiance, self.points = radiance, points
        self._irradiance = None
        self._specular: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self._ggx: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self._lobe: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}

    def diffuse(self, rho) -> np.ndarray:
        if self._irradiance is None:
            self._irradiance = ibl_reference.irradiance(self.radiance, self.points.normals)
        return np.asarray(rho, np.float64) / np.pi * self._irradiance

    def specular(self, s: float, f0) -> np.ndarray:
        if s not in self._specular:
            self._specular[s] = ibl_reference.blinn_phong(self.radiance, self.points.normals, self.points.eyes, s)
        a, b = self._specular[s]
        return np.asarray(f0, np.float64) * a + b

    def ggx(self, roughness: float, f0) -> np.ndarray:
        if roughness not in self._ggx:
            self._ggx[roughness] = ibl_reference.ggx(self.radiance, self.points.normals, self.points.eyes, roughness)
        a, b = self._ggx[roughness]
        return np.asarray(f0, np.float64) * a + b


    def lobe(self, cfg, params: dict, f0) -> np.ndarray:
        """F0 A + B of the configuration's declared specular lobe at its parameters (brute_force.lobe)."""
        cfg = cfg.canonical()
        variant = cfg.variant("specular")
        key = (cfg.specular,) + tuple(float(np.asarray(params[p])) for p in variant.params)
        if key not in self._lobe:
            self._lobe[key] = ibl_reference.lobe(cfg, params, self.radiance, self.points.normals, self.points.eyes)
        a, b = self._lobe[key]
        return np.asarray(f0, np.float64) * a + b


def measure(renderer: Renderer, reference: Reference, tier: Tier, params: dict, size) -> dict[str, float]:
    """Errors of one tier at one parameter set (values for base_color, f0, shininess as needed)."""
    params = dict(params, **dict(tier.params))
    if tier.kind == "diffuse":
        params["specular_scale"] = 0.0
        config = tier.config
    else:
        config = tier.config + (",debug_view=specular" if ":" in tier.config else ":debug_view=specular")
    scene = sphere_scene(config, params)
    img = render(renderer, scene, size)
    gpu = img[reference.points.mask]
    if tier.kind == "diffuse":
        ref = reference.diffuse(scene.params["base_color"])
    elif tier.kind == "lobe":
        ref = scene.params["specular_scale"] * reference.lobe(scene.shader_config(), scene.params.values,
                                                              scene.params["f0"])
    elif tier.kind == "ggx":
        ref = scene.params["specular_scale"] * reference.ggx(float(scene.params["roughness"]), scene.params["f0"])
    else:
        ref = scene.params["specular_scale"] * reference.specular(float(scene.params["shininess"]),
                                                                  scene.params["f0"])
    return band_errors(gpu, ref, reference.points, tier.kind)
