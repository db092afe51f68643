"""`lookdev report --quick`: the command runs, writes JSON / Markdown / PNG, every number is finite, references
have zero error, the GL-query trap is stated on a software renderer, leave-out outputs match; plus unit tests of
the Monte Carlo integrator, the metrics and the Pareto front."""

import json
import math

import numpy as np
import pytest

pytestmark = pytest.mark.gpu


def _finite(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    from lookdev.cli import main

    out = tmp_path_factory.mktemp("report")
    rc = main(["report", "--quick", "--out", str(out), "--no-progress"])
    return rc, json.loads((out / "report.json").read_text()), out


def test_quick_report_runs_and_writes_its_files(quick_report):
    rc, data, out = quick_report
    assert rc == 0
    assert (out / "report.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    md = (out / "report.md").read_text()
    for heading in ("## The paper's cost-ratio targets", "## Error against run time", "## Approximations",
                    "## Monte Carlo ground truth", "## Timing", "## Leaving out what a scene does not need"):
        assert heading in md
    assert "Settings: quick = True" in md and "](report.png)" in md
    assert "load average (1 minute)" in md.split("\n")[2] and "Machine load during this run" in md


def test_json_schema_and_finite_numbers(quick_report):
    _, data, _ = quick_report
    for key in ("lookdev_version", "command", "machine", "settings", "timing", "errors", "targets", "leaveout",
                "seconds"):
        assert key in data
    assert data["command"] == "lookdev report --quick"
    for case in data["timing"]["cases"]:
        assert _finite(case["wall_ms_median"]) and case["wall_ms_median"] > 0
        assert len(case["wall_ms"]) == data["settings"]["timing_rounds"]
        assert _finite(case["ratio"]) and case["ratio"] > 0
    assert {t["key"] for t in data["targets"]} == {"fig6c", "fig2a", "fig2b", "fig3b", "fig11"}
    for t in data["targets"]:
        assert _finite(t["ratio"]) and _finite(t["net_ratio"]) and _finite(t["paper_max"])
        assert t["error"] and all(_finite(v) for v in t["error"].values())
    grid = {r["key"]: r for r in data["errors"]["grid"]["rows"]}
    for r in grid.values():
        assert _finite(r["rms_rel"]) and _finite(r["max_rel"]) and r["gpu_vs_numpy_max_rel"] < 1e-3
    for ref in ("on_full", "layer_exact", "norm_exact"):
        assert grid[ref]["rms_rel"] == 0.0
    assert grid["on_eq25"]["rms_rel"] > 0.0 and grid["norm_linear"]["rms_rel"] > 0.0
    images = data["errors"]["images"]
    for r in images["rows"]:
        e = r["per_env"]["studio"]
        assert all(_finite(e[k]) for k in ("rms_rel", "max_rel", "noise_rel", "rms_rel_corrected"))
    for ref in images["references"]:
        assert _finite(ref["noise_rms_rel"]) and ref["samples"] > 0 and ref["points"] > 100


def test_image_errors_on_two_processes_are_the_in_process_numbers(quick_report, tmp_path):
    from lookdev.cli import main

    _, data, _ = quick_report
    out = tmp_path / "jobs2"
    assert main(["report", "--quick", "--out", str(out), "--no-progress", "--jobs", "2"]) == 0
    batched = json.loads((out / "report.json").read_text())["errors"]["images"]
    images = data["errors"]["images"]
    for ref in images["references"] + batched["references"]:
        assert ref.pop("seconds") > 0
    assert len(batched["references"]) == len(images["references"]) > 1
    assert batched == images


def test_more_sh_bands_do_not_lose_to_fewer(quick_report):
    _, data, _ = quick_report
    rows = {r["key"]: r["per_env"]["studio"]["rms_rel"] for r in data["errors"]["images"]["rows"]}
    assert rows["sh3_lambert"] < rows["sh2_lambert"]


def test_gl_query_is_not_trusted_on_a_software_renderer(quick_report):
    from lookdev.render.context import headless_context, is_software

    _, data, _ = quick_report
    note = data["timing"]["gl_query_note"]
    if is_software(headless_context()):
        assert data["timing"]["software"] is True
        assert "rasterises at flush" in note and "every figure uses the finish-fenced wall clock" in note
    assert "finish-fenced" in data["timing"]["settings"]["method"] or "glFinish" in data["timing"]["settings"]["method"]


def test_leaveout_same_output_and_cpu_checks(quick_report):
    _, data, _ = quick_report
    rows = {r["key"]: r for r in data["leaveout"]["gpu"]}
    assert set(rows) == {"no_environment", "no_direct_light", "single_light", "no_absorption", "sigma_zero", "no_coat"}
    for r in rows.values():
        assert _finite(r["spec_ms"]) and _finite(r["uber_ms"])
        assert r["same_program_as_minimal"], r
        if r["exact"]:
            assert r["max_abs_diff"] == 0.0, r
    assert all(c["ok"] for c in data["leaveout"]["cpu"]["checks"])


def test_metrics_and_pareto_front():
    from lookdev.report.errors import metrics
    from lookdev.report.output import pareto_front

    m = metrics(np.array([1.0, 2.0, 0.0]), np.array([1.0, 4.0, 0.0]))
    assert m["rms_rel"] == pytest.approx(np.sqrt(4 / 3) / np.sqrt(17 / 3))
    assert m["max_rel"] == pytest.approx(0.5)
    pts = [(1.0, 0.5), (2.0, 0.1), (1.5, 0.6), (3.0, 0.2), (0.5, 1.0)]
    assert pareto_front(pts) == [4, 0, 1]


def test_irradiance_blocks_are_the_texel_sum(gl_ctx):
    from lookdev.reference.montecarlo import _IrradianceBlocks, cell_vectors

    rng = np.random.default_rng(3)
    rad = rng.random((32, 64, 3)) ** 4 * 10
    normals = rng.normal(size=(50, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    v = cell_vectors(32, 64).reshape(-1, 3)
    brute = np.maximum(normals @ v.T, 0.0) @ rad.reshape(-1, 3)
    assert np.allclose(_IrradianceBlocks(rad, block=8).irradiance(normals), brute, rtol=1e-12, atol=1e-12)
    assert np.allclose(v.sum(axis=0), 0.0, atol=1e-12)
    assert np.linalg.norm(cell_vectors(64, 128), axis=-1).sum() == pytest.approx(4 * np.pi, rel=1e-3)


def test_monte_carlo_matches_closed_forms_under_a_white_furnace(gl_ctx):
    from dataclasses import replace

    from lookdev.registry.config import parse_config
    from lookdev.environment.image import Environment
    from lookdev.report.errors import full_params
    from lookdev.reference.montecarlo import MonteCarlo
    from lookdev.shading.albedo import albedo_eq25_shininess

    rng = np.random.default_rng(4)
    n = rng.normal(size=(400, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    e = n + 0.6 * rng.normal(size=(400, 3))
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    mc = MonteCarlo(gl_ctx, Environment.constant(1.0, 64, 128))
    try:
        p = full_params({"shininess": 8.0})
        lam = mc.integrate(replace(parse_config("bp-lambert"), debug_view="diffuse"), p, n, e, batches=4, per_batch=16)
        # Lambert: rho (1 - F0) E/pi, E = pi to the horizon-cut error of a 64-row environment (< 3e-4)
        assert np.allclose(lam.mean, 0.8 * 0.96, rtol=3e-4)
        on = mc.integrate(replace(parse_config("bp-oren-nayar"), debug_view="diffuse"), p, n, e, batches=8,
                          per_batch=64)
        mu = np.clip(np.sum(n * e, axis=1), 1e-4, 1.0)
        expected = 0.8 * 0.96 * albedo_eq25_shininess(mu, 8.0)       # Eq 26 closed form for Eq 25
        err = np.sqrt(np.mean((on.mean[:, 0] - expected) ** 2)) / np.sqrt(np.mean(expected ** 2))
        assert err < 3.0 * on.noise_rms_rel + 1e-3
    finally:
        mc.release()


def test_texture_map_costs_and_the_roughness_conversion(quick_report):
    _, data, out = quick_report
    rows = {r["case"]: r for r in data["maps"]["gpu"]}
    assert {"no map", "1 map: base_color", "2 maps: + shininess", "4 maps: + f0, specular_scale",
            "normal map"} <= set(rows)
    for r in rows.values():
        assert all(_finite(r[k]) and r[k] > 0 for k in ("shading_ms", "shading_ratio", "frame_ms", "frame_ratio"))
    assert rows["no map"]["shading_ratio"] == 1.0
    for c in data["maps"]["conversion"]:
        assert abs(c["mass_bp"] - 1) < 1e-3 and abs(c["mass_ggx"] - 1) < 1e-2      # projected NDFs integrate to 1
        assert c["peak_ratio"] == pytest.approx(1.0)                                # s = 2/alpha^2 - 2 matches the peak
        assert 0.0 < c["l1"] < 2.0
    assert "## Texture maps" in (out / "report.md").read_text()


def test_tier_table_pareto_column_and_within_noise(quick_report):
    """The which-tier table holds every tier group measured, the Pareto front is exactly the undominated rows of
    each family (recomputed here from the JSON), and a row is 'within noise' exactly when its error is at most
    WITHIN_NOISE times the reference's noise."""
    from lookdev.report import catalogue
    from lookdev.report.errors import WITHIN_NOISE
    from lookdev.report.tiers import family_points, pareto_keys

    _, data, out = quick_report
    md = (out / "report.md").read_text()
    section = md.split("## Image-based lighting: which tier to pick")[1].split("## Approximations")[0]
    for group in catalogue.GROUPS:
        assert f"**{group}**" in section
    assert "irradiance_map" in section and "importance, 8 samples" in section and "Pareto front" in section
    front = pareto_keys(data)
    for points in family_points(data).values():
        for p in points:
            dominated = any(q is not p and q["time"] <= p["time"] and q["error"] <= p["error"]
                            and (q["time"], q["error"]) != (p["time"], p["error"]) for q in points)
            assert (p["key"] in front) == (not dominated), p
    assert {"ibl_bp_lambert", "whole_irradiance_map_importance_n8"} & front
    for r in data["errors"]["images"]["rows"]:
        for e in r["per_env"].values():
            if r["reference"] != r["config"]:
                assert e["within_noise"] == (e["rms_rel"] <= WITHIN_NOISE * e["noise_rel"])
            if "max_rel_corrected" in e:
                assert 0.0 <= e["max_rel_corrected"] <= e["max_rel"]


def test_max_beyond_noise():
    from lookdev.report.errors import max_beyond_noise

    r = np.array([1.0, 2.0, 4.0])
    a = np.array([1.5, 2.0, 4.0])
    assert max_beyond_noise(a, r, np.zeros(3)) == pytest.approx(0.5 / 4.0)
    assert max_beyond_noise(a, r, np.array([0.1, 0.0, 0.0])) == pytest.approx(0.2 / 4.0)
    assert max_beyond_noise(a, r, np.array([0.2, 0.0, 0.0])) == 0.0


def test_rows_that_leave_no_family_to_plot_still_write_every_file(tmp_path):
    """`--rows` with a single row: no family has two points to plot; the report still writes its three files
    (the figure says there is nothing to plot) instead of failing."""
    from lookdev.cli import main

    assert main(["report", "--quick", "--rows", "sh3_lambert", "--out", str(tmp_path), "--no-progress"]) == 0
    assert (tmp_path / "report.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "SH 3 bands" in (tmp_path / "report.md").read_text()
    assert json.loads((tmp_path / "report.json").read_text())
