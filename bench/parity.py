"""Parity with GarmentCode over its reference corpus (../shared/corpus), by ../shared/tools/parity.py's measure.

    python bench/parity.py [--area corpus|bottoms|upper|sleeves] [--subset random|sweep] [--only GROUP,...]
                           [--program ENTRY.d2g] [--keep DIR] [--summary FILE] [--verbose]

An area picks the cases and the groups they are counted in:
  corpus   every case, grouped by subset
  bottoms  lower garments and waistbands without an upper garment, by garment type ("Pants", "FittedWB alone")
  upper    designs with an upper garment, by "<upper|upper+lower>/<sleeveless|sleeves>"
  sleeves  designs whose upper garment has a sleeve on either half, by upper garment
Each case GarmentCode built (status ok or self_intersecting) is compiled and validated and its pattern compared
with GarmentCode's specification.json (same panel names and edge counts, area and perimeter within 1 %,
translations within 1 cm, same stitch count; sleeved designs get the tool's sleeve allowance). When GarmentCode
marked a case self_intersecting (its own output is invalid), d2gc's pattern is compared whatever d2gc's validator
reports, and the panels that validator flags on GarmentCode's output and on d2gc's are listed side by side. A case
GarmentCode could not build (status exception) passes when d2gc refuses it with an error. Other statuses
(GarmentCode's sampler rejected the design) are counted as skipped. The deviations docs/deviations.md names
(EXPECTED_DIFFERENCES) pass as expected differences.

Prints matched/total per subset and group and the reason of each failure; --summary writes the same counts as
JSON. Exits 1 when a case fails, 2 without the corpus.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import yaml

from corpus_cases import CORPUS, SHARED, Case, cases, compile_result

from d2gc.pattern import gcjson
from d2gc.pattern.validate import validate_pattern

PARITY_TOOL = SHARED / "tools" / "parity.py"
SUBSETS = ("random", "sweep")
BUILT = ("ok", "self_intersecting")
REFUSED = ("exception",)
SELF_INTERSECTION = "pattern-self-intersection"

#: cases where d2gc differs from GarmentCode on purpose (docs/deviations.md names each): they pass as expected
#: differences, and a case listed here that matches again passes as a match
EXPECTED_DIFFERENCES = {
    "sweep_pencil_skirt.style_side_cut__SIGGRAPH_logo":
        "not supported: the side cut follows GarmentCode's SVG logo outline, which the corpus does not give",
    "dev_1243": "d2gc's hood self-intersects where GarmentCode's does not (the hood bottom curve is solved exactly)",
}


@dataclass(frozen=True)
class Garment:
    """What a case's design.yaml asks for (its meta choices and whether either half has a sleeve)."""
    upper: str | None
    bottom: str | None
    wb: str | None
    sleeves: bool


def _value(design: dict, path: str):
    node = design
    for key in path.split("."):
        node = node[key]
    return node["v"]


def _half_has_sleeve(design: dict, prefix: str, fitted: bool) -> bool:
    strapless = fitted and _value(design, prefix + "shirt.strapless")
    return not strapless and not _value(design, prefix + "sleeve.sleeveless")


def garment_of(case: Case) -> Garment:
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    design = yaml.load((case.folder / "design.yaml").read_text(), Loader=loader)["design"]
    upper = _value(design, "meta.upper")
    sleeves = False
    if upper is not None:
        fitted = upper == "FittedShirt"
        left = "left." if _value(design, "left.enable_asym") else ""
        sleeves = _half_has_sleeve(design, "", fitted) or _half_has_sleeve(design, left, fitted)
    return Garment(upper, _value(design, "meta.bottom"), _value(design, "meta.wb"), sleeves)


def _corpus_group(garment: Garment) -> str | None:
    return "all"


def _bottoms_group(garment: Garment) -> str | None:
    if garment.upper is not None or (garment.bottom is None and garment.wb is None):
        return None
    return garment.bottom if garment.bottom is not None else f"{garment.wb} alone"


def _upper_group(garment: Garment) -> str | None:
    if garment.upper is None:
        return None
    lower = garment.bottom is not None or garment.wb is not None
    return f"{'upper+lower' if lower else 'upper'}/{'sleeves' if garment.sleeves else 'sleeveless'}"


def _sleeves_group(garment: Garment) -> str | None:
    return garment.upper if garment.sleeves else None


#: area name -> the group of a case's garment in that area (None: not in the area)
AREAS: dict[str, Callable[[Garment], str | None]] = {
    "corpus": _corpus_group,
    "bottoms": _bottoms_group,
    "upper": _upper_group,
    "sleeves": _sleeves_group,
}


@dataclass(frozen=True)
class Entry:
    """One case of an area, with the group it is counted in."""
    case: Case
    group: str


def select(area: str, subsets=SUBSETS, only: tuple[str, ...] = ()) -> list[Entry]:
    """The cases of ``area`` GarmentCode built or crashed on; with ``only``, those whose group starts with one."""
    group_of = AREAS[area]
    out = []
    for case in cases(tuple(subsets), statuses=BUILT + REFUSED):
        group = group_of(garment_of(case))
        if group is not None and (not only or group.startswith(tuple(only))):
            out.append(Entry(case, group))
    return out


