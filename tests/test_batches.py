"""Batch commands on the executor: `lookdev stress --jobs 2` gives the rows one process gives."""

import json

import pytest

from lookdev.cli import main
from lookdev.report.batch import merge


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


def test_bad_jobs_is_a_clean_error(tmp_path, capsys):
    assert main(["stress", "--quick", "--jobs", "0", "--out", str(tmp_path / "s")]) == 2
    assert "--jobs must be a whole number >= 1" in capsys.readouterr().err
    assert not (tmp_path / "s").exists()
