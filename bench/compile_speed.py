"""Compile time per design over the corpus, beside GarmentCode's build time for the same cases.

    python bench/compile_speed.py [--subset random|sweep] [--bottom Skirt2] [--repeat 3]

GarmentCode's figure is each case's meta.json `build_s` (measured on a busy 2-core machine: rough). d2gc's is
the best of --repeat runs of read + compile + validate + JSON, in this process, after one warm-up compile (the
library is parsed and checked once per process). Only cases both tools built are compared. Prints median and
p95 of each and the ratio GarmentCode / d2gc (per case, then summarised).
"""

from __future__ import annotations

import argparse
import statistics
import sys

from corpus_cases import CORPUS, cases, compile_case


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--subset", choices=("random", "sweep"), action="append")
    parser.add_argument("--bottom", help="only cases with this meta.bottom (e.g. Skirt2)")
    parser.add_argument("--upper", help="only cases with this meta.upper")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    if not CORPUS.is_dir():
        sys.exit(f"the reference corpus {CORPUS} is not here")
    selected = [c for c in cases(tuple(args.subset or ("random", "sweep")))
                if c.meta.get("build_s") and (not args.bottom or _field(c, "bottom") == args.bottom)
                and (not args.upper or _field(c, "upper") == args.upper)]
    if not selected:
        sys.exit("no cases selected")
    compile_case(selected[0])  # warm-up: parse and check the library once
    ours, theirs, ratios, reads = [], [], [], []
    for case in selected:
        runs = [compile_case(case) for _ in range(args.repeat)]
        if runs[0].json_text is None:
            continue
        best = min(r.seconds for r in runs)
        ours.append(best)
        reads.append(min(r.read_seconds for r in runs))
        theirs.append(case.meta["build_s"])
        ratios.append(case.meta["build_s"] / best)
    if not ours:
        sys.exit("none of the selected cases compiled")
    print(f"cases compared: {len(ours)} (of {len(selected)} selected)")
    print(f"GarmentCode build_s: median {statistics.median(theirs) * 1e3:9.2f} ms   p95 {percentile(theirs, 0.95) * 1e3:9.2f} ms")
    print(f"d2gc compile:        median {statistics.median(ours) * 1e3:9.2f} ms   p95 {percentile(ours, 0.95) * 1e3:9.2f} ms")
    print(f"d2gc reading the design and body YAML (not in either figure above): median "
          f"{statistics.median(reads) * 1e3:.2f} ms")
    print(f"ratio GarmentCode/d2gc: median of medians {statistics.median(theirs) / statistics.median(ours):.1f}x, "
          f"per-case median {statistics.median(ratios):.1f}x, per-case min {min(ratios):.1f}x")


def _field(case, key: str):
    meta = case.meta
    if key in meta:
        return meta[key]
    from d2gc.inputs.design import read_design
    from d2gc.inputs.source import load_path
    design, _ = read_design(load_path(str(case.folder / "design.yaml"))[0])
    return design[f"meta.{key}"]


if __name__ == "__main__":
    main()
