"""From a pattern IR to its cut plan: pieces with allowances and markings, seams matched.

Notches are placed by arc length from the ends of each stitch that meet (a stitch joins
the start of one edge to the end of the other, or start to start with ``right_wrong``), at
the same fractions of each side's length, so that on two sides of equal length they are at
the same distance from the seam's start, and any ease or gathering is spread evenly between
them. A seam whose longer side exceeds the shorter by more than :data:`GATHER_RATIO` (and
:data:`GATHER_MIN_CM`) is gathered: the longer side gets a gather mark; one longer by more than
:data:`EASE_MIN_CM` but less is eased, and says so.
"""

from __future__ import annotations

import math
from dataclasses import replace

import shapely
from shapely.geometry import LineString, Point

from d2gc.pattern.ir import Panel, Pattern, Stitch
from d2gc.pattern.pieces import outline
from d2gc.pattern.pieces.allowance import cutting_ring, ring_polygon
from d2gc.pattern.pieces.plan import (HEM, CutCount, CutPlan, DartMark, GatherMark, Notch, Piece,
                                       PieceEdge, Point2, PrintOptions, SeamRecord)

GATHER_RATIO = 1.05
GATHER_MIN_CM = 1.0
#: a seam whose sides differ by more than this (cm) is eased: the longer side is marked
EASE_MIN_CM = 0.3
#: seams shorter than this get no matching notch
NOTCH_MIN_SEAM_CM = 4.0
#: where two stitched edges meet at a turn smaller than this (degrees), their meeting point is notched
SMOOTH_JOIN_DEGREES = 25.0
#: a notch whose cutting-line point is further than this (cm) from the cutting line is marked on the sewing line
NOTCH_ON_CUT_CM = 0.01
#: the grainline spans this part of the piece's height along it
GRAINLINE_SPAN = 0.7
GRAINLINE_MIN_CM = 2.0
#: the grainline is tried this far (parts of the piece's width) beside the middle, where the label goes ...
GRAINLINE_SIDE_SHARES = (-0.25, 0.25)
#: ... and kept there when its chord is at least this part of the middle one
GRAINLINE_SIDE_MIN = 0.6


def build_cut_plan(pattern: Pattern, options: PrintOptions = PrintOptions(), *, invalid: tuple[str, ...] = ()
                   ) -> CutPlan:
    numbers = _stitch_numbers(pattern)
    lengths = {(p.name, k): outline.edge_length(p, e) for p in pattern.panels if outline.chained(p)
               for k, e in enumerate(p.edges)}
    seams, placed = _seams(pattern, lengths, options)
    pieces = [_piece(pattern, panel, options, numbers, placed, seams) for panel in pattern.panels]
    if options.merge_mirrored:
        pieces = _merge_mirror_twins(pieces)
    return CutPlan(pattern.name, size_label(pattern), tuple(pieces), tuple(seams), options, tuple(invalid),
                   size_code(pattern))


def size_label(pattern: Pattern) -> str:
    body = pattern.body
    if body is None:
        return "body: not recorded"
    shown = [(key, body.measurements[key]) for key in ("height", "bust", "waist", "hips") if key in body.measurements]
    return f"body {body.name}: " + ", ".join(f"{key} {value:.1f}" for key, value in shown)


#: the measurements a size is told by, and their letters in :func:`size_code`
SIZE_MEASUREMENTS = (("height", "H"), ("bust", "B"), ("waist", "W"), ("hips", "Hp"))


def size_code(pattern: Pattern) -> str:
    """The body as a short size on a label: ``H172 B100 W84 Hp103`` (cm)."""
    body = pattern.body
    if body is None:
        return "size not recorded"
    return " ".join(f"{letter}{body.measurements[key]:.0f}" for key, letter in SIZE_MEASUREMENTS
                    if key in body.measurements)


def _stitch_numbers(pattern: Pattern) -> dict[tuple[str, int], tuple[int, ...]]:
    marks: dict[tuple[str, int], list[int]] = {}
    for number, stitch in enumerate(pattern.stitches, start=1):
        for ref in (stitch.a, stitch.b):
            marks.setdefault((ref.panel, ref.edge), []).append(number)
    return {key: tuple(v) for key, v in marks.items()}


