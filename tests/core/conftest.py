from pathlib import Path

import pytest


REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared"


@pytest.fixture
def shared() -> Path:
    if not SHARED.is_dir():
        pytest.skip(f"reference material {SHARED} is absent (it is not part of a user's clone)")
    return SHARED


