"""The scenes the report measures and the renderers that draw them: the bundled shader ball, one directional
light or none, an environment or none, no background (so only the surface pass differs between configurations),
drawn by the project's `Renderer`; one renderer per environment, sharing one program cache and one mesh."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..render.context import headless_context
from ..render.renderer import Renderer
from ..scene.scene import Light, Scene
from ..render.shaderlib import shared_cache

LIGHT = Light((0.55, 0.75, 0.35))          # one directional light, above and to the right of the camera
# samples per pixel of the report's shader-ball images: the Monte Carlo reference integrates the surface point at
# each pixel's centre (lookdev/reference/mc_points.py surface_points), so the image compared with it is the
# unjittered one (`--samples 1`: sample 0 is the pixel centre, lookdev/scene/supersample.py)
IMAGE_SAMPLES = 1
ENVIRONMENTS = ("studio", "courtyard", "sunset", "city")   # city: the sunny one


def make_scene(config: str, env: str | None, lights: int = 0, params: dict | None = None,
               mesh: str = "shaderball") -> Scene:
    """A report scene: `config` (NAME[:choice=value,...]), the environment by bundled name (None: none),
    `lights` copies of LIGHT (the first of weight 1, the others of weight 0), parameter overrides."""
    scene = Scene(mesh=mesh, environment=env, config=config)
    scene.background = False
    scene.lights = [Light(LIGHT.direction, 1.0 if i == 0 else 0.0) for i in range(lights)]
    if params:
        scene.params.update(params)
    return scene


@dataclass
class Renderers:
    """One `Renderer` per environment name (None: no environment), created on first use."""

    ctx: object = None
    mesh_name: str = "shaderball"
    renderer_class: type = Renderer
    _by_env: dict = field(default_factory=dict)
    _mesh: object = None
    _envs: dict = field(default_factory=dict)

    def __post_init__(self):
        self.ctx = self.ctx or headless_context()

    def environment(self, name: str):
        from ..environment.image import load_environment
        from ..scene.scene import HDRI_DIR

        if name not in self._envs:
            self._envs[name] = load_environment(HDRI_DIR / f"{name}.exr")
        return self._envs[name]

    def get(self, env: str | None) -> Renderer:
        r = self._by_env.get(env)
        if r is None:
            from ..mesh.load import load_mesh

            if self._mesh is None:
                self._mesh = load_mesh(Scene(mesh=self.mesh_name).mesh_path())
            r = self.renderer_class(self.ctx, programs=shared_cache(self.ctx))   # with eval and Monte Carlo
            r.set_mesh(self._mesh)
            r.set_environment(self.environment(env) if env else None)
            self._by_env[env] = r
        return r


def render_image(renderer: Renderer, scene: Scene, size: tuple[int, int], config=None,
                 samples: int = IMAGE_SAMPLES) -> np.ndarray:
    """The linear HDR surface image (h, w, 3) float64, top row first, of `samples` jittered samples per pixel
    (lookdev/scene/supersample.py; one: the pixel centres)."""
    renderer.render_samples(scene, size, config, samples)
    return renderer.read_hdr(size).astype(np.float64)


def mesh_mask(renderer: Renderer, size: tuple[int, int], img: np.ndarray) -> np.ndarray:
    """Pixels the mesh covers in the last frame, (h, w) bool, top row first: the deferred renderer's G-buffer
    coverage where it has one, else every pixel that is not the no-environment clear colour (at the HDR target's
    precision)."""
    from ..render.renderer import NO_ENV_BACKGROUND

    w, h = size
    if hasattr(renderer, "gbuffer"):
        _, _, fbo = renderer.gbuffer(size)
        data = np.frombuffer(fbo.read(components=4, attachment=0, dtype="f4"), np.float32).reshape(h, w, 4)
        return data[::-1, :, 3] > 0.5
    return ~np.all(np.isclose(img, np.asarray(NO_ENV_BACKGROUND)[None, None, :], rtol=1e-3, atol=0.0), axis=-1)
