#!/usr/bin/env python3
"""Parity of d2gc's sleeves with GarmentCode: every corpus case whose GarmentCode pattern has sleeve
panels (random/ and sweep/), compiled by d2gc into a temporary folder tree that mirrors the corpus,
then measured with ../shared/tools/parity.py --dirs (the sleeve allowance: sleeve, cuff and torso
panels may differ by up to 2 edges and 5 % area/perimeter, the stitch count by up to 4).

usage: python bench/parity_sleeves.py [--group random|sweep] [--limit N] [--keep DIR] [--program FILE]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT / ".." / "shared"
sys.path.insert(0, str(ROOT))


def sleeve_cases(group: str, status: str = "ok") -> list[Path]:
    """Corpus cases whose GarmentCode pattern has sleeve panels, with the given meta.json status
    ("ok": built cleanly; "self_intersecting": built, but GarmentCode flagged a panel)."""
    out = []
    for spec in sorted((SHARED / "corpus" / group).glob("*/specification.json")):
        if json.loads((spec.parent / "meta.json").read_text()).get("status") != status:
            continue
        panels = json.loads(spec.read_text())["pattern"]["panels"]
        if any("_sleeve_" in name for name in panels):
            out.append(spec.parent)
    return out


def compile_case(case: Path, program: str | None) -> tuple[str | None, str]:
    """(specification JSON text or None, the first error "code: message")."""
    from d2gc.compiler import gcjson
    from d2gc.compiler.pipeline import compile_design
    from d2gc.spec.body import read_body
    from d2gc.spec.design import read_design
    from d2gc.spec.source import load_path

    design, _ = read_design(load_path(str(case / "design.yaml"))[0])
    body, _ = read_body(load_path(str(case / "body.yaml"))[0])
    result = compile_design(design, body, program=program, name=case.name)
    if not result.ok:
        errors = [d for d in result.diagnostics if d.is_error]
        return None, f"{errors[0].code}: {errors[0].message}" if errors else "no pattern"
    return gcjson.dumps(result.pattern), ""


def run(group: str, limit: int | None, keep: Path | None, program: str | None) -> tuple[int, int, str]:
    cases = sleeve_cases(group)[:limit] if limit else sleeve_cases(group)
    with tempfile.TemporaryDirectory() as tmp:
        ref_root, cand_root = Path(tmp) / "ref", keep or Path(tmp) / "cand"
        failures = []
        start = time.perf_counter()
        for case in cases:
            (ref_root / case.name).mkdir(parents=True, exist_ok=True)
            (ref_root / case.name / "specification.json").write_bytes((case / "specification.json").read_bytes())
            text, why = compile_case(case, program)
            if text is None:
                failures.append(f"{case.name}: {why}")
                continue
            (cand_root / case.name).mkdir(parents=True, exist_ok=True)
            (cand_root / case.name / "specification.json").write_text(text)
        elapsed = time.perf_counter() - start
        report = subprocess.run([sys.executable, str(SHARED / "tools" / "parity.py"), "--dirs", str(ref_root),
                                 str(cand_root)], capture_output=True, text=True).stdout
    matched = int(report.rsplit("parity: ", 1)[1].split("/")[0]) if "parity: " in report else 0
    lines = [f"[{group}] {len(cases)} cases with sleeves, compiled in {elapsed:.1f} s"]
    lines += [f"  not compiled: {f}" for f in failures[:20]]
    lines.append(report.rstrip())
    lines.append(_self_intersecting(group, limit, program))
    return matched, len(cases), "\n".join(lines)


def _self_intersecting(group: str, limit: int | None, program: str | None) -> str:
    """GarmentCode's self-intersecting sleeved cases: does d2gc report the self-intersection?"""
    cases = sleeve_cases(group, "self_intersecting")[:limit] if limit else sleeve_cases(group, "self_intersecting")
    reported, other = 0, []
    for case in cases:
        text, why = compile_case(case, program)
        if text is None and why.startswith("pattern-self-intersection"):
            reported += 1
        else:
            other.append(f"{case.name}: {why or 'compiled without a self-intersection'}")
    lines = [f"  self-intersecting in GarmentCode: {reported}/{len(cases)} reported as pattern-self-intersection"]
    return "\n".join(lines + [f"    {x}" for x in other[:20]])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--group", choices=("random", "sweep"), action="append")
    parser.add_argument("--limit", type=int, default=None)
    parser.add_argument("--keep", type=Path, default=None, help="write d2gc's patterns here")
    parser.add_argument("--program", default=None, help="entry program (default: the built-in library)")
    args = parser.parse_args(argv)
    if not (SHARED / "corpus").is_dir():
        print("no ../shared/corpus next to the repository")
        return 1
    total_matched = total = 0
    for group in args.group or ["random", "sweep"]:
        matched, n, text = run(group, args.limit, args.keep and args.keep / group, args.program)
        print(text)
        total_matched, total = total_matched + matched, total + n
    print(f"sleeve parity: {total_matched}/{total}")
    return 0 if total_matched == total else 1


if __name__ == "__main__":
    sys.exit(main())
