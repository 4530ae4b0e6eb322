"""Parity of the bottoms library with GarmentCode's own output (corpus/random and corpus/sweep).

Every corpus case GarmentCode built whose garment is a lower garment and/or a waistband (no
upper garment) is compiled and compared with the shared parity measure (tools/parity.py: panel
names, edge counts, stitch count, area and perimeter within 1 %, translations within 1 cm).
By default a small sample (the first cases of each garment type); the full set is ``slow``.
"""

from collections import defaultdict
from pathlib import Path

import pytest

from shared_data import shared_path

SHARED = shared_path()

#: cases GarmentCode built that d2gc knowingly does not reproduce, with the reason
EXPECTED_DIFFERENCES = {
    "sweep_pencil_skirt.style_side_cut__SIGGRAPH_logo":
        "the SIGGRAPH logo side cut needs GarmentCode's SVG outline, which the reference does not give; "
        "d2gc reports eval-failed with that explanation",
}

SAMPLE_PER_TYPE = 2
MANY_PANELS_ENTRY = Path(__file__).resolve().parent / "bottoms_many_panels_entry.d2g"


def _bench():
    if not (SHARED / "corpus").is_dir() or not (SHARED / "tools" / "parity.py").is_file():
        pytest.skip(f"no GarmentCode corpus or parity tool at {SHARED} (a clone without shared/)")
    import parity  # bench/parity.py, on sys.path through tests/conftest.py
    return parity


def _run(cases, program=None):
    bench = _bench()
    tool = bench.load_tool()
    tally = defaultdict(lambda: [0, 0])
    failures = []
    for entry in cases:
        if entry.case.name in EXPECTED_DIFFERENCES:
            continue
        outcome = bench.check(entry, tool, program)
        tally[(entry.case.subset, entry.group)][0] += outcome.ok
        tally[(entry.case.subset, entry.group)][1] += 1
        if not outcome.ok:
            failures.append((entry.case.name, f"{outcome.verdict}: {outcome.detail}"))
    for corpus in ("random", "sweep"):
        rows = {k: v for (c, k), v in tally.items() if c == corpus}
        if rows:
            print(f"{corpus}: {sum(v[0] for v in rows.values())}/{sum(v[1] for v in rows.values())} match: "
                  + ", ".join(f"{k} {m}/{t}" for k, (m, t) in sorted(rows.items())))
    return failures


def _sample(cases):
    seen = defaultdict(int)
    out = []
    for entry in cases:
        key = (entry.case.subset, entry.group)
        if seen[key] < SAMPLE_PER_TYPE and entry.case.name not in EXPECTED_DIFFERENCES:
            seen[key] += 1
            out.append(entry)
    return out


def test_bottoms_sample_matches_garmentcode():
    bench = _bench()
    cases = _sample([e for e in bench.select("bottoms") if e.group != "SkirtManyPanels"])
    kinds = {e.group for e in cases}
    assert {"SkirtCircle", "AsymmSkirtCircle", "PencilSkirt", "Pants", "GodetSkirt", "SkirtLevels"} <= kinds
    failures = _run(cases)
    assert not failures, failures


def test_many_panels_sample_matches_garmentcode():
    bench = _bench()
    cases = _sample(bench.select("bottoms", only=("SkirtManyPanels",)))
    assert cases
    failures = _run(cases, MANY_PANELS_ENTRY)
    assert not failures, failures


@pytest.mark.slow
def test_all_bottoms_cases_match_garmentcode():
    bench = _bench()
    cases = bench.select("bottoms")
    assert len(cases) > 150
    failures = _run([e for e in cases if e.group != "SkirtManyPanels"])
    failures += _run([e for e in cases if e.group == "SkirtManyPanels"], MANY_PANELS_ENTRY)
    assert not failures, failures


def test_expected_differences_are_corpus_cases_garmentcode_built():
    _bench()
    for name in EXPECTED_DIFFERENCES:
        assert (SHARED / "corpus" / "sweep" / name / "specification.json").is_file(), name
