"""Parity of the upper garments (Shirt, FittedShirt) with GarmentCode on the reference corpus.

Compiles every corpus case with meta.upper set (random/ and sweep/), writes
``<out>/cand/<group>/<case>/specification.json`` beside a reference tree of links to the same
cases, and runs ../shared/tools/parity.py on each group. Also checks the cases GarmentCode could
not build (status ``exception``: d2gc must report an error, not a pattern) and, for the cases
GarmentCode marked ``self_intersecting``, whether d2gc's validator flags the same panels on
GarmentCode's output and on d2gc's.

Groups: ``<random|sweep>/<upper|upper+lower>/<sleeveless|sleeves>``; a design has sleeves when
either half has one (sleeve.sleeveless false and not a strapless fitted half).

    python bench/parity_upper.py [--program ENTRY.d2g] [--out DIR] [--only GROUP-PREFIX] [--quiet]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import yaml

from d2gc.compiler import gcjson
from d2gc.compiler.pipeline import compile_design
from d2gc.compiler.validate import validate_pattern
from d2gc.spec.body import read_body
from d2gc.spec.design import read_design
from d2gc.spec.source import load_path

SHARED = Path(__file__).resolve().parents[1] / ".." / "shared"
CORPUS = SHARED / "corpus"
PARITY = SHARED / "tools" / "parity.py"
BUILT = ("ok", "self_intersecting")


@dataclass(frozen=True)
class Case:
    path: Path
    source: str      # random | sweep
    status: str
    upper: str
    lower: bool
    sleeves: bool

    @property
    def name(self) -> str:
        return self.path.name

    @property
    def group(self) -> str:
        return f"{self.source}/{'upper+lower' if self.lower else 'upper'}/{'sleeves' if self.sleeves else 'sleeveless'}"


def _v(design: dict, path: str):
    node = design
    for key in path.split("."):
        node = node[key]
    return node["v"]


def _half_has_sleeve(design: dict, prefix: str, fitted: bool) -> bool:
    strapless = fitted and _v(design, prefix + "shirt.strapless")
    return not strapless and not _v(design, prefix + "sleeve.sleeveless")


def read_case(path: Path, source: str) -> Case | None:
    design = yaml.safe_load((path / "design.yaml").read_text())["design"]
    upper = _v(design, "meta.upper")
    if upper is None:
        return None
    meta = json.loads((path / "meta.json").read_text())
    fitted = upper == "FittedShirt"
    left = "left." if _v(design, "left.enable_asym") else ""
    sleeves = _half_has_sleeve(design, "", fitted) or _half_has_sleeve(design, left, fitted)
    lower = _v(design, "meta.wb") is not None or _v(design, "meta.bottom") is not None
    return Case(path, source, meta["status"], upper, lower, sleeves)


def corpus_cases() -> list[Case]:
    cases = []
    for source in ("random", "sweep"):
        for path in sorted((CORPUS / source).iterdir()):
            case = read_case(path, source)
            if case is not None:
                cases.append(case)
    return cases


def compile_case(case: Case, program: str | None):
    design_doc, _ = load_path(str(case.path / "design.yaml"))
    design, _ = read_design(design_doc)
    body_doc, _ = load_path(str(case.path / "body.yaml"))
    body, _ = read_body(body_doc)
    return compile_design(design, body, program=program, name=case.name)


def error_summary(diagnostics) -> str:
    errors = [d for d in diagnostics if d.severity.name == "ERROR" and d.code != "pattern-self-intersection"]
    return "; ".join(f"{d.code}: {d.message}" for d in errors[:2])


def flagged_panels(pattern) -> set[str]:
    found = set()
    for d in validate_pattern(pattern):
        if d.code == "pattern-self-intersection":
            found.add(d.ctx.get("panel") or d.message.split("'")[1])
    return found


def run(program: str | None, out: Path, only: str | None, quiet: bool) -> dict:
    cases = [c for c in corpus_cases() if only is None or c.group.startswith(only)]
    report: dict = {"groups": defaultdict(lambda: {"built": 0, "compiled": 0, "failures": []}),
                    "exceptions": [], "self_intersecting": [], "skipped": defaultdict(int)}
    for case in cases:
        if case.status not in BUILT and case.status != "exception":
            report["skipped"][case.status] += 1
            continue
        result = compile_case(case, program)
        if case.status == "exception":
            refused = result.pattern is None
            report["exceptions"].append((case.group, case.name, refused, error_summary(result.diagnostics)))
            continue
        group = report["groups"][case.group]
        group["built"] += 1
        (out / "ref" / case.group).mkdir(parents=True, exist_ok=True)
        link = out / "ref" / case.group / case.name
        if not link.exists():
            link.symlink_to(case.path.resolve())
        if result.pattern is None:
            group["failures"].append((case.name, "no pattern: " + error_summary(result.diagnostics)))
            continue
        group["compiled"] += 1
        target = out / "cand" / case.group / case.name
        target.mkdir(parents=True, exist_ok=True)
        (target / "specification.json").write_text(gcjson.dumps(result.pattern))
        if case.status == "self_intersecting":
            reference, _ = gcjson.read_pattern_file(str(case.path / "specification.json"))
            theirs = flagged_panels(reference) if reference is not None else set()
            ours = flagged_panels(result.pattern)
            report["self_intersecting"].append((case.group, case.name, sorted(theirs), sorted(ours)))
    for name, group in sorted(report["groups"].items()):
        ref_dir, cand_dir = out / "ref" / name, out / "cand" / name
        proc = subprocess.run([sys.executable, str(PARITY), "--dirs", str(ref_dir), str(cand_dir)],
                              capture_output=True, text=True)
        lines = proc.stdout.strip().splitlines()
        group["parity"] = lines[-1] if lines else proc.stderr.strip()[-300:]
        group["matched"] = _matched(group["parity"])
        group["mismatches"] = [line for line in lines[:-1]]
    return report


def _matched(line: str) -> int:
    try:
        return int(line.split("parity: ")[1].split("/")[0])
    except (IndexError, ValueError):
        return 0


def print_report(report: dict, quiet: bool) -> None:
    for name, group in sorted(report["groups"].items()):
        print(f"{name}: {group['matched']}/{group['built']} match GarmentCode "
              f"({group['compiled']} compiled)  [{group['parity']}]")
        if not quiet:
            for case, why in group["failures"]:
                print(f"    {case}: {why[:200]}")
            for line in group["mismatches"]:
                print(f"    {line[:240]}")
    refused = sum(1 for e in report["exceptions"] if e[2])
    print(f"GarmentCode exceptions refused with an error: {refused}/{len(report['exceptions'])}")
    if not quiet:
        for group, case, ok, why in report["exceptions"]:
            print(f"    {'ok ' if ok else 'BUILT'} {group} {case}: {why[:160]}")
    si = report["self_intersecting"]
    same = sum(1 for _, _, theirs, ours in si if theirs == ours)
    print(f"self-intersecting (GarmentCode): d2gc flags the same panels as on GarmentCode's output "
          f"in {same}/{len(si)}")
    if not quiet:
        for group, case, theirs, ours in si:
            mark = "same" if theirs == ours else "DIFF"
            print(f"    {mark} {group} {case}: GarmentCode output {theirs}; d2gc {ours}")
    print("skipped (GarmentCode built nothing):", dict(report["skipped"]))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--program", help="entry program instead of the built-in garment.d2g")
    parser.add_argument("--out", help="folder for the two case trees (default: a temporary one)")
    parser.add_argument("--only", help="only groups starting with this, e.g. random/upper/sleeveless")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    if not CORPUS.is_dir():
        print(f"no corpus at {CORPUS}")
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out) if args.out else Path(tmp)
        report = run(args.program, out, args.only, args.quiet)
        print_report(report, args.quiet)
    return 0


if __name__ == "__main__":
    sys.exit(main())
