"""The host-side set-up of one drape, stage by stage: meshing, model build, solver construction.

    python bench/drape_setup.py [--cases random/dev_1001 ...] [--resolution 1.0] [--repeat 3]
                                [--device cpu] [--save FILE.json] [--baseline FILE.json]

Every stage runs in Python on the host before the first frame, on a GPU machine too, so it
adds to every garment's drape time. For each case (by default a few corpus garments of
different types, at 1 cm) it times, best of ``--repeat``:

* ``mesh``     ``mesh_pattern`` (outline sampling, lattice, Delaunay, relaxation);
* ``build``    ``solver._build`` (newton ModelBuilder: particles, triangles, bending edges,
               seam springs, graph colouring, finalize onto the device);
* ``solver``   the solver's construction (VBD: self-contact detector and its contact filter);
* ``pipeline`` the body collision pipeline, its contact buffers and the two states.

``--save`` writes the numbers as JSON; ``--baseline`` reads such a file (measured on the same
machine before a change) and prints, per stage, baseline / now (above 1: faster now).
``bench/drape_setup_baseline.json`` holds the set-up before it was sped up (per-panel
``add_cloth_mesh`` and ``builder.color``, newton's Python n-ring contact filter, the
mesher's Python loops), measured on the 2-core development machine when it was idle;
compare against it on that machine only:

    python bench/drape_setup.py --baseline bench/drape_setup_baseline.json
Warp's kernels are loaded once before timing (their compilation is cached by Warp and is
not part of a drape's set-up once the cache is warm).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from d2gc.compiler.gcjson import read_pattern_file  # noqa: E402
from d2gc.sim import solver as S  # noqa: E402
from d2gc.sim.bodymesh import read_body_mesh  # noqa: E402
from d2gc.sim.mesh import mesh_pattern  # noqa: E402

SHARED = ROOT / ".." / "shared"
# shirt + circle skirt, shirt + pants (28 panels), a shirt alone, a many-panel skirt, pants
DEFAULT_CASES = ("random/dev_1001", "random/dev_1030", "random/dev_1023", "random/dev_1056", "random/dev_1055")
STAGES = ("mesh", "build", "solver", "pipeline")


def time_case(newton, wp, pattern, body, resolution: float, opts: S.SimOptions) -> dict:
    """One pass through the set-up; seconds per stage and the garment's size."""
    out = {}
    t = time.perf_counter()
    garment = mesh_pattern(pattern, resolution)
    out["mesh"] = time.perf_counter() - t
    opts = S.for_resolution(opts, resolution)  # as simulate_batch does
    with wp.ScopedDevice(opts.device):
        t = time.perf_counter()
        model = S._build(newton, wp, garment, body, opts)
        out["build"] = time.perf_counter() - t
        t = time.perf_counter()
        S.SOLVERS[opts.solver](newton, model, opts, garment.seam_pairs)
        out["solver"] = time.perf_counter() - t
        t = time.perf_counter()
        pipeline = newton.CollisionPipeline(model, soft_contact_gap=opts.body_gap)
        pipeline.contacts()
        model.state(), model.state(), model.control()
        wp.synchronize()
        out["pipeline"] = time.perf_counter() - t
    out["total"] = sum(out[s] for s in STAGES)
    out["vertices"] = garment.vertex_count
    out["triangles"] = int(len(garment.triangles()))
    return out


def best_of(runs: list[dict]) -> dict:
    best = {k: min(r[k] for r in runs) for k in (*STAGES, "total")}
    return {**best, "vertices": runs[0]["vertices"], "triangles": runs[0]["triangles"]}


def print_table(results: dict, baseline: dict | None) -> None:
    head = f"{'case':18s} {'verts':>6s} " + " ".join(f"{s:>9s}" for s in (*STAGES, "total"))
    print(head)
    for case, r in results.items():
        print(f"{case:18s} {r['vertices']:6d} " + " ".join(f"{r[s]:9.3f}" for s in (*STAGES, "total")))
        base = (baseline or {}).get("cases", {}).get(case)
        if base:
            ratios = " ".join(f"{base[s] / max(r[s], 1e-9):8.1f}x" for s in (*STAGES, "total"))
            print(f"{'  baseline/now':18s} {'':6s} {ratios}")
    if baseline:
        common = [c for c in results if c in baseline.get("cases", {})]
        if common:
            before = sum(baseline["cases"][c]["total"] for c in common)
            now = sum(results[c]["total"] for c in common)
            print(f"all cases: {before:.2f} s -> {now:.2f} s ({before / now:.1f}x); baseline: "
                  f"{baseline.get('label', '?')}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=list(DEFAULT_CASES), help="case folders under corpus/")
    ap.add_argument("--resolution", type=float, default=1.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--solver", default="vbd")
    ap.add_argument("--body", default=str(SHARED / "garmentcode" / "bodies" / "mean_all.obj"))
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="override a SimOptions field, e.g. --set contact_filter_rings=1")
    ap.add_argument("--save", help="write the results (JSON) here")
    ap.add_argument("--label", default="", help="a note saved with --save (what code was measured)")
    ap.add_argument("--baseline", help="a file written by --save to compare against")
    args = ap.parse_args()

    newton, wp = S._import_newton()
    wp.init()
    body = read_body_mesh(args.body)
    try:
        opts = replace(S.SimOptions(device=args.device, solver=args.solver), **S.parse_sim_overrides(args.set))
    except ValueError as exc:
        raise SystemExit(f"--set: {exc}") from None
    patterns = {}
    for case in args.cases:
        pattern, diags = read_pattern_file(str(SHARED / "corpus" / case / "specification.json"))
        if pattern is None:
            raise SystemExit(f"{case}: cannot read its specification.json ({diags})")
        patterns[case] = pattern
    # warm-up: loads (or compiles) Warp's kernels, so that no case pays for it
    time_case(newton, wp, next(iter(patterns.values())), body, max(args.resolution, 3.0), opts)
    results = {}
    for case, pattern in patterns.items():
        runs = [time_case(newton, wp, pattern, body, args.resolution, opts) for _ in range(args.repeat)]
        results[case] = best_of(runs)
    baseline = json.loads(Path(args.baseline).read_text()) if args.baseline else None
    print(f"set-up seconds, best of {args.repeat}, at {args.resolution} cm on {args.device}"
          f" ({args.solver}{', ' + ', '.join(args.set) if args.set else ''})")
    print_table(results, baseline)
    if args.save:
        doc = {"label": args.label, "resolution_cm": args.resolution, "device": args.device,
               "repeat": args.repeat, "overrides": args.set, "cases": results}
        Path(args.save).write_text(json.dumps(doc, indent=2, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
