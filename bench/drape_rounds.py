"""How long one frame takes for a garment alone and for N garments side by side.

    python bench/drape_rounds.py [--device cuda] [--count 16] [--resolution 1.0] [--repeat 10] [--set F=V]...

Builds the first ``--count`` cases of the benchmark's spread order on mean_all.obj (each in a
model of its own, as ``drape_side_by_side`` does), runs one frame of each so that its CUDA graph
is captured, then times: the first garment's frame alone, one round of every garment's frame
side by side (launched on their own streams, then waited for), and reading every garment's
positions back. "host" is the time the launches take to return, "wall" the time until the
device has run them. Every frame is a regular one (gravity on, no holds, seams at rest length),
so this measures the steady state that most of a drape's frames are, not any outcome.
``--set FIELD=VALUE`` overrides a SimOptions field (as in drape_gpu.py), to time a setting.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from drape_gpu import SHARED, ok_cases, spread_order  # noqa: E402

from d2gc.compiler.gcjson import read_pattern_file  # noqa: E402
from d2gc.sim import solver as S  # noqa: E402
from d2gc.sim.bodymesh import read_body_mesh  # noqa: E402
from d2gc.sim.mesh import mesh_pattern  # noqa: E402


def timed(wp, launch, repeat: int) -> tuple[float, float]:
    """(host, wall) seconds per call of ``launch``, averaged over ``repeat`` calls."""
    wp.synchronize_device()
    t = time.perf_counter()
    for _ in range(repeat):
        launch()
    host = (time.perf_counter() - t) / repeat
    wp.synchronize_device()
    return host, (time.perf_counter() - t) / repeat


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--count", type=int, default=16)
    ap.add_argument("--resolution", type=float, default=1.0)
    ap.add_argument("--repeat", type=int, default=10)
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="override a SimOptions field (repeatable), e.g. --set iterations=5")
    args = ap.parse_args()

    _, wp = S._import_newton()
    wp.init()
    body = read_body_mesh(SHARED / "garmentcode" / "bodies" / "mean_all.obj")
    regular = S.SimOptions(device=args.device, settle_fraction=0.0, sew_frames=0, hold_frames=0, seam_ramp_frames=0)
    try:
        regular = replace(regular, **S.parse_sim_overrides(args.set))
    except ValueError as exc:
        raise SystemExit(f"--set: {exc}") from None
    opts = S.for_resolution(regular, args.resolution)
    none = np.zeros(0, dtype=int)
    garments = [mesh_pattern(read_pattern_file(str(case / "specification.json"))[0], args.resolution)
                for case in spread_order(ok_cases("*/*"))[: args.count]]
    runs = [S.prepare_garment(g, body, none, opts) for g in garments]
    for run in runs:  # the first frame captures the graph
        run.launch()
        run.outcome()
    steppers = [run.stepper for run in runs]

    def frames(of):
        return lambda: [stepper.frame(False, opts.substeps) for stepper in of]

    alone = timed(wp, frames(steppers[:1]), args.repeat)
    side = timed(wp, frames(steppers), args.repeat)
    reads = timed(wp, lambda: [stepper.positions() for stepper in steppers], args.repeat)
    vertices = [g.vertex_count for g in garments]
    row = {"device": wp.get_device(args.device).name, "resolution_cm": args.resolution, "overrides": args.set,
           "substeps": opts.substeps, "graphs": all(s.graphs.get((False, opts.substeps, True)) is not None for s in steppers),
           "vertices": vertices, "alone_host_ms": 1e3 * alone[0], "alone_wall_ms": 1e3 * alone[1],
           "alone_us_per_vertex": 1e6 * alone[1] / vertices[0],
           "side_by_side_host_ms": 1e3 * side[0], "side_by_side_wall_ms": 1e3 * side[1],
           "side_by_side_us_per_vertex": 1e6 * side[1] / sum(vertices), "reads_ms": 1e3 * reads[1]}
    print(json.dumps(row))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
