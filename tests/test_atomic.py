"""Atomic writes (``crane_rl.util.atomic``): all files or none, no temporary left, readable results."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from crane_rl.util.atomic import write_file, write_files


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def test_a_failed_write_touches_no_target_and_leaves_no_temporary(tmp_path):
    first, blocker = tmp_path / "a.csv", tmp_path / "not-a-folder"
    first.write_text("old a")
    blocker.write_text("")
    with pytest.raises(OSError):
        write_files([(first, "new a"), (blocker / "b.json", "b")])  # the second cannot be created
    assert first.read_text() == "old a"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "not-a-folder"]


def test_text_is_written_as_utf8_without_newline_translation(tmp_path):
    path = tmp_path / "sub" / "r.csv"
    write_file(path, "a,b\r\nü,1\n")
    assert path.read_bytes() == "a,b\r\nü,1\n".encode()


def test_a_new_file_gets_the_umask_permissions_not_mkstemps_0600(tmp_path):
    old = os.umask(0o022)
    try:
        write_file(tmp_path / "new.json", "{}")
    finally:
        os.umask(old)
    assert _mode(tmp_path / "new.json") == 0o644  # readable by the other users of a shared results folder


def test_a_replaced_file_keeps_its_permissions(tmp_path):
    path = tmp_path / "kept.json"
    path.write_text("{}")
    path.chmod(0o640)
    write_file(path, b"[]")
    assert path.read_bytes() == b"[]" and _mode(path) == 0o640
