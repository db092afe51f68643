"""Leaving out what a scene does not need, measured.

GPU side: for scenes that do not use a feature, the program the scene gets (`ShaderConfig.specialise` compiles
the feature out) against an "uber" program built from the same shader files with the feature present and switched
off by values only. Both render the scene at the timing size; the report shows the largest difference of the two
HDR images (the "same output" check) and the surface-pass time of each (finish-fenced wall clock, interleaved
rounds, medians), so the time saved by leaving the feature out.

    scene                  program the scene gets             uber program, feature off by values
    no environment         has_env = 0                        has_env = 1, env_intensity = 0 (environment bound)
    no direct light        light_count = 0                    light_count = 1, light_intensity = 0
    a single light         light_count = 1                    light_count = 8, seven lights of weight 0
    no absorption          layered, absorption none           absorption exact (Eq 2), coat_absorption = 0
    sigma = 0              Lambert                            full Oren-Nayar with sigma = 0
    no coat                single layer, F0 = 0.04            layered, coat_ior = 1 (no refraction, T = 1),
                                                              base_ior = 1.5 (F0 = 0.04), no absorption,
                                                              coat_shininess = 0 (the dimmest coat lobe)

Every row but "no coat" switches the feature off exactly (adding 0 or multiplying by 1 in fp32); no value makes
the coat vanish exactly (its Schlick term (1 - L.h)^5 and the exact dielectric Fresnel of the base remain), so that
row's difference is the coat's residual, stated as such.

CPU side: which derived resources the renderer builds for a scene (`EnvironmentResources.sh_projections`,
`is_prefiltered`, the AmbientBRDF texture), and the time of each, so what a scene that does not need them saves.
"""

from __future__ import annotations

import random
import statistics
import time
from dataclasses import dataclass, replace

import numpy as np

from ..registry.config import parse_config
from ..render.renderer import Renderer
from .scenes import Renderers, make_scene


class UberRenderer(Renderer):
    """A Renderer whose frame configuration is the specialised one passed through `force` (the uber program)."""

    force = None

    def frame_config(self, cfg, scene):
        base = super().frame_config(cfg, scene)
        return self.force(base) if self.force is not None else base


@dataclass(frozen=True)
class LeaveOut:
    key: str
    scene_text: str
    uber_text: str
    config: str
    spec_env: bool
    spec_lights: int
    spec_params: tuple
    uber_env: bool
    uber_lights: int
    uber_params: tuple
    force: tuple = ()          # ((choice, value), ...) applied to the specialised configuration for the uber program
    exact: bool = True
    minimal: str = ""          # configuration of the same scene built without the feature ("" = `config`)


CASES = (
    LeaveOut("no_environment", "no environment", "has_env = 1, env_intensity = 0", "bp-lambert",
             False, 1, (), True, 1, (("env_intensity", 0.0),)),
    LeaveOut("no_direct_light", "no direct light", "light_count = 1, light_intensity = 0", "bp-lambert",
             True, 0, (), True, 1, (("light_intensity", 0.0),)),
    LeaveOut("single_light", "a single light", "light_count = 8, 7 lights of weight 0", "bp-lambert",
             True, 1, (), True, 8, ()),
    LeaveOut("no_absorption", "no absorption (layered)", "absorption exact, coat_absorption = 0",
             "layered-bp-lambert", True, 1, (("coat_absorption", 0.0),), True, 1, (("coat_absorption", 0.0),),
             (("absorption", "exact"),)),
    LeaveOut("sigma_zero", "sigma = 0 (full Oren-Nayar)", "full Oren-Nayar, sigma = 0", "bp-on-full",
             True, 1, (("sigma", 0.0),), True, 1, (("sigma", 0.0),), (("diffuse", "on_full"),),
             minimal="bp-lambert"),
    LeaveOut("no_coat", "no coat", "layered, coat_ior = 1, base_ior = 1.5, no absorption, coat_shininess = 0",
             "bp-lambert", True, 1, (), True, 1,
             (("coat_ior", 1.0), ("base_ior", 1.5), ("coat_absorption", 0.0), ("coat_shininess", 0.0)),
             (("layered", True), ("absorption", "exact")), exact=False),
)


