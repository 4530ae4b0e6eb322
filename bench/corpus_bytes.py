"""Compile the whole reference corpus to files, to check that outputs are the same bytes everywhere.

    python bench/corpus_bytes.py OUT [--subset random|sweep] [--limit N] [--against MANIFEST]

Every case of ../shared/corpus (whatever GarmentCode's status) is compiled with its own body and written
as `d2gc compile` writes it: OUT/<subset>/<case>/<case>_specification.json, _pattern.svg, _pattern.dxf
(through the emitters, at their documented precision). A case that does not compile gets
OUT/<subset>/<case>/diagnostics.txt (code and message of each error) instead, so that a failure that
depends on the machine shows up too. OUT/MANIFEST.sha256 lists every file's SHA-256, sorted.

Compare two runs (another numpy/scipy, OPENBLAS_CORETYPE set or unset) with `diff -r OUT1 OUT2`, or with
`--against OUT1/MANIFEST.sha256`, which prints the files that differ and exits 1 if any do.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
import time
from pathlib import Path

from corpus_cases import Case, cases

from d2gc.pattern.emit import EMITTERS
from d2gc.pipeline import compile_design
from d2gc.diagnostics import has_errors
from d2gc.inputs.body import read_body
from d2gc.inputs.design import read_design
from d2gc.inputs.source import load_path

FORMATS = ("json", "svg", "dxf")
MANIFEST = "MANIFEST.sha256"


def case_files(case: Case) -> dict[str, bytes]:
    """File name -> bytes of one case's outputs (or of its error report)."""
    design_doc, design_problems = load_path(str(case.folder / "design.yaml"))
    body_doc, body_problems = load_path(str(case.folder / "body.yaml"))
    problems = list(design_problems) + list(body_problems)
    pattern = None
    if not has_errors(problems):
        design, design_problems = read_design(design_doc)
        body, body_problems = read_body(body_doc)
        problems += list(design_problems) + list(body_problems)
        if not has_errors(problems):
            result = compile_design(design, body, name=case.name)
            problems += list(result.diagnostics)
            pattern = result.pattern
    if pattern is None or has_errors(problems):
        lines = [f"{d.code}: {d.message}" for d in problems if d.is_error]
        return {"diagnostics.txt": ("\n".join(lines) + "\n").encode("utf-8")}
    emitted = [EMITTERS[f].emit(pattern) for f in FORMATS]
    return {e.file_name: e.data for e in emitted}


def write_corpus(out: Path, selected: list[Case]) -> list[tuple[str, str]]:
    """Write every case's files under ``out``; returns (sha256, relative path) per file."""
    entries = []
    for case in selected:
        folder = out / case.subset / case.name
        folder.mkdir(parents=True, exist_ok=True)
        for name, data in sorted(case_files(case).items()):
            (folder / name).write_bytes(data)
            entries.append((hashlib.sha256(data).hexdigest(), f"{case.subset}/{case.name}/{name}"))
    return sorted(entries, key=lambda e: e[1])


def read_manifest(path: Path) -> dict[str, str]:
    pairs = (line.split("  ", 1) for line in path.read_text().splitlines() if line)
    return {name: digest for digest, name in pairs}


def differing(ours: dict[str, str], theirs: dict[str, str]) -> list[str]:
    """Files whose hashes differ, or that only one side has."""
    return sorted(n for n in ours.keys() | theirs.keys() if ours.get(n) != theirs.get(n))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path, help="output folder (created)")
    parser.add_argument("--subset", choices=("random", "sweep"), action="append",
                        help="only this subset (repeatable; default both)")
    parser.add_argument("--limit", type=int, default=None, help="only the first N cases of each subset")
    parser.add_argument("--against", type=Path, help="a MANIFEST.sha256 of another run to compare with")
    args = parser.parse_args(argv)
    selected = []
    for subset in args.subset or ("random", "sweep"):
        selected += cases((subset,), statuses=None)[:args.limit]
    started = time.perf_counter()
    entries = write_corpus(args.out, selected)
    (args.out / MANIFEST).write_text("".join(f"{digest}  {name}\n" for digest, name in entries))
    failed = sum(1 for _, name in entries if name.endswith("/diagnostics.txt"))
    print(f"corpus bytes: {len(selected)} cases ({len(selected) - failed} compiled, {failed} with errors), "
          f"{len(entries)} files, {time.perf_counter() - started:.0f} s -> {args.out}")
    if args.against is None:
        return 0
    diff = differing(read_manifest(args.out / MANIFEST), read_manifest(args.against))
    print(f"against {args.against}: {len(diff)} differing files")
    for name in diff:
        print(f"    {name}")
    return 1 if diff else 0


if __name__ == "__main__":
    sys.exit(main())
