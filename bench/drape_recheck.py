"""The success checks re-evaluated on draped meshes fetched from the GPU machine (``run.sh "objs TAG"``).

    python bench/drape_recheck.py RUN_DIR BODIES_DIR [--rows ROWS.jsonl] [--case GLOB] [--resolution CM]

RUN_DIR holds ``cases/<corpus folder>/<case>/drape.obj`` (the unpacked objs-TAG.tar.xz). Each case is
meshed again from its ``specification.json`` in ../shared/corpus (meshing is deterministic, so the
OBJ's vertices are the mesh's), its final positions are read from the OBJ and
:func:`d2gc.sim.checks.measure` and :func:`~d2gc.sim.checks.decide` run on them against the body
it was draped on (``BODIES_DIR/<body>.obj``, as ``bench/drape_pictures.py``). The OBJ keeps no
run state: with ``--rows`` (the run's rows) the frames, whether it settled, timed out or
exploded and its moving share are the row's, and its old verdict is printed beside the new;
without, the run is taken to have settled. ``--poke-depth-mm`` tries another poke depth. Prints one JSON line per case and a count at the end.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

# bench/ is on sys.path when this script runs
from drape_gpu import NamedBodies
from drape_pictures import read_drape_obj

from d2gc.pattern.gcjson import read_pattern_file
from d2gc.sim.bodymesh import read_body_mesh
from d2gc.sim.checks import Thresholds, decide, measure, where_it_failed
from d2gc.sim.drape import held_vertices, mesh_for_drape
from d2gc.sim.queries import BodyQueries
from d2gc.sim.solver import SimRun

CORPUS = ROOT.parent / "shared" / "corpus"
DEFAULT_BODY = ROOT / "d2gc" / "sim" / "bodies" / "mean_all.obj.xz"
SHOWN = ("body_crossing_fraction", "body_poke_max_m", "body_poke_depth_m", "body_poke_panel",
         "body_poke_shallow_max_m", "seam_slit_max_m", "seam_open_fraction", "inside_fraction")


def run_of(x: np.ndarray, row: dict | None) -> SimRun:
    """The run as the row records it (settled, with no frames, where there is no row)."""
    if row is None:
        return SimRun(x, 0, True, False, False, 0.0)
    old = set(row.get("reasons", []))
    return SimRun(x, int(row.get("frames", 0)), "not-settled" not in old, "timeout" in old, "explosion" in old,
                  float(row.get("measures", {}).get("moving_fraction", 0.0)))


def recheck(case: str, obj: Path, bodies: NamedBodies, queries_of: dict, resolution_cm: float,
            row: dict | None, device: str, t: Thresholds) -> dict:
    folder = CORPUS / case
    pattern = read_pattern_file(str(folder / "specification.json"))[0]
    garment = mesh_for_drape(pattern, resolution_cm).garment
    x, _, _ = read_drape_obj(obj)
    if garment is None or len(x) != len(garment.positions()):
        return {"case": case, "error": "the OBJ's vertices are not the case's mesh at this resolution"}
    body = bodies.mesh_for(folder)
    if id(body) not in queries_of:
        queries_of[id(body)] = BodyQueries(body.vertices, body.triangles, device)
    queries = queries_of[id(body)]
    run = run_of(x, row)
    signed = queries.signed_distance(x) if np.isfinite(x).all() else np.full(len(x), -1.0)
    m = measure(run, garment, float(body.vertices[:, 1].min()), signed, queries, device,
                queries.signed_distance(garment.positions() * 0.01), held_vertices(pattern, garment), t)
    checks = decide(run, m, t)
    out = {"case": case, "reason": checks.reason, "reasons": list(checks.reasons),
           **{k: m.get(k) for k in SHOWN}, "where": where_it_failed(m, t)}
    if row is not None:
        out["old_reason"] = row.get("reason")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("bodies_dir")
    ap.add_argument("--rows", help="the run's rows (JSONL): run state and the old verdict")
    ap.add_argument("--case", default="*/*", metavar="GLOB", help="case folders under cases/ (default */*)")
    ap.add_argument("--resolution", type=float, default=1.0, help="the resolution the run meshed at (cm)")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--poke-depth-mm", type=float, default=None,
                    help="count only pokes with a cloth vertex this deep inside the body (default: Thresholds')")
    args = ap.parse_args()
    t = Thresholds() if args.poke_depth_mm is None else Thresholds(poke_depth_m=args.poke_depth_mm / 1000)
    rows = {}
    if args.rows:
        for line in Path(args.rows).read_text().splitlines():
            if line.strip():
                row = json.loads(line)
                rows[row["case"]] = row
    bodies = NamedBodies(args.bodies_dir, read_body_mesh(DEFAULT_BODY))
    queries_of: dict = {}
    cases = Path(args.run_dir) / "cases"
    counts: dict[str, int] = {}
    for obj in sorted(cases.glob(f"{args.case}/drape.obj")):
        case = obj.parent.relative_to(cases).as_posix()
        out = recheck(case, obj, bodies, queries_of, args.resolution, rows.get(case), args.device, t)
        print(json.dumps(out), flush=True)
        verdict = "error" if "error" in out else out["reason"] or "ok"
        counts[verdict] = counts.get(verdict, 0) + 1
    print(json.dumps({"verdicts": counts}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
