"""Parity of whole sleeved garments with GarmentCode's corpus, by ../shared/tools/parity.py's
measure (the sleeve allowance: sleeve, cuff and torso panels within 2 edges and 5 %, stitch count
within 4). A fast sample by default (one case per kind of sleeve), every sleeved corpus case with
status "ok" under -m slow; `python bench/parity.py --area sleeves` measures every sleeved case."""

import importlib.util
import json
from pathlib import Path

import pytest

from d2gc.pattern import gcjson
from d2gc.pipeline import compile_design
from d2gc.inputs.body import read_body
from d2gc.inputs.design import read_design
from d2gc.inputs.source import load_path
from shared_data import shared_path

SHARED = shared_path()
CORPUS = SHARED / "corpus"

# loose shirts (male body, standing shoulder, gathered cap; asymmetric halves; female body with a
# band-and-skirt cuff), fitted with a band cuff, asymmetric with skirt cuffs, and one-parameter sweeps
SAMPLE = ["random/dev_1017", "random/dev_1084", "random/dev_1124", "random/dev_1141", "random/dev_1202",
          "sweep/sweep_left.sleeve.length__1.15",
          "sweep/sweep_sleeve.standing_shoulder__True", "sweep/sweep_sleeve.connect_ruffle__2",
          "sweep/sweep_sleeve.connecting_width__2", "sweep/sweep_sleeve.cuff.type__CuffBandSkirt"]


def _parity():
    tool = SHARED / "tools" / "parity.py"
    if not tool.is_file():
        pytest.skip("../shared/tools/parity.py is not available")
    spec = importlib.util.spec_from_file_location("gc_parity", tool)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _sleeved_ok_cases() -> list[str]:
    out = []
    for spec in sorted(CORPUS.glob("*/*/specification.json")):
        if json.loads((spec.parent / "meta.json").read_text()).get("status") != "ok":
            continue
        if '_sleeve_f"' in spec.read_text():  # a panel named <tag>_sleeve_f (cheap at collection time)
            out.append(f"{spec.parent.parent.name}/{spec.parent.name}")
    return out


def _check(case: str):
    folder = CORPUS / case
    if not (folder / "specification.json").is_file():
        pytest.skip(f"corpus case {case} is not available")
    parity = _parity()
    design, _ = read_design(load_path(str(folder / "design.yaml"))[0])
    body, _ = read_body(load_path(str(folder / "body.yaml"))[0])
    result = compile_design(design, body, name=folder.name)
    assert result.ok, [f"{d.code}: {d.message}" for d in result.diagnostics if d.is_error]
    ours = json.loads(gcjson.dumps(result.pattern))
    theirs = json.loads((folder / "specification.json").read_text())
    report = parity.compare(theirs, ours)
    assert report["match"], report


@pytest.mark.parametrize("case", SAMPLE)
def test_sleeve_parity_sample(case):
    _check(case)


@pytest.mark.slow
@pytest.mark.parametrize("case", _sleeved_ok_cases() if CORPUS.is_dir() else [])
def test_sleeve_parity_corpus(case):
    _check(case)
