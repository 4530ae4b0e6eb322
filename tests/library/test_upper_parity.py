"""Parity of the upper garments with GarmentCode's own output (../shared/corpus).

Default: a sample of sleeveless upper-only designs (asymmetry, strapless, every collar
component, several necklines and armholes) compared with ../shared/tools/parity.py's measure
and, more strictly, vertex by vertex, plus two designs GarmentCode crashes on. The whole
corpus (with lower garments) runs as the slow test through bench/parity.py --area upper."""

import json
from pathlib import Path

import pytest

from d2gc.pattern import gcjson
from shared_data import shared_path

SHARED = shared_path()
ENTRY = Path(__file__).resolve().parent / "upper_only.d2g"

if not (SHARED / "corpus").is_dir():
    pytest.skip("../shared/corpus (GarmentCode's reference output) is not available", allow_module_level=True)


import corpus_cases  # noqa: E402 - bench/, on sys.path through tests/conftest.py
import parity as bench  # noqa: E402

parity = bench.load_tool()

SAMPLE = ["dev_1000", "dev_1006", "dev_1043", "dev_1101", "dev_1192", "dev_1207", "dev_1234", "dev_1255",
          "dev_1279", "dev_1284", "dev_1287"]
CRASHES = {"dev_1028": "neckline does not fit", "dev_1070": "armhole does not fit"}


def _stitch_set(spec):
    return sorted(tuple(sorted([(s[0]["panel"], s[0]["edge"]), (s[1]["panel"], s[1]["edge"])])) + (len(s) > 2,)
                  for s in spec["stitches"])


@pytest.mark.parametrize("name", SAMPLE)
def test_sample_matches_garmentcode(name):
    case = corpus_cases.case_at(SHARED / "corpus" / "random" / name)
    result = corpus_cases.compile_result(case, str(ENTRY))
    assert result.pattern is not None, bench.error_text(result.diagnostics, (bench.SELF_INTERSECTION,))
    mine = json.loads(gcjson.dumps(result.pattern))
    ref = json.loads((case.folder / "specification.json").read_text())
    verdict = parity.compare(ref, mine)
    assert verdict["match"], verdict
    for panel, theirs in ref["pattern"]["panels"].items():
        ours = mine["pattern"]["panels"][panel]
        assert len(ours["vertices"]) == len(theirs["vertices"])
        assert [e.get("label") for e in ours["edges"]] == [e.get("label") for e in theirs["edges"]]
        if "hood" in panel:
            continue  # GarmentCode's hood curve is a chaotic fit (docs/deviations.md)
        for p, q in zip(ours["vertices"], theirs["vertices"]):
            assert abs(p[0] - q[0]) < 1e-4 and abs(p[1] - q[1]) < 1e-4, (panel, p, q)
        for a, b in zip(ours["translation"], theirs["translation"]):
            assert abs(a - b) < 1e-4, panel
    assert _stitch_set(mine["pattern"]) == _stitch_set(ref["pattern"])


@pytest.mark.parametrize("name,reason", sorted(CRASHES.items()))
def test_designs_garmentcode_crashes_on_are_refused(name, reason):
    case = corpus_cases.case_at(SHARED / "corpus" / "random" / name)
    assert case.status == "exception"
    result = corpus_cases.compile_result(case, str(ENTRY))
    assert result.pattern is None
    assert any(d.code == "geometry-error" and reason in d.message for d in result.diagnostics)


@pytest.mark.slow
def test_whole_corpus_sleeveless_uppers(tmp_path):
    outcomes = bench.run("upper", keep=tmp_path)
    print(bench.format_report(outcomes, verbose=True))
    for o in outcomes:
        if "sleeveless" in o.entry.group:
            assert o.ok or "is not in the library yet" in o.detail, (o.entry.case.name, o.verdict, o.detail)
    assert all(o.verdict == "refused" for o in outcomes if o.entry.case.status == "exception")
    assert all(o.flags_agree for o in outcomes)
