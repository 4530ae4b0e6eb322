"""Shared fixtures of the drape tests: corpus patterns as IR, the GarmentCode body mesh.

Patterns are read with the compiler's ``read_pattern`` when it exists; until then a small
private loader below turns GarmentCode JSON into the IR (tests only: the package itself
never reads pattern JSON on its own).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from d2gc.compiler.ir import Curvature, Edge, EdgeRef, Panel, Pattern, Stitch

SHARED = Path(__file__).resolve().parents[2] / ".." / "shared"
CORPUS = SHARED / "corpus"
BODY_OBJ = SHARED / "garmentcode" / "bodies" / "mean_all.obj"

# A plain straight skirt with a waistband and a fitted shirt with sleeves, both "ok".
SKIRT_CASE = "sweep/sweep_skirt.length__0.375"
SHIRT_CASE = "sweep/sweep_shirt.length__0.5"


def _curvature(doc):
    if doc is None:
        return None
    kind, params = doc["type"], doc["params"]
    if kind == "circle":
        return Curvature.circle(params[0], bool(params[1]), bool(params[2]))
    if kind == "quadratic":
        return Curvature.quadratic(*params[0])
    return Curvature.cubic(params[0], params[1])


def _private_read(doc: dict, name: str) -> Pattern:
    panels = []
    spec = doc["pattern"]
    order = spec.get("panel_order") or sorted(spec["panels"])
    for pname in order:
        p = spec["panels"][pname]
        edges = tuple(
            Edge(e["endpoints"][0], e["endpoints"][1], _curvature(e.get("curvature")), e.get("label"))
            for e in p["edges"]
        )
        panels.append(Panel(pname, tuple(tuple(map(float, v)) for v in p["vertices"]), edges,
                            tuple(map(float, p["translation"])), tuple(map(float, p["rotation"])),
                            p.get("label")))
    stitches = tuple(
        Stitch(EdgeRef(s[0]["panel"], s[0]["edge"]), EdgeRef(s[1]["panel"], s[1]["edge"]),
               len(s) > 2 and s[2] == "right_wrong")
        for s in spec["stitches"]
    )
    return Pattern(name, tuple(panels), stitches)


def load_case(case: str) -> Pattern:
    path = CORPUS / case / "specification.json"
    if not path.exists():
        pytest.skip(f"GarmentCode corpus case {case} not found under {CORPUS} (needs ../shared)")
    text = path.read_text()
    try:
        from d2gc.compiler.gcjson import read_pattern
    except ImportError:
        return _private_read(json.loads(text), case.split("/")[-1])
    pattern, diags = read_pattern(text, str(path))
    assert pattern is not None, diags
    return pattern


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
