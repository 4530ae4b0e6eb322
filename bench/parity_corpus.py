"""Parity with GarmentCode over the reference corpus (issue 4's measure), per subset.

    python bench/parity_corpus.py [--subset random|sweep] [--keep DIR]

Compiles every case GarmentCode built (status ok) into DIR/<subset>/<case>/<case>_specification.json and
runs ../shared/tools/parity.py --dirs against the corpus. Prints matched/total per subset and the reasons
of every failure (compile errors with their codes, then parity mismatches).
"""

from __future__ import annotations

import argparse
import collections
import subprocess
import sys
import tempfile
from pathlib import Path

from corpus_cases import CORPUS, SHARED, cases, compile_case


def run_subset(subset: str, out: Path) -> None:
    selected = cases((subset,))
    failed = collections.Counter()
    for case in selected:
        compiled = compile_case(case)
        if compiled.json_text is None:
            failed[", ".join(compiled.codes) or "no pattern"] += 1
            continue
        target = out / subset / case.name / f"{case.name}_specification.json"
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(compiled.json_text)
    built = len(selected) - sum(failed.values())
    print(f"[{subset}] compiled {built}/{len(selected)} of the cases GarmentCode built")
    for reason, count in failed.most_common():
        print(f"    {count:4d}  not compiled: {reason}")
    ref = out / f"ref_{subset}"
    ref.mkdir(parents=True, exist_ok=True)
    for case in selected:
        link = ref / case.name
        if not link.exists():
            link.symlink_to(case.folder)
    result = subprocess.run([sys.executable, str(SHARED / "tools" / "parity.py"), "--dirs", str(ref),
                             str(out / subset)], capture_output=True, text=True)
    print(result.stdout.strip())
    if result.returncode not in (0, 1):
        print(result.stderr.strip())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--subset", choices=("random", "sweep"), action="append")
    parser.add_argument("--keep", help="folder for the compiled cases (default: a temporary folder)")
    args = parser.parse_args()
    if not CORPUS.is_dir():
        sys.exit(f"the reference corpus {CORPUS} is not here")
    out = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="d2gc-parity-"))
    for subset in args.subset or ("random", "sweep"):
        run_subset(subset, out)


if __name__ == "__main__":
    main()
