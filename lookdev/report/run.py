"""`lookdev report`: every approximation's error against its reference beside its GPU cost, the paper's
cost-ratio targets, and the saving of leaving out what a scene does not need, measured in one run; written as
JSON, a Markdown table and a PNG plot of error against time. Every figure comes from this run; the settings are
printed in the output."""

from __future__ import annotations

import os
import platform
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from .. import __version__
from . import catalogue, errors, leaveout, map_cost, output, specular_aa, tiers, timing
from ..reference import montecarlo
from .scenes import ENVIRONMENTS, Renderers


@dataclass
class Settings:
    quick: bool = False
    timing_size: tuple = (1280, 720)
    timing_rounds: int = 25
    timing_warmup: int = 2
    timing_env: str = "studio"
    grid: tuple = (32, 64)
    image_size: tuple = (224, 126)
    envs: tuple = ENVIRONMENTS
    # the Monte Carlo references: batches of 256 samples, from 1024 up to 32768 samples per point, or twice that
    # where the noise projects to reach its target within it (montecarlo.STRETCH)
    mc: dict = field(default_factory=lambda: {"per_batch": 256, "min_batches": 4, "max_batches": 128,
                                              "target_noise": 0.005, "bright_texels": 512})
    leaveout_rounds: int = 10
    rows: tuple | None = None          # catalogue keys; None: all
    # specular_aa's turntable and bias (lookdev/report/specular_aa.py): image size, frames, normal-map size
    aa_size: tuple = (480, 270)
    aa_frames: int = 9
    aa_map: int = 512

    @classmethod
    def for_mode(cls, quick: bool) -> "Settings":
        if not quick:
            return cls()
        return cls(quick=True, timing_size=(320, 180), timing_rounds=3, timing_warmup=1, grid=(8, 16),
                   image_size=(96, 54), envs=("studio",),
                   mc={"per_batch": 32, "min_batches": 4, "max_batches": 8, "target_noise": 0.01, "bright_texels": 64},
                   leaveout_rounds=2, aa_size=(160, 90), aa_frames=3, aa_map=128,
                   rows=("on_full", "lambert", "on_eq25", "on_eq25_shininess", "eon", "layer_exact", "abs_linear",
                         "layer_approx", "norm_exact", "norm_linear", "sh2_lambert", "sh3_lambert", "on_none_sh3",
                         "on_eq28_29_sh3", "libl_linear", "libl_exponential", "dibl_sh_b3_w0", "dibl_irradiance_map",
                         "sibl_split_sum_classic_s64", "sibl_split_sum_s64", "sibl_importance_n8_s64", "ibl_bp_lambert",
                         "whole_irradiance_map_importance_n8"))

    def to_dict(self) -> dict:
        return {"quick": self.quick, "timing_size": list(self.timing_size), "timing_rounds": self.timing_rounds,
                "timing_warmup_frames": self.timing_warmup, "timing_environment": self.timing_env,
                "grid_n_theta_n_phi": list(self.grid), "image_size": list(self.image_size),
                "image_environments": list(self.envs), "montecarlo": dict(self.mc),
                "leaveout_rounds": self.leaveout_rounds, "rows": list(self.rows) if self.rows else "all",
                "specular_aa": {"size": list(self.aa_size), "frames": self.aa_frames, "map": self.aa_map}}


