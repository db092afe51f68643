"""The folder a batch run's workers share (lookdev/io/run_cache.py): an entry is built once and read by the others,
a worker waits for one being built instead of building it twice, and a claim whose builder is gone is taken
over."""

import os
import subprocess
import sys
import threading
import time

import pytest

from lookdev.io import run_cache


@pytest.fixture
def run_folder(tmp_path, monkeypatch):
    monkeypatch.setenv(run_cache.RUN_CACHE_VARIABLE, str(tmp_path))
    return tmp_path


def test_no_run_no_folder(monkeypatch):
    monkeypatch.delenv(run_cache.RUN_CACHE_VARIABLE, raising=False)
    assert run_cache.entry_path("chain", b"x") is None
    assert run_cache.shared(None, [1], lambda: [b"a"]) == [b"a"]


def test_built_once_then_read(run_folder):
    path = run_cache.entry_path("chain", b"texels", "settings")
    assert path.parent == run_folder and path != run_cache.entry_path("chain", b"texels", "other settings")
    assert run_cache.entry_path("chain", b"ab", "c") != run_cache.entry_path("chain", b"a", "bc")
    builds = []

    def build():
        builds.append(1)
        return [b"abc", b"de"]

    assert run_cache.shared(path, [3, 2], build) == [b"abc", b"de"]
    assert run_cache.shared(path, [3, 2], build) == [b"abc", b"de"] and len(builds) == 1
    assert not list(run_folder.glob("*.claim")) and not list(run_folder.glob(".entry-*"))
    # an entry of the wrong length is not read: built again and replaced
    assert run_cache.shared(path, [3, 3], lambda: [b"abc", b"def"]) == [b"abc", b"def"]
    assert path.read_bytes() == b"abcdef"


def test_a_worker_waits_for_the_entry_another_is_building(run_folder):
    path = run_cache.entry_path("chain", b"texels")
    path.with_suffix(".claim").write_text(str(os.getpid()))         # a live builder holds the claim

    def builder():
        time.sleep(0.3)
        path.write_bytes(b"built")
        path.with_suffix(".claim").unlink()

    thread = threading.Thread(target=builder)
    thread.start()
    t0 = time.perf_counter()
    assert run_cache.shared(path, [5], lambda: pytest.fail("built twice")) == [b"built"]
    thread.join()
    assert time.perf_counter() - t0 >= 0.25


def test_a_claim_whose_builder_is_gone_is_taken_over(run_folder):
    path = run_cache.entry_path("chain", b"texels")
    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    path.with_suffix(".claim").write_text(gone.stdout.strip())
    assert run_cache.shared(path, [2], lambda: [b"ok"]) == [b"ok"]
    assert path.read_bytes() == b"ok" and not path.with_suffix(".claim").exists()
