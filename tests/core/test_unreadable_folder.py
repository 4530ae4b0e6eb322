"""A folder whose only file cannot be read is an I/O error (exit 2), never "0 files" and exit 0.

Root reads any file whatever its mode, so the denial is made by the operating system call the
safe-file layer opens files with (os.open), for the files of the folder only."""

from __future__ import annotations

import errno
import io
import os
from pathlib import Path

import pytest

from d2gc.cli.app import run

ROOT = Path(__file__).resolve().parents[2]
DESIGN = (ROOT / "examples" / "t-shirt.yaml").read_text()
PROGRAM = "fn f() -> count = 1\n"


@pytest.fixture
def unreadable(tmp_path, monkeypatch):
    """A folder ``locked/`` whose files every open refuses with EACCES."""
    folder = tmp_path / "locked"
    folder.mkdir()
    real_open = os.open

    def denying_open(path, *args, **kwargs):
        if os.path.abspath(os.fspath(path)).startswith(str(folder) + os.sep):
            raise PermissionError(errno.EACCES, "Permission denied", os.fspath(path))
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr(os, "open", denying_open)
    return folder


def _run(*argv: str) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    code = run(list(argv), out, err)
    return code, out.getvalue() + err.getvalue()


@pytest.mark.parametrize("command, name, text", [
    (("check",), "garment.d2g", PROGRAM),
    (("validate",), "design.yaml", DESIGN),
    (("lint",), "design.yaml", DESIGN),
    (("compile",), "design.yaml", DESIGN),
])
def test_only_file_unreadable_is_reported(unreadable, tmp_path, command, name, text):
    (unreadable / name).write_text(text)
    extra = ("-o", str(tmp_path / "out")) if command == ("compile",) else ()
    code, output = _run(*command, str(unreadable), *extra)
    assert code in (1, 2) and "file-unreadable" in output, output
    assert "0 files" not in output


def test_compile_reports_the_unreadable_design_beside_a_readable_one(unreadable, tmp_path, monkeypatch):
    (unreadable / "a.yaml").write_text(DESIGN)
    readable = tmp_path / "open"
    readable.mkdir()
    (readable / "b.yaml").write_text(DESIGN)
    code, output = _run("compile", str(unreadable), str(readable), "-o", str(tmp_path / "out"))
    assert code == 2 and "file-unreadable" in output and "a.yaml" in output
    assert (tmp_path / "out" / "b").is_dir()