def gpu_rows(size, rounds: int, env: str, ctx=None, progress=None, cases=CASES) -> list[dict]:
    renderers = Renderers(ctx, renderer_class=UberRenderer)
    jobs = []
    for case in cases:
        spec_scene = make_scene(case.config, env if case.spec_env else None, case.spec_lights, dict(case.spec_params))
        uber_scene = make_scene(case.config, env if case.uber_env else None, case.uber_lights, dict(case.uber_params))
        spec_r = renderers.get(env if case.spec_env else None)
        uber_r = renderers.get(env if case.uber_env else None)
        jobs.append((case, spec_scene, spec_r, uber_scene, uber_r))

    def draw(renderer, scene, force, measure=True):
        renderer.force = force
        try:
            renderer.render_hdr(scene, size, measure=measure)
            return renderer.last_times.ms["surface"], renderer.frame_config(scene.shader_config(), scene)
        finally:
            renderer.force = None

    rows = []
    times = {}
    forces = {}
    for case, spec_scene, spec_r, uber_scene, uber_r in jobs:
        force = (lambda c, ch=dict(case.force): replace(c, **ch)) if case.force else None
        forces[case.key] = force
        _, spec_cfg = draw(spec_r, spec_scene, None)
        spec_img = spec_r.read_hdr(size).astype(np.float64)
        _, uber_cfg = draw(uber_r, uber_scene, force)
        uber_img = uber_r.read_hdr(size).astype(np.float64)
        diff = float(np.max(np.abs(spec_img - uber_img)))
        minimal_cfg = spec_r.frame_config(parse_config(case.minimal or case.config), spec_scene)
        peak = float(np.max(np.abs(spec_img)))
        rows.append({"key": case.key, "scene": case.scene_text, "config": case.config,
                     "program": spec_cfg.label() + _scene_part(spec_cfg), "uber": case.uber_text,
                     "uber_program": uber_cfg.label() + _scene_part(uber_cfg),
                     "max_abs_diff": diff, "max_rel_diff": diff / max(peak, 1e-30), "exact": case.exact,
                     "same_output": diff == 0.0,
                     "same_program_as_minimal": minimal_cfg.key() == spec_cfg.key(),
                     "minimal_program": minimal_cfg.label() + _scene_part(minimal_cfg)})
        times[case.key] = ([], [])
    rng = random.Random(1)
    order = [(j, side) for j in range(len(jobs)) for side in (0, 1)]
    for _ in range(rounds):
        rng.shuffle(order)
        for j, side in order:
            case, spec_scene, spec_r, uber_scene, uber_r = jobs[j]
            if side == 0:
                t, _ = draw(spec_r, spec_scene, None)
            else:
                t, _ = draw(uber_r, uber_scene, forces[case.key])
            times[case.key][side].append(t)
        if progress is not None:
            progress()
    for row in rows:
        spec_t, uber_t = (np.asarray(v) for v in times[row["key"]])
        row["spec_ms"] = float(np.median(spec_t))
        row["uber_ms"] = float(np.median(uber_t))
        row["saved"] = float(np.median(1.0 - spec_t / uber_t))      # per round, paired
        row["frames"] = len(spec_t)
    return rows


def _scene_part(cfg) -> str:
    return f" [has_env={int(cfg.has_env)}, lights={cfg.light_count}, specular={int(cfg.has_specular)}]"


def cpu_checks(env: str, ctx=None, frames: int = 3, size=(64, 36)) -> dict:
    """Resources the renderer builds for scenes with and without the features that need them, and their cost."""
    from ..environment import sh
    from ..environment.image import load_environment
    from ..render.env_maps import PrefilteredEnvironment
    from ..scene.scene import HDRI_DIR
    from ..render.shaderlib import shared_cache
    from ..render.context import headless_context

    ctx = ctx or headless_context()

    def resources(config, env_name, params=(), background=False, lights=1):
        renderers = Renderers(ctx)
        scene = make_scene(config, env_name, lights, dict(params))
        scene.background = background
        r = renderers.get(env_name)
        for _ in range(frames):
            r.render_hdr(scene, size)
        res = r.env
        out = {"environment_loaded": res is not None,
               "sh_projections": res.sh_projections if res is not None else 0,
               "prefiltered": bool(res is not None and res.is_prefiltered),
               "ambient_brdf_texture": "t_ambient_brdf" in r._tables}
        if res is not None:
            res.release()
        return out

    checks = [
        ("no environment", "bp-lambert", None, (), False,
         {"environment_loaded": False, "sh_projections": 0, "prefiltered": False, "ambient_brdf_texture": False}),
        ("environment, no specular (specular_scale = 0), no background", "bp-lambert", env,
         (("specular_scale", 0.0),), False,
         {"environment_loaded": True, "sh_projections": 1, "prefiltered": False, "ambient_brdf_texture": False}),
        ("environment, specular, no background", "bp-lambert", env, (), False,
         {"environment_loaded": True, "sh_projections": 1, "prefiltered": True, "ambient_brdf_texture": True}),
        ("environment, no specular, background shown", "bp-lambert", env, (("specular_scale", 0.0),), True,
         {"environment_loaded": True, "sh_projections": 1, "prefiltered": True, "ambient_brdf_texture": False}),
    ]
    rows = []
    for label, config, env_name, params, background, expect in checks:
        got = resources(config, env_name, params, background)
        rows.append({"scene": label, "frames": frames, "expected": expect, "measured": got, "ok": got == expect})
    # what each resource costs (so what the scenes above that skip it save)
    t0 = time.perf_counter()
    e = load_environment(HDRI_DIR / f"{env}.exr")
    load_ms = (time.perf_counter() - t0) * 1e3
    sh_ms = _median_ms(lambda: sh.project(e.radiance, 3), 3)
    programs = shared_cache(ctx)

    def prefilter():
        pre = PrefilteredEnvironment(ctx, programs, e.radiance)
        ctx.finish()
        pre.release()

    prefilter()
    pre_ms = _median_ms(prefilter, 3)
    return {"checks": rows,
            "costs_ms": {"environment_load": load_ms, "sh_projection_3_bands": sh_ms, "prefiltered_chain": pre_ms},
            "environment": env, "settings": {"frames_per_scene": frames, "size": list(size)}}


def _median_ms(fn, repeat: int) -> float:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(out)
