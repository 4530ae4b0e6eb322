"""Fixtures shared by every test folder."""

import io
import sys
from pathlib import Path

import pytest

from d2gc.cli import run
from shared_data import require_shared  # tests/ is on sys.path: conftest.py's folder

# the benchmarks' modules (bench/*.py import each other by plain name, as when run as scripts)
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))


class CliResult:
    """What one `d2gc` invocation returned and printed."""

    def __init__(self, code: int, out: str, err: str):
        self.code, self.out, self.err = code, out, err


@pytest.fixture(autouse=True, scope="session")
def _session_library_cache(tmp_path_factory):
    """The tests neither read nor fill the user's library cache (~/.cache/d2gc): the session
    has its own (d2gc.lang.library_cache), which subprocesses inherit through the environment."""
    patch = pytest.MonkeyPatch()
    patch.setenv("D2GC_CACHE_DIR", str(tmp_path_factory.mktemp("d2gc-library-cache")))
    yield
    patch.undo()


@pytest.fixture
def cli():
    """Run the CLI in-process with captured streams: ``cli("validate", path)``."""
    def invoke(*argv: str) -> CliResult:
        out, err = io.StringIO(), io.StringIO()
        code = run(list(argv), out, err)
        return CliResult(code, out.getvalue(), err.getvalue())
    return invoke


@pytest.fixture(scope="session")
def shared() -> Path:
    """GarmentCode's reference material (../shared); the test is skipped, with the reason, without it."""
    require_shared("garmentcode")
    return require_shared()
