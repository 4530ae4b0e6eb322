"""The success checks that decide whether a drape succeeded (SSR), each a named reason.

A drape fails for the first reason in :data:`CHECK_ORDER` that applies (all that apply
are reported). The thresholds follow GarmentCodeData's simulation checks where it has
one (body penetration and self-intersection counted on the final mesh, a frame cap,
NaN); d2gc adds seams that did not close (too many pairs apart, or a slit along one stitch),
the body coming out through one patch of cloth (a poke, however few edges the garment has
through the body in all) and garments that slid off. ``docs/drape.md`` lists and justifies
every number and shows what the pictures of the examples showed beside each verdict.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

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
    # a slit: a stretch of one stitch whose sides lie farther apart than slit_gap_m ...
    slit_gap_m: float = 0.007
    slit_length_m: float = 0.04  # ... over more than this length of the stitched edge
    # a poke: the body through one patch of cloth, more than this length of its cloth edges
    # inside the body. Calibrated on the pictures of the examples (docs/drape.md, "What the
    # pictures show"), as the slit's: a seam shut to 5 mm shows as a line of 1-2 pixels on most
    # seams at 4 cm and is no opening; a slit is a wedge, and a poke a grey spot on the cloth
    poke_length_m: float = 0.015
    # ... counted only where a cloth vertex of the patch lies at least this deep inside the body.
    # 0: every patch counts. No depth tells the pokes the pictures show from the false alarms of
    # 1 cm drapes: a high collar's vertices lie up to 4.3 mm inside the neck (its edges cut the
    # jaw 12 mm deep), while fingers through a skirt have theirs within 2.2 mm of the surface
    # (edges 8.5 mm deep), and at 4 cm the examples' pokes within 0 mm: a depth that passes the
    # collars passes those too (docs/drape.md, "Poke depth")
    poke_depth_m: float = 0.0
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


# a run the frame cap stopped is judged on a frame of the drape in motion: that it did not
# settle is said first, what the checks found on that frame after it
CHECK_ORDER = (
    "explosion", "timeout", "not-settled", "penetration", "self-intersection", "slid-off", "seam-open",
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
    distance lower than they started. Reported, not a failure: the body has no floor, so the hems
    of floor-length gowns hang past the feet while their waists and shoulders stay in place."""
    t = t or Thresholds()
    fallen = (end_y < floor_y + t.floor_m) & (start_y - end_y > t.slide_drop_m)
    return float(fallen.mean()) if len(fallen) else 0.0


def measure(run: SimRun, garment: GarmentMesh, body_min_y: float, signed_dist: np.ndarray,
            queries: BodyQueries, device: str, initial_signed: np.ndarray | None = None,
            held: np.ndarray | None = None, t: Thresholds = Thresholds()) -> dict:
    """The numbers the checks decide on (all also written to the report). ``held``: the vertices
    of the attached lines (waist, collar, strapless top), whose drop tells a garment that slid;
    ``t``: the thresholds, of which the poke's depth selects the pokes measured."""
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
        "seam_crossing_fraction": float(queries.segments_through(x[seams[:, 0]], x[seams[:, 1]]).mean())
        if len(seams) else 0.0,
        **_self_crossing(x, tris, seams, device, finite),
        **_pokes(x, edges, queries, garment, finite, t),
        "seam_gap_max_m": float(gaps.max()) if len(gaps) else 0.0,
        "seam_open_fraction": float((gaps > Thresholds.seam_gap_m).mean()) if len(gaps) else 0.0,
        **_slits(x, garment, finite),
        "top_drop_m": _top(start[:, 1]) - _top(x[:, 1]),
        # the whole garment, not its top: a hood placed above the head drops onto it by
        # 10 cm and more while the garment stays where it belongs (docs/drape.md)
        "median_drop_m": float(np.median(start[:, 1] - x[:, 1])) if finite else 0.0,
        "on_floor_fraction": fallen_to_floor_fraction(start[:, 1], x[:, 1], body_min_y),
        "held_drop_m": _held_drop(start, x, held) if finite else 0.0,
    }
    return out


def slit_lengths(x: np.ndarray, garment: GarmentMesh, gap_m: float) -> np.ndarray:
    """The slits along the stitches, each as the length (m, of the stitched edge at rest) over
    which its two sides lie farther apart than ``gap_m``: between two pairs the gap is taken to
    change linearly, so a slit is measured to where it closes, not to the next pair."""
    return np.asarray([length for length, _ in stitch_slits(x, garment, gap_m)], dtype=float)


