"""Batch commands on the executor: `lookdev stress --jobs 2` gives the rows one process gives; the report's image
errors merge from their shares as one process computes them (the --quick run on two processes: test_report.py);
bad --jobs / --scheduler values are refused before any work."""

import json

import pytest

from lookdev.cli import main
from lookdev.report.batch import merge, merge_image_errors


@pytest.mark.gpu
def test_stress_in_two_processes_matches_one(tmp_path):
    configs = ["--config", "bp-lambert", "--config", "bp-oren-nayar", "--config", "bp-fon"]
    rows = {}
    for jobs in ("1", "2"):
        out = tmp_path / f"j{jobs}"
        assert main(["stress", "--quick", *configs, "--out", str(out), "--no-progress", "--jobs", jobs]) == 0
        data = json.loads((out / "stress.json").read_text())
        assert data["settings"]["configurations"] == 3 and data["ok"]
        assert sorted(p.name for p in (out / "furnace").iterdir()) == ["bp-fon.png", "bp-lambert.png",
                                                                      "bp-oren-nayar.png"]
        rows[jobs] = [{k: v for k, v in r.items() if k != "furnace_png"} for r in data["rows"]]
    assert [r["config"] for r in rows["2"]] == ["bp-lambert", "bp-oren-nayar", "bp-fon"]
    assert rows["1"] == rows["2"]


def test_merge_recounts_failures():
    share = {"renderer": "r", "settings": {"configurations": 1}, "ok": True, "shipped_failed": []}
    a = {**share, "rows": [{"config": "a", "shipped": True, "problems": 0}]}
    b = {**share, "rows": [{"config": "b", "shipped": True, "problems": 2}]}
    merged = merge([a, b])
    assert merged["settings"]["configurations"] == 2 and merged["shipped_failed"] == ["b"] and not merged["ok"]


def test_image_error_shares_merge_in_the_in_process_order():
    from types import SimpleNamespace

    def share(env, key, rms, refs):
        entry = {"key": key, "label": key, "per_env": {env: {"rms_rel": rms, "rms_rel_corrected": rms / 2,
                                                             "max_rel": 10 * rms}}, "rms_rel_mean": -1.0}
        return {"settings": {"environments": [env], "size": [8, 4]}, "references": [refs], "rows": [entry]}

    parts = [share("studio", "a", 0.1, "s-a"), share("studio", "b", 0.3, "s-b"),
             share("sunset", "a", 0.2, "u-a"), share("sunset", "b", 0.5, "u-b")]
    rows = [SimpleNamespace(key="b"), SimpleNamespace(key="a")]
    merged = merge_image_errors(parts, rows, ["studio", "sunset"])
    assert merged["settings"] == {"environments": ["studio", "sunset"], "size": [8, 4]}
    assert merged["references"] == ["s-a", "s-b", "u-a", "u-b"]
    b, a = merged["rows"]
    assert [b["key"], a["key"]] == ["b", "a"] and list(a["per_env"]) == ["studio", "sunset"]
    assert a["rms_rel_mean"] == pytest.approx(0.15) and a["rms_rel_corrected_mean"] == pytest.approx(0.075)
    assert b["max_rel_max"] == pytest.approx(5.0)


@pytest.mark.parametrize("command", ["stress", "report"])
@pytest.mark.parametrize("jobs", ["0", "-1"])
def test_bad_jobs_is_a_clean_error(tmp_path, capsys, command, jobs):
    assert main([command, "--quick", "--jobs", jobs, "--out", str(tmp_path / "s")]) == 2
    assert f"--jobs must be a whole number >= 1, got {jobs}" in capsys.readouterr().err
    assert not (tmp_path / "s").exists()


@pytest.mark.parametrize("command", ["stress", "report", "test", "sheet"])
def test_jobs_that_is_not_a_number_is_a_usage_error(tmp_path, capsys, command):
    with pytest.raises(SystemExit) as exit_:
        main([command, *(["suite.toml"] if command == "test" else []), "--jobs", "two"])
    assert exit_.value.code == 2
    assert "argument --jobs/-j: invalid int value: 'two'" in capsys.readouterr().err


@pytest.mark.parametrize("scheduler, message", [("localhost:8786", "--scheduler must be tcp://HOST:PORT"),
                                                ("tcp://127.0.0.1:9", "cannot reach the Dask scheduler")])
def test_bad_scheduler_is_refused_before_the_report_runs(tmp_path, capsys, scheduler, message):
    pytest.importorskip("distributed")
    assert main(["report", "--quick", "--scheduler", scheduler, "--out", str(tmp_path / "r")]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "r").exists()
