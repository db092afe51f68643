"""The batch executor: local processes and a Dask LocalCluster give the same frames and metrics as in-process."""

import sys

import numpy as np
import pytest

from lookdev.errors import LookdevError
from lookdev.batch.executor import Executor, Progress
from lookdev.testing.suite import load_suite
from lookdev.testing.run import run_suite, write_goldens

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


@pytest.mark.full      # waits out the Dask client's 10 s connect timeout
def test_unreachable_scheduler_is_a_clean_error():
    with pytest.raises(LookdevError, match="cannot reach the Dask scheduler 'tcp://127.0.0.1:9'"):
        Executor(1, "tcp://127.0.0.1:9").map(square, [1])


def test_workers_ask_for_the_cores_and_no_more(monkeypatch):
    from lookdev.batch.executor import THREAD_VARIABLES, worker_environment, worker_threads
    from lookdev.io.run_cache import RUN_CACHE_VARIABLE

    assert [worker_threads(j, cores=2) for j in (1, 2, 3)] == [2, 1, 1]
    assert [worker_threads(j, cores=16) for j in (1, 2, 5, 32)] == [16, 8, 3, 1]
    monkeypatch.setattr("lookdev.batch.executor.usable_cores", lambda: 4)
    env = worker_environment(2, "/run/cache")
    assert {k: env[k] for k in THREAD_VARIABLES} == dict.fromkeys(THREAD_VARIABLES, "2")
    assert env[RUN_CACHE_VARIABLE] == "/run/cache" and RUN_CACHE_VARIABLE not in worker_environment(2)


def drain(queue, order):
    """Hand out every item, workers asking in `order` (cycled); returns each worker's items."""
    taken = {w: [] for w in set(order)}
    k = 0
    while True:
        w = order[k % len(order)]
        i = queue.next_for(w)
        if i is None:
            return taken
        taken[w].append(i)
        k += 1


def test_affinity_queue_keeps_workers_on_their_environment_and_balances():
    from lookdev.batch.affinity import AffinityQueue

    # two environments of 4 cases each (meshes a, b): each worker keeps to one environment, mesh by mesh
    keys = [("e1", "a"), ("e1", "a"), ("e1", "b"), ("e1", "b"), ("e2", "a"), ("e2", "a"), ("e2", "b"), ("e2", "b")]
    taken = drain(AffinityQueue(keys, 2), [0, 1])
    assert taken == {0: [0, 1, 2, 3], 1: [4, 5, 6, 7]}
    # one environment: the second worker takes the far end (the first keeps the near end), nothing twice
    taken = drain(AffinityQueue([("e",)] * 6, 2), [0, 1])
    assert taken[0] == [0, 1, 2] and taken[1] == [5, 4, 3]
    # a worker that finishes its group takes over the largest group left, so none idles while items remain
    keys = [("big",)] * 5 + [("small",)]
    taken = drain(AffinityQueue(keys, 2), [0, 1, 1, 1, 0, 0])
    assert taken[1][0] == 5 and taken[1][1:] == [4, 3]
    assert sorted(taken[0] + taken[1]) == list(range(6))
    # no keys: plain order
    assert drain(AffinityQueue([()] * 3, 2), [0, 1]) == {0: [0, 2], 1: [1]}


