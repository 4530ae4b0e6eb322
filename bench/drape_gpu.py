"""Drape every `ok` case of ../shared/corpus and print SSR and drape times.

    python bench/drape_gpu.py --device cuda --out DIR [--resolution 1.0] [--limit N] [--cases GLOB]...

For each case: mesh at the resolution, simulate on the device, run the success checks;
per-case report.json under DIR/<case>/ (with pictures if --pictures), and a summary
(SSR, every failure with its reason, median/p95 time with its breakdown: meshing, model
build + kernel compile, the first frame, the remaining steps, checks; vertex counts) on
stdout and in DIR/summary.json. The first case pays Warp's kernel compilation; its
build time is reported separately and left out of the medians.

Every case is draped on GarmentCode's mean_all.obj unless --body names another mesh.
The corpus drafts 78 of its 492 `ok` cases for mean_female or mean_male, for which
GarmentCode ships no mesh: with --bodies DIR each case drapes on DIR/<its meta.json body>.obj
where that file exists (``python bench/corpus_bodies.py DIR`` writes mean_all.obj and anny
fitted to the other two).

``--batch N`` drapes N garments side by side (``drape_side_by_side``: each in a model of its own,
on CUDA each on a stream of its own), taking the next case as one ends; a row's ``wall_s`` is the
garment's own build, its share of the frames' wall time and its checks (and its meshing when it
was meshed in this process). The first N cases to start are marked ``first_batch``: they share
Warp's kernel compilation.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path


ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import drape_merge  # noqa: E402 - bench/ is on sys.path when this script runs
from d2gc.pattern.gcjson import read_pattern_file  # noqa: E402
from d2gc.sim.bodymesh import read_body_mesh  # noqa: E402
from d2gc.sim.drape import DrapeJob, DrapeOptions, drape_side_by_side, mesh_for_drape, write_drape  # noqa: E402
from d2gc.sim.solver import SimOptions, parse_sim_overrides  # noqa: E402

SHARED = ROOT / ".." / "shared"


def ok_cases(pattern_glob: str) -> list[Path]:
    out = []
    for meta in sorted((SHARED / "corpus").glob(f"{pattern_glob}/meta.json")):
        if json.loads(meta.read_text()).get("status") == "ok" and (meta.parent / "specification.json").exists():
            out.append(meta.parent)
    return out


def spread_order(items: list) -> list:
    """The items reordered by the fractional part of i times the golden ratio: every prefix is
    spread evenly over the original order (a low-discrepancy sequence), and the order is fixed."""
    golden = (5 ** 0.5 - 1) / 2
    return [items[i] for i in sorted(range(len(items)), key=lambda i: (i * golden) % 1.0)]


def first_listed(cases: list[Path], names: list[str]) -> list[Path]:
    """``cases`` with those ``names`` lists (GROUP/CASE) first, in the order of ``names``."""
    rank = {name: k for k, name in enumerate(names)}
    key = lambda case: rank.get(f"{case.parent.name}/{case.name}", len(rank))  # noqa: E731
    return sorted(cases, key=key)  # stable: the others keep their order


def body_name(case: Path) -> str:
    """The body GarmentCode drafted the case for (its meta.json's ``body``)."""
    return str(json.loads((case / "meta.json").read_text()).get("body", ""))


class NamedBodies:
    """``DIR/<body name>.obj`` per case where the file exists, else the default body; each read once."""

    def __init__(self, folder: str | None, default):
        self.folder = Path(folder) if folder else None
        self.default = default
        self._read: dict[str, object] = {}

    def name_for(self, case: Path) -> str | None:
        name = body_name(case)
        return name if self.folder is not None and (self.folder / f"{name}.obj").is_file() else None

    def mesh_for(self, case: Path):
        name = self.name_for(case)
        if name is None:
            return self.default
        if name not in self._read:
            self._read[name] = read_body_mesh(self.folder / f"{name}.obj")
        return self._read[name]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--out", required=True)
    ap.add_argument("--resolution", type=float, default=1.0)
    ap.add_argument("--solver", default="vbd")
    ap.add_argument("--frames", type=int, default=None)
    ap.add_argument("--limit", type=int, default=0, help="only the first N cases (0: all)")
    ap.add_argument("--cases", action="append", metavar="GLOB",
                    help="glob of case folders under corpus/ (repeatable: the cases of any; default */*)")
    ap.add_argument("--body", default=str(SHARED / "garmentcode" / "bodies" / "mean_all.obj"))
    ap.add_argument("--pictures", action="store_true")
    ap.add_argument("--no-graph", action="store_true", help="run frames eagerly (no CUDA graph capture)")
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="override a SimOptions field (repeatable), e.g. --set self_contact=false")
    ap.add_argument("--every", type=int, default=1, help="every K-th case only (a spread-out sample)")
    ap.add_argument("--spread", action="store_true",
                    help="drape the cases in an order whose every prefix is spread over the whole list "
                         "(a run cut short is still a fair sample)")
    ap.add_argument("--first", default=None, metavar="FILE",
                    help="drape the cases FILE lists (one per line, as corpus/GROUP/CASE) before the others, "
                         "in its order: a run cut short has measured those")
    ap.add_argument("--skip", type=int, default=0, help="leave out the first N cases (after --spread): "
                                                       "go on from where a run cut short stopped")
    ap.add_argument("--exclude-rows", action="append", default=[], metavar="ROWS",
                    help="leave out the cases that have a row in ROWS (a rows.jsonl of an earlier run, "
                         "repeatable): go on after a run cut short, whatever order its batches closed in")
    ap.add_argument("--shard", default="0/1", help="I/N: the I-th of N interleaved shards (parallel runs)")
    ap.add_argument("--case-dir", default=None,
                    help="where per-case reports go (default OUT/cases; the summary stays in OUT)")
    ap.add_argument("--batch", type=int, default=1,
                    help="drape this many garments side by side (each in a model of its own, on CUDA each on a "
                         "stream of its own), the next case starting as one ends")
    ap.add_argument("--mesh-workers", type=int, default=0,
                    help="mesh the cases in this many other processes, ahead of the garments that simulate "
                         "(0: each case is meshed in this process when a slot frees up for it)")
    ap.add_argument("--bodies", default=None, metavar="DIR",
                    help="drape each case on DIR/<its meta.json body>.obj where that exists "
                         "(bench/corpus_bodies.py writes them), else on --body")
    args = ap.parse_args()

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    body = read_body_mesh(args.body)
    sim = SimOptions(device=args.device, solver=args.solver, cuda_graph=not args.no_graph)
    if args.frames:
        sim = replace(sim, max_frames=args.frames)
    try:
        sim = replace(sim, **parse_sim_overrides(args.set))
    except ValueError as exc:
        raise SystemExit(f"--set: {exc}") from None
    options = DrapeOptions(args.resolution, sim)
    cases = sorted({case for pattern_glob in args.cases or ["*/*"] for case in ok_cases(pattern_glob)})[:: args.every]
    shard, shards = (int(x) for x in args.shard.split("/"))
    cases = cases[shard::shards]
    if args.spread:
        cases = spread_order(cases)
    if args.first:
        cases = first_listed(cases, Path(args.first).read_text().split())
    cases = cases[args.skip:]
    done_before = {json.loads(line)["case"] for rows in args.exclude_rows
                   for line in Path(rows).read_text().splitlines() if line.strip()}
    cases = [case for case in cases if f"{case.parent.name}/{case.name}" not in done_before]
    if args.limit:
        cases = cases[: args.limit]
    bodies = NamedBodies(args.bodies, body)
    case_dir = Path(args.case_dir) if args.case_dir else out / "cases"
    (out / "rows.jsonl").write_text("")  # one row per case, appended as each finishes
    done = 0

    def emit(row: dict) -> None:
        with open(out / "rows.jsonl", "a") as log:
            log.write(json.dumps(row, sort_keys=True, default=float) + "\n")

    named = [(f"{case.parent.name}/{case.name}", case, read_pattern_file(str(case / "specification.json"))[0])
             for case in cases]
    for name, _, pattern in named:
        if pattern is None:
            emit({"case": name, "success": False, "reason": "unreadable", "reasons": ["unreadable"]})
    named = [item for item in named if item[2] is not None]
    # spawn, not fork: the workers must not inherit this process' CUDA context
    pool = (ProcessPoolExecutor(args.mesh_workers, mp_context=multiprocessing.get_context("spawn"))
            if args.mesh_workers else None)
    jobs = [DrapeJob(pattern, bodies.mesh_for(case),
                     pool.submit(mesh_for_drape, pattern, args.resolution).result if pool else None)
            for _, case, pattern in named]
    t_run = time.perf_counter()
    for k, result in drape_side_by_side(jobs, options, args.batch):
        name, case, _ = named[k]
        write_drape(result, jobs[k].body, case_dir / name, pictures=args.pictures)
        own = ("build_s", "first_frame_s", "steps_s", "checks_s") + (() if pool else ("meshing_s",))
        row = {"case": name, "body": bodies.name_for(case) or Path(jobs[k].body.source).stem,
               "success": result.success, "reason": result.reason,
               "wall_s": sum(result.timings.get(key, 0.0) for key in own),
               "vertices": result.garment.vertex_count if result.garment else 0,
               "frames": result.run.frames if result.run else 0, **result.timings,
               "reasons": list(result.checks.reasons) if result.checks else [result.reason],
               "measures": result.checks.measures if result.checks else {},
               "elapsed_s": time.perf_counter() - t_run, "slots": args.batch, "overrides": args.set}
        if k < args.batch and args.batch > 1:
            row["first_batch"] = True  # started with the first slots: shared the kernel compilation
        emit(row)
        done += 1
        print(f"[{done}/{len(cases)}] {name}: {'ok' if result.success else 'FAIL ' + str(result.reason)} "
              f"{row['wall_s']:.2f} s, {row['vertices']} vertices, {row['frames']} frames", flush=True)
    if pool:
        pool.shutdown()
    # the one summary (SSR, failures, timings without the kernel-compiling first case) is drape_merge's
    meta = {"device": args.device, "resolution_cm": args.resolution, "solver": args.solver,
            "overrides": args.set, "shard": args.shard, "every": args.every, "batch": args.batch,
            "spread": args.spread, "skip": args.skip, "excluded": len(done_before), "bodies": args.bodies,
            "mesh_workers": args.mesh_workers}
    drape_merge.merge(out, [out / "rows.jsonl"], meta)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
