"""The batch executor: local processes and a Dask LocalCluster give the same frames and metrics as in-process."""

import sys

import numpy as np
import pytest

from lookdev.errors import LookdevError
from lookdev.executor import Executor, Progress
from lookdev.suite import load_suite
from lookdev.suite_run import run_suite, write_goldens

SUITE = """
[defaults]
size = "64x36"
tolerance = { flip_mean = 0.5 }

[[case]]
name = "ball"
mesh = "shaderball"
environment = "studio"

[[case]]
name = "bunny"
mesh = "bunny"
environment = "courtyard"
config = "bp-oren-nayar"

[[case]]
name = "teapot"
mesh = "teapot"
environment = "none"
lights = [{ direction = [1.0, 1.0, 1.0] }]
"""


def square(x):
    return x * x


def test_results_come_back_in_order_with_progress():
    class Stream:
        text = ""

        def write(self, s):
            Stream.text += s

        def flush(self):
            pass

    progress = Progress(4, "sq", stream=Stream())
    assert Executor(2).map(square, [1, 2, 3, 4], progress=progress, names="abcd") == [1, 4, 9, 16]
    assert Stream.text.count("sq [") == 4 and "[4/4]" in Stream.text


def test_dask_missing_is_a_clean_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(LookdevError, match=r"pip install 'lookdev\[distributed\]'"):
        Executor(1, "local").map(square, [1])


@pytest.mark.gpu
def test_processes_and_dask_local_cluster_match_in_process(tmp_path, gl_ctx):
    path = tmp_path / "suite.toml"
    path.write_text(SUITE)
    suite = load_suite(path)
    write_goldens(suite, run_suite(suite, suite.cases, Executor(), update=True))
    # a changed material, so the metrics are not all zero
    path.write_text(SUITE.replace('size = "64x36"', 'size = "64x36"\nparams = { base_color = [0.3, 0.6, 0.2] }'))
    suite = load_suite(path)
    inline = run_suite(suite, suite.cases, Executor())
    assert all(r.metrics["flip_mean"] > 0 for r in inline)
    for executor in (Executor(2), Executor(2, scheduler="local")):
        other = run_suite(suite, suite.cases, executor)
        assert [r.name for r in other] == suite.names
        for a, b in zip(inline, other):
            assert a.metrics == b.metrics, executor.describe()
            assert np.array_equal(a.hdr, b.hdr) and a.status == b.status


def test_unreachable_scheduler_is_a_clean_error():
    with pytest.raises(LookdevError, match="cannot reach the Dask scheduler 'tcp://127.0.0.1:9'"):
        Executor(1, "tcp://127.0.0.1:9").map(square, [1])
