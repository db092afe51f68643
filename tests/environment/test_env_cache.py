"""The user cache of environment-derived data (lookdev/environment/cache.py): a hit gives what a miss builds, a corrupt
entry is ignored and rebuilt, --no-cache writes nothing, the folder stays under its bound, concurrent writers
leave whole entries. Every test uses a cache folder of its own (XDG_CACHE_HOME)."""

from __future__ import annotations

import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

from lookdev.environment import cache as env_cache

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    monkeypatch.delenv(env_cache.NO_CACHE_VARIABLE, raising=False)
    return tmp_path / "xdg" / "lookdev"


def entries(folder: Path) -> list[Path]:
    return sorted(folder.glob("*.bin")) if folder.is_dir() else []


def sky(h=32, w=64):
    rng = np.random.default_rng(5)
    rad = (0.2 + rng.random((h, w, 3))).astype(np.float32)
    rad[4, 10] = 500.0                                   # a sun, so env_lights has a light to split off
    return rad


def test_the_folder_follows_xdg(cache):
    assert env_cache.folder() == cache


def test_a_hit_returns_what_the_miss_built_and_builds_nothing(cache):
    calls = []

    def build():
        calls.append(1)
        return [b"abc", b"defgh"]

    first = env_cache.cached("t", ["key"], [3, 5], build)
    second = env_cache.cached("t", ["key"], [3, 5], build)
    assert first == second == [b"abc", b"defgh"] and len(calls) == 1
    assert len(entries(cache)) == 1
    env_cache.cached("t", ["other key"], [3, 5], build)
    assert len(calls) == 2 and len(entries(cache)) == 2


@pytest.mark.parametrize("damage", ["flip a byte", "truncate", "empty"])
def test_a_corrupt_entry_is_ignored_and_rebuilt(cache, damage):
    env_cache.cached("t", ["key"], [4], lambda: [b"good"])
    (path,) = entries(cache)
    data = bytearray(path.read_bytes())
    if damage == "flip a byte":
        data[-1] ^= 0x01
    elif damage == "truncate":
        data = data[:-2]
    else:
        data = bytearray()
    path.write_bytes(bytes(data))
    rebuilt = []
    assert env_cache.cached("t", ["key"], [4], lambda: rebuilt.append(1) or [b"good"]) == [b"good"]
    assert rebuilt == [1]
    assert env_cache.read_entry(path, [4]) == [b"good"]           # and the entry is whole again


def test_no_cache_reads_and_writes_nothing(cache, monkeypatch):
    env_cache.cached("t", ["key"], [1], lambda: [b"a"])
    monkeypatch.setenv(env_cache.NO_CACHE_VARIABLE, "1")
    assert env_cache.cached("t", ["key"], [1], lambda: [b"b"]) == [b"b"]      # not read
    env_cache.cached("t", ["new"], [1], lambda: [b"c"])
    assert len(entries(cache)) == 1                                            # not written


def test_the_folder_is_bounded_least_recently_used_first(cache, monkeypatch):
    import os
    import time

    monkeypatch.setattr(env_cache, "MAX_BYTES", 3 * (1000 + 40) + 10)
    for i in range(3):
        env_cache.cached("t", [str(i)], [1000], lambda: [bytes(1000)])
    paths = {p.name: p for p in entries(cache)}
    old = time.time() - 100
    for i, p in enumerate(sorted(paths.values())):
        os.utime(p, (old + i, old + i))
    first = env_cache.entry_path("t", ["0"])
    env_cache.cached("t", ["0"], [1000], lambda: [bytes(1000)])               # a hit refreshes it
    env_cache.cached("t", ["3"], [1000], lambda: [bytes(1000)])               # over the bound: one goes
    left = entries(cache)
    assert len(left) == 3 and first in left and env_cache.entry_path("t", ["3"]) in left