def load_tool():
    """GarmentCode's parity measure (../shared/tools/parity.py) as a module."""
    spec = importlib.util.spec_from_file_location("gc_parity", PARITY_TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@dataclass(frozen=True)
class Outcome:
    """How one case compared: ``verdict`` is match, mismatch, not-compiled, refused, built-what-garmentcode-could-not,
    crash, or expected-difference (a listed deviation)."""
    entry: Entry
    verdict: str
    detail: str
    seconds: float
    flagged: tuple[tuple[str, ...], tuple[str, ...]] | None = None  # (on GarmentCode's output, on d2gc's)

    @property
    def ok(self) -> bool:
        return self.verdict in ("match", "refused", "expected-difference")

    @property
    def flags_agree(self) -> bool:
        """d2gc's validator flags the same panels on both outputs (or the case is a listed deviation)."""
        same = self.flagged is None or self.flagged[0] == self.flagged[1]
        return same or self.entry.case.name in EXPECTED_DIFFERENCES


def error_text(diagnostics, skip: tuple[str, ...] = ()) -> str:
    """The first two errors as "code: message", leaving out the codes in ``skip``."""
    errors = [d for d in diagnostics if d.is_error and d.code not in skip]
    return "; ".join(f"{d.code}: {d.message}" for d in errors[:2]) or "no pattern"


def flagged_panels(diagnostics) -> tuple[str, ...]:
    return tuple(sorted({d.ctx.get("panel") or d.message.split("'")[1]
                         for d in diagnostics if d.code == SELF_INTERSECTION}))


def check(entry: Entry, tool, program: str | Path | None = None, keep: Path | None = None) -> Outcome:
    """Compile one case and compare it with GarmentCode's output (``keep``: write d2gc's specification there)."""
    case = entry.case
    started = time.perf_counter()
    result = compile_result(case, program)
    seconds = time.perf_counter() - started
    if case.status in REFUSED:
        verdict = "refused" if result.pattern is None else "built-what-garmentcode-could-not"
        return Outcome(entry, verdict, error_text(result.diagnostics), seconds)
    # GarmentCode's own output is invalid there: d2gc's pattern is compared whatever its validator says
    invalid_allowed = case.status == "self_intersecting"
    if result.pattern is None or (not invalid_allowed and any(d.is_error for d in result.diagnostics)):
        return Outcome(entry, "not-compiled", error_text(result.diagnostics), seconds)
    text = gcjson.dumps(result.pattern)
    if keep is not None:
        target = keep / case.subset / case.name / "specification.json"
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text)
    verdict = tool.compare(json.loads((case.folder / "specification.json").read_text()), json.loads(text))
    detail = "" if verdict["match"] else json.dumps({k: v for k, v in verdict.items() if k != "match"})
    flagged = None
    if case.status == "self_intersecting":
        reference, _ = gcjson.read_pattern_file(str(case.folder / "specification.json"))
        theirs = flagged_panels(validate_pattern(reference)) if reference is not None else ()
        flagged = (theirs, flagged_panels(result.diagnostics))
    return Outcome(entry, "match" if verdict["match"] else "mismatch", detail, seconds, flagged)


def expected(outcome: Outcome) -> Outcome:
    """A failure of a case listed in EXPECTED_DIFFERENCES, marked as the deviation it is."""
    reason = EXPECTED_DIFFERENCES.get(outcome.entry.case.name)
    if outcome.ok or reason is None:
        return outcome
    return replace(outcome, verdict="expected-difference", detail=f"{reason} ({outcome.verdict}: {outcome.detail})")


def run(area: str, subsets=SUBSETS, only: tuple[str, ...] = (), program: str | Path | None = None,
        keep: Path | None = None) -> list[Outcome]:
    tool = load_tool()
    return [expected(_check_guarded(entry, tool, program, keep)) for entry in select(area, subsets, only)]


def _check_guarded(entry: Entry, tool, program, keep) -> Outcome:
    try:
        return check(entry, tool, program, keep)
    except Exception as crash:  # a compiler bug is a failure of this case; the others still run
        return Outcome(entry, "crash", f"{type(crash).__name__}: {crash}", 0.0)


