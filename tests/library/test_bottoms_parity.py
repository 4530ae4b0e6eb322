"""Parity of the bottoms library with GarmentCode's own output (corpus/random and corpus/sweep).

Every corpus case GarmentCode built whose garment is a lower garment and/or a waistband (no
upper garment) is compiled and compared with the shared parity measure (tools/parity.py: panel
names, edge counts, stitch count, area and perimeter within 1 %, translations within 1 cm).
By default a small sample (the first cases of each garment type); the full set is ``slow``.
"""

import importlib.util
from collections import defaultdict
from pathlib import Path

import pytest

SHARED = Path(__file__).resolve().parents[2] / ".." / "shared"
BENCH = Path(__file__).resolve().parents[2] / "bench" / "parity_bottoms.py"

#: cases GarmentCode built that d2gc knowingly does not reproduce, with the reason
EXPECTED_DIFFERENCES = {
    "sweep_pencil_skirt.style_side_cut__SIGGRAPH_logo":
        "the SIGGRAPH logo side cut needs GarmentCode's SVG outline, which the reference does not give; "
        "d2gc reports eval-failed with that explanation",
}

#: the evaluator's design-path aliases miss nested hyphenated groups (flare-skirt.skirt-many-panels);
#: while that is so, SkirtManyPanels cases fail with this diagnostic (fix belongs to evaluate.design_path)
ALIAS_BUG = "design.flare-skirt.skirt_many_panels is not a design parameter"

SAMPLE_PER_TYPE = 2
MANY_PANELS_ENTRY = Path(__file__).resolve().parent / "bottoms_many_panels_entry.d2g"


def _bench():
    if not (SHARED / "corpus").is_dir() or not (SHARED / "tools" / "parity.py").is_file():
        pytest.skip(f"no GarmentCode corpus or parity tool at {SHARED} (a clone without shared/)")
    spec = importlib.util.spec_from_file_location("parity_bottoms", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _run(cases, program=None):
    bench = _bench()
    parity = bench.load_parity()
    tally = defaultdict(lambda: [0, 0])
    failures = []
    for corpus, case, kind in cases:
        if case.name in EXPECTED_DIFFERENCES:
            continue
        result, error, _ = bench.run_case(case, None, parity, program)
        ok = result is not None and result["match"]
        tally[(corpus, kind)][0] += ok
        tally[(corpus, kind)][1] += 1
        if not ok:
            failures.append((case.name, error or {k: v for k, v in result.items() if k != "match"}))
    for corpus in ("random", "sweep"):
        rows = {k: v for (c, k), v in tally.items() if c == corpus}
        if rows:
            print(f"{corpus}: {sum(v[0] for v in rows.values())}/{sum(v[1] for v in rows.values())} match: "
                  + ", ".join(f"{k} {m}/{t}" for k, (m, t) in sorted(rows.items())))
    return failures


def _sample(cases):
    seen = defaultdict(int)
    out = []
    for corpus, case, kind in cases:
        if seen[(corpus, kind)] < SAMPLE_PER_TYPE and case.name not in EXPECTED_DIFFERENCES:
            seen[(corpus, kind)] += 1
            out.append((corpus, case, kind))
    return out


def test_bottoms_sample_matches_garmentcode():
    bench = _bench()
    cases = _sample([c for c in bench.select_cases() if c[2] != "SkirtManyPanels"])
    kinds = {kind for _, _, kind in cases}
    assert {"SkirtCircle", "AsymmSkirtCircle", "PencilSkirt", "Pants", "GodetSkirt", "SkirtLevels"} <= kinds
    failures = _run(cases)
    assert not failures, failures


def test_many_panels_sample_matches_garmentcode():
    bench = _bench()
    cases = _sample(bench.select_cases(only=("SkirtManyPanels",)))
    assert cases
    failures = _run(cases, MANY_PANELS_ENTRY)
    assert not failures, failures


@pytest.mark.slow
def test_all_bottoms_cases_match_garmentcode():
    bench = _bench()
    cases = bench.select_cases()
    assert len(cases) > 150
    failures = _run([c for c in cases if c[2] != "SkirtManyPanels"])
    failures += _run([c for c in cases if c[2] == "SkirtManyPanels"], MANY_PANELS_ENTRY)
    assert not failures, failures


def test_expected_differences_are_corpus_cases_garmentcode_built():
    _bench()
    for name in EXPECTED_DIFFERENCES:
        assert (SHARED / "corpus" / "sweep" / name / "specification.json").is_file(), name
