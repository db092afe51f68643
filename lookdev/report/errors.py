"""Error of each approximation against its reference (catalogue.py):

* over a dense grid of directions (`lookdev.shading.directions.direction_grid`, N = +z, grazing pairs included):
  the numpy float64 twins (`lookdev.shading.model.direct`) of the approximation and of the reference, for every
  parameter set of the row; the GPU program (`lookdev.render.gpu_eval.eval_direct`) is evaluated on the same grid and its
  largest departure from its twin is reported beside the error, so the figure is the error of the shader too;
* over rendered images of the shader ball under real environments (hdri/*.exr): direct-light approximations as
  the Monte Carlo integral of the environment with each BRDF (montecarlo.py; one seed set for a family, so the
  difference is measured with common random numbers), image-based-lighting approximations as the renderer's own
  output against the Monte Carlo ground truth of the reference BRDF.

Metrics (over all samples and RGB channels; on the grid, for each parameter set, then the mean of rms_rel and the
largest max_rel over the sets, so a bright parameter set does not drown a dim one):
  rms_rel = sqrt(sum (a - r)^2) / sqrt(sum r^2)
  max_rel = max |a - r| / max |r|                    (the largest error as a fraction of the reference's peak)
For Monte Carlo references, noise_rel is the standard error of the compared quantity relative to RMS(r) (batch
means), and rms_rel_corrected = sqrt(max(rms_rel^2 - noise_rel^2, 0)) removes the noise's expected share; a row
with rms_rel <= WITHIN_NOISE x noise_rel cannot be told from the reference at this noise (`within_noise`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..registry.config import parse_config
from ..shading.directions import direction_grid
from ..registry.parameters import BY_NAME as PARAMS
from .catalogue import Approx


WITHIN_NOISE = 2.0
GRAZING = 0.3            # N.E below this: the grazing pixels of the reference's noise breakdown


def metrics(a: np.ndarray, r: np.ndarray) -> dict:
    a = np.asarray(a, np.float64)
    r = np.asarray(r, np.float64)
    rms_r = float(np.sqrt(np.mean(r * r)))
    d = np.abs(a - r)
    rms_rel = float(np.sqrt(np.mean(d * d)) / max(rms_r, 1e-300))
    max_rel = float(np.max(d) / max(float(np.max(np.abs(r))), 1e-300))
    return {"rms_rel": rms_rel, "max_rel": max_rel}


def max_beyond_noise(a: np.ndarray, r: np.ndarray, stderr: np.ndarray, k: float = 3.0) -> float:
    """The largest error the reference's noise cannot explain: max(|a - r| - k stderr, 0) / max |r|, per pixel and
    channel (a lower bound of the true largest error wherever the reference is within k standard errors)."""
    excess = np.maximum(np.abs(np.asarray(a, np.float64) - r) - k * np.nan_to_num(stderr, posinf=0.0), 0.0)
    return float(np.max(excess) / max(float(np.max(np.abs(r))), 1e-300))


def full_params(overrides) -> dict:
    """Every declared parameter: defaults with the row's overrides (tuples of (name, value))."""
    p = {name: decl.default for name, decl in PARAMS.items()}
    p.update(dict(overrides))
    return p


def _direct_cfg(text: str):
    return replace(parse_config(text), has_env=False, light_count=1)


def grid_errors(rows: list[Approx], n_theta: int, n_phi: int, gpu: bool = True, progress=None) -> dict:
    """Direction-grid errors of the direct-light rows (module docstring)."""
    from ..shading.model import direct

    dirs = direction_grid(n_theta, n_phi, include_grazing=True)
    L, E = dirs[:, 0], dirs[:, 1]
    N = np.broadcast_to([0.0, 0.0, 1.0], L.shape)
    out = []
    for row in rows:
        if row.kind != "direct":
            continue
        per_param, gpu_dev = [], 0.0
        for params in row.grid_params:
            p = full_params(params)
            pa = {k: np.asarray(v, np.float64) for k, v in p.items()}
            a = direct(_direct_cfg(row.config), pa, N, L, E)
            r = direct(_direct_cfg(row.reference or row.config), pa, N, L, E)
            per_param.append({"params": dict(params), **metrics(a, r)})
            if gpu:
                from ..render.gpu_eval import eval_direct

                g = eval_direct(parse_config(row.config), p, dirs)
                gpu_dev = max(gpu_dev, float(np.max(np.abs(g - a)) / max(np.max(np.abs(a)), 1e-30)))
        entry = {"key": row.key, "family": row.family, "label": row.label, "equation": row.equation,
                 "config": row.config, "reference": row.reference or row.config, "per_param": per_param,
                 "rms_rel": float(np.mean([m["rms_rel"] for m in per_param])),
                 "max_rel": float(np.max([m["max_rel"] for m in per_param]))}
        if gpu:
            entry["gpu_vs_numpy_max_rel"] = gpu_dev
        out.append(entry)
        if progress is not None:
            progress()
    return {"settings": {"n_theta": n_theta, "n_phi": n_phi, "pairs": len(dirs), "normal": [0, 0, 1],
                         "grid": "direction_grid(n_theta, n_phi, include_grazing=True): polar angles k/n_theta "
                                 "(pi/2) plus cos = 1e-6 and 0, relative azimuths 2 pi k/n_phi",
                         "evaluation": "numpy float64 twins; gpu_vs_numpy_max_rel = max |GPU - numpy| / max|numpy| "
                                       "of the approximation's own program on the same grid"},
            "rows": out}


def _mc_family_members(rows: list[Approx]):
    """Monte Carlo integrals needed: {reference config: [rows]} for the direct rows (CRN families) and the
    references of the IBL rows."""
    families: dict[tuple, list] = {}
    for row in rows:
        ref = row.reference or row.config
        families.setdefault((ref, row.image_params), []).append(row)
    return families