@pytest.mark.gpu
def test_a_chain_shared_through_the_run_folder_is_the_chain_built(tmp_path, gl_ctx, monkeypatch):
    from lookdev.environment import prefilter
    from lookdev.render import env_maps
    from lookdev.environment.image import load_environment
    from lookdev.io.run_cache import RUN_CACHE_VARIABLE
    from lookdev.scene.scene import HDRI_DIR
    from lookdev.render.shaderlib import ProgramCache

    def texels(pre):
        return [pre.chain.read(level=k) for k in range(pre.layout.levels)]

    from lookdev.environment.cache import NO_CACHE_VARIABLE

    monkeypatch.setenv(NO_CACHE_VARIABLE, "1")      # the run folder alone (not the user cache, env_cache.py)
    radiance = load_environment(HDRI_DIR / "courtyard.exr").radiance[::4, ::4].copy()
    programs = ProgramCache(gl_ctx)
    built = env_maps.PrefilteredEnvironment(gl_ctx, programs, radiance)
    monkeypatch.setenv(RUN_CACHE_VARIABLE, str(tmp_path))
    first = env_maps.PrefilteredEnvironment(gl_ctx, programs, radiance)          # builds and writes it
    assert len(list(tmp_path.glob("chain-*.bin"))) == 1

    def no_build(self, programs):
        raise AssertionError("the chain was built again")

    monkeypatch.setattr(env_maps.PrefilteredEnvironment, "_build", no_build)
    shared = env_maps.PrefilteredEnvironment(gl_ctx, programs, radiance)         # reads it
    assert texels(shared) == texels(first) == texels(built)
    # another environment is not served the first one's chain, nor is a truncated file read
    with pytest.raises(AssertionError, match="built again"):
        env_maps.PrefilteredEnvironment(gl_ctx, programs, radiance * np.float32(0.5))
    path = next(tmp_path.glob("chain-*.bin"))
    path.write_bytes(path.read_bytes()[:-8])
    with pytest.raises(AssertionError, match="built again"):
        env_maps.PrefilteredEnvironment(gl_ctx, programs, radiance)
    for pre in (built, first, shared):
        pre.release()


def _exit_on_negative(value):
    """A task that ends its process (as a library calling exit() would) for a negative item."""
    import os

    if value < 0:
        os._exit(7)
    return value * 2


def test_a_worker_process_that_dies_gives_its_item_a_result_and_the_run_goes_on():
    from lookdev.batch.executor import Executor

    results = Executor(jobs=2).map(_exit_on_negative, [1, -1, 2, 3, -2, 4],
                                   lost=lambda item, why: f"lost {item}: {why}")
    assert [results[i] for i in (0, 2, 3, 5)] == [2, 4, 6, 8]
    lost = [r for r in results if isinstance(r, str)]
    assert len(lost) == 2 and all("worker process died" in r for r in lost)
    assert results[1].startswith("lost -1") and results[4].startswith("lost -2")


def test_without_a_lost_rule_a_dead_worker_is_an_error_naming_the_item():
    import pytest

    from lookdev.errors import LookdevError
    from lookdev.batch.executor import Executor

    with pytest.raises(LookdevError, match="died while running 'b'"):
        Executor(jobs=2).map(_exit_on_negative, [1, -1], names=["a", "b"])


def test_a_dask_worker_that_dies_gives_its_item_a_result_and_the_run_goes_on():
    """In a fresh interpreter (Dask's IO loop is process-wide; see tests/reference/test_hostile_reference_batches.py):
    a task that ends its worker process on a LocalCluster is given up by the scheduler after its allowed failures
    (KilledWorker), gets the `lost` result as with local processes, and the other items finish; without `lost` it
    is an error naming the item."""
    pytest.importorskip("distributed")
    import os
    import subprocess
    from pathlib import Path

    code = (
        "import sys\n"
        "from lookdev.errors import LookdevError\n"
        "from lookdev.batch.executor import Executor\n"
        "sys.path.insert(0, sys.argv[1])\n"
        "from test_executor import _exit_on_negative\n"
        "ex = Executor(2, scheduler='local')\n"
        "print(ex.map(_exit_on_negative, [1, -1, 2, 3], names=list('abcd'), lost=lambda item, why: f'lost {item}: {why}'))\n"
        "try:\n"
        "    ex.map(_exit_on_negative, [5, -5], names=['e', 'f'])\n"
        "except LookdevError as exc:\n"
        "    print('error:', exc)\n")
    # one retry instead of Dask's three: each death is a worker restart
    env = {**os.environ, "DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "1"}
    done = subprocess.run([sys.executable, "-c", code, str(Path(__file__).parent)], capture_output=True, text=True,
                          timeout=300, env=env)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    results = eval(lines[-2])            # the printed list
    assert [results[i] for i in (0, 2, 3)] == [2, 4, 6]
    assert results[1].startswith("lost -1: the Dask worker process died while running 'b'")
    assert lines[-1].startswith("error: the Dask worker process died while running 'f'")