def run_report(settings: Settings, out_dir: Path, show_progress: bool = True, log=print, executor=None) -> dict:
    """`executor` (lookdev/batch/executor.py; None: this process) computes the image errors, the report's
    independent Monte Carlo work (batch.py); everything timed runs in this process."""
    t_start = time.perf_counter()
    load = {"start": timing.load_average()}
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = [a for a in catalogue.ALL if settings.rows is None or a.key in settings.rows]
    renderers = Renderers()

    def bar(total, label):
        return output.Progress(total, label, enabled=show_progress)

    cases, aliases = catalogue.timing_cases({a.key for a in rows})
    p = bar(settings.timing_rounds, f"timing {len(cases)} cases at {settings.timing_size[0]}x{settings.timing_size[1]}")
    timing_res = timing.measure(cases, tuple(settings.timing_size), settings.timing_rounds, settings.timing_env,
                                renderers, warmup=settings.timing_warmup, progress=p)
    p.close()
    load["after_timing"] = timing.load_average()
    direct_rows = [a for a in rows if a.kind == "direct"]
    p = bar(len(direct_rows), "direction-grid errors")
    grid_res = errors.grid_errors(direct_rows, *settings.grid, gpu=True, progress=p)
    p.close()
    if executor is None or executor.in_process:
        p = bar(errors.mc_integrals_count(rows, list(settings.envs)), "image errors (Monte Carlo)")
        image_res = errors.image_errors(rows, list(settings.envs), tuple(settings.image_size), renderers,
                                        settings.mc, progress=p)
        p.close()
    else:
        from .batch import image_errors_in_batches

        image_res = image_errors_in_batches(rows, list(settings.envs), tuple(settings.image_size), settings.mc,
                                            executor, show_progress)
    p = bar(settings.leaveout_rounds, "leave-out")
    leave_rows = leaveout.gpu_rows(tuple(settings.timing_size), settings.leaveout_rounds, settings.timing_env,
                                   renderers.ctx, progress=p)
    p.close()
    cpu = leaveout.cpu_checks(settings.timing_env, renderers.ctx)
    map_size = tuple(min(a, b) for a, b in zip(settings.timing_size, map_cost.MAX_SIZE))
    p = bar(settings.leaveout_rounds, f"texture maps at {map_size[0]}x{map_size[1]}")
    maps = {"gpu": map_cost.gpu_rows(map_size, settings.leaveout_rounds, settings.timing_env, renderers.ctx,
                                     progress=p, quick=settings.quick),
            "conversion": map_cost.conversion_rows(), "size": list(map_size)}
    p.close()
    p = bar(1, f"specular anti-aliasing at {settings.aa_size[0]}x{settings.aa_size[1]}")
    aa = specular_aa.measure(renderers.ctx, tuple(settings.aa_size), settings.aa_frames, map_size=settings.aa_map)
    p()
    p.close()
    result = {
        "lookdev_version": __version__,
        "command": "lookdev report" + (" --quick" if settings.quick else ""),
        "generated": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": {"renderer": timing_res["renderer"], "software_renderer": timing_res["software"],
                    "cpus": os.cpu_count(), "python": platform.python_version(), "platform": platform.platform(),
                    "load_average": {**load, "end": timing.load_average()}},
        "settings": settings.to_dict(),
        "timing": timing_res,
        "aliases": aliases,
        "errors": {"grid": grid_res, "images": image_res},
        "leaveout": {"gpu": leave_rows, "cpu": cpu},
        "maps": maps,
        "specular_aa": aa,
    }
    result["targets"] = targets(result)
    result["seconds"] = time.perf_counter() - t_start
    write_outputs(result, out_dir)
    result["seconds"] = time.perf_counter() - t_start
    output.write_json(out_dir / "report.json", result)
    return result


# -- derived tables ---------------------------------------------------------------------------------------------

def _error_of(result: dict, key: str) -> dict:
    grid = {r["key"]: r for r in result["errors"]["grid"]["rows"]}
    images = {r["key"]: r for r in result["errors"]["images"]["rows"]}
    out = {}
    if key in grid:
        out["grid_rms_rel"] = grid[key]["rms_rel"]
        out["grid_max_rel"] = grid[key]["max_rel"]
    if key in images:
        out["image_rms_rel"] = images[key]["rms_rel_mean"]
        out["image_rms_rel_corrected"] = images[key]["rms_rel_corrected_mean"]
    return out