# --- seams and their notches -------------------------------------------------------------

def _seams(pattern: Pattern, lengths, options: PrintOptions):
    """(seam records, notches to place: (panel, edge) -> [(arc from the edge's start, stitch)])."""
    darts = outline.self_dart_edges(pattern)
    records, placed = [], {}
    for number, stitch in enumerate(pattern.stitches, start=1):
        a, b = (stitch.a.panel, stitch.a.edge), (stitch.b.panel, stitch.b.edge)
        if a not in lengths or b not in lengths or a in darts:
            continue
        record = _seam(number, stitch, lengths[a], lengths[b], options)
        records.append(record)
        placed.setdefault(a, []).extend((s, number) for s in record.notches_a)
        # b's notches are measured from the end that meets a's start: its end, unless right_wrong
        placed.setdefault(b, []).extend(((s if stitch.right_wrong else lengths[b] - s), number)
                                        for s in record.notches_b)
    return records, placed


def _seam(number: int, stitch: Stitch, la: float, lb: float, options: PrintOptions) -> SeamRecord:
    short, long_ = min(la, lb), max(la, lb)
    gathered = long_ > GATHER_RATIO * short and long_ - short > GATHER_MIN_CM
    count = 0 if short < NOTCH_MIN_SEAM_CM else max(1, round(short / options.notch_spacing_cm))
    fractions = [j / (count + 1) for j in range(1, count + 1)]
    at_a, at_b = tuple(f * la for f in fractions), tuple(f * lb for f in fractions)
    return SeamRecord(number, (stitch.a.panel, stitch.a.edge), (stitch.b.panel, stitch.b.edge), la, lb, gathered,
                      at_a, at_b)


# --- one piece -----------------------------------------------------------------------------

def _piece(pattern: Pattern, panel: Panel, options: PrintOptions, numbers, placed, seams) -> Piece:
    if not outline.chained(panel):
        return _unusable_piece(panel)
    kinds = outline.edge_kinds(pattern, panel)
    samples = [outline.sample(panel, e) for e in panel.edges]
    allowances = [_allowance(options, panel.name, k, kind) for k, kind in enumerate(kinds)]
    ccw = shapely.LinearRing([p for pts in samples for p in pts[:-1]]).is_ccw
    darts = _darts(pattern, panel)
    base, base_allowances = _close_darts(samples, allowances, darts)
    if ccw:
        cutting = cutting_ring(base, base_allowances, options.mitre_limit)
    else:
        cutting = cutting_ring([pts[::-1] for pts in reversed(base)], base_allowances[::-1], options.mitre_limit)
    sewing = [p for pts in samples for p in pts[:-1]]
    cut_base = [p for pts in base for p in pts[:-1]]
    eased = _eased_edges(panel.name, seams)
    edges = tuple(PieceEdge(k, kinds[k], allowances[k], outline.edge_length(panel, e), samples[k],
                            numbers.get((panel.name, k), ()), eased.get((panel.name, k), (0, False))[1])
                  for k, e in enumerate(panel.edges))
    side = 1.0 if ccw else -1.0
    return Piece(panel.name, panel, tuple(sewing if ccw else sewing[::-1]), cutting, edges,
                 notches=_notches(panel, edges, placed, side, cutting),
                 gathers=tuple(GatherMark(k, edges[k].points if ccw else edges[k].points[::-1], edges[k].length,
                                          eased[(panel.name, k)][0], "gather" if eased[(panel.name, k)][1] else "ease")
                               for k in range(len(edges)) if (panel.name, k) in eased),
                 darts=darts, cut_base=tuple(cut_base if ccw else cut_base[::-1]),
                 crossed=not shapely.Polygon(sewing).is_valid,
                 grainline=_grainline(sewing, outline.grain_direction(panel, _arm_pose(pattern))))