def image_errors(rows: list[Approx], envs: list[str], size: tuple[int, int], renderers, mc_settings: dict,
                 progress=None) -> dict:
    """Shader-ball image errors under each environment (module docstring). mc_settings: per_batch, min_batches,
    max_batches, target_noise, bright_texels (optional: the most bright texels summed, montecarlo.SUN_TEXELS)."""
    from ..reference.montecarlo import MonteCarlo, difference_noise, surface_points, techniques_for
    from .scenes import IMAGE_SAMPLES, make_scene, render_image

    samples = IMAGE_SAMPLES          # the count every image below is rendered with, and the one the report states

    ctx = renderers.ctx
    results = {row.key: {"key": row.key, "family": row.family, "label": row.label, "equation": row.equation,
                         "config": row.config, "reference": row.reference or row.config, "kind": row.kind,
                         "params": dict(row.image_params + row.render_params), "per_env": {}} for row in rows}
    references = []
    families = _mc_family_members(rows)
    for env in envs:
        renderer = renderers.get(env)
        mask, normals, eyes = surface_points(renderer, make_scene("bp-lambert", env), size)
        mc = MonteCarlo(ctx, renderers.environment(env), bright=mc_settings.get("bright_texels"))
        try:
            for (ref_text, image_params), members in families.items():
                p = full_params(image_params)
                ref_cfg = _direct_cfg(ref_text)
                tech = techniques_for(ref_cfg, p)
                ref, converged = mc.integrate_converged(
                    ref_cfg, p, normals, eyes, mc_settings["target_noise"], mc_settings["per_batch"],
                    mc_settings["min_batches"], mc_settings["max_batches"], tech)
                batches = len(ref.batches)
                var = np.sum(ref.stderr ** 2, axis=1)
                top = np.sort(var)[::-1][:max(len(var) // 100, 1)]
                n_dot_e = np.sum(normals * eyes, axis=1)
                references.append({"env": env, "config": ref_text, "params": dict(image_params),
                                   "variance_top1pct_share": float(top.sum() / max(var.sum(), 1e-300)),
                                   "variance_grazing_share": float(var[n_dot_e < GRAZING].sum()
                                                                   / max(var.sum(), 1e-300)),
                                   "points": len(normals), "samples": ref.samples,
                                   "projected_samples": ref.projected_samples,
                                   "noise_rms_rel": ref.noise_rms_rel, "converged": converged,
                                   "target_noise": mc_settings["target_noise"], "seconds": ref.seconds,
                                   "techniques": ref.techniques})
                if progress is not None:
                    progress()
                for row in members:
                    if row.kind == "direct":
                        if not row.reference:
                            res = {"rms_rel": 0.0, "max_rel": 0.0, "noise_rel": 0.0}
                        else:
                            a, _ = mc.integrate_converged(_direct_cfg(row.config), p, normals, eyes, 0.0,
                                                          mc_settings["per_batch"], mc_settings["min_batches"],
                                                          batches, tech, plan=ref)
                            res = {**metrics(a.mean, ref.mean), "noise_rel": difference_noise(a, ref)}
                    else:
                        scene = make_scene(row.config, env, 0, dict(image_params + row.render_params))
                        img = render_image(renderer, scene, size, samples=samples)[mask]
                        res = {**metrics(img, ref.mean), "noise_rel": ref.noise_rms_rel,
                               "max_rel_corrected": max_beyond_noise(img, ref.mean, ref.stderr)}
                    res["rms_rel_corrected"] = float(np.sqrt(max(res["rms_rel"] ** 2 - res["noise_rel"] ** 2, 0.0)))
                    res["within_noise"] = bool(row.reference) and res["rms_rel"] <= WITHIN_NOISE * res["noise_rel"]
                    res["mc_samples"] = ref.samples
                    results[row.key]["per_env"][env] = res
                    if progress is not None:
                        progress()
        finally:
            mc.release()
    out = [summarise_row(results[row.key]) for row in rows]
    return {"settings": {"size": list(size), "samples_per_pixel": samples, "environments": list(envs),
                         "mesh": renderers.mesh_name,
                         "points": "shader-ball pixels (surface_points: DEBUG_NORMAL read-back, E = -camera ray)",
                         "montecarlo": dict(mc_settings),
                         "direct rows": "Monte Carlo of the environment with the approximate BRDF against the same "
                                        "with the reference BRDF, common random numbers",
                         "ibl rows": "the renderer's image (SH / AmbientBRDF / prefiltered / Eq 6-9) against the Monte "
                                     "Carlo of the reference BRDF"},
            "references": references, "rows": out}


def summarise_row(entry: dict) -> dict:
    """A row's figures over its environments (`per_env`): the mean rms_rel (raw and noise-corrected), the
    largest max_rel and the largest max beyond the reference's noise, added to the entry."""
    vals = [v["rms_rel"] for v in entry["per_env"].values()]
    entry["rms_rel_mean"] = float(np.mean(vals)) if vals else float("nan")
    entry["rms_rel_corrected_mean"] = float(np.mean([v["rms_rel_corrected"] for v in entry["per_env"].values()])) \
        if vals else float("nan")
    entry["max_rel_max"] = float(np.max([v["max_rel"] for v in entry["per_env"].values()])) if vals else float("nan")
    beyond = [v["max_rel_corrected"] for v in entry["per_env"].values() if "max_rel_corrected" in v]
    if beyond:
        entry["max_rel_corrected_max"] = float(np.max(beyond))
    return entry


def mc_integrals_count(rows: list[Approx], envs: list[str]) -> int:
    """Progress steps of `image_errors`."""
    return len(envs) * (len(_mc_family_members(rows)) + len(rows))
