"""Reading a file resolves its path once (the checks before and after the open and the bytes kept
for excerpts share it), and still refuses what it refused: a link into /proc, a file swapped for
another while it was opened; the bytes recalled are the ones read, under any spelling of the path."""

from __future__ import annotations

import os

import pytest

from d2gc.files import reading
from d2gc.files.reading import FileRefused


def test_a_file_read_is_resolved_once_and_recalled_by_any_spelling(tmp_path, monkeypatch):
    target = tmp_path / "design.yaml"
    target.write_bytes(b"design: {}\n")
    (tmp_path / "link.yaml").symlink_to(target)
    resolved = []
    original = os.path.realpath

    def counting(path, *args, **kwargs):
        resolved.append(os.fspath(path))
        return original(path, *args, **kwargs)

    monkeypatch.setattr(reading.os.path, "realpath", counting)
    assert reading.read_file(tmp_path / "link.yaml", 1000) == b"design: {}\n"
    assert resolved == [str(tmp_path / "link.yaml")]
    monkeypatch.setattr(reading.os.path, "realpath", original)
    assert reading.recall(target) == b"design: {}\n"
    assert reading.recall(str(tmp_path / "." / "link.yaml")) == b"design: {}\n"


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="needs /proc")
def test_a_link_to_a_system_file_is_still_refused(tmp_path):
    (tmp_path / "body.yaml").symlink_to("/proc/self/status")
    with pytest.raises(FileRefused) as refused:
        reading.read_file(tmp_path / "body.yaml", 10**6)
    assert refused.value.code == "file-unreadable"


def test_a_file_swapped_while_it_was_opened_is_refused(tmp_path, monkeypatch):
    target, other = tmp_path / "design.yaml", tmp_path / "other.yaml"
    target.write_bytes(b"design: {}\n")
    other.write_bytes(b"design: {meta: {}}\n")
    original = os.open

    def swapping(path, *args, **kwargs):
        os.replace(other, target)  # another file takes the name between the stat and the open
        return original(path, *args, **kwargs)

    monkeypatch.setattr(reading.os, "open", swapping)
    with pytest.raises(FileRefused) as refused:
        reading.read_file(target, 1000)
    assert "changed while it was opened" in refused.value.message