def stitch_slits(x: np.ndarray, garment: GarmentMesh, gap_m: float) -> list[tuple[float, int]]:
    """(length, index of its stitch in :meth:`GarmentMesh.stitch_runs`) of every slit."""
    slits: list[tuple[float, int]] = []
    uv = garment.uvs() * CM
    for k, run in enumerate(garment.stitch_runs()):
        gaps = np.linalg.norm(x[run[:, 0]] - x[run[:, 1]], axis=1)
        rest = 0.5 * (np.linalg.norm(np.diff(uv[run[:, 0]], axis=0), axis=1)
                      + np.linalg.norm(np.diff(uv[run[:, 1]], axis=0), axis=1))
        slits += [(length, k) for length in _runs_of(_open_share(gaps[:-1], gaps[1:], gap_m) * rest, gaps > gap_m)]
    return slits


def _open_share(a: np.ndarray, b: np.ndarray, gap_m: float) -> np.ndarray:
    """The share of each segment over which a gap changing linearly from a to b exceeds gap_m."""
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    span = np.where(hi > lo, hi - lo, 1.0)
    share = np.where(lo > gap_m, 1.0, np.clip((hi - gap_m) / span, 0.0, 1.0))
    return share * (hi > gap_m)


def _runs_of(lengths: np.ndarray, open_pairs: np.ndarray) -> list[float]:
    """Sums of the open lengths of consecutive segments: a slit goes on past a pair that is open
    itself (segment j runs from pair j to pair j + 1) and ends at one that is closed."""
    out, current = [], 0.0
    for j, length in enumerate(lengths):
        current += float(length)
        if not open_pairs[j + 1]:
            if current > 0.0:
                out.append(current)
            current = 0.0
    if current > 0.0:
        out.append(current)
    return out


#: points sampled along a cloth edge that crosses the body, to measure how much of it lies inside
POKE_SAMPLES = 8


@dataclass(frozen=True)
class Poke:
    """The body through one patch of cloth: its cloth edges' length inside the body (m), how deep
    inside the body its deepest cloth vertex lies (m, 0 when none is inside) and a vertex of the
    patch (to name the panel)."""

    length_m: float
    depth_m: float
    vertex: int


def body_pokes(x: np.ndarray, edges: np.ndarray, crossing: np.ndarray, queries: BodyQueries) -> list[Poke]:
    """Where the body comes out through the cloth: the crossing edges grouped into pokes (edges
    that share a vertex, so one panel's each), every poke the summed length of its edges that
    lies inside the body. A poke is local: one of a few centimetres shows in the pictures although
    the garment's share of crossing edges stays far below the global threshold."""
    hit = edges[crossing]
    if len(hit) == 0:
        return []
    t = (np.arange(POKE_SAMPLES) + 0.5) / POKE_SAMPLES
    a, b = x[hit[:, 0]], x[hit[:, 1]]
    samples = a[:, None, :] + t[None, :, None] * (b - a)[:, None, :]
    inside = queries.signed_distance(samples.reshape(-1, 3)).reshape(len(hit), POKE_SAMPLES) < 0.0
    inside_length = np.linalg.norm(b - a, axis=1) * inside.mean(axis=1)
    ids, local = np.unique(hit, return_inverse=True)
    local = local.reshape(-1, 2)
    graph = sp.coo_matrix((np.ones(len(hit)), (local[:, 0], local[:, 1])), shape=(len(ids), len(ids)))
    count, component = connected_components(graph, directed=False)
    of_edge = component[local[:, 0]]
    lengths = np.bincount(of_edge, weights=inside_length, minlength=count)
    depths = np.zeros(count)
    np.maximum.at(depths, component, np.maximum(-queries.signed_distance(x[ids]), 0.0))
    first = {int(c): int(hit[e, 0]) for e, c in reversed(list(enumerate(of_edge)))}
    return [Poke(float(lengths[c]), float(depths[c]), first[c]) for c in range(count)]


