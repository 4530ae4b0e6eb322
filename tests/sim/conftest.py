"""Fixtures of the drape tests (helpers in simcase.py, a name unique across the suite)."""

from __future__ import annotations

from pathlib import Path

import pytest

from d2gc.pattern.ir import Pattern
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
        pytest.fail(f"the packaged body mesh {BODY_OBJ} is missing (package data not installed?)")
    return BODY_OBJ


@pytest.fixture(scope="session")
def wp():
    """Warp, initialised, as the solver imports it (the tests that use it skip without warp and newton)."""
    pytest.importorskip("warp", reason="the solver needs warp-lang (pip install warp-lang==1.19.0)")
    pytest.importorskip("newton", reason="the solver needs newton (pip install newton==1.8.0)")
    from d2gc.sim import solver as S

    _, wp = S._import_newton()
    wp.init()
    return wp
