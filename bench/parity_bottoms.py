"""Parity of the bottoms library (skirts, pants, waistbands, cuffs) with GarmentCode's corpus.

Compiles every corpus case whose garment is a lower garment (no upper garment) built by
GarmentCode, from both corpus/random and corpus/sweep, writes ``<case>/specification.json``
into a temporary folder tree mirroring the corpus, compares each case with the shared parity
measure (/work/shared/tools/parity.py) and prints matched/total per garment type, per corpus,
with the reason of every failure.

    python bench/parity_bottoms.py [--only SkirtCircle,FittedWB] [--keep DIR] [--corpus random|sweep]

The case selection and comparison are importable (``select_cases``, ``run_case``) for the tests.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import yaml

SHARED = Path(__file__).resolve().parents[1] / ".." / "shared"
CORPUS = SHARED / "corpus"
PARITY_TOOL = SHARED / "tools" / "parity.py"

#: the lower garments and waistbands this library covers
BOTTOMS = ("SkirtCircle", "AsymmSkirtCircle", "Skirt2", "SkirtManyPanels", "PencilSkirt", "GodetSkirt",
           "SkirtLevels", "Pants")
BANDS = ("StraightWB", "FittedWB")
BUILT = ("ok", "self_intersecting")


def load_parity():
    spec = importlib.util.spec_from_file_location("gc_parity", PARITY_TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _read(case: Path):
    from d2gc.spec.body import read_body
    from d2gc.spec.design import read_design
    from d2gc.spec.source import load_path

    ddoc, _ = load_path(str(case / "design.yaml"))
    bdoc, _ = load_path(str(case / "body.yaml"))
    design, _ = read_design(ddoc)
    body, _ = read_body(bdoc)
    return design, body


#: sweep parameters whose base garment is a lower garment or a waistband
SWEEP_GROUPS = ("skirt.", "flare-skirt.", "godet-skirt.", "pencil-skirt.", "levels-skirt.", "pants.",
                "waistband.", "meta.bottom", "meta.wb", "meta.upper")


def garment_type(upper, bottom, wb) -> str:
    """The bucket a case is reported under: its bottom, or its waistband when it has none."""
    kind = bottom if bottom is not None else (f"{wb} alone" if wb is not None else "empty")
    return f"{upper} + {kind}" if upper is not None else kind


def _meta_parts(case: Path, meta: dict) -> tuple:
    """(upper, bottom, wb): from meta.json for random cases, from the design for sweep cases."""
    if "bottom" in meta:
        return meta.get("upper"), meta.get("bottom"), meta.get("wb")
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    doc = yaml.load((case / "design.yaml").read_text(), Loader=loader)
    m = doc["design"]["meta"]
    return m["upper"]["v"], m["bottom"]["v"], m["wb"]["v"]


def select_cases(corpus: str | None = None, only: tuple[str, ...] = (), with_upper: bool = False
                 ) -> list[tuple[str, Path, str]]:
    """(corpus name, case folder, garment type) for every built case of a lower garment or
    waistband; with an upper garment too only if ``with_upper`` (reported as "<upper> + <type>").
    Random cases are picked by meta.json's upper/wb/bottom, sweep cases by their parameter."""
    out = []
    for name in ("random", "sweep"):
        if corpus and name != corpus:
            continue
        for case in sorted((CORPUS / name).iterdir()):
            meta = json.loads((case / "meta.json").read_text())
            if meta["status"] not in BUILT or not (case / "specification.json").is_file():
                continue
            if name == "sweep" and not (meta.get("param", "").startswith(SWEEP_GROUPS) or with_upper):
                continue
            upper, bottom, wb = _meta_parts(case, meta)
            if (upper is not None and not with_upper) or (bottom is None and wb is None):
                continue
            if only and bottom not in only and wb not in only:
                continue
            out.append((name, case, garment_type(upper, bottom, wb)))
    return out


def run_case(case: Path, out_root: Path | None, parity, program: str | Path | None = None
             ) -> tuple[dict | None, str | None, float]:
    """Compile one case; returns (parity result, error text, compile seconds).

    A pattern whose only errors are self-intersections is still compared when GarmentCode marked
    the case self-intersecting too (the issue asks for the diagnostic, on the right panel)."""
    from d2gc.compiler import gcjson
    from d2gc.compiler.pipeline import compile_design

    design, body = _read(case)
    t0 = time.perf_counter()
    result = compile_design(design, body, name=case.name, program=program)
    elapsed = time.perf_counter() - t0
    errors = [d for d in result.diagnostics if d.is_error]
    gc_status = json.loads((case / "meta.json").read_text())["status"]
    tolerated = gc_status == "self_intersecting" and all(d.code == "pattern-self-intersection" for d in errors)
    if result.pattern is None or (errors and not tolerated):
        first = errors[0] if errors else None
        text = f"{first.code}: {first.message} @ {first.location.file}:{first.location.line}" if first else "no pattern"
        return None, text, elapsed
    spec = gcjson.to_spec(result.pattern)
    if out_root is not None:
        folder = out_root / case.parent.name / case.name
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "specification.json").write_text(json.dumps(spec, indent=2))
    ref = json.loads((case / "specification.json").read_text())
    return parity.compare(ref, spec), None, elapsed


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="", help="comma-separated garment types (bottoms or waistbands)")
    ap.add_argument("--corpus", choices=("random", "sweep"))
    ap.add_argument("--keep", help="write the candidate tree here instead of a temporary folder")
    ap.add_argument("--with-upper", action="store_true",
                    help="also the cases with an upper garment (they depend on the upper-garment library)")
    ap.add_argument("--program", help="entry program to compile instead of the library's garment.d2g")
    ap.add_argument("--verbose", action="store_true", help="print every failure in full")
    args = ap.parse_args(argv)
    if not CORPUS.is_dir():
        print(f"no corpus at {CORPUS}")
        return 2
    parity = load_parity()
    only = tuple(x for x in args.only.split(",") if x)
    cases = select_cases(args.corpus, only, args.with_upper)
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(args.keep) if args.keep else Path(tmp)
        tally: dict[tuple[str, str], list[int]] = defaultdict(lambda: [0, 0])
        failures = []
        times = []
        for corpus, case, kind in cases:
            try:
                res, error, elapsed = run_case(case, root, parity, args.program)
            except Exception as crash:  # a compiler bug must not hide the other cases
                res, error, elapsed = None, f"crash: {type(crash).__name__}: {crash}", 0.0
            times.append(elapsed)
            ok = res is not None and res["match"]
            tally[(corpus, kind)][0] += ok
            tally[(corpus, kind)][1] += 1
            if not ok:
                why = error if error else json.dumps({k: v for k, v in res.items() if k != "match"})
                failures.append((corpus, kind, case.name, why))
        for corpus, kind, name, why in failures:
            print(f"FAIL {corpus}/{name} [{kind}]: {why if args.verbose else why[:260]}")
        print()
        for corpus in ("random", "sweep"):
            rows = sorted((k, v) for (c, k), v in tally.items() if c == corpus)
            if not rows:
                continue
            matched = sum(v[0] for _, v in rows)
            total = sum(v[1] for _, v in rows)
            print(f"{corpus}: {matched}/{total} cases match")
            for kind, (m, t) in rows:
                print(f"  {kind:18s} {m}/{t}")
        if times:
            times.sort()
            print(f"compile time: median {times[len(times) // 2] * 1000:.1f} ms, max {times[-1] * 1000:.1f} ms")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
