"""`lookdev render --reference`: the scene's ground truth, rendered by the report's GPU Monte Carlo integrator
(lookdev/reference/montecarlo.py) instead of the real-time IBL approximations.

The mesh, camera and environment are the scene's; the shading points are the renderer's own (its G-buffer
normals and positions, `surface_points`), and at each one the integrator sums L_env(w) f_r(w, E) (N.w) over the
sphere with the configuration's full direct-light BRDF (`material_direct`), so no SH, prefiltering, AmbientBRDF
or Eq 6-9 term enters. The environment rotation is applied by turning N and E into the environment's frame
(the BRDF is invariant under a common rotation), `env_intensity` scales the integral. Background pixels are the
real-time frame's (the environment lookup itself, not an approximation).

The pixels are integrated in tiles with running statistics per pixel (lookdev/reference/mc_tiles.py): memory grows
with the tile, not the image, and the image does not depend on the tiling.

Accumulation is progressive, in batches of `PER_BATCH` samples per pixel: `--spp N` runs ceil(N / PER_BATCH)
batches (at least two, so the noise can be estimated); `--noise X` adds batches until the estimated relative
noise is at most X or MAX_SPP samples are spent (then it says so and records `converged: false`).

Noise estimator: each batch is an independent unbiased estimate of every pixel; a pixel's standard error is
the standard deviation of its batch estimates over sqrt(batches), and the image's relative noise is
RMS(standard error) / RMS(estimate) over the mesh pixels (`MCResult.noise_rms_rel`).

What the integrator cannot do is refused with a clear error: no environment, directional lights, texture maps,
per-part mesh materials, debug views other than the diffuse / specular split.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import LookdevError

PER_BATCH = 64
MIN_SPP = 2 * PER_BATCH            # two batches: the least that estimates the noise
MAX_SPP = 1 << 16
NOISE_RANGE = (1e-4, 0.5)
DEFAULT_NOISE = 0.005


@dataclass(frozen=True)
class ReferenceTarget:
    """Stop rule of the accumulation: a sample count per pixel, or a relative noise level."""

    spp: int | None = None
    noise: float | None = None

    @classmethod
    def from_args(cls, spp: int | None, noise: float | None) -> "ReferenceTarget":
        if spp is not None and noise is not None:
            raise LookdevError("--spp and --noise are two stop rules for --reference: give one of them")
        if spp is not None:
            if not MIN_SPP <= spp <= MAX_SPP:
                raise LookdevError(f"--spp {spp} is out of range: {MIN_SPP} to {MAX_SPP} samples per pixel "
                                   f"(batches of {PER_BATCH}, at least two to estimate the noise)")
            return cls(spp=spp)
        if noise is None:
            noise = DEFAULT_NOISE
        if not (math.isfinite(noise) and NOISE_RANGE[0] <= noise <= NOISE_RANGE[1]):
            raise LookdevError(f"--noise {noise} is out of range: {NOISE_RANGE[0]:g} to {NOISE_RANGE[1]:g} "
                               "(relative RMS noise of the image)")
        return cls(noise=noise)

    def batches(self) -> int:
        return -(-self.spp // PER_BATCH)


def check_reference_scene(scene) -> None:
    """Refuse, before any GPU work, what the Monte Carlo integrator cannot render."""
    if scene.environment_path() is None:
        raise LookdevError("--reference integrates an environment: this scene has none (--env none); "
                           "directional lights alone are exact in the real-time render")
    if any(light.weight > 0.0 for light in scene.lights):
        raise LookdevError("--reference integrates the environment only: remove the directional lights "
                           "(--light, [[lights]]) or render without --reference")
    if scene.maps:
        raise LookdevError("--reference shades one uniform material: texture maps (--map, [maps]) are not "
                           "supported")
    cfg = scene.shader_config()
    if cfg.debug_view not in ("none", "diffuse", "specular"):
        raise LookdevError(f"--reference renders shading, not the debug view '{cfg.debug_view}'")


def check_reference_mesh(scene, mesh) -> None:
    """Refuse a mesh whose parts carry their own materials (the integrator shades one uniform material)."""
    if scene.mesh_materials and any(part.material is not None for part in getattr(mesh, "parts", ())):
        raise LookdevError("--reference shades one uniform material: this mesh carries its own part materials "
                           "(add --no-mesh-materials)")


def integration_environment(env):
    """The environment the Monte Carlo integrator is given: `env`, or, narrower than the irradiance table's
    source (lookdev/environment/irradiance.py SOURCE_W), `env` with its texels split k x k (`split_texels`). The integrator
    reads the environment texel by texel (nearest), so its radiance is the same; its control variate's exact
    irradiance, a sum at texel centres, then follows the cosine across each texel (a constant 8x4 environment's
    reference came out 3.6% dark, 1.8% at 10x5)."""
    from ..environment.irradiance import split_texels

    radiance = split_texels(env.radiance)
    return env if radiance is env.radiance else replace(env, radiance=radiance)


def env_frame(vectors: np.ndarray, rotation_deg: float) -> np.ndarray:
    """World directions -> the environment's own frame: undo the rotation about +Y (shaders/environment/env_specular.glsl
    env_unrotate, docs/conventions.md)."""
    a = math.radians(rotation_deg)
    c, s = math.cos(a), math.sin(a)
    x, y, z = vectors[:, 0], vectors[:, 1], vectors[:, 2]
    return np.stack([c * x - s * z, y, s * x + c * z], axis=1)


def render_reference(scene, out: Path, target: ReferenceTarget, log=None, tile: int | None = None):
    """Render `scene` by Monte Carlo and write it to `out` (PNG tone-mapped, EXR linear, atomically), its pixels
    in tiles of `tile` points (default lookdev/reference/mc_tiles.py TILE_POINTS; the image is the same for any)."""
    from ..render.context import headless_context, renderer_string
    from ..render.headless import RenderResult, check_output_path, load_scene_assets, metadata, write_render
    from ..render.offscreen import Offscreen
    from ..render.renderer import Renderer
    from .mc_tiles import TiledIntegration
    from .montecarlo import MonteCarlo, surface_points, techniques_for
    from ..shading.tonemap import display

    from .mc_tiles import TILE_POINTS

    log = log or (lambda msg: print(msg, file=sys.stderr))
    tile = TILE_POINTS if tile is None else tile
    out = Path(out)
    check_output_path(out)
    check_reference_scene(scene)
    from ..io.memory_budget import check_render

    check_render(scene.width, scene.height, reference=True)
    ctx = headless_context()
    renderer = Renderer(ctx)
    load_ms = load_scene_assets(renderer, scene, log)
    check_reference_mesh(scene, renderer.mesh.mesh)
    cfg = scene.shader_config()
    size = (scene.width, scene.height)
    target_fbo = Offscreen(ctx, size)
    try:
        rgb = target_fbo.frame(renderer, scene, cfg).copy()
        hdr = renderer.read_hdr(size).astype(np.float64)
        mask, normals, eyes = surface_points(renderer, scene, size)
        if not mask.any():
            raise LookdevError("the mesh covers no pixel of the image: nothing for --reference to integrate")
        params = {k: v for k, v in scene.params.values.items()}
        rotation = float(params.get("env_rotation", 0.0))
        normals, eyes = env_frame(normals, rotation), env_frame(eyes, rotation)
        mc_cfg = replace(cfg, has_env=False, light_count=1)
        mc = MonteCarlo(ctx, integration_environment(renderer.env.env))
        try:
            tech = techniques_for(mc_cfg, params)
            tiles = TiledIntegration(mc, mc_cfg, params, normals, eyes, tech, PER_BATCH, tile=tile)
            if target.spp is not None:
                result, converged = tiles.fixed(target.batches()), True
            else:
                result, converged = tiles.converged(target.noise, 4, MAX_SPP // PER_BATCH)
                if not converged:
                    log(f"note: --reference stopped at {result.samples} samples per pixel with relative noise "
                        f"{result.noise_rms_rel:.4f}, above the target {target.noise:g}")
        finally:
            mc.release()
        radiance = result.mean * float(params.get("env_intensity", 1.0))
        hdr[mask] = radiance
        exposure = float(scene.params["exposure"])
        exposed = (hdr * 2.0 ** exposure).astype(np.float32)
        rgb[mask] = np.round(display(radiance, exposure, scene.tonemap) * 255.0).astype(np.uint8)
        name = renderer_string(ctx)
        meta = metadata(scene, name, renderer.frame_config(cfg, scene).label())
        meta.update({
            "lookdev:reference": "monte carlo",
            "lookdev:reference_spp": str(result.samples),
            "lookdev:reference_noise": f"{result.noise_rms_rel:.6g}",
            "lookdev:reference_converged": "true" if converged else "false",
            "lookdev:reference_target": json.dumps({"spp": target.spp, "noise": target.noise}),
            "lookdev:reference_estimator": "RMS over mesh pixels of the batch-means standard error / RMS of the "
                                           f"estimate; batches of {PER_BATCH} samples"
                                           + (f", after two pilot passes of {PER_BATCH} (the albedo control "
                                              "variate's beta, the mixture per pixel)"
                                              if "albedo control variate" in result.techniques else ""),
            "lookdev:reference_techniques": result.techniques,
        })
        write_render(out, exposed, rgb, meta)
    finally:
        target_fbo.release()
    return RenderResult(out, size, name, scene.config.text, {"reference_s": result.seconds * 1e3}, load_ms), result, \
        converged


def add_reference_arguments(p) -> None:
    """`lookdev render` options of the Monte Carlo reference."""
    p.add_argument("--reference", action="store_true",
                   help="render the ground truth by GPU Monte Carlo of the environment (lookdev/reference/render.py)")
    p.add_argument("--spp", type=int, metavar="N",
                   help=f"--reference: stop at N samples per pixel ({MIN_SPP}-{MAX_SPP}, batches of {PER_BATCH})")
    p.add_argument("--noise", type=float, metavar="X",
                   help=f"--reference: stop when the relative RMS noise is at most X (default {DEFAULT_NOISE:g}; "
                        f"{NOISE_RANGE[0]:g}-{NOISE_RANGE[1]:g})")


def cmd_reference(args, scene, out: Path) -> int:
    """`lookdev render --reference`: the checks, the render, one line on stdout."""
    if not args.reference:
        raise LookdevError("--spp and --noise set how long --reference accumulates: add --reference")
    if args.timings:
        raise LookdevError("--timings measures the real-time passes: it does not apply to --reference")
    target = ReferenceTarget.from_args(args.spp, args.noise)
    result, mc, converged = render_reference(scene, out, target)
    state = "" if converged else " (noise target not reached)"
    print(f"wrote {result.path} ({result.size[0]}x{result.size[1]}, {result.config}, Monte Carlo reference: "
          f"{mc.samples} samples per pixel, relative noise {mc.noise_rms_rel:.4f}{state}, {mc.seconds:.1f} s) "
          f"on {result.renderer}")
    return 0