def _close_darts(samples: list, allowances: list[float], darts: tuple[DartMark, ...]) -> tuple[list, list[float]]:
    """The edge chain the cutting line is offset from: each dart's two legs replaced by the
    straight line across its mouth, so the dart is folded out of one piece of fabric, not cut
    away (its legs stay sewing lines inside the piece)."""
    n = len(samples)
    second_of = {}
    for dart in darts:
        i, j = sorted(dart.legs)
        if j - i == 1:
            second_of[i] = j
        elif (i, j) == (0, n - 1):
            second_of[n - 1] = 0
    seconds = set(second_of.values())
    start = next((k for k in range(n) if k not in seconds), 0)  # no dart straddles the chain's start
    chain, chain_allowances, skip = [], [], set()
    for k in ((start + m) % n for m in range(n)):
        if k in skip:
            continue
        if k in second_of:
            j = second_of[k]
            chain.append((samples[k][0], samples[j][-1]))
            chain_allowances.append(max(allowances[k], allowances[j]))
            skip.add(j)
        else:
            chain.append(samples[k])
            chain_allowances.append(allowances[k])
    return chain, chain_allowances


def _unusable_piece(panel: Panel) -> Piece:
    """A panel whose edges do not close (an invalid pattern written anyway): its corners only."""
    ring = tuple((float(x), float(y)) for x, y in panel.vertices if math.isfinite(x) and math.isfinite(y))
    return Piece(panel.name, panel, ring, ring, ())


def _allowance(options: PrintOptions, panel: str, edge: int, kind: str) -> float:
    override = options.override(panel, edge)
    if override is not None:
        return max(0.0, override)
    return options.hem_allowance_cm if kind == HEM else options.seam_allowance_cm


def _eased_edges(panel: str, seams) -> dict[tuple[str, int], tuple[float, bool]]:
    """(panel, edge) of the longer side of each eased or gathered seam -> (the partner's length,
    whether it is gathered)."""
    out = {}
    for seam in seams:
        if seam.gathered or abs(seam.length_a - seam.length_b) > EASE_MIN_CM:
            longer, to = (seam.a, seam.length_b) if seam.length_a > seam.length_b else (seam.b, seam.length_a)
            if longer[0] == panel:
                out[longer] = (to, seam.gathered)
    return out


def _outward(tangent: Point2, side: float) -> Point2:
    return (side * tangent[1], -side * tangent[0])


def _notches(panel: Panel, edges: tuple[PieceEdge, ...], placed, side: float, cutting) -> tuple[Notch, ...]:
    notches = []
    cut_line = LineString(list(cutting) + list(cutting[:1]))
    for edge in edges:
        at = [(arc, stitch, "match") for arc, stitch in placed.get((panel.name, edge.index), [])]
        at += [(arc, stitch, "join") for arc, stitch in _smooth_join(panel, edges, edge.index)]
        for arc, stitch, kind in sorted(at):
            point, tangent = outline.frame_at(panel, panel.edges[edge.index], arc)
            normal = _outward(tangent, side)
            cut = (point[0] + edge.allowance * normal[0], point[1] + edge.allowance * normal[1])
            on_cut = cut_line.distance(Point(cut)) <= NOTCH_ON_CUT_CM
            notches.append(Notch(edge.index, arc, tuple(point), cut, stitch, kind, on_cut))
    return tuple(notches)


def _smooth_join(panel: Panel, edges: tuple[PieceEdge, ...], index: int) -> list[tuple[float, int]]:
    """A notch at the start of a stitched edge that continues the previous stitched edge
    smoothly: the point where one seam ends and the next begins along one line."""
    edge, before = edges[index], edges[index - 1]
    if not edge.stitches or not before.stitches or set(edge.stitches) & set(before.stitches):
        return []
    _, t_in = outline.frame_at(panel, panel.edges[index - 1], before.length)
    _, t_out = outline.frame_at(panel, panel.edges[index], 0.0)
    turn = math.degrees(abs(math.atan2(t_in[0] * t_out[1] - t_in[1] * t_out[0], t_in[0] * t_out[0] + t_in[1] * t_out[1])))
    return [(0.0, edge.stitches[0])] if turn < SMOOTH_JOIN_DEGREES else []


def _darts(pattern: Pattern, panel: Panel) -> tuple[DartMark, ...]:
    marks = []
    for stitch in pattern.stitches:
        if stitch.a.panel == panel.name == stitch.b.panel:
            apex = outline.dart_apex(panel, stitch.a.edge, stitch.b.edge)
            if apex is not None and outline.adjacent(panel, stitch.a.edge, stitch.b.edge):
                marks.append(DartMark(tuple(panel.vertices[apex]), (stitch.a.edge, stitch.b.edge)))
    return tuple(marks)


