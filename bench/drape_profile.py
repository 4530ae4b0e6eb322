"""Where a batch's simulation time goes, and what the solver settings change in it.

    python bench/drape_profile.py [--device cuda] [--batch 16] [--frames 60] [--resolution 1.0]
                                  [--variant NAME:FIELD=VALUE,FIELD=VALUE ...] [--kernels NAME,...]
                                  [--bodies DIR] [--skip N] [--out FILE.jsonl]

Meshes the first ``--batch`` cases of the corpus in the benchmark's spread order (one body),
then for each variant (``base`` = the defaults with every frame at the full substep count,
then every ``--variant``, whose fields override
SimOptions as ``--set`` does) drapes them together for ``--frames`` frames and prints: vertices,
colours, seconds per frame after the first (the first builds the CUDA graph), seconds per
substep, microseconds per vertex and substep, and the ratio of each variant's frame time to
``base``'s. ``--kernels`` adds, for the variants it names, one eager frame timed kernel by kernel on the GPU
(Warp's CUDA activity timer): the kernels that take the most time, summed over the frame.

A profile, not an outcome: the frames stop at ``--frames`` whatever the garments do, so this
says nothing about SSR (``bench/drape_gpu.py`` measures that).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from drape_gpu import SHARED, NamedBodies, ok_cases, spread_order  # noqa: E402

from d2gc.compiler.gcjson import read_pattern_file  # noqa: E402
from d2gc.sim import solver as S  # noqa: E402
from d2gc.sim.bodymesh import read_body_mesh  # noqa: E402
from d2gc.sim.drape import held_vertices  # noqa: E402
from d2gc.sim.mesh import mesh_pattern  # noqa: E402


def parse_variant(text: str) -> tuple[str, dict]:
    name, _, fields = text.partition(":")
    return name, S.parse_sim_overrides([f for f in fields.split(",") if f])


def first_cases(count: int, skip: int, bodies: NamedBodies) -> list[Path]:
    """The first ``count`` cases of the spread order after ``skip`` that share the first one's body."""
    cases = spread_order(ok_cases("*/*"))[skip:]
    body = bodies.name_for(cases[0])
    return [case for case in cases if bodies.name_for(case) == body][:count]


def frame_times(garments, body, helds, opts: S.SimOptions) -> tuple[list[float], dict, int]:
    """Wall seconds of every frame (each ends when its positions reach the host), the timings and
    the number of colours."""
    batch = S.prepare_batch(garments, body, helds, opts)
    stamps = [time.perf_counter()]
    run = S.run_batch(batch, progress=lambda *_: stamps.append(time.perf_counter()))[0]
    return [b - a for a, b in zip(stamps[1:], stamps[2:])], run.timings, max(len(r.model.particle_color_groups) for r in batch.runs)


def kernel_totals(wp, garments, body, helds, opts: S.SimOptions) -> list[tuple[str, float, int]]:
    """(kernel, milliseconds, launches) of one eager frame, the largest first."""
    one = replace(opts, max_frames=1, cuda_graph=False)
    S.simulate_batch(garments, body, helds, one)  # loads the modules outside the timed frame
    with wp.ScopedTimer("frame", cuda_filter=wp.TIMING_KERNEL, print=False, synchronize=True) as timer:
        S.simulate_batch(garments, body, helds, one)
    totals, counts = defaultdict(float), defaultdict(int)
    for result in timer.timing_results:
        totals[result.name] += result.elapsed
        counts[result.name] += 1
    return sorted(((name, ms, counts[name]) for name, ms in totals.items()), key=lambda row: -row[1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--resolution", type=float, default=1.0)
    ap.add_argument("--skip", type=int, default=0)
    ap.add_argument("--body", default=str(SHARED / "garmentcode" / "bodies" / "mean_all.obj"))
    ap.add_argument("--bodies", default=None, metavar="DIR")
    ap.add_argument("--variant", action="append", default=[], metavar="NAME:FIELD=VALUE,...")
    ap.add_argument("--kernels", default="", metavar="NAME,NAME",
                    help="the variants whose eager frame is also timed kernel by kernel (CUDA only)")
    ap.add_argument("--out", default=None, help="append one JSON row per variant to this file")
    args = ap.parse_args()

    newton, wp = S._import_newton()
    wp.init()
    bodies = NamedBodies(args.bodies, read_body_mesh(args.body))
    cases = first_cases(args.batch, args.skip, bodies)
    body = bodies.mesh_for(cases[0])
    patterns = [read_pattern_file(str(case / "specification.json"))[0] for case in cases]
    garments = [mesh_pattern(p, args.resolution) for p in patterns]
    helds = [held_vertices(p, g) for p, g in zip(patterns, garments)]
    vertices = sum(g.vertex_count for g in garments)
    print(f"{len(cases)} garments, {vertices} vertices, body {Path(body.source).stem}", flush=True)

    # every frame at the full substep count (no cheaper sewing frames), so frames compare
    base = S.SimOptions(device=args.device, max_frames=args.frames, settle_fraction=0.0, sew_substeps=0)
    base_frame = None
    for name, fields in [("base", {})] + [parse_variant(v) for v in args.variant]:
        try:
            opts = S.for_resolution(replace(base, **fields), args.resolution)
        except (TypeError, ValueError) as exc:
            raise SystemExit(f"--variant {name}: {exc}") from None
        times, timings, colours = frame_times(garments, body, helds, opts)
        per_frame = sorted(times[1:])[len(times[1:]) // 2] if len(times) > 1 else float("nan")
        base_frame = base_frame or per_frame
        row = {"variant": name, "fields": fields, "garments": len(cases), "vertices": vertices,
               "device": args.device, "colours": colours, "substeps": opts.substeps, "frames": len(times) + 1,
               "median_frame_s": per_frame, "substep_ms": 1e3 * per_frame / opts.substeps,
               "us_per_vertex_substep": 1e6 * per_frame / opts.substeps / vertices,
               "ratio_to_base": per_frame / base_frame, "build_s": timings.get("build_s"),
               "first_frame_s": timings.get("first_frame_s")}
        print(json.dumps(row, default=float), flush=True)
        if name in args.kernels.split(",") and wp.get_device(args.device).is_cuda:
            rows = kernel_totals(wp, garments, body, helds, opts)
            row["kernels"] = rows[:20]
            total = sum(ms for _, ms, _ in rows)
            print(f"  kernels of one eager frame: {total:.1f} ms GPU, {sum(n for *_, n in rows)} launches")
            for kernel, ms, n in rows[:14]:
                print(f"  {ms:8.2f} ms {100 * ms / total:5.1f} % {n:6d}x  {kernel}")
        if args.out:
            with open(args.out, "a") as log:
                log.write(json.dumps(row, default=float) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
