"""`lookdev stress --quick`: the shipped configurations report no NaN, Inf, negative or energy-gaining output
and the command exits 0; a model deliberately broken to return NaN is counted, named with its worst parameters,
and makes the exit status non-zero."""

import json

import numpy as np
import pytest

pytestmark = pytest.mark.gpu


@pytest.mark.full      # every shipped configuration through the stress sweep: over a minute
def test_quick_stress_reports_zero_for_shipped_configs(tmp_path):
    from lookdev.cli import main
    from lookdev.registry.config import CONFIGS

    rc = main(["stress", "--quick", "--out", str(tmp_path), "--no-progress"])
    data = json.loads((tmp_path / "stress.json").read_text())
    assert rc == 0 and data["ok"] and data["shipped_failed"] == []
    assert {r["config"] for r in data["rows"] if r["shipped"]} == set(CONFIGS)
    for r in data["rows"]:
        for side in ("gpu", "numpy"):
            assert r[side]["samples"] > 0
            assert all(v == 0 for v in r[side]["counts"].values()), (r["config"], side, r[side])
        assert r["isolated_dark"]["count"] == 0, (r["config"], r["isolated_dark"])   # 143 each layered, unfixed
        assert (tmp_path / "furnace").joinpath(f"{r['config']}.png").read_bytes()[:4] == b"\x89PNG"
    nm = data["normal_maps"]
    assert nm["problems"] == 0 and nm["gpu"]["counts"]["pixels"] > 0 and 180.0 in nm["tilts_deg"]


def test_a_broken_model_is_counted_and_fails_the_command(tmp_path, monkeypatch):
    from lookdev.cli import main
    from lookdev.shading import diffuse

    def broken(N, L, E, rho):
        out = diffuse._radiance(diffuse._rgb(rho, len(np.atleast_2d(N))), np.zeros(len(np.atleast_2d(N))))
        return out * np.nan

    monkeypatch.setattr(diffuse, "lambert", broken)
    rc = main(["stress", "--quick", "--config", "bp-lambert", "--out", str(tmp_path), "--no-progress"])
    data = json.loads((tmp_path / "stress.json").read_text())
    assert rc == 1 and data["shipped_failed"] == ["bp-lambert"]
    row = data["rows"][0]
    assert row["numpy"]["counts"]["nan"] > 0 and row["gpu"]["counts"]["nan"] == 0
    worst = row["numpy"]["worst"]["nan"]
    assert worst["where"] and "params" in worst and "N" in worst["sample"]


def test_tally_counts_each_problem_with_its_worst_case():
    from lookdev.report.stress import Tally

    t = Tally()
    t.add(np.array([[0.5], [np.nan], [np.inf], [-2.0], [-1.0], [1.5], [1.2]]), "here", {"p": 1}, limit=1.0)
    assert t.counts == {"nan": 1, "inf": 1, "negative": 2, "energy": 2}
    assert t.worst["negative"]["value"] == -2.0 and t.worst["negative"]["sample"] == 3
    assert t.worst["energy"]["value"] == pytest.approx(1.5)
    t.add(np.array([[1.0005]]), "there", {}, limit=1.0)     # within the tolerance: not a gain
    assert t.counts["energy"] == 2


def test_white_furnace_deviation_is_small_for_the_exact_paths_and_catches_a_wrong_model(monkeypatch):
    from lookdev.report import furnace
    from lookdev.shading import model

    lambert = furnace.furnace_deviation("bp-lambert")
    assert lambert["max_abs_deviation"] < 2e-3 and lambert["pixels"] > 2000
    exact_on = furnace.furnace_deviation("bp-on-full:sh_diffuse=exact")
    assert exact_on["max_abs_deviation"] < 2e-3          # the exact Eq 26 albedo scales the DC band
    original = model.direct
    monkeypatch.setattr(model, "direct", lambda *a, **k: 1.1 * original(*a, **k))
    assert furnace.furnace_deviation("bp-lambert")["mean_deviation"] < -0.05
