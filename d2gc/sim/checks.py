"""The success checks that decide whether a drape succeeded (SSR), each a named reason.

A drape fails for the first reason in :data:`CHECK_ORDER` that applies (all that apply
are reported). The thresholds follow GarmentCodeData's simulation checks where it has
one (body penetration and self-intersection counted on the final mesh, a frame cap,
NaN); d2gc adds seams that did not close and garments that slid off. ``docs/drape.md``
lists and justifies every number.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from d2gc.sim.mesh import GarmentMesh
from d2gc.sim.queries import BodyQueries, mesh_edges, self_crossing_edges
from d2gc.sim.solver import SimRun

CM = 0.01


@dataclass(frozen=True)
class Thresholds:
    inside_depth_m: float = 0.005  # a vertex this deep inside the body is penetrating
    inside_fraction: float = 0.01  # ... and this share of vertices may be
    body_crossing_fraction: float = 0.01  # cloth edges passing through the body
    seam_crossing_fraction: float = 0.05  # seam vertex pairs whose segment passes through the body
    self_crossing_fraction: float = 0.005  # cloth edges crossing a cloth triangle
    seam_gap_m: float = 0.02  # a seam pair farther apart than this is open
    seam_open_fraction: float = 0.05  # ... and this share of pairs may be
    placed_inside_depth_m: float = 0.05  # at the start, a vertex this deep inside the body ...
    placed_inside_fraction: float = 0.15  # ... on this share of one panel's vertices: placed inside
    # the garment as a whole (its median vertex) or the lines it hangs from (its waist, collar,
    # strapless top: the median of their vertices) fell farther than this
    slide_drop_m: float = 0.10
    floor_m: float = 0.02  # a vertex this close to the body's lowest point lies on the floor


@dataclass(frozen=True)
class CheckResult:
    reason: str | None  # None: success
    reasons: tuple[str, ...]
    measures: dict

    @property
    def success(self) -> bool:
        return self.reason is None


CHECK_ORDER = (
    "explosion", "timeout", "penetration", "self-intersection", "slid-off", "seam-open", "not-settled",
)


def _top(y: np.ndarray) -> float:
    return float(np.quantile(y, 0.95))


def placed_inside_fraction(garment: GarmentMesh, initial_signed: np.ndarray, t: Thresholds = Thresholds()) -> float:
    """The largest share of one panel's vertices that start deep inside the body.

    Penalty contacts push such a panel out to the nearest surface, so the final mesh can
    look fine; the placement itself is wrong (GarmentCode's corpus stays below 5 %).
    """
    inside = initial_signed < -t.placed_inside_depth_m
    shares = [inside[o:o + len(p.uv)].mean() for p, o in zip(garment.panels, garment.offsets)]
    return float(max(shares)) if shares else 0.0


def fallen_to_floor_fraction(start_y: np.ndarray, end_y: np.ndarray, floor_y: float,
                             t: "Thresholds | None" = None) -> float:
    """Share of the vertices that fell onto the floor: at the floor now, and more than the slide
    distance lower than they started. Reported, not a failure: it was one until session 12, when 7
    floor-length gowns of the corpus failed by it with their waists and shoulders in place."""
    t = t or Thresholds()
    fallen = (end_y < floor_y + t.floor_m) & (start_y - end_y > t.slide_drop_m)
    return float(fallen.mean()) if len(fallen) else 0.0


def measure(run: SimRun, garment: GarmentMesh, body_min_y: float, signed_dist: np.ndarray,
            queries: BodyQueries, device: str, initial_signed: np.ndarray | None = None,
            held: np.ndarray | None = None) -> dict:
    """The numbers the checks decide on (all also written to the report). ``held``: the vertices
    of the attached lines (waist, collar, strapless top), whose drop tells a garment that slid."""
    x = run.positions
    tris = garment.triangles()
    edges = mesh_edges(tris)
    seams = garment.seam_pairs
    start = garment.positions() * CM
    gaps = np.linalg.norm(x[seams[:, 0]] - x[seams[:, 1]], axis=1) if len(seams) else np.zeros(0)
    finite = np.isfinite(x).all()
    out = {
        "frames": run.frames,
        "moving_fraction": run.moving_fraction,
        "inside_fraction": float((signed_dist < -Thresholds.inside_depth_m).mean()),
        "placed_inside_fraction": placed_inside_fraction(garment, initial_signed) if initial_signed is not None
        else 0.0,
        "body_crossing_fraction": float(queries.segments_through(x[edges[:, 0]], x[edges[:, 1]]).mean()),
        "seam_crossing_fraction": float(queries.segments_through(x[seams[:, 0]], x[seams[:, 1]]).mean())
        if len(seams) else 0.0,
        **_self_crossing(x, tris, seams, device, finite),
        "seam_gap_max_m": float(gaps.max()) if len(gaps) else 0.0,
        "seam_open_fraction": float((gaps > Thresholds.seam_gap_m).mean()) if len(gaps) else 0.0,
        "top_drop_m": _top(start[:, 1]) - _top(x[:, 1]),
        # the whole garment, not its top: a hood placed above the head drops onto it by
        # 10 cm and more while the garment stays where it belongs (docs/drape.md)
        "median_drop_m": float(np.median(start[:, 1] - x[:, 1])) if finite else 0.0,
        "on_floor_fraction": fallen_to_floor_fraction(start[:, 1], x[:, 1], body_min_y),
        "held_drop_m": _held_drop(start, x, held) if finite else 0.0,
    }
    return out


def _held_drop(start: np.ndarray, x: np.ndarray, held: np.ndarray | None) -> float:
    """How far the attached lines (the lines that hold a garment up: its waist, collar, strapless
    top) dropped, their median vertex; 0 for a garment without such lines."""
    if held is None or len(held) == 0:
        return 0.0
    return float(np.median(start[held, 1] - x[held, 1]))


def _self_crossing(x: np.ndarray, tris: np.ndarray, seams: np.ndarray, device: str, finite: bool) -> dict:
    """The share of cloth edges crossing a cloth triangle (d2gc's check), and their number, which
    is what GarmentCodeData counts (its default fails a drape above 300)."""
    if not finite:
        return {"self_crossing_fraction": 1.0, "self_crossing_count": -1}
    crossing = self_crossing_edges(x, tris, seams, device)
    return {"self_crossing_fraction": float(crossing.mean()), "self_crossing_count": int(crossing.sum())}


def decide(run: SimRun, m: dict, t: Thresholds = Thresholds()) -> CheckResult:
    failed = {
        "explosion": run.exploded,
        "timeout": run.timed_out,
        "penetration": m["inside_fraction"] > t.inside_fraction
        or m.get("placed_inside_fraction", 0.0) > t.placed_inside_fraction
        or m["body_crossing_fraction"] > t.body_crossing_fraction
        or m["seam_crossing_fraction"] > t.seam_crossing_fraction,
        "self-intersection": m["self_crossing_fraction"] > t.self_crossing_fraction,
        # not cloth on the floor: the body has no floor under it, and the hems of gowns drafted to
        # the floor hang past the feet while their waists stay up (docs/drape.md, session 12)
        "slid-off": m["median_drop_m"] > t.slide_drop_m or m.get("held_drop_m", 0.0) > t.slide_drop_m,
        "seam-open": m["seam_open_fraction"] > t.seam_open_fraction,
        "not-settled": not run.settled and not run.exploded and not run.timed_out,
    }
    reasons = tuple(name for name in CHECK_ORDER if failed[name])
    return CheckResult(reasons[0] if reasons else None, reasons, m)
