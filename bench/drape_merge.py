"""Merge the rows.jsonl files of parallel drape_gpu.py shards into one summary.

    python bench/drape_merge.py [--recheck] OUT_DIR ROWS.jsonl [ROWS.jsonl ...]

Writes OUT_DIR/rows.jsonl (all rows, sorted by case) and OUT_DIR/summary.json, and prints
the SSR, the failures by reason, and median/p95 of each timing. Each shard's first case (its
first batch, when garments were draped in batches) paid Warp's kernel compilation, so those
rows are left out of the timing figures. A case with rows in several files counts once, by its
row in the last of them (a re-run); the timings keep every row. ``--recheck`` judges every row
again by the current checks (``d2gc.sim.checks.decide``) from the measures it carries and the run's
own outcome (settled, timed out, exploded), so rows of older runs count by today's thresholds; a
measure a row lacks counts as passing, and the summary says how many rows lacked one.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # d2gc, for --recheck

TIMINGS = ("wall_s", "meshing_s", "build_s", "first_frame_s", "steps_s", "checks_s", "vertices", "frames")


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--recheck", action="store_true", help="judge every row again by the current checks")
    parser.add_argument("out", type=Path, help="folder for rows.jsonl and summary.json (created)")
    parser.add_argument("rows", type=Path, nargs="+", help="rows.jsonl files of drape_gpu.py runs")
    args = parser.parse_args(argv)
    merge(args.out, args.rows, recheck=args.recheck)
    return 0


def judged_again(row: dict) -> dict:
    """The row with its success and reasons decided by the current checks from its measures."""
    from d2gc.sim.checks import Thresholds, decide
    from d2gc.sim.solver import SimRun

    measures = row.get("measures") or {}
    if not measures:  # it never simulated (meshing failed, unreadable): nothing to judge again
        return row
    had = set(row.get("reasons") or [])
    run = SimRun(np.zeros((0, 3)), row.get("frames", 0), "not-settled" not in had, "timeout" in had,
                 "explosion" in had, measures.get("moving_fraction", 0.0))
    result = decide(run, {**{k: 0.0 for k in _MEASURES}, **measures}, Thresholds())
    return {**row, "success": result.success, "reason": result.reason, "reasons": list(result.reasons),
            "judged_before": {"success": row["success"], "reasons": sorted(had)}}


# the measures decide() reads (a row of an older run may lack one)
_MEASURES = ("inside_fraction", "placed_inside_fraction", "body_crossing_fraction", "seam_crossing_fraction",
             "self_crossing_fraction", "median_drop_m", "held_drop_m", "seam_open_fraction")


def merge(out: Path, row_files: list[Path], meta: dict | None = None, recheck: bool = False) -> dict:
    """Merge the row files into OUT/rows.jsonl and OUT/summary.json (with ``meta``), print, return it."""
    out.mkdir(parents=True, exist_ok=True)
    rows, steady, spans = [], [], []
    for name in row_files:
        shard = [json.loads(line) for line in Path(name).read_text().splitlines() if line.strip()]
        rows += shard
        first, later = _warm_up_split(shard)
        steady += later
        spans.append(_steady_span(first, later))
    latest = {r["case"]: r for r in rows}  # files in order: a re-run's row replaces the earlier one
    repeated = len(rows) - len(latest)
    rows = sorted(latest.values(), key=lambda r: r["case"])
    lacking = 0
    if recheck:
        lacking = sum(1 for r in rows if r.get("measures") and not set(_MEASURES) <= set(r["measures"]))
        rows = [judged_again(r) for r in rows]
    ok = [r for r in rows if r["success"]]
    summary = {
        **(meta or {}),
        "cases": len(rows), "rows_replaced_by_reruns": repeated,
        **({"rechecked": True, "rows_lacking_a_measure": lacking} if recheck else {}), "succeeded": len(ok), "ssr": len(ok) / max(len(rows), 1),
        "reasons": dict(Counter(r["reason"] for r in rows if not r["success"]).most_common()),
        "failures": {r["case"]: r.get("reasons") or [r["reason"]] for r in rows if not r["success"]},
    }
    seconds, garments = (sum(x) for x in zip(*spans)) if spans else (0.0, 0)
    # what the whole run took per garment after the first batch (everything overlapped or not:
    # meshing ahead in other processes, simulating, checks, writing the outputs)
    summary["throughput_s_per_garment"] = seconds / garments if garments else None
    for key in TIMINGS:
        vals = [float(r.get(key, 0.0)) for r in steady]
        summary[key] = {"median": float(np.median(vals)) if vals else None,
                        "p95": float(np.percentile(vals, 95)) if vals else None,
                        "max": max(vals) if vals else None}
    (out / "rows.jsonl").write_text("".join(json.dumps(r, sort_keys=True) + "\n" for r in rows))
    (out / "summary.json").write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    print(f"SSR {summary['ssr'] * 100:.1f}% ({len(ok)}/{len(rows)}); failures by reason: {summary['reasons']}")
    if summary["throughput_s_per_garment"] is not None:
        print(f"  throughput     {summary['throughput_s_per_garment']:.3f} s per garment after the warm-up")
    for key in TIMINGS:
        s = summary[key]
        if s["median"] is not None:
            print(f"  {key:14s} median {s['median']:9.3f}  p95 {s['p95']:9.3f}  max {s['max']:.3f}")
    for case, reasons in list(summary["failures"].items())[:60]:
        print(f"  FAILED {case}: {', '.join(map(str, reasons))}")
    return summary


def _warm_up_split(shard: list[dict]) -> tuple[list[dict], list[dict]]:
    """A shard's draped rows split into those that paid the kernel compilation (its first batch,
    or its first case when it drapes one at a time) and the rest."""
    draped = [r for r in shard if "wall_s" in r]
    if any(r.get("first_batch") for r in draped):
        return [r for r in draped if r.get("first_batch")], [r for r in draped if not r.get("first_batch")]
    return draped[:1], draped[1:]


def _steady_span(first: list[dict], later: list[dict]) -> tuple[float, int]:
    """(seconds, garments) of a shard's run after its warm-up, from the rows' ``elapsed_s`` (the
    run's clock when the row was written); (0, 0) for rows without it. Garments draped side by
    side (rows with ``slots``) end at any time, the first ones among later ones: there it is
    the span from the first garment's end to the last one's, over the garments that ended in it."""
    first = [r for r in first if "elapsed_s" in r]
    later = [r for r in later if "elapsed_s" in r]
    if any("slots" in r for r in first + later):
        ends = sorted(r["elapsed_s"] for r in first + later)
        return (ends[-1] - ends[0], len(ends) - 1) if len(ends) > 1 else (0.0, 0)
    if not first or not later:
        return 0.0, 0
    return max(r["elapsed_s"] for r in later) - max(r["elapsed_s"] for r in first), len(later)


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