def targets(result: dict) -> list[dict]:
    aliases = result["aliases"]
    cases = {c["key"]: c for c in result["timing"]["cases"]}
    out = []
    for t in catalogue.TARGETS:
        num, den = aliases.get(t.numerator), aliases.get(t.denominator)
        if num not in cases or den not in cases:
            continue
        r = timing.pair_ratio(result["timing"], num, den)
        scene = cases[num]["scene"]
        geo = aliases[f"geometry_{scene}"]
        a, b, g = (np.asarray(cases[k]["wall_ms"]) for k in (num, den, geo))
        net = (a - g) / np.where(np.abs(b - g) > 1e-9, b - g, np.nan)
        entry = {"key": t.key, "figure": t.figure, "text": t.text, "paper_max": t.paper_max, **r,
                 "net_ratio": float(np.nanmedian(net)), "net_ratio_q1": float(np.nanpercentile(net, 25)),
                 "net_ratio_q3": float(np.nanpercentile(net, 75)),
                 "error_key": t.error_key, "error": _error_of(result, t.error_key)}
        entry["met_pass"] = entry["ratio"] <= t.paper_max
        entry["met_net"] = entry["net_ratio"] <= t.paper_max
        out.append(entry)
    return out


def plot_panels(result: dict) -> list[dict]:
    panels = []
    for family, points in tiers.family_points(result).items():
        if len(points) < 2:
            continue
        direct = any(a.family == family and a.kind == "direct" for a in catalogue.ALL)
        panels.append({"title": family, "points": points,
                       "xlabel": "surface-pass time / bp-lambert (" + ("direct light" if direct else "IBL") + ")",
                       "ylabel": "relative RMS error (" + ("direction grid" if direct else
                                                           "shader-ball images vs Monte Carlo") + ")"})
    return panels


def image_samples_text(result: dict) -> str:
    """The sample count the image errors were rendered with, as the run recorded it (errors.image_errors)."""
    n = result["errors"]["images"]["settings"].get("samples_per_pixel")
    if n is None:
        return "sample count not recorded"
    return f"{n} sample{'s' if n != 1 else ''} per pixel" + (" (the pixel centres)" if n == 1 else " (R2 jitter, box)")