def _pokes(x: np.ndarray, edges: np.ndarray, queries: BodyQueries, garment: GarmentMesh, finite: bool,
           t: Thresholds = Thresholds()) -> dict:
    """The share of cloth edges through the body; the largest poke (m of cloth edge inside) of
    those with a vertex at least ``poke_depth_m`` deep, its depth (m, its deepest cloth vertex) and
    the panel it is on; and the largest of the shallower ones."""
    if not finite:
        return {"body_crossing_fraction": 1.0, "body_poke_max_m": 0.0, "body_poke_depth_m": 0.0,
                "body_poke_panel": None, "body_poke_shallow_max_m": 0.0}
    crossing = queries.segments_through(x[edges[:, 0]], x[edges[:, 1]])
    pokes = body_pokes(x, edges, crossing, queries)
    deep = [poke for poke in pokes if poke.depth_m >= t.poke_depth_m]
    worst = max(deep, key=lambda poke: poke.length_m, default=None)
    shallow = max((poke.length_m for poke in pokes if poke.depth_m < t.poke_depth_m), default=0.0)
    return {"body_crossing_fraction": float(crossing.mean()) if len(crossing) else 0.0,
            "body_poke_max_m": worst.length_m if worst else 0.0,
            "body_poke_depth_m": worst.depth_m if worst else 0.0,
            "body_poke_panel": garment.panels[garment.vertex_panel()[worst.vertex]].name if worst else None,
            "body_poke_shallow_max_m": shallow}


def _slits(x: np.ndarray, garment: GarmentMesh, finite: bool, t: Thresholds = Thresholds()) -> dict:
    """The longest slit, the panels its stitch joins, and the summed length of all slits (m of
    stitched edge)."""
    slits = stitch_slits(x, garment, t.slit_gap_m) if finite else []
    worst = max(slits, default=None)
    where = None
    if worst is not None:
        run, panel_of = garment.stitch_runs()[worst[1]], garment.vertex_panel()
        where = [garment.panels[panel_of[v]].name for v in run[0]]
    return {"seam_slit_max_m": worst[0] if worst else 0.0, "seam_slit_panels": where,
            "seam_slit_total_m": float(sum(length for length, _ in slits))}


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


def where_it_failed(m: dict, t: Thresholds = Thresholds()) -> list[str]:
    """The panels where the local checks failed, in words: where a person should look."""
    places = []
    if m.get("body_poke_max_m", 0.0) > t.poke_length_m and m.get("body_poke_panel"):
        depth_mm = 1000 * m.get("body_poke_depth_m", 0.0)
        # the body between cloth vertices that stay outside it shows only where the edges do
        depth = f"its deepest cloth vertex {depth_mm:.0f} mm inside" if depth_mm >= 0.5 else "its cloth vertices outside it"
        places.append(f"the body comes through panel {m['body_poke_panel']!r} "
                      f"({100 * m['body_poke_max_m']:.1f} cm of cloth edge inside it, {depth})")
    if m.get("seam_slit_max_m", 0.0) > t.slit_length_m and m.get("seam_slit_panels"):
        places.append("the seam of " + " and ".join(repr(p) for p in m["seam_slit_panels"])
                      + f" is open over {100 * m['seam_slit_max_m']:.1f} cm")
    return places


def decide(run: SimRun, m: dict, t: Thresholds = Thresholds()) -> CheckResult:
    failed = {
        "explosion": run.exploded,
        "timeout": run.timed_out,
        "penetration": m["inside_fraction"] > t.inside_fraction
        or m.get("placed_inside_fraction", 0.0) > t.placed_inside_fraction
        or m["body_crossing_fraction"] > t.body_crossing_fraction
        or m["seam_crossing_fraction"] > t.seam_crossing_fraction
        or m.get("body_poke_max_m", 0.0) > t.poke_length_m,
        "self-intersection": m["self_crossing_fraction"] > t.self_crossing_fraction,
        # not cloth on the floor: the body has no floor under it, and the hems of gowns drafted to
        # the floor hang past the feet while their waists stay up (docs/drape.md, "slid-off")
        "slid-off": m["median_drop_m"] > t.slide_drop_m or m.get("held_drop_m", 0.0) > t.slide_drop_m,
        "seam-open": m["seam_open_fraction"] > t.seam_open_fraction or m.get("seam_slit_max_m", 0.0) > t.slit_length_m,
        "not-settled": not run.settled and not run.exploded and not run.timed_out,
    }
    reasons = tuple(name for name in CHECK_ORDER if failed[name])
    return CheckResult(reasons[0] if reasons else None, reasons, m)
