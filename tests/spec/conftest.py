"""Helpers for the spec tests: running `d2gc validate` in-process."""

from __future__ import annotations

import io
import json
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from d2gc.cli import run

REPO = Path(__file__).resolve().parents[2]
CASES = REPO / "tests" / "cases" / "inputs"


@dataclass(frozen=True)
class Validation:
    """One `d2gc validate --format json` run: exit code, parsed report, stderr, wall time."""

    exit_code: int
    report: dict | None
    stdout: str
    stderr: str
    seconds: float

    @property
    def diagnostics(self) -> list[dict]:
        if not self.report:
            return []
        return [d for f in self.report["files"] for d in f["diagnostics"]]


def validate(*paths: str | Path, extra: tuple[str, ...] = ()) -> Validation:
    out, err = io.StringIO(), io.StringIO()
    start = time.perf_counter()
    code = run(["validate", "--format", "json", *extra, *map(str, paths)], out, err)
    seconds = time.perf_counter() - start
    text = out.getvalue()
    return Validation(code, json.loads(text) if text.strip() else None, text, err.getvalue(), seconds)


@pytest.fixture(scope="session")
def validate_json():
    """`validate(*paths)` -> Validation, running the CLI in-process with StringIO streams."""
    # The first call imports every subcommand's modules; keep that out of the per-case timings.
    run(["explain", "--list"], io.StringIO(), io.StringIO())
    return validate