def markdown(result: dict, plot_name: str) -> str:
    s = result["settings"]
    tm = result["timing"]
    pct, num = output.pct, output.num
    lines = [
        "# lookdev report",
        "",
        f"Generated by `{result['command']}` (lookdev {result['lookdev_version']}) on {result['generated']}, in "
        f"{result['seconds']:.0f} s, on `{result['machine']['renderer']}` ({result['machine']['cpus']} CPUs; "
        f"{timing.load_text(result)}). Every number below was measured in that run.",
        "",
        "Settings: " + "; ".join(f"{k} = {v}" for k, v in s.items()) + ".",
        "",
        "## The paper's cost-ratio targets",
        "",
        "Pass ratio: surface-pass time over the denominator's, median over interleaved rounds [quartiles]. Shading "
        "only: the same with the geometry-only pass (DEBUG_NORMAL, same mesh) subtracted from both (closer to the "
        "paper's full-screen passes). Targets are the paper's PS3 ratios at 1280x720.",
        "",
    ]
    trows = []
    for t in result["targets"]:
        e = t["error"]
        err = []
        if "grid_rms_rel" in e:
            err.append(f"grid RMS {pct(e['grid_rms_rel'])}")
        if "image_rms_rel_corrected" in e:
            err.append(f"image RMS {pct(e['image_rms_rel_corrected'])}")
        trows.append([f"{t['figure']}: {t['text']}", f"<= {t['paper_max']:.2f}",
                      f"{t['ratio']:.3f} [{t['ratio_q1']:.3f}, {t['ratio_q3']:.3f}]",
                      f"{t['net_ratio']:.3f} [{t['net_ratio_q1']:.3f}, {t['net_ratio_q3']:.3f}]",
                      ("yes" if t["met_pass"] else "no") + " / " + ("yes" if t["met_net"] else "no"),
                      ", ".join(err) + f" ({t['error_key']})"])
    lines += [output.table(["target", "paper", "ours: pass ratio", "ours: shading only", "met (pass / shading)",
                            "error of the approximation"], trows), ""]
    lines += ["## Error against run time", "", f"![error against time]({plot_name})", "",
              "Each point is one approximation: x its surface-pass cost relative to bp-lambert in the same scene, "
              "y its relative RMS error against its reference (direct light: direction grid; IBL: shader-ball "
              "images against the Monte Carlo ground truth, noise-corrected, mean over environments); the red step "
              "line is each family's Pareto front; the reference sits on the dotted floor (error 0).", ""]
    tier_lines = tiers.tier_tables(result)
    if tier_lines:
        lines += ["## Image-based lighting: which tier to pick", "",
                  "Each tier of `diffuse_ibl` and `specular_ibl` (lookdev/registry/models.py; `sh_window` and `ibl_samples` at "
                  "the values of catalogue.TIER_VALUES), rendered on the shader ball and measured against the Monte "
                  "Carlo ground truth of the full BRDF. Cost: surface-pass time relative to bp-lambert (SH 3 + split "
                  "sum) in the IBL scene at "
                  f"{s['timing_size'][0]}x{s['timing_size'][1]}, finish-fenced wall clock, median ratio over "
                  f"{s['timing_rounds']} interleaved rounds of this run. Error: relative RMS over the sphere's pixels, "
                  "corrected for the reference's noise, mean over "
                  f"{', '.join(s['image_environments'])} (in brackets the worst); 'within noise' where the error "
                  "is at most twice the reference's noise on every environment. Max beyond noise: the largest "
                  "per-pixel error less 3 standard errors of the reference, over the peak. Pareto front: no tier of "
                  "the same family is both cheaper and more accurate. Full rows: the tier families below.", ""]
        lines += tier_lines
    front = tiers.pareto_keys(result)
    lines += ["## Approximations", "",
              f"Direction grid: {result['errors']['grid']['settings']['pairs']} (L, E) pairs "
              f"({result['errors']['grid']['settings']['grid']}), every parameter set of the row; rms = RMS(a - r) / "
              "RMS(r), max = max |a - r| / max |r|, averaged (rms) or maximised (max) over parameter sets; GPU = largest departure of the GPU program from its numpy twin, relative to its peak. Images: "
              f"shader ball at {s['image_size'][0]}x{s['image_size'][1]}, {image_samples_text(result)}, under "
              f"{', '.join(s['image_environments'])}; "
              "rms corrected for the Monte Carlo noise (noise column: the largest over environments).", ""]
    grid = {r["key"]: r for r in result["errors"]["grid"]["rows"]}
    images = {r["key"]: r for r in result["errors"]["images"]["rows"]}
    cases = {c["key"]: c for c in tm["cases"]}
    aliases = result["aliases"]
    envs = s["image_environments"]
    fam_order = list(dict.fromkeys(a.family for a in catalogue.ALL))
    for fam in fam_order:
        members = [a for a in catalogue.ALL if a.family == fam and (a.key in grid or a.key in images)]
        if not members:
            continue
        lines += [f"### {fam}", ""]
        rows = []
        for a in members:
            g = grid.get(a.key)
            im = images.get(a.key)
            c = cases.get(aliases.get(a.key, ""))
            per_env = " / ".join(tiers.env_cell(im["per_env"][e]) for e in envs if e in im["per_env"]) if im else "-"
            noise = pct(max(im["per_env"][e]["noise_rel"] for e in envs if e in im["per_env"]), 2) if im else "-"
            label = a.label + (" (" + ", ".join(f"{k} = {v:g}" for k, v in a.render_params) + ")"
                               if a.render_params and not a.group else "")
            rows.append([label, a.equation, (a.reference or "(reference)").replace(":", ": "),
                         pct(g["rms_rel"]) if g else "-", pct(g["max_rel"], 1) if g else "-",
                         f"{g['gpu_vs_numpy_max_rel']:.1e}" if g else "-", per_env,
                         pct(im["max_rel_max"], 1) if im else "-", noise,
                         num(c.get("ratio")) if c else "-", num(c.get("net_ratio")) if c and "net_ratio" in c else "-",
                         num(c["wall_ms_median"], 1) if c else "-", num(c["gl_query_ms_median"], 3) if c else "-",
                         "yes" if a.key in front else ""])
        lines += [output.table(["approximation", "equation", "reference", "grid rms", "grid max", "GPU",
                                f"image rms ({' / '.join(envs)})", "image max", "MC noise", "pass ratio",
                                "shading ratio", "wall ms", "GL query ms", "Pareto front"], rows), ""]
    lines += ["## Monte Carlo ground truth", "",
              "The environment integrated with the reference configuration's full direct-light BRDF "
              "(`lookdev/reference/montecarlo.py`: control variate c (N.L) L with exact irradiance, the bright texels "
              "of a sun summed texel by texel, multi-sample balance-heuristic MIS of environment luminance / "
              "cosine / the material's Blinn-Phong lobes at their own powers, randomised QMC per technique, "
              "batch-means noise; where a "
              "single-layer lobe is sampled, a second control variate beta m(L) with its exact directional albedo "
              "and the mixture chosen per point among four, both from pilot passes of their own; batches are "
              f"added to max_batches, or to {montecarlo.STRETCH:g} x max_batches where the noise projects to reach "
              "its target within that). Where a reference stops short of its target, the column says how many "
              "samples the noise projects to need and where its variance is: the share in the 1% noisiest pixels "
              f"and at grazing (N.E < {errors.GRAZING:g}).", ""]

    def converged(r):
        if r["converged"]:
            return "yes"
        why = ""
        if r.get("projected_samples"):
            why += f"; it would take about {r['projected_samples']:.2g} samples"
        if "variance_top1pct_share" in r:
            why += (f"; {pct(r['variance_top1pct_share'], 0)} of the variance in 1% of the pixels, "
                    f"{pct(r['variance_grazing_share'], 0)} at grazing")
        return f"no (target {pct(r['target_noise'], 2)}{why})"

    mrows = [[r["env"], r["config"] + "".join(f", {k} = {v:g}" for k, v in r["params"].items()
                                              if k in ("shininess", "roughness", "sigma")), str(r["points"]),
              str(r["samples"]),
              pct(r["noise_rms_rel"], 3), converged(r), r["techniques"],
              f"{r['seconds']:.1f}"] for r in result["errors"]["images"]["references"]]
    lines += [output.table(["environment", "reference", "points", "samples", "noise (RMS stderr / RMS)",
                            "converged", "techniques", "s"], mrows), ""]
    lines += ["## Timing", "", tm["gl_query_note"], "",
              f"Machine load during this run: {timing.load_text(result)}.", "",
              "Settings: " + "; ".join(f"{k} = {v}" for k, v in tm["settings"].items()) + ".", ""]
    trows = [[c["label"], c["config"], c["scene"], num(c["wall_ms_median"], 2),
              f"[{c['wall_ms_q1']:.2f}, {c['wall_ms_q3']:.2f}]", num(c.get("ratio")),
              num(c.get("net_ratio")) if "net_ratio" in c else "-", num(c["gl_query_ms_median"], 3)]
             for c in tm["cases"]]
    lines += [output.table(["case", "configuration", "scene", "wall ms (median)", "quartiles", "ratio",
                            "shading ratio", "GL query ms"], trows), ""]
    lo = result["leaveout"]
    lines += ["## Leaving out what a scene does not need", "",
              f"Each scene rendered at {s['timing_size'][0]}x{s['timing_size'][1]} by the program it gets and by an "
              "uber program with the feature present and switched off by values; surface-pass medians over "
              f"{s['leaveout_rounds']} interleaved rounds; saved = median over rounds of 1 - get / uber. Pays: what "
              "the scene pays for the feature it does not use, against the program of the same scene built without "
              "the feature; 0 where both are one compiled program (same configuration key; target: at most 2%).", ""]
    lrows = [[r["scene"], r["program"], r["uber"], f"{r['max_abs_diff']:.3g}" + ("" if r["exact"] else
             " (coat residual, see note)"), num(r["spec_ms"], 2), num(r["uber_ms"], 2), pct(r["saved"], 1),
              "0 (same program)" if r["same_program_as_minimal"] else "DIFFERENT program: " + r["minimal_program"]]
             for r in lo["gpu"]]
    lines += [output.table(["scene", "program the scene gets", "uber program (feature off by values)",
                            "max abs diff", "ms (gets)", "ms (uber)", "saved", "pays"], lrows), "",
              "Note: no parameter values remove the coat exactly (its Schlick term (1 - L.h)^5 and the base's exact "
              "dielectric Fresnel remain), so the no-coat row's difference is that residual, not an error.", ""]
    crows = [[c["scene"], ", ".join(f"{k} {v}" for k, v in c["measured"].items()), "yes" if c["ok"] else "NO"]
             for c in lo["cpu"]["checks"]]
    costs = lo["cpu"]["costs_ms"]
    lines += ["CPU side: what the renderer built after "
              f"{lo['cpu']['settings']['frames_per_scene']} frames of each scene (environment {lo['cpu']['environment']}).",
              "", output.table(["scene", "measured", "as expected"], crows), "",
              f"Cost of what a scene that does not need it skips: environment load {costs['environment_load']:.1f} ms, "
              f"SH projection (3 bands) {costs['sh_projection_3_bands']:.1f} ms, prefiltered chain "
              f"{costs['prefiltered_chain']:.1f} ms.", ""]
    if "maps" in result:
        lines += map_cost.markdown(result["maps"])
    if "specular_aa" in result:
        lines += specular_aa.markdown(result["specular_aa"])
    return "\n".join(lines) + "\n"


