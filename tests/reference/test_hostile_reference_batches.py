"""Hostile input for the ground truth and the batches (issue 9): the stop rules and refused scenes of `lookdev
render --reference`, and `--jobs` / `--scheduler`. Each ends in an error naming the problem, exit 2, no traceback
and nothing written."""

import numpy as np
import pytest

from lookdev.errors import LookdevError
from tests.reference.test_hostile_ibl import SMALL, assert_refused

# -- render --reference --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("args, message", [
    (["--reference", "--spp", "0"], "--spp 0 is out of range: 128 to 65536"),
    (["--reference", "--spp", "-1"], "--spp -1 is out of range"),
    (["--reference", "--spp", "100000000"], "--spp 100000000 is out of range"),
    (["--reference", "--spp", "2.5"], "argument --spp: invalid int value: '2.5'"),
    (["--reference", "--spp", "nan"], "argument --spp: invalid int value: 'nan'"),
    (["--reference", "--noise", "-1"], "--noise -1.0 is out of range: 0.0001 to 0.5"),
    (["--reference", "--noise", "inf"], "--noise inf is out of range"),
    (["--reference", "--noise", "0.9"], "--noise 0.9 is out of range"),
    (["--reference", "--noise", "x"], "argument --noise: invalid float value: 'x'"),
    (["--reference", "--spp", "0", "--noise", "0"], "give one of them"),
    (["--noise", "0.01"], "add --reference"),
    (["--reference", "--env", "none"], "this scene has none (--env none)"),
    (["--reference", "--env", "none", "--light", "0,1,1"], "this scene has none"),
    (["--reference", "--light", "0,1,1"], "remove the directional lights"),
    (["--reference", "--config", "bp-lambert:debug_view=normal"], "not the debug view 'normal'"),
])
def test_bad_reference_stop_rules_and_scenes(tmp_path, capsys, args, message):
    assert_refused(capsys, tmp_path, ["render", "--size", SMALL, *args, "--out", tmp_path / "a.exr"], message)


def test_reference_refuses_texture_maps(tmp_path, capsys):
    from lookdev.io.images import write_png_atomic

    texture = tmp_path / "albedo.png"
    write_png_atomic(texture, np.full((8, 8, 3), 128, np.uint8), {})
    assert_refused(capsys, tmp_path, ["render", "--size", SMALL, "--reference", "--spp", "128",
                                      "--map", f"base_color={texture}", "--out", tmp_path / "a.exr"],
                   "texture maps (--map, [maps]) are not supported")


# -- report --jobs / --scheduler -----------------------------------------------------------------------------------
@pytest.mark.parametrize("args, message", [
    (["--jobs", "0"], "--jobs must be a whole number >= 1, got 0"),
    (["--jobs", "-3"], "--jobs must be a whole number >= 1, got -3"),
    (["--jobs", "abc"], "argument --jobs/-j: invalid int value: 'abc'"),
    (["--jobs", "1.5"], "argument --jobs/-j: invalid int value: '1.5'"),
    (["--scheduler", "nope"], "--scheduler must be tcp://HOST:PORT"),
    (["--scheduler", "tcp://"], "a host and a port in [1, 65535] are needed"),
    (["--scheduler", "tls://"], "a host and a port in [1, 65535] are needed"),
    (["--scheduler", "tcp://localhost:notaport"], "a host and a port"),
    (["--scheduler", "tcp://localhost:0"], "a host and a port"),
    (["--scheduler", "tcp://localhost:70000"], "a host and a port"),
    (["--scheduler", "tcp://:8786"], "a host and a port"),
    (["--scheduler", "tcp://[::1"], "a host and a port"),
    (["--scheduler", "inproc://x"], "--scheduler must be tcp://HOST:PORT"),
    (["--scheduler", ""], "--scheduler must be tcp://HOST:PORT"),
])
def test_bad_report_jobs_and_scheduler(tmp_path, capsys, args, message):
    assert_refused(capsys, tmp_path, ["report", "--quick", "--no-progress", *args, "--out", tmp_path / "r"],
                   message)


def test_a_scheduler_needing_tls_settings_is_a_clean_error():
    from lookdev.batch.executor import Executor

    with pytest.raises(LookdevError, match="cannot reach the Dask scheduler 'tls://127.0.0.1:9'"):
        Executor(1, "tls://127.0.0.1:9").preflight()


def test_a_local_cluster_starts_no_more_workers_than_items():
    """In a fresh interpreter, as `lookdev report --scheduler local --jobs 1000000` runs: Dask's IO loop is a
    process-wide thread, and a test process that has run a thousand tests is not where a user starts one."""
    pytest.importorskip("distributed")
    import subprocess
    import sys

    code = ("from lookdev.batch.executor import Executor\n"
            "print(Executor(10 ** 6, scheduler='local').map(abs, [-1, -2]))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "[1, 2]"


def test_a_local_cluster_that_will_not_start_is_tried_again_then_a_clean_error():
    from lookdev.batch.executor import _start_local_cluster

    calls = []

    def slow_then_up(**kwargs):
        calls.append(kwargs)
        if len(calls) == 1:
            raise AssertionError()          # what Dask raises when its IO loop misses its 10 s
        return "cluster"

    assert _start_local_cluster(slow_then_up, 2, {}) == "cluster" and len(calls) == 2
    assert calls[0]["n_workers"] == 2 and calls[0]["threads_per_worker"] == 1

    def never_up(**kwargs):
        raise TimeoutError("no IO loop")

    with pytest.raises(LookdevError, match=r"could not start a Dask LocalCluster of 3 workers after 2 tries "
                                           r"\(TimeoutError: no IO loop\)"):
        _start_local_cluster(never_up, 3, {})
