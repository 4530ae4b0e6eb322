"""Fixtures of the drape tests (helpers in simcase.py, a name unique across the suite)."""

from __future__ import annotations

from pathlib import Path

import pytest

from d2gc.compiler.ir import Pattern
from simcase import BODY_OBJ, SHIRT_CASE, SKIRT_CASE, load_case


@pytest.fixture(scope="session")
def skirt_pattern() -> Pattern:
    return load_case(SKIRT_CASE)


@pytest.fixture(scope="session")
def shirt_pattern() -> Pattern:
    return load_case(SHIRT_CASE)


@pytest.fixture(scope="session")
def body_obj_path() -> Path:
    if not BODY_OBJ.exists():
        pytest.skip(f"GarmentCode body mesh not found at {BODY_OBJ} (needs ../shared)")
    return BODY_OBJ
