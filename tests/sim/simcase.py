"""Helpers of the drape tests: where the reference corpus and the body mesh lie, corpus patterns read as IR
with the compiler's reader."""

from __future__ import annotations

from pathlib import Path

import pytest

from d2gc.pattern.gcjson import read_pattern
from d2gc.pattern.ir import Pattern
from d2gc.sim.bodymesh import default_body_path
from shared_data import shared_path

SHARED = shared_path()
CORPUS = SHARED / "corpus"
BODY_OBJ = default_body_path()  # GarmentCode's mean_all.obj, shipped with d2gc

# A straight skirt with a waistband, and a shirt with short sleeves: both GarmentCode "ok".
SKIRT_CASE = "sweep/sweep_skirt.length__0.375"
SHIRT_CASE = "sweep/sweep_shirt.length__2.0"
PANTS_CASE = "sweep/sweep_meta.bottom__Pants"


def load_case(case: str) -> Pattern:
    path = CORPUS / case / "specification.json"
    if not path.exists():
        pytest.skip(f"GarmentCode corpus case {case} not found under {CORPUS} (needs ../shared)")
    pattern, diags = read_pattern(path.read_text(), str(path))
    assert pattern is not None, diags
    return pattern
