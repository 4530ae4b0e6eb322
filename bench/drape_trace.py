"""One corpus case draped frame by frame, printing how the lines it hangs from behave.

    python bench/drape_trace.py CASE [--body OBJ | --bodies DIR] [--resolution CM] [--device cpu]
                                     [--every N] [--panels K] [--set FIELD=VALUE]...

CASE is a folder under ../shared/corpus (``random/dev_1125``). Each printed frame gives, for every
closed line of the garment's waist or strapless top (``drape.stayed_segments`` joined through their
seams, ``solver.StayedLines``): its length against the drafted length, and its mean height; the
garment's median drop from where it was placed and its lowest point; the widest seam gap; the share
of vertices moving (the settle check's measure: net motion over the last frames faster than
settle_cm a frame). That is where a slide shows itself first: a waist stretched by the sewing or by
the weight below it, then moving down. Nothing is written; the final check result is printed at the
end.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
sys.path.insert(0, str(ROOT))

from d2gc.pattern.gcjson import read_pattern_file  # noqa: E402
from d2gc.sim.bodymesh import read_body_mesh  # noqa: E402
from d2gc.sim.drape import DrapeJob, DrapeOptions, drape_side_by_side, mesh_for_drape, stayed_segments  # noqa: E402
from d2gc.sim.solver import SimOptions, StayedLines, parse_sim_overrides  # noqa: E402
from drape_gpu import body_name  # noqa: E402


def line_table(garment, pattern) -> list[tuple[np.ndarray, float]]:
    """Each closed stayed line as (its segments, its drafted length in metres)."""
    lines = StayedLines.of(stayed_segments(pattern, garment), garment.seam_pairs)
    rest = garment.positions() * 0.01
    out = []
    for c in range(int(lines.line_of.max()) + 1 if len(lines.line_of) else 0):
        seg = lines.segments[lines.line_of == c]
        out.append((seg, float(np.linalg.norm(rest[seg[:, 1]] - rest[seg[:, 0]], axis=1).sum())))
    return out


def describe(frame: int, x: np.ndarray, x0: np.ndarray, lines, pairs: np.ndarray) -> str:
    parts = [f"frame {frame:4d}"]
    for k, (seg, drafted) in enumerate(lines):
        length = float(np.linalg.norm(x[seg[:, 1]] - x[seg[:, 0]], axis=1).sum())
        parts.append(f"line{k} {100 * length:6.1f} cm ({100 * (length / drafted - 1):+5.1f} %) "
                     f"y {100 * x[np.unique(seg), 1].mean():6.1f}")
    parts.append(f"median drop {100 * float(np.median(x0[:, 1] - x[:, 1])):5.1f} cm")
    parts.append(f"lowest y {100 * float(x[:, 1].min()):5.1f}")
    if len(pairs):
        widest = float(np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1).max())
        parts.append(f"seam gap max {100 * widest:5.1f} cm")
    return "  ".join(parts)


def panels_moving(garment, history: list[np.ndarray], settle_cm: float, top: int) -> str:
    """The panels with the largest share of vertices moving (net over the window, as the settle
    check measures it), each with its moving share and mean net velocity (x, y, z cm/frame):
    a slide shows as a steady -y, a swing as a velocity that turns round from print to print."""
    frames = len(history) - 1
    if frames < 1:
        return ""
    velocity = 100 * (history[-1] - history[0]) / frames
    moving = np.linalg.norm(velocity, axis=1) > settle_cm
    rows = []
    for panel, start in zip(garment.panels, garment.offsets):
        part = slice(start, start + len(panel.uv))
        rows.append((float(moving[part].mean()), panel.name, velocity[part].mean(axis=0)))
    rows.sort(key=lambda r: -r[0])
    return "\n    " + "\n    ".join(f"{name:24s} moving {100 * share:5.1f} %  v "
                                    + " ".join(f"{c:+.3f}" for c in v) for share, name, v in rows[:top])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case")
    which_body = ap.add_mutually_exclusive_group()
    which_body.add_argument("--body", default=None, help="body OBJ (default: GarmentCode's mean_all.obj)")
    which_body.add_argument("--bodies", default=None, metavar="DIR",
                            help="the body the case was drafted for: DIR/<its meta.json's body>.obj "
                                 "(drape_gpu's --bodies)")
    ap.add_argument("--resolution", type=float, default=1.0)
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--every", type=int, default=10, help="print every N-th frame")
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE", help="a SimOptions field")
    ap.add_argument("--panels", type=int, default=0, metavar="K",
                    help="also print the K panels moving most, with their mean velocity (cm/frame)")
    args = ap.parse_args()
    case = SHARED / "corpus" / args.case
    pattern = read_pattern_file(case / "specification.json")[0]
    if args.bodies:
        body_file = Path(args.bodies) / f"{body_name(case)}.obj"
    else:
        body_file = Path(args.body) if args.body else SHARED / "garmentcode" / "bodies" / "mean_all.obj"
    body = read_body_mesh(body_file)
    meshed = mesh_for_drape(pattern, args.resolution)
    if meshed.garment is None:
        print("not meshed:", [d.message for d in meshed.failures])
        return 1
    garment = meshed.garment
    lines = line_table(garment, pattern)
    x0 = garment.positions() * 0.01
    print(f"{args.case}: {garment.vertex_count} vertices; drafted lines "
          + ", ".join(f"{100 * d:.1f} cm" for _, d in lines))
    try:
        sim = SimOptions(device=args.device, **parse_sim_overrides(args.set))
    except ValueError as exc:
        raise SystemExit(f"--set: {exc}") from None

    # the drape's own loop, watched: each frame's outcome (which every garment's run reads once a
    # frame) prints the positions it has just read; put back when the drape has ended
    from d2gc.sim import solver

    original = solver._GarmentRun.outcome

    def traced(run):
        ended = original(run)
        if run.frame % args.every == 0 or ended is not None:
            print(describe(run.frame, run.prev, x0, lines, garment.seam_pairs)
                  + f"  moving {100 * run.moving:5.1f} %"
                  + (panels_moving(garment, run.history, sim.settle_cm, args.panels) if args.panels else ""),
                  flush=True)
        return ended

    options = DrapeOptions(resolution_cm=args.resolution, sim=sim)
    solver._GarmentRun.outcome = traced
    try:
        [(_, result)] = list(drape_side_by_side([DrapeJob(pattern, body, meshed)], options, 1))
    finally:
        solver._GarmentRun.outcome = original
    m = result.checks.measures if result.checks else {}
    for diagnostic in result.diagnostics:
        print(f"{diagnostic.code}: {diagnostic.message}")
    print(json.dumps({"success": result.success, "reason": result.reason,
                      **{k: (round(v, 4) if isinstance(v, float) else v) for k, v in m.items()}}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
