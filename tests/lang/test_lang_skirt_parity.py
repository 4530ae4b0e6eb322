"""Skirt2 + StraightWB, written in the garment language, against GarmentCode's own output.

Every corpus case with meta.bottom = Skirt2, no upper garment, a waistband the library has
(StraightWB or none) and status ok is compiled and compared with ../shared/tools/parity.py's
measure: same panel names, edge counts and stitch count, area and perimeter within 1 %,
translations within 1 cm.
"""

import importlib.util
import json
import re
from pathlib import Path

import pytest
import yaml

from d2gc.pattern import gcjson
from d2gc.pipeline import compile_design
from d2gc.inputs.body import default_body, read_body
from d2gc.inputs.design import default_design, read_design
from d2gc.inputs.source import load_path
from shared_data import shared_path

SHARED = shared_path()
CORPUS = SHARED / "corpus"
WAISTBANDS_WRITTEN = {"StraightWB", "FittedWB", None}


def _cases() -> list[Path]:
    if not CORPUS.is_dir():
        return []
    out = []
    for meta_file in sorted(CORPUS.glob("*/*/meta.json")):
        case = meta_file.parent
        if json.loads(meta_file.read_text()).get("status") != "ok" or not (case / "specification.json").is_file():
            continue
        text = (case / "design.yaml").read_text()
        if not re.search(r"^    bottom:\n      v: Skirt2$", text, re.M):
            continue  # a cheap filter before parsing the whole design
        meta = yaml.load(text,
                         Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))["design"]["meta"]
        if meta["upper"]["v"] is None and meta["wb"]["v"] in WAISTBANDS_WRITTEN:
            out.append(case)
    return out


CASES = _cases()


def _parity():
    spec = importlib.util.spec_from_file_location("parity", SHARED / "tools" / "parity.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _compile(case: Path):
    design, problems = read_design(load_path(str(case / "design.yaml"))[0])
    assert design is not None, problems
    body, problems = read_body(load_path(str(case / "body.yaml"))[0])
    assert body is not None, problems
    return compile_design(design, body)


@pytest.mark.skipif(not CASES, reason="../shared/corpus (GarmentCode's reference output) is not available")
def test_skirt2_cases_match_garmentcode():
    parity = _parity()
    failures = []
    for case in CASES:
        result = _compile(case)
        assert result.ok, (case.name, [d.message for d in result.diagnostics])
        candidate = json.loads(gcjson.dumps(result.pattern))
        reference = json.loads((case / "specification.json").read_text())
        report = parity.compare(reference, candidate)
        if not report["match"]:
            failures.append((case.name, report))
    print(f"Skirt2 parity: {len(CASES) - len(failures)}/{len(CASES)} corpus cases match")
    assert len(CASES) >= 20
    assert not failures, failures


@pytest.mark.skipif(not CASES, reason="../shared/corpus is not available")
def test_worked_example_numbers():
    """bottoms.md §11.4: mean_all, Skirt2 and StraightWB defaults."""
    case = next(c for c in CASES if c.name == "sweep_meta.bottom__Skirt2")
    pattern = _compile(case).pattern
    front = pattern.panel("skirt_front")
    assert front.translation == pytest.approx((-29.3787, 59.231, 25), abs=1e-3)
    assert front.vertices[2] == pytest.approx((58.757, 40.541), abs=1e-3)
    assert pattern.panel("wb_front").edges[2].label == "lower_interface"
    assert pattern.panel("skirt_back").label == "leg"
    assert len(pattern.stitches) == 6


def test_compiling_twice_gives_identical_bytes():
    design = default_design().with_values({"meta.bottom": "Skirt2", "meta.wb": "StraightWB", "meta.upper": None})
    first = gcjson.dumps(compile_design(design, default_body()).pattern)
    second = gcjson.dumps(compile_design(design, default_body()).pattern)
    assert first == second


def test_every_panel_edge_and_stitch_points_into_the_program():
    design = default_design().with_values({"meta.bottom": "Skirt2", "meta.wb": "StraightWB", "meta.upper": None,
                                           "skirt.bottom_cut": 0.5})
    pattern = compile_design(design, default_body()).pattern
    for panel in pattern.panels:
        assert panel.provenance.file.endswith(".d2g") and panel.provenance.line
        assert all(e.provenance is not None and e.provenance.line for e in panel.edges)
    assert all(s.provenance is not None and s.provenance.file.endswith(".d2g") for s in pattern.stitches)
    assert len(pattern.panel("skirt_front").edges) == 6  # the slit splits both sides


def test_unsupported_option_is_a_diagnostic():
    # The SIGGRAPH logo's outline is not part of the construction notes: a clear failure, not a crash.
    design = default_design().with_values({"meta.bottom": "PencilSkirt", "meta.upper": None,
                                           "pencil-skirt.style_side_cut": "SIGGRAPH_logo"})
    result = compile_design(design, default_body())
    assert result.pattern is None
    assert [d.code for d in result.diagnostics] == ["eval-failed"]