def test_concurrent_writers_and_readers_see_whole_entries_or_none(cache):
    payload = [bytes(range(256)) * 64, b"x" * 12345]
    sizes = [len(c) for c in payload]
    path = env_cache.entry_path("t", ["shared"])
    seen, errors = [], []

    def writer():
        for _ in range(20):
            env_cache.write_entry(path, payload)

    def reader():
        for _ in range(200):
            got = env_cache.read_entry(path, sizes)
            if got is not None and got != payload:
                errors.append(got)
            seen.append(got is not None)

    threads = [threading.Thread(target=f) for f in (writer, writer, reader, reader)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and any(seen)
    assert not list(cache.glob(".entry-*"))                                    # no temporary file left


def test_sh_and_lights_hits_equal_misses(cache):
    from lookdev.environment.image import Environment
    from lookdev.render.resources import cached_lights, cached_sh

    env = Environment.from_array(sky(), "sky")
    miss_sh, miss_lights = cached_sh(env, 3), cached_lights(env.radiance)
    assert len(entries(cache)) == 2
    hit_sh, hit_lights = cached_sh(env, 3), cached_lights(env.radiance)
    np.testing.assert_array_equal(hit_sh, miss_sh)
    np.testing.assert_array_equal(hit_sh, env.sh_coefficients(3))
    assert miss_lights.count > 0
    for name in ("directions", "irradiance", "mask", "remainder"):
        np.testing.assert_array_equal(getattr(hit_lights, name), getattr(miss_lights, name))
    assert hit_lights.power == miss_lights.power


@pytest.mark.gpu
def test_prefiltered_chain_and_irradiance_table_hits_equal_misses(cache, gl_ctx, monkeypatch):
    from lookdev.render.env_maps import IrradianceMap
    from lookdev.environment.prefilter import level_sizes
    from lookdev.render.env_maps import PrefilteredEnvironment
    from lookdev.render.shaderlib import shared_cache

    programs = shared_cache(gl_ctx)
    radiance = sky()

    def chain_levels():
        env = PrefilteredEnvironment(gl_ctx, programs, radiance)
        try:
            return [env.chain.read(level=k) for k in range(1, len(level_sizes(env.layout)) + 1)]
        finally:
            env.release()

    def table():
        m = IrradianceMap(gl_ctx, programs, radiance)
        try:
            return m.read()
        finally:
            m.release()

    monkeypatch.setenv(env_cache.NO_CACHE_VARIABLE, "1")
    built_chain, built_table = chain_levels(), table()
    assert not entries(cache)
    monkeypatch.delenv(env_cache.NO_CACHE_VARIABLE)
    miss_chain, miss_table = chain_levels(), table()
    assert len(entries(cache)) == 2
    hit_chain, hit_table = chain_levels(), table()
    assert hit_chain == miss_chain == built_chain
    np.testing.assert_array_equal(hit_table, miss_table)
    np.testing.assert_array_equal(hit_table, built_table)


@pytest.mark.gpu
def test_render_no_cache_writes_nothing_and_a_warm_render_is_the_same_image(tmp_path):
    import os

    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "xdg")}
    common = [sys.executable, "-m", "lookdev", "render", "--size", "48x27"]

    def render(name, *extra):
        run = subprocess.run([*common, "--out", str(tmp_path / name), *extra], capture_output=True, text=True,
                             cwd=ROOT, env=env, timeout=300)
        assert run.returncode == 0, run.stderr
        return (tmp_path / name).read_bytes()

    uncached = render("a.png", "--no-cache")
    assert not (tmp_path / "xdg" / "lookdev").exists()         # (Mesa keeps its shader cache beside it)
    cold = render("b.png")
    assert entries(tmp_path / "xdg" / "lookdev")
    warm = render("c.png")
    assert uncached == cold == warm


def test_a_whole_entry_that_holds_no_arrays_is_rebuilt(cache):
    key = ["key"]
    env_cache.write_entry(env_cache.entry_path("t", key), [b"PK\x03\x04 not an npz"])
    assert env_cache.cached_arrays("t", key, lambda: {"a": np.arange(3)})["a"].tolist() == [0, 1, 2]
    assert env_cache.cached_arrays("t", key, lambda: {"a": np.zeros(1)})["a"].tolist() == [0, 1, 2]
