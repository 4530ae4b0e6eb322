"""The safe-file layer (:mod:`d2gc.files.reading`) as diagnostics: what every reader of
designs, bodies, programs and pattern files calls."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterable

from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.files import reading
from d2gc.files.reading import FileRefused

#: codes that mean the file system, not the content, is at fault (exit code 2)
IO_CODES = frozenset({"file-not-found", "file-unreadable"})


def refused_diagnostic(refusal: FileRefused) -> Diagnostic:
    return make(refusal.code, refusal.message, Location(file=refusal.path), **refusal.ctx)


def read_checked(path: str | os.PathLike, limit: int) -> tuple[bytes | None, list[Diagnostic]]:
    """A regular file's bytes within ``limit``, or None and the diagnostic why not."""
    try:
        return reading.read_file(path, limit), []
    except FileRefused as refusal:
        return None, [refused_diagnostic(refusal)]


def scan(root: str | os.PathLike, suffixes: Iterable[str]) -> tuple[list[Path], list[Diagnostic]]:
    """The files of ``root`` with these suffixes, and a diagnostic for each one refused."""
    found = reading.scan_folder(root, suffixes)
    return list(found.files), [refused_diagnostic(r) for r in found.refused]


def excerpt_text(path: str | os.PathLike | None) -> str | None:
    """The text of ``path`` as it was read in this run, for a diagnostic's excerpt; None when it
    was not read (the file is never opened again: it may have changed, or the name may now
    name another file)."""
    if not path:
        return None
    raw = reading.recall(path)
    if raw is None:
        return None
    return raw.decode("utf-8-sig", errors="replace")
