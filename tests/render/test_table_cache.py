"""A model's pre-integrated table kept in the user cache (lookdev.render.resources.cached_table): a second read is
the cache's and identical to the builder's table, --no-cache builds it every time."""

from __future__ import annotations

import numpy as np
import pytest

from lookdev.environment import cache as env_cache
from lookdev.render.resources import cached_table
from lookdev.shading import ambient_brdf

BUILDER = "lookdev.shading.ambient_brdf:table"


@pytest.fixture
def builds(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    monkeypatch.delenv(env_cache.NO_CACHE_VARIABLE, raising=False)
    calls = []
    real = ambient_brdf.table

    def counting(*args, **kw):
        calls.append(1)
        return real(*args, **kw)

    monkeypatch.setattr(ambient_brdf, "table", counting)
    return calls


def test_a_second_read_is_the_cache_s_and_the_builder_s_table(builds, tmp_path):
    first = cached_table(BUILDER)
    second = cached_table(BUILDER)
    assert len(builds) == 1 and len(list((tmp_path / "xdg" / "lookdev").glob("table-*.bin"))) == 1
    expected = np.asarray(ambient_brdf.table(), np.float32)           # the builder's own, computed here
    assert first.dtype == second.dtype == np.float32 and np.array_equal(first, expected)
    assert np.array_equal(second, first)


def test_no_cache_builds_every_time(builds, monkeypatch):
    monkeypatch.setenv(env_cache.NO_CACHE_VARIABLE, "1")
    cached_table(BUILDER)
    cached_table(BUILDER)
    assert len(builds) == 2
