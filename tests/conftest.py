"""Fixtures shared by every test folder."""

import io

import pytest

from d2gc.cli import run


class CliResult:
    """What one `d2gc` invocation returned and printed."""

    def __init__(self, code: int, out: str, err: str):
        self.code, self.out, self.err = code, out, err


@pytest.fixture
def cli():
    """Run the CLI in-process with captured streams: ``cli("validate", path)``."""
    def invoke(*argv: str) -> CliResult:
        out, err = io.StringIO(), io.StringIO()
        code = run(list(argv), out, err)
        return CliResult(code, out.getvalue(), err.getvalue())
    return invoke