def summary(area: str, outcomes: list[Outcome], skipped: Counter) -> dict:
    """Counts per subset and group, the failures, and the self-intersection agreement, as plain data."""
    groups: dict[str, dict[str, int]] = {}
    for o in outcomes:
        tally = groups.setdefault(f"{o.entry.case.subset}/{o.entry.group}", Counter())
        tally[o.verdict] += 1
        tally["cases"] += 1
    flagged = [o for o in outcomes if o.flagged is not None]
    times = sorted(o.seconds for o in outcomes if o.seconds)
    return {
        "area": area,
        "cases": len(outcomes),
        "passed": sum(o.ok for o in outcomes),
        "groups": {name: dict(sorted(t.items())) for name, t in sorted(groups.items())},
        "by_garmentcode_status": _passed_by_status(outcomes),
        "failures": {f"{o.entry.case.subset}/{o.entry.case.name}": f"{o.verdict}: {o.detail}"
                     for o in outcomes if not o.ok},
        "self_intersecting_same_panels": [sum(o.flagged[0] == o.flagged[1] for o in flagged), len(flagged)],
        "expected_differences": {o.entry.case.name: o.detail or EXPECTED_DIFFERENCES[o.entry.case.name]
                                 for o in outcomes if _deviates(o)},
        "skipped_statuses": dict(sorted(skipped.items())),
        "compile_ms": {"median": round(times[len(times) // 2] * 1e3, 1), "max": round(times[-1] * 1e3, 1)}
        if times else {},
    }


def _deviates(outcome: Outcome) -> bool:
    """A listed deviation that shows: the case fails, or the two outputs' flagged panels differ."""
    flags_differ = outcome.flagged is not None and outcome.flagged[0] != outcome.flagged[1]
    listed = outcome.entry.case.name in EXPECTED_DIFFERENCES
    return listed and (outcome.verdict == "expected-difference" or flags_differ)


def _passed_by_status(outcomes: list[Outcome]) -> dict[str, list[int]]:
    """GarmentCode's status -> [passed, cases] (status ok: the strict parity figure docs/deviations.md gives)."""
    out: dict[str, list[int]] = {}
    for o in outcomes:
        tally = out.setdefault(o.entry.case.status, [0, 0])
        tally[0] += o.ok
        tally[1] += 1
    return dict(sorted(out.items()))


def format_report(outcomes: list[Outcome], verbose: bool = False) -> str:
    lines = []
    for o in outcomes:
        if not o.ok:
            detail = o.detail if verbose else o.detail[:260]
            lines.append(f"FAIL {o.entry.case.subset}/{o.entry.case.name} [{o.entry.group}] {o.verdict}: {detail}")
    for o in outcomes:
        if verbose and o.flagged is not None:
            mark = "same" if o.flagged[0] == o.flagged[1] else "DIFF"
            lines.append(f"  {mark} self-intersecting {o.entry.case.name}: on GarmentCode's output "
                         f"{list(o.flagged[0])}, on d2gc's {list(o.flagged[1])}")
    for subset in SUBSETS:
        mine = [o for o in outcomes if o.entry.case.subset == subset]
        if not mine:
            continue
        lines.append(f"{subset}: {sum(o.ok for o in mine)}/{len(mine)} cases pass")
        for group in sorted({o.entry.group for o in mine}):
            of_group = [o for o in mine if o.entry.group == group]
            verdicts = Counter(o.verdict for o in of_group)
            lines.append(f"  {group:28s} {sum(o.ok for o in of_group)}/{len(of_group)}  "
                         + ", ".join(f"{v} {n}" for v, n in sorted(verdicts.items())))
    for status, (passed, total) in _passed_by_status(outcomes).items():
        lines.append(f"GarmentCode status {status}: {passed}/{total} pass")
    flagged = [o for o in outcomes if o.flagged is not None]
    if flagged:
        same = sum(o.flagged[0] == o.flagged[1] for o in flagged)
        lines.append(f"self_intersecting in GarmentCode: d2gc flags the same panels on both outputs in "
                     f"{same}/{len(flagged)}")
    return "\n".join(lines)


def skipped_statuses(subsets) -> Counter:
    """GarmentCode statuses no area compares (the sampler rejected the design), with their counts."""
    return Counter(c.status for c in cases(tuple(subsets), statuses=None) if c.status not in BUILT + REFUSED)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--area", choices=sorted(AREAS), default="corpus")
    parser.add_argument("--subset", choices=SUBSETS, action="append", help="repeatable; default both")
    parser.add_argument("--only", default="", help="comma-separated group prefixes, e.g. SkirtCircle,FittedWB")
    parser.add_argument("--program", help="entry program to compile instead of the library's garment.d2g")
    parser.add_argument("--keep", type=Path, help="write d2gc's specifications here (<subset>/<case>/)")
    parser.add_argument("--summary", type=Path, help="write the counts and failures as JSON here")
    parser.add_argument("--verbose", action="store_true", help="every failure in full, every self-intersection")
    args = parser.parse_args(argv)
    if not CORPUS.is_dir() or not PARITY_TOOL.is_file():
        print(f"no corpus at {CORPUS} or no parity tool at {PARITY_TOOL}", file=sys.stderr)
        return 2
    subsets = tuple(args.subset or SUBSETS)
    only = tuple(x for x in args.only.split(",") if x)
    outcomes = run(args.area, subsets, only, args.program, args.keep)
    print(format_report(outcomes, args.verbose))
    if args.summary is not None:
        data = summary(args.area, outcomes, skipped_statuses(subsets))
        args.summary.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")
    return 0 if all(o.ok and o.flags_agree for o in outcomes) else 1


if __name__ == "__main__":
    sys.exit(main())