def write_outputs(result: dict, out_dir: Path) -> None:
    plot = out_dir / "report.png"
    output.plot_error_time(plot, plot_panels(result),
                           f"error against cost, {result['machine']['renderer'].split('|')[0].strip()}"
                           + (" (quick mode)" if result["settings"]["quick"] else ""))
    output.write_markdown(out_dir / "report.md", markdown(result, plot.name))


def summary_lines(result: dict) -> list[str]:
    lines = [f"{result['command']}: {result['seconds']:.0f} s on {result['machine']['renderer']}; "
             f"{timing.load_text(result)}",
             "settings: " + "; ".join(f"{k}={v}" for k, v in result["settings"].items()),
             result["timing"]["gl_query_note"], "targets (paper PS3 ratio; ours: pass ratio, shading-only ratio):"]
    for t in result["targets"]:
        e = t["error"]
        err = ", ".join(f"{k} {100 * v:.2f}%" for k, v in e.items())
        lines.append(f"  {t['figure']} {t['text']}: paper <= {t['paper_max']:.2f}; ours {t['ratio']:.3f} "
                     f"(shading {t['net_ratio']:.3f}) -> {'met' if t['met_pass'] else 'not met'} / "
                     f"{'met' if t['met_net'] else 'not met'}; error {err}")
    for r in result["leaveout"]["gpu"]:
        lines.append(f"  leave-out {r['scene']}: max abs diff {r['max_abs_diff']:.3g}, {r['spec_ms']:.2f} ms vs "
                     f"{r['uber_ms']:.2f} ms uber, saved {100 * r['saved']:.1f}%, pays "
                     + ("0 (same program as without the feature)" if r["same_program_as_minimal"] else "?"))
    bad = [c["scene"] for c in result["leaveout"]["cpu"]["checks"] if not c["ok"]]
    lines.append("  CPU-side checks: " + ("all as expected" if not bad else "NOT as expected: " + ", ".join(bad)))
    if "specular_aa" in result:
        aa = result["specular_aa"]
        lines.append(f"  specular_aa geometric: flicker excess {aa['turntable']['excess_ratio_geometric_to_none']:.2f} "
                     "of none's (target <= 0.5), sphere bias "
                     f"{100 * aa['bias']['sphere']['geometric']['mean_relative_difference']:.3f}% (target < 1%)")
    return lines
