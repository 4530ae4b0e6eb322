"""Parity of the upper garments with GarmentCode's own output (../shared/corpus).

Default: a sample of sleeveless upper-only designs (asymmetry, strapless, every collar
component, several necklines and armholes) compared with ../shared/tools/parity.py's measure
and, more strictly, vertex by vertex, plus two designs GarmentCode crashes on. The whole
corpus (with lower garments) runs as the slow test through bench/parity_upper.py."""

import importlib.util
import json
import sys
from pathlib import Path

import pytest

from d2gc.compiler import gcjson

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT / ".." / "shared"
ENTRY = Path(__file__).resolve().parent / "upper_only.d2g"

if not (SHARED / "corpus").is_dir():
    pytest.skip("../shared/corpus (GarmentCode's reference output) is not available", allow_module_level=True)


def _load(name, path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


parity = _load("gc_parity", SHARED / "tools" / "parity.py")
bench = _load("parity_upper", ROOT / "bench" / "parity_upper.py")

SAMPLE = ["dev_1000", "dev_1006", "dev_1043", "dev_1101", "dev_1192", "dev_1207", "dev_1234", "dev_1255",
          "dev_1279", "dev_1284", "dev_1287"]
CRASHES = {"dev_1028": "neckline does not fit", "dev_1070": "armhole does not fit"}


def _stitch_set(spec):
    return sorted(tuple(sorted([(s[0]["panel"], s[0]["edge"]), (s[1]["panel"], s[1]["edge"])])) + (len(s) > 2,)
                  for s in spec["stitches"])


@pytest.mark.parametrize("name", SAMPLE)
def test_sample_matches_garmentcode(name):
    case = bench.read_case(SHARED / "corpus" / "random" / name, "random")
    result = bench.compile_case(case, str(ENTRY))
    assert result.pattern is not None, bench.error_summary(result.diagnostics)
    mine = json.loads(gcjson.dumps(result.pattern))
    ref = json.loads((case.path / "specification.json").read_text())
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
    case = bench.read_case(SHARED / "corpus" / "random" / name, "random")
    assert case.status == "exception"
    result = bench.compile_case(case, str(ENTRY))
    assert result.pattern is None
    assert any(d.code == "geometry-error" and reason in d.message for d in result.diagnostics)


@pytest.mark.slow
def test_whole_corpus_sleeveless_uppers(tmp_path):
    report = bench.run(None, tmp_path, None, True)
    bench.print_report(report, False)
    for name, group in report["groups"].items():
        if "sleeveless" in name:
            missing_lower = [c for c, why in group["failures"] if "is not in the library yet" in why]
            assert group["matched"] + len(missing_lower) == group["built"], name
    assert all(refused for _, _, refused, _ in report["exceptions"])
    assert all(theirs == ours for _, _, theirs, ours in report["self_intersecting"])