def _arm_pose(pattern: Pattern) -> float:
    body = pattern.body
    if body is not None and "arm_pose_angle" in body.measurements:
        return float(body.measurements["arm_pose_angle"])
    return outline.DEFAULT_ARM_POSE_DEGREES


def _grainline(sewing: list[Point2], direction: Point2) -> tuple[Point2, Point2] | None:
    """A line along ``direction`` spanning GRAINLINE_SPAN of the piece's chord, inside the
    piece: beside its middle (a quarter of the piece's width across the grain, so that it
    clears the label there) where that chord is long enough, else through the middle."""
    polygon = ring_polygon(sewing)
    middle = polygon.centroid if polygon.contains(polygon.centroid) else polygon.representative_point()
    across = (-direction[1], direction[0])
    spread = [(x - middle.x) * across[0] + (y - middle.y) * across[1] for x, y in polygon.exterior.coords]
    central = _chord(polygon, (middle.x, middle.y), direction)
    if central is None:
        return None
    for share in GRAINLINE_SIDE_SHARES:
        shift = share * (max(spread) - min(spread))
        chord = _chord(polygon, (middle.x + shift * across[0], middle.y + shift * across[1]), direction)
        if chord is not None and chord[2] >= GRAINLINE_SIDE_MIN * central[2]:
            break
    else:
        chord = central
    cx, cy, length = chord
    half = GRAINLINE_SPAN * length / 2
    if 2 * half < GRAINLINE_MIN_CM:
        return None
    dx, dy = direction  # drawn from the bottom (as worn) to the top
    return ((cx + half * dx, cy + half * dy), (cx - half * dx, cy - half * dy))


def _chord(polygon, through: Point2, direction: Point2) -> tuple[float, float, float] | None:
    """(middle x, middle y, length) of the longest chord of the polygon along ``direction``
    through the point."""
    x0, y0, x1, y1 = polygon.bounds
    reach = math.hypot(x1 - x0, y1 - y0) + 1.0
    (px, py), (dx, dy) = through, direction
    cut = polygon.intersection(LineString([(px - reach * dx, py - reach * dy), (px + reach * dx, py + reach * dy)]))
    segments = [g for g in getattr(cut, "geoms", [cut]) if isinstance(g, LineString) and not g.is_empty]
    if not segments:
        return None
    longest = max(segments, key=lambda g: g.length)
    (ax, ay), (bx, by) = longest.coords[0], longest.coords[-1]
    return ((ax + bx) / 2, (ay + by) / 2, longest.length)


# --- mirror twins ----------------------------------------------------------------------------

def _merge_mirror_twins(pieces: list[Piece]) -> list[Piece]:
    kept: list[Piece] = []
    for piece in pieces:
        twin_index = next((k for k, other in enumerate(kept) if other.cut.twin is None and _mirrors(other, piece)), None)
        if twin_index is None:
            kept.append(piece)
        else:
            first = kept[twin_index]
            kept[twin_index] = replace(first, cut=CutCount(2, mirrored=True, twin=piece.name))
    return kept


def _signature(points, mirrored: bool) -> list[tuple[float, float]]:
    pts = [(-x, y) if mirrored else (x, y) for x, y in points]
    x0, y0 = min(p[0] for p in pts), min(p[1] for p in pts)
    return sorted((round(x - x0, 2), round(y - y0, 2)) for x, y in pts)


def _mirrors(a: Piece, b: Piece) -> bool:
    """Whether b is a's mirror image: outline corners, cutting area and notches alike."""
    if not a.edges or not b.edges or len(a.notches) != len(b.notches) or len(a.edges) != len(b.edges):
        return False
    if abs(ring_polygon(a.cutting).area - ring_polygon(b.cutting).area) > 1e-2:
        return False
    if sorted(e.kind for e in a.edges) != sorted(e.kind for e in b.edges):
        return False
    corners = list(a.panel.vertices), list(b.panel.vertices)
    if _signature(corners[0], False) != _signature(corners[1], True):
        return False
    return not a.notches or _signature([n.sewing for n in a.notches] + corners[0], False) == _signature(
        [n.sewing for n in b.notches] + corners[1], True)
