"""Atomic writes: readable like a plain open(), nothing left behind on failure, an existing file kept."""

import os

import pytest

from lookdev.io.atomic import atomic_target, write_text_atomic
from lookdev.errors import LookdevError


def test_permissions_follow_the_umask(tmp_path):
    path = tmp_path / "a.txt"
    write_text_atomic(path, "hello")
    mask = os.umask(0)
    os.umask(mask)
    assert path.read_text() == "hello"
    assert (path.stat().st_mode & 0o777) == (0o666 & ~mask)


def test_failure_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "a.txt"
    path.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_target(path) as tmp:
            tmp.write_text("half")
            raise RuntimeError("crash while writing")
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_missing_folder_is_a_clear_error(tmp_path):
    with pytest.raises(LookdevError, match="folder .* does not exist"):
        write_text_atomic(tmp_path / "no" / "a.txt", "x")
