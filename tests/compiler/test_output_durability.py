"""Which writes are synced to disk: the files a user authors are (a design written by normalize,
edit, design or fit survives a power cut whole); the files of a compile are build outputs, written
atomically but synced only when asked (``write_outputs(durable=True)``, ``d2gc compile --durable``)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from d2gc.files import writing
from d2gc.pattern.emit import write_outputs
from pattern_io_support import two_squares

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "pencil-skirt.yaml"


@pytest.fixture
def synced(monkeypatch) -> list[int]:
    """The descriptors os.fsync is called on (each still synced for real)."""
    calls: list[int] = []
    real = os.fsync

    def fsync(fd: int) -> None:
        calls.append(fd)
        real(fd)

    monkeypatch.setattr(writing.os, "fsync", fsync)
    return calls


def test_write_outputs_does_not_sync_by_default(tmp_path, synced):
    result = write_outputs(two_squares(), tmp_path / "out", ["json", "svg"])
    assert result.ok and len(result.written) == 2
    assert synced == []
    assert sorted(os.listdir(tmp_path / "out")) == ["two_pattern.svg", "two_specification.json"]  # no temporaries


def test_write_outputs_syncs_every_file_when_durable(tmp_path, synced):
    result = write_outputs(two_squares(), tmp_path / "out", ["json", "svg"], durable=True)
    assert result.ok and len(result.written) == 2
    assert len(synced) == 2


def test_the_same_bytes_either_way(tmp_path):
    quick = write_outputs(two_squares(), tmp_path / "a", ["json", "svg"])
    durable = write_outputs(two_squares(), tmp_path / "b", ["json", "svg"], durable=True)
    assert [p.read_bytes() for p in quick.written] == [p.read_bytes() for p in durable.written]


def test_write_file_syncs_by_default(tmp_path, synced):
    writing.write_file(tmp_path / "design.yaml", b"design: {}\n", folder=tmp_path)
    assert len(synced) == 1
    writing.write_file(tmp_path / "design.yaml", b"design: {}\n", folder=tmp_path, durable=False)
    assert len(synced) == 1


def test_compile_syncs_nothing_unless_durable(cli, tmp_path, synced):
    r = cli("compile", str(EXAMPLE), "-o", str(tmp_path / "quick"), "--format", "json,svg")
    assert r.code == 0, r.out + r.err
    assert len(list((tmp_path / "quick" / EXAMPLE.stem).iterdir())) == 3  # json, svg, the design record
    assert synced == []
    r = cli("compile", str(EXAMPLE), "-o", str(tmp_path / "durable"), "--format", "json,svg", "--durable")
    assert r.code == 0, r.out + r.err
    assert len(synced) == 3
    for name in os.listdir(tmp_path / "quick" / EXAMPLE.stem):
        assert (tmp_path / "quick" / EXAMPLE.stem / name).read_bytes() == \
            (tmp_path / "durable" / EXAMPLE.stem / name).read_bytes()


def test_a_design_the_user_writes_is_synced(cli, tmp_path, synced):
    target = tmp_path / "full.yaml"
    r = cli("normalize", str(EXAMPLE), "-o", str(target))
    assert r.code == 0, r.out + r.err
    assert "design:" in target.read_text(encoding="utf-8")
    assert len(synced) == 1


def test_compile_help_offers_durable(cli):
    r = cli("compile", "--help")
    assert "--durable" in r.out and "power cut" in " ".join(r.out.split())
