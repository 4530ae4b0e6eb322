"""Where GarmentCode's reference material lies for the tests that compare with it.

The material (GarmentCode's data, bodies, designs, the reference corpus and its parity tool) sits in
``../shared`` beside the repository in the project's workspace and CI; a user's clone does not have it,
and the tests that need it skip, saying so. This module is the only place that knows the path: test
modules import ``shared_path`` for module-level constants, tests take the ``shared`` fixture of
tests/conftest.py, which skips when the material is absent.
"""

from __future__ import annotations

from pathlib import Path

import pytest

#: ../shared, beside the repository root.
SHARED = (Path(__file__).resolve().parents[1].parent / "shared").resolve()

ABSENT_REASON = f"GarmentCode's reference material is not at {SHARED} (only the workspace and CI have it)"


def shared_path(*parts: str) -> Path:
    """A path inside ../shared (which may not exist: check it, or use :func:`require_shared`)."""
    return SHARED.joinpath(*parts)


def require_shared(*parts: str) -> Path:
    """A path inside ../shared that must exist; skips the calling test, with the reason, when it does not."""
    path = shared_path(*parts)
    if not path.exists():
        pytest.skip(f"{path} is absent: {ABSENT_REASON}")
    return path
