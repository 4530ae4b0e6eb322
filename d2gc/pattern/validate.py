"""Validation of a pattern IR: is it a pattern that can be cut, sewn and simulated?

``validate_pattern`` checks, in one pass, everything the GarmentCode format cannot express
(bottoms.md §10 and the schema's list of cross-reference rules) plus the geometry
GarmentCode's own self-intersection check looks at:

* panels: at least two edges, endpoint indices in range, one closed edge loop, no
  zero-length edges, usable curvature parameters, no unused vertices (warning), a simple
  outline (no two edges crossing, curves sampled finely), positive area, and the winding
  convention below;
* stitches: both sides name existing panels and edges, no edge sewn twice or to itself,
  lengths that agree up to gathering, and ends that meet the way the 3D placement suggests.

Winding convention: GarmentCode does not fix the sense of a panel's loop in its own frame
(about half the corpus panels run clockwise), but every valid corpus panel satisfies one
rule, which is what is checked: the oriented normal ``R·(0, 0, sign(area))`` (R the writer
rotation, area the signed area in the panel frame, y up) points away from the body's
vertical axis (world x = z = 0), i.e. the loop is counter-clockwise seen from outside.

Every diagnostic carries the panel / edge / stitch in ``ctx`` and is located at the IR
node's ``provenance`` when it has one, else at its JSON pointer in the written file.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from itertools import chain
from typing import Any, Iterable, Iterator

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPoint, Point, Polygon
from shapely.ops import unary_union
from shapely.validation import explain_validity

from d2gc.runtime import geometry
from d2gc.pattern.gcjson import rotation_in_range
from d2gc.pattern.ir import Edge, EdgeRef, Panel, Pattern, Stitch
from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.diagnostics.pointers import pointer_join

#: Points per curved edge for the outline checks (GarmentCode's own check uses 10).
CURVE_SAMPLES = 64
#: Segments per curved edge in GarmentCode's own self-intersection check.
GARMENTCODE_SEGMENTS = 10
#: Intersections closer than this (cm) to the vertex two adjacent edges share are their join.
JOIN_TOLERANCE_CM = 1e-6
#: Smallest enclosed area (cm^2) a panel may have.
MIN_AREA_CM2 = 1e-3
#: Stitch length ratio (longer / shorter) above which gathering is flagged, and from which (3:1
#: and more, the fullest gathering sewing practice uses) the stitch is an error. The largest
#: ratio over every valid GarmentCode corpus pattern is 2.71 (a ruffled cuff); 99% are below 1.79.
GATHER_WARNING_RATIO = 2.0
GATHER_ERROR_RATIO = 3.0
#: A stitch is "twisted" when its pairing of ends is this much worse than the other pairing
#: in the initial 3D placement: chosen > ratio * other + slack (corpus: chosen <= 1.11 * other).
TWIST_RATIO = 1.5
TWIST_SLACK_CM = 5.0
#: Relative slack of the Bézier length bounds that spare the stitch check the exact lengths.
_LENGTH_MARGIN = 1e-6
#: At most this many crossing pairs are reported per panel.
MAX_CROSSINGS_PER_PANEL = 20
#: the largest coordinate (vertex or translation, cm) a pattern may have: 100 m, far beyond any
#: garment, while squares and sums of such numbers stay exact enough for every later stage
MAX_COORDINATE_CM = 1e4
#: errors whose numbers no emitter can write (bare NaN is not JSON; a 1e300 cm outline cannot be
#: laid out or meshed): such a pattern is refused even where invalid patterns may be written
UNWRITABLE_CODES = frozenset({"pattern-not-finite", "pattern-too-large"})


#: the last pattern validated and what was found: a compile validates the pattern at the written
#: precision, and writing its files validates that same (frozen) object again before writing
_LAST: tuple[Pattern, tuple[Diagnostic, ...]] | None = None


def validate_pattern(pattern: Pattern) -> list[Diagnostic]:
    """Every problem of the pattern, panels in IR order, then stitches."""
    global _LAST
    last = _LAST
    if last is not None and last[0] is pattern:
        return list(last[1])
    out = _validate(pattern)
    _LAST = (pattern, tuple(out))
    return out


def _validate(pattern: Pattern) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    if not pattern.panels:
        out.append(make("pattern-empty", "the pattern has no panels", Location(pointer="/pattern/panels")))
    checked: list[tuple[Panel, list[Diagnostic], bool]] = []  # each panel's findings, and whether it is sound
    first: dict[str, Panel] = {}
    for panel in pattern.panels:
        if panel.name in first:
            checked.append((panel, [_panel_diag(panel, "pattern-duplicate-panel",
                                                f"panel name {panel.name!r} is used twice")], False))
            continue
        first[panel.name] = panel
        problems, sound = _check_panel(panel)
        checked.append((panel, problems, sound))
    sound = [panel for panel, _, ok in checked if ok]
    outlines: dict[str, _Outline | None] = dict.fromkeys(first)
    outlines.update(zip((p.name for p in sound), _sample_outlines(sound)))
    for panel, problems, ok in checked:
        out += problems
        if ok:
            out += _check_outline(outlines[panel.name])
    out += _check_stitches(pattern, outlines)
    return out


# ----------------------------------------------------------------------------- locations


def _panel_pointer(panel: str) -> str:
    return pointer_join("/pattern/panels", panel)


def _edge_pointer(panel: str, edge: int) -> str:
    return pointer_join(_panel_pointer(panel) + "/edges", edge)


def _where(node: Any, pointer: str) -> Location:
    provenance = getattr(node, "provenance", None)
    return provenance if provenance is not None else Location(pointer=pointer)


def _panel_diag(panel: Panel, code: str, message: str, **ctx: Any) -> Diagnostic:
    return make(code, f"panel {panel.name!r}: {message}", _where(panel, _panel_pointer(panel.name)),
                panel=panel.name, **ctx)


def _edge_diag(panel: Panel, index: int, code: str, message: str, **ctx: Any) -> Diagnostic:
    edge = panel.edges[index] if 0 <= index < len(panel.edges) else None
    node = edge if edge is not None and edge.provenance is not None else panel
    pointer = _edge_pointer(panel.name, index)
    return make(code, f"panel {panel.name!r}, edge {index}: {message}", _where(node, pointer),
                panel=panel.name, edge=index, **ctx)


# ----------------------------------------------------------------------------- panels


@dataclass(frozen=True)
class _Outline:
    """A structurally sound panel's sampled outline (panel frame): its vertices and each curved
    edge's samples as float arrays, the closed ring they make (each edge's points but its last),
    its signed area, simplicity and centre: sampled once, read by every check."""

    panel: Panel
    vertices: np.ndarray  # (n, 2): each vertex's x and y as floats
    curves: dict[int, np.ndarray]  # curved edge index -> its CURVE_SAMPLES + 1 points, (m, 2)
    ring: np.ndarray  # (r, 2)
    area: float
    rotation: Any  # the panel's rotation matrix
    simple: bool  # LinearRing(ring).is_simple, for a ring of 3 points or more
    centre: tuple[float, float]  # the mean of the ring's points

    def polyline(self, index: int) -> tuple[geometry.Point2, ...]:
        """Edge ``index`` as sampled: a straight edge's two ends, a curve's samples."""
        samples = self.curves.get(index)
        if samples is not None:
            return tuple(map(tuple, samples.tolist()))
        edge = self.panel.edges[index]
        return tuple(map(tuple, self.vertices[[edge.start, edge.end]].tolist()))

    def end_point(self, index: int) -> geometry.Point2:
        """The last point of :meth:`polyline` (the edge's end as sampled)."""
        samples = self.curves.get(index)
        if samples is not None:
            return tuple(samples[-1].tolist())
        return tuple(self.vertices[self.panel.edges[index].end].tolist())

    def edge_ends(self, index: int) -> tuple[geometry.Point2, geometry.Point2]:
        edge = self.panel.edges[index]
        return self.panel.vertices[edge.start], self.panel.vertices[edge.end]

    def edge_length(self, index: int) -> float:
        edge = self.panel.edges[index]
        start, end = self.panel.vertices[edge.start], self.panel.vertices[edge.end]
        if edge.curvature is None:  # geometry.edge_length's chord, without its calls
            return math.hypot(end[0] - start[0], end[1] - start[1])
        return geometry.edge_length(start, end, edge.curvature)

    def length_bounds(self, index: int) -> tuple[float, float]:
        """Bounds on :meth:`edge_length` that hold for the computed length too: lines and arcs
        are measured exactly, a Bézier is no shorter than its chord and no longer than its
        control polygon (the margin covers the quadrature's error many times over)."""
        edge = self.panel.edges[index]
        curvature = edge.curvature
        if curvature is None or curvature.kind == "circle":
            length = self.edge_length(index)
            return length, length
        start, end = self.panel.vertices[edge.start], self.panel.vertices[edge.end]
        ctrl = geometry.bezier_controls(start, end, curvature)
        chord = math.hypot(end[0] - start[0], end[1] - start[1])
        polygon = sum([math.hypot(q[0] - p[0], q[1] - p[1]) for p, q in zip(ctrl, ctrl[1:])])
        return chord * (1 - _LENGTH_MARGIN), polygon * (1 + _LENGTH_MARGIN)


def _check_panel(panel: Panel) -> tuple[list[Diagnostic], bool]:
    """The panel's number, structure and curvature problems, and whether it is sound enough for
    its outline to be sampled and checked (no error among them)."""
    if _plain_numbers(panel) and _plain_structure(panel) and _plain_curvatures(panel):
        return [], True  # the common case: nothing to say, no generator run
    structural = list(_check_numbers(panel)) + list(_check_structure(panel))
    if any(d.is_error for d in structural):
        return structural, False
    curves = list(_check_curvatures(panel))
    structural += curves
    return structural, not any(d.is_error for d in curves)


def _finite(values: Iterable[float]) -> bool:
    return all(isinstance(v, (int, float)) and math.isfinite(v) for v in values)


def _plain_points(points) -> bool:
    """True when every point is made of finite floats or ints (``_finite`` of each), told with a
    few calls; False says nothing (the long way decides)."""
    try:
        values = [*chain.from_iterable(points)]
    except TypeError:
        return False
    if not {*map(type, values)} <= _PLAIN_NUMBER_TYPES:
        return False
    try:
        return math.isfinite(sum(values))
    except OverflowError:  # an int too large for a float
        return False


_PLAIN_NUMBER_TYPES = frozenset({float, int})


def _plain_numbers(panel: Panel) -> bool:
    """True when :func:`_check_numbers` has nothing to say, told with a few calls: every number a
    float or int, all finite (their sum is), none beyond MAX_COORDINATE_CM, the rotation in range."""
    try:
        values = [*panel.translation, *chain.from_iterable(panel.vertices)]
    except TypeError:
        return False
    rotation = panel.rotation
    if len(rotation) != 3 or not {*map(type, values), *map(type, rotation)} <= _PLAIN_NUMBER_TYPES:
        return False
    try:
        finite = math.isfinite(sum(values))
    except OverflowError:  # an int too large for a float
        return False
    return finite and (not values or max(map(abs, values)) <= MAX_COORDINATE_CM) and rotation_in_range(rotation)


def _check_numbers(panel: Panel) -> Iterator[Diagnostic]:
    if _plain_numbers(panel):
        return
    for what, values in (("translation", panel.translation), ("rotation", panel.rotation)):
        if not _finite(values):
            yield _panel_diag(panel, "pattern-not-finite", f"{what} {list(values)} is not finite", what=what)
    bad = [i for i, v in enumerate(panel.vertices) if not _finite(v)]
    if bad:
        yield _panel_diag(panel, "pattern-not-finite", f"vertices {bad} are not finite", vertices=bad)
    yield from _check_extent(panel)
    if _finite(panel.rotation) and not rotation_in_range(panel.rotation):
        yield _panel_diag(panel, "pattern-rotation-range", f"rotation {list(panel.rotation)} is outside "
                          "GarmentCode's Euler ranges", value=list(panel.rotation))


def _too_far(values: Iterable[float]) -> bool:
    return _finite(values) and any(abs(v) > MAX_COORDINATE_CM for v in values)


def _check_extent(panel: Panel) -> Iterator[Diagnostic]:
    far = [i for i, v in enumerate(panel.vertices) if _too_far(v)]
    if far:
        worst = max(abs(c) for i in far for c in panel.vertices[i])
        yield _panel_diag(panel, "pattern-too-large", f"vertices {far[:10]}{' ...' * (len(far) > 10)} lie "
                          f"{worst:.6g} cm from the origin, beyond {MAX_COORDINATE_CM:g} cm",
                          vertices=far, value=worst, max=MAX_COORDINATE_CM, unit="cm")
    if _too_far(panel.translation):
        yield _panel_diag(panel, "pattern-too-large", f"translation {list(panel.translation)} is beyond "
                          f"{MAX_COORDINATE_CM:g} cm", what="translation", max=MAX_COORDINATE_CM, unit="cm")


def _plain_structure(panel: Panel) -> bool:
    """True when :func:`_check_structure` has nothing to say, told in one pass: integer indices
    forming one closed loop (each edge starts where the one before ends) through every vertex
    once, no edge from a vertex to itself or between two coinciding points."""
    edges, vertices = panel.edges, panel.vertices
    if len(edges) < 2:
        return False
    starts, ends = [e.start for e in edges], [e.end for e in edges]
    if {*map(type, starts), *map(type, ends)} != {int} or starts != ends[-1:] + ends[:-1]:
        return False  # the ends are then the starts, shifted: the same vertices
    if min(starts) < 0 or max(starts) >= len(vertices) or len(set(starts)) != len(vertices):
        return False
    tol = geometry.SAME_POINT_TOL
    for start, end in zip(starts, ends):
        a, b = vertices[start], vertices[end]
        if start == end or (abs(a[0] - b[0]) < tol and abs(a[1] - b[1]) < tol):  # geometry.same_point
            return False
    return True


def _check_structure(panel: Panel) -> Iterator[Diagnostic]:
    if _plain_structure(panel):
        return
    n_edges, n_vertices = len(panel.edges), len(panel.vertices)
    if n_edges < 2:
        yield _panel_diag(panel, "pattern-panel-too-few-edges", f"{n_edges} edge(s); a closed outline needs "
                          "at least 2", edges=n_edges)
        return
    in_range = True
    for k, edge in enumerate(panel.edges):
        for end in (edge.start, edge.end):
            if not 0 <= end < n_vertices:
                in_range = False
                yield _edge_diag(panel, k, "pattern-vertex-index", f"vertex {end} does not exist "
                                 f"(the panel has {n_vertices})", value=end, vertices=n_vertices)
    yield from _check_loop(panel)
    if in_range:
        yield from _check_degenerate(panel)
        used = {e.start for e in panel.edges} | {e.end for e in panel.edges}
        for v in range(n_vertices):
            if v not in used:
                yield _panel_diag(panel, "pattern-vertex-unused", f"vertex {v} is not used by any edge", vertex=v)


def _check_loop(panel: Panel) -> Iterator[Diagnostic]:
    for k, edge in enumerate(panel.edges):
        previous = panel.edges[k - 1]
        if edge.start != previous.end:
            yield _edge_diag(panel, k, "pattern-loop-broken", f"starts at vertex {edge.start} but edge "
                             f"{(k - 1) % len(panel.edges)} ends at vertex {previous.end}",
                             value=edge.start, expected=previous.end)


def _check_degenerate(panel: Panel) -> Iterator[Diagnostic]:
    for k, edge in enumerate(panel.edges):
        start, end = panel.vertices[edge.start], panel.vertices[edge.end]
        if edge.start == edge.end or geometry.same_point(start, end):
            yield _edge_diag(panel, k, "pattern-edge-degenerate", f"start {list(start)} and end {list(end)} "
                             "coincide", min=geometry.SAME_POINT_TOL, start=list(start), end=list(end))


def _check_curvatures(panel: Panel) -> Iterator[Diagnostic]:
    for k, edge in enumerate(panel.edges):
        if edge.curvature is None:
            continue
        problem = _curvature_problem(panel, edge)
        if problem is not None:
            message, ctx = problem
            yield _edge_diag(panel, k, "pattern-curvature-invalid", message, **ctx)


def _plain_curvatures(panel: Panel) -> bool:
    """True when :func:`_check_curvatures` has nothing to say about a panel whose structure is
    plain (its edges' ends are vertices): every Bezier's control points finite numbers, every arc
    without a problem."""
    for edge in panel.edges:
        curvature = edge.curvature
        if curvature is None:
            continue
        if curvature.kind == "circle":
            if _curvature_problem(panel, edge) is not None:
                return False
        elif not _plain_points(curvature.params):
            return False
    return True


def _curvature_problem(panel: Panel, edge: Edge) -> tuple[str, dict] | None:
    curvature = edge.curvature
    if curvature is None:
        return None
    if curvature.kind != "circle":
        if not (_plain_points(curvature.params) or all(_finite(p) for p in curvature.params)):
            return f"{curvature.kind} control points {list(curvature.params)} are not finite", {}
        return None
    radius = curvature.params[0]
    start, end = panel.vertices[edge.start], panel.vertices[edge.end]
    half_chord = geometry.norm(geometry.sub(end, start)) / 2
    if not (_finite([radius]) and radius > 0):
        return f"arc radius {radius!r} is not a positive number", {"value": radius, "min": 0.0}
    if radius * radius - half_chord * half_chord < -geometry.ARC_HALF_CIRCLE_TOL:
        return (f"arc radius {radius:.6g} cm is smaller than half the chord ({half_chord:.6g} cm)",
                {"value": radius, "min": half_chord})
    return None


#: the curve parameters of CURVE_SAMPLES + 1 points, k / n as Python divides them (correctly rounded)
_SAMPLE_TS = np.arange(CURVE_SAMPLES + 1) / CURVE_SAMPLES
_BERNSTEIN: dict[int, np.ndarray] = {}
_BEZIER_KINDS = ("quadratic", "cubic")


def _bernstein(order: int) -> np.ndarray:
    """The Bernstein weights of ``geometry.bezier_point`` at the sample parameters, shape
    (order + 1, samples, 1), element by element the same operations in the same order (so the
    same bits)."""
    weights = _BERNSTEIN.get(order)
    if weights is None:
        t = _SAMPLE_TS
        s = 1.0 - t
        if order == 2:
            weights = np.stack((s * s, 2 * s * t, t * t))[:, :, None]
        else:
            weights = np.stack((s * s * s, 3 * s * s * t, 3 * s * t * t, t * t * t))[:, :, None]
        _BERNSTEIN[order] = weights
    return weights


def _curve_samples(curves: list[tuple[geometry.Point2, geometry.Point2, Any]]) -> list[np.ndarray]:
    """``geometry.sample_edge(start, end, curvature, CURVE_SAMPLES)`` of each curve as a float
    array, bit for bit: the Béziers of each order are evaluated together, at all the parameters
    at once (numpy's products and sums are IEEE's, one operation at a time, as Python's), the
    arcs together likewise (:func:`_arc_samples`), anything else by the geometry kernel."""
    out: list[np.ndarray | None] = [None] * len(curves)
    by_order: dict[int, tuple[list[int], list]] = {}
    arcs, setups = [], []  # the arcs' places in ``curves`` and their set-ups
    for i, (start, end, curvature) in enumerate(curves):
        if curvature.kind == "circle":
            try:
                setup = geometry.arc_setup(start, end, curvature)
            except (geometry.GeometryError, TypeError, ValueError):  # the kernel raises its error
                out[i] = _kernel_samples(start, end, curvature)
                continue
            arcs.append(i)
            setups.append(setup)
            continue
        ctrl = geometry.bezier_controls(start, end, curvature) if curvature.kind in _BEZIER_KINDS else ()
        if len(ctrl) in (3, 4):
            members, controls = by_order.setdefault(len(ctrl) - 1, ([], []))
            members.append(i)
            controls.append(ctrl)
        else:
            out[i] = _kernel_samples(start, end, curvature)
    if arcs:
        for i, samples in zip(arcs, _arc_samples(setups, [curves[i] for i in arcs])):
            out[i] = samples
    for order, (members, controls) in by_order.items():
        ctrl = _pairs_array([*chain.from_iterable(controls)])  # every curve's controls, end to end
        if ctrl is None:  # a point that is not a pair: the kernel takes what it reads of it
            for i in members:
                out[i] = _kernel_samples(*curves[i])
            continue
        ctrl = ctrl.reshape(len(controls), order + 1, 2)
        weights = _bernstein(order)
        points = weights[0] * ctrl[:, 0:1]
        for k in range(1, order + 1):
            points += weights[k] * ctrl[:, k:k + 1]
        points[:, 0], points[:, -1] = ctrl[:, 0], ctrl[:, -1]  # the ends exactly
        for i, samples in zip(members, points):
            out[i] = samples
    return out


_RADIANS_PER_DEGREE = math.pi / 180.0


def _arc_samples(setups: list, curves: list) -> np.ndarray:
    """The arcs' samples as the kernel computes each point (``geometry._sample_arc``): at the
    angle ``(theta + t * delta) * pi / 180``, ``r * cos + cx`` and ``r * sin + cy``, with the
    exact ends; the angles and the products are array operations (IEEE's, one at a time), the
    cosines and sines Python's (libm's, as the kernel's)."""
    setup = np.fromiter(chain.from_iterable([(cx, cy, r, theta, delta) for (cx, cy), r, theta, delta in setups]),
                        float, 5 * len(setups)).reshape(-1, 5)  # a flat list converts faster than rows
    cx, cy, r, theta, delta = (setup[:, k:k + 1] for k in range(5))
    angles = ((theta + _SAMPLE_TS[1:-1] * delta) * _RADIANS_PER_DEGREE).ravel().tolist()
    inner = (len(setups), CURVE_SAMPLES - 1)
    points = np.empty((len(setups), CURVE_SAMPLES + 1, 2))
    count = len(angles)
    points[:, 1:-1, 0] = r * np.fromiter(map(math.cos, angles), float, count).reshape(inner) + cx
    points[:, 1:-1, 1] = r * np.fromiter(map(math.sin, angles), float, count).reshape(inner) + cy
    coordinates = 2 * len(curves)  # the exact ends, through flat lists as above
    points[:, 0] = np.fromiter(chain.from_iterable([(float(start[0]), float(start[1])) for start, _, _ in curves]),
                               float, coordinates).reshape(-1, 2)
    points[:, -1] = np.fromiter(chain.from_iterable([(float(end[0]), float(end[1])) for _, end, _ in curves]),
                                float, coordinates).reshape(-1, 2)
    return points


def _kernel_samples(start, end, curvature) -> np.ndarray:
    return np.array(geometry.sample_edge(start, end, curvature, CURVE_SAMPLES), dtype=float)


def _sample_curve(start, end, curvature) -> tuple[geometry.Point2, ...]:
    """One curve's samples as ``geometry.sample_edge`` gives them (a tuple of points)."""
    return tuple(map(tuple, _curve_samples([(start, end, curvature)])[0].tolist()))


def _sample_outlines(panels: list[Panel]) -> list[_Outline]:
    """Each sound panel's outline, all of them together: every curve sampled in one
    :func:`_curve_samples`, the rings laid end to end in one array (gathered from the vertices
    and the samples in one indexing), so that their areas, sums and simplicity take a few array
    operations for the whole pattern."""
    if not panels:
        return []
    vertex_arrays, every = _vertex_arrays(panels)
    curves: list[tuple] = []
    curved: list[dict[int, int]] = []  # per panel: curved edge index -> its curve's number
    index: list[int] = []  # each ring point's row in [every vertex, every curve's samples]
    spans: list[tuple[int, int]] = []  # each panel's ring in ``index``
    first_sample, offset = len(every), 0
    for panel in panels:
        vertices, start, mine = panel.vertices, len(index), {}
        for k, edge in enumerate(panel.edges):
            if edge.curvature is None:  # a straight edge's points but its last: its start
                index.append(offset + edge.start)
                continue
            row = first_sample + len(curves) * (CURVE_SAMPLES + 1)
            index.extend(range(row, row + CURVE_SAMPLES))  # its samples but the last
            mine[k] = len(curves)
            curves.append((vertices[edge.start], vertices[edge.end], edge.curvature))
        curved.append(mine)
        spans.append((start, len(index)))
        offset += len(vertices)
    samples = _curve_samples(curves)
    rows = np.fromiter(index, np.intp, len(index))  # a list index is converted slower, item by item
    rings = np.concatenate([every, *samples])[rows] if samples else every[rows]
    following = np.arange(1, len(rings) + 1)  # the index of each ring point's successor in its ring
    following[[b - 1 for _, b in spans]] = [a for a, _ in spans]
    # the sum of cross(a, b) over each ring's sides, term by term as a[0] * b[1] - a[1] * b[0], in order
    successors = rings[following]
    terms = rings[:, 0] * successors[:, 1] - rings[:, 1] * successors[:, 0]
    sums = _ring_sums(np.column_stack((terms, rings)), spans)  # per ring: the terms', the x's, the y's
    simple = _simple_rings(rings, spans)
    return [_Outline(panel, vertices, {k: samples[j] for k, j in mine.items()}, rings[a:b], 0.5 * cross,
                     _rotation_matrix(panel.rotation), is_simple, (x / (b - a), y / (b - a)))
            for panel, vertices, mine, (a, b), is_simple, (cross, x, y)
            in zip(panels, vertex_arrays, curved, spans, simple, sums)]


def _ring_sums(values: np.ndarray, spans: list[tuple[int, int]]) -> list[list[float]]:
    """For each span (a, b) of the rows of ``values``, each column's ``sum(column[a:b].tolist())``,
    bit for bit: Python's sum adds the floats one by one to 0.0, in order, and so does a running
    sum (``np.cumsum``, sequential, unlike ``np.sum``'s pairwise one) along a row that holds 0.0
    and then the span's values, padded with zeros after them (read before the padding)."""
    sizes = [b - a for a, b in spans]
    rows = np.zeros((len(spans), max(sizes) + 1, values.shape[1]))
    which = np.repeat(np.arange(len(spans)), sizes)
    at = np.arange(len(values)) - np.repeat([a - 1 for a, _ in spans], sizes)  # 1 + the place in its span
    rows[which, at] = values
    return np.cumsum(rows, axis=1)[np.arange(len(spans)), sizes].tolist()


def _vertex_arrays(panels: list[Panel]) -> tuple[list[np.ndarray], np.ndarray]:
    """Each panel's vertices' x and y as an (n, 2) float array (a straight edge's samples are
    its ends), and all of them end to end: one conversion when every vertex is a pair of numbers."""
    counts = [len(p.vertices) for p in panels]
    every = _pairs_array([*chain.from_iterable(p.vertices for p in panels)])
    if every is None:
        each = [np.array([(float(p[0]), float(p[1])) for p in panel.vertices], dtype=float).reshape(-1, 2)
                for panel in panels]
        return each, np.concatenate(each)
    ends = np.cumsum(counts).tolist()
    return [every[end - count:end] for count, end in zip(counts, ends)], every


def _pairs_array(points: list) -> np.ndarray | None:
    """``np.array(points, dtype=float)`` of points that are all pairs, shape (n, 2), through the flat
    list of their coordinates (numpy converts a flat list of numbers faster than nested ones);
    None when a point is not a pair or a coordinate not a number."""
    try:
        if {*map(len, points)} != {2}:
            return None
        return np.fromiter(chain.from_iterable(points), float, 2 * len(points)).reshape(-1, 2)
    except (TypeError, ValueError, OverflowError):
        return None


def _simple_rings(rings: np.ndarray, spans: list[tuple[int, int]]) -> list[bool]:
    """``LinearRing(ring).is_simple`` for each ring of 3 points or more (False for the others),
    GEOS asked once for all."""
    sized = [k for k, (a, b) in enumerate(spans) if b - a >= 3]
    simple = [False] * len(spans)
    if not sized:
        return simple
    if len(sized) == len(spans):
        coordinates, sizes = rings, [b - a for a, b in spans]
    else:
        coordinates = np.concatenate([rings[spans[k][0]:spans[k][1]] for k in sized])
        sizes = [spans[k][1] - spans[k][0] for k in sized]
    which = np.repeat(np.arange(len(sized)), sizes)
    for k, flag in zip(sized, shapely.is_simple(shapely.linearrings(coordinates, indices=which)).tolist()):
        simple[k] = flag
    return simple


def _check_outline(outline: _Outline) -> list[Diagnostic]:
    if outline.simple and abs(outline.area) >= MIN_AREA_CM2:  # the common case: only the winding to check
        return _check_winding(outline)
    return list(_outline_problems(outline))


def _outline_problems(outline: _Outline) -> Iterator[Diagnostic]:
    panel = outline.panel
    crossings = list(_crossings(outline))
    for i, j, point in crossings[:MAX_CROSSINGS_PER_PANEL]:
        what = "crosses itself" if i == j else f"crosses edge {j}"
        code = "pattern-corner-fold" if _is_corner_fold(outline, i, j) else "pattern-self-intersection"
        yield _edge_diag(panel, i, code, f"{what} near ({point[0]:.4g}, {point[1]:.4g})",
                         edges=[i, j], point=list(point), samples=CURVE_SAMPLES + 1,
                         crossings=len(crossings))
    if abs(outline.area) < MIN_AREA_CM2:
        yield _panel_diag(panel, "pattern-panel-area-zero", f"encloses {abs(outline.area):.3g} cm^2",
                          value=abs(outline.area), min=MIN_AREA_CM2)
    elif not crossings:
        yield from _check_winding(outline)


def _crossings(outline: _Outline) -> Iterator[tuple[int, int, tuple[float, float]]]:
    """Each crossing of the outline: an edge crossing itself, then its crossings with the edges
    after it, edge by edge. GEOS is asked once per panel for every edge's simplicity, for every
    pair whose envelopes meet whether they touch, and for the intersections of those that do."""
    ring = outline.ring
    if outline.simple:
        return
    coordinates, which = _stacked(_edge_arrays(outline))
    lines = shapely.linestrings(coordinates, indices=which)
    simple = shapely.is_simple(lines).tolist()
    pairs = _meeting_pairs(shapely.bounds(lines))
    overlaps = _overlaps(lines, pairs)
    found = False
    for i, (line, line_is_simple) in enumerate(zip(lines, simple)):
        if not line_is_simple:
            found = True
            yield i, i, _representative(_self_crossing_point(line))
        for j in range(i + 1, len(lines)):
            overlap = overlaps.get((i, j))
            if overlap is None:  # envelopes apart, or GEOS's intersects says no
                continue
            point = _crossing_of_overlap(outline, overlap, (i, j))
            if point is not None:
                found = True
                yield i, j, point
    if not found:  # e.g. fewer than 3 distinct points: report what GEOS sees
        yield 0, 0, _representative(_validity_point(list(map(tuple, ring.tolist()))))


def _edge_arrays(outline: _Outline) -> list[np.ndarray]:
    """Each edge as :meth:`_Outline.polyline` samples it, as the float array it is read from."""
    curves, vertices = outline.curves, outline.vertices
    return [curves[k] if k in curves else vertices[[edge.start, edge.end]]
            for k, edge in enumerate(outline.panel.edges)]


def _stacked(arrays: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The polylines end to end and each point's polyline number, as ``shapely.linestrings`` takes them."""
    return np.concatenate(arrays), np.repeat(np.arange(len(arrays)), [len(a) for a in arrays])


def _overlaps(lines: np.ndarray, pairs: list[tuple[int, int]]) -> dict[tuple[int, int], Any]:
    """The intersection of each pair of lines that intersects, by pair."""
    if not pairs:
        return {}
    first, second = (np.array(side) for side in zip(*pairs))
    touching = np.flatnonzero(shapely.intersects(lines[first], lines[second]))
    meeting = shapely.intersection(lines[first[touching]], lines[second[touching]])
    return dict(zip([pairs[k] for k in touching.tolist()], meeting))


def _meeting_pairs(bounds: np.ndarray) -> list[tuple[int, int]]:
    """The pairs (i, j), i < j, whose closed envelopes (``shapely.bounds`` rows) overlap or touch,
    in row-major order."""
    x0, y0, x1, y1 = (bounds[:, k] for k in range(4))
    meet = (x0[:, None] <= x1[None, :]) & (x0[None, :] <= x1[:, None]) & \
        (y0[:, None] <= y1[None, :]) & (y0[None, :] <= y1[:, None])
    rows, cols = np.nonzero(np.triu(meet, 1))
    return list(zip(rows.tolist(), cols.tolist()))


def _line(points) -> LineString:
    """A polyline for GEOS, through a float array (shapely converts a tuple point by point)."""
    return LineString(np.array(points, dtype=float))


def _is_corner_fold(outline: _Outline, i: int, j: int) -> bool:
    """Two consecutive edges that cross only near their shared corner, so finely that
    GarmentCode's own check (GARMENTCODE_SEGMENTS-segment polylines) does not see it: the
    curve leaves the corner on the wrong side of its neighbour and folds back. Reported as a
    warning, because GarmentCode accepts such patterns (2 of its 492 valid corpus cases)."""
    if i == j or not _shared_joins(outline, i, j):
        return False
    coarse = [_line(_coarse_polyline(outline.panel, k)) for k in (i, j)]
    return _pair_crossing(outline, coarse, 0, 1, pair=(i, j)) is None


def _coarse_polyline(panel: Panel, index: int) -> tuple[geometry.Point2, ...]:
    """An edge linearised as GarmentCode does for its check (bottoms.md §2.3): arcs angle-uniform,
    Béziers arc-length-uniform, GARMENTCODE_SEGMENTS segments; straight edges as they are."""
    edge = panel.edges[index]
    start, end = panel.vertices[edge.start], panel.vertices[edge.end]
    if edge.curvature is None:
        return (start, end)
    by_length = edge.curvature.kind != "circle"
    return geometry.sample_edge(start, end, edge.curvature, GARMENTCODE_SEGMENTS, by_length=by_length)


def _pair_crossing(outline: _Outline, lines: list[LineString], i: int, j: int,
                   pair: tuple[int, int] | None = None) -> tuple[float, float] | None:
    """Where lines i and j meet other than at the corner they share (edges ``pair``, by
    default (i, j)), or None."""
    a, b = lines[i], lines[j]
    if not a.intersects(b):  # GEOS's own envelope test comes first
        return None
    return _crossing_of_overlap(outline, a.intersection(b), pair or (i, j))


def _crossing_of_overlap(outline: _Outline, overlap: Any, pair: tuple[int, int]) -> tuple[float, float] | None:
    """:func:`_pair_crossing` from the intersection of two lines that intersect."""
    joins = _shared_joins(outline, *pair)
    if joins:
        if overlap.geom_type == "Point" and not overlap.is_empty and (overlap.x, overlap.y) in joins:
            return None  # exactly the corner they share: the centre of what the difference removes
        overlap = overlap.difference(MultiPoint(joins).buffer(JOIN_TOLERANCE_CM))
    if overlap.is_empty:
        return None
    return _representative(overlap)


def _shared_joins(outline: _Outline, i: int, j: int) -> list[geometry.Point2]:
    """The vertices where edges i and j legitimately meet (consecutive in the loop)."""
    n = len(outline.panel.edges)
    points = []
    if (i + 1) % n == j:
        points.append(outline.end_point(i))
    if (j + 1) % n == i:
        points.append(outline.end_point(j))
    return points


def _self_crossing_point(line: LineString):
    noded = unary_union(line)  # nodes the line at its crossings
    ends: dict[tuple[float, float], int] = {}
    for part in getattr(noded, "geoms", [noded]):
        for p in (part.coords[0], part.coords[-1]):
            ends[p] = ends.get(p, 0) + 1
    crossing = [p for p, count in ends.items() if count > 2]
    return Point(crossing[0]) if crossing else line.centroid


def _validity_point(ring: list) -> Any:
    text = explain_validity(Polygon(ring)) if len(ring) >= 3 else ""
    if "[" in text:
        x, y = text[text.index("[") + 1:text.index("]")].split()[:2]
        return Point(float(x), float(y))
    return Point(ring[0]) if ring else Point(0.0, 0.0)


def _representative(geom: Any) -> tuple[float, float]:
    point = geom.representative_point() if not isinstance(geom, Point) else geom
    return (round(point.x, 6), round(point.y, 6))


def _check_winding(outline: _Outline) -> list[Diagnostic]:
    panel = outline.panel
    rot = outline.rotation
    normal = geometry.apply3(rot, (0.0, 0.0, math.copysign(1.0, outline.area)))
    cx, cy = outline.centre
    centre = geometry.apply3(rot, (cx, cy, 0.0))
    radial = (centre[0] + panel.translation[0], centre[2] + panel.translation[2])
    distance = math.hypot(*radial)
    if distance < 1.0:  # a panel on the body's axis has no outside to face
        return []
    facing = (normal[0] * radial[0] + normal[2] * radial[1]) / distance
    if facing < 0:
        return [_panel_diag(panel, "pattern-winding-inward", "the outline runs clockwise seen from outside the "
                            "body (its normal points towards the body's axis)", value=round(facing, 6),
                            area=outline.area)]
    return []


#: rotation matrices by the bits of their Euler triple (-0.0 and 0.0 apart): panels share a few
_ROTATIONS: dict[bytes, Any] = {}
_TRIPLE_BITS = struct.Struct("<3d").pack


def _rotation_matrix(rotation: tuple[float, float, float]):
    """``geometry.euler_xyz_to_matrix(*rotation)``, each distinct rotation computed once."""
    key = _TRIPLE_BITS(*rotation)
    found = _ROTATIONS.get(key)
    if found is None:
        if len(_ROTATIONS) >= 4096:
            _ROTATIONS.clear()
        found = _ROTATIONS[key] = geometry.euler_xyz_to_matrix(*rotation)
    return found


# ----------------------------------------------------------------------------- stitches


def _check_stitches(pattern: Pattern, outlines: dict[str, _Outline | None]) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    panels = {p.name: p for p in pattern.panels}
    edge_counts = {name: len(panel.edges) for name, panel in panels.items()}
    users: dict[tuple[str, int], list[int]] = {}
    world: dict[str, list[Point3]] = {}  # panel -> its vertices placed in 3D, made on first use
    for s, stitch in enumerate(pattern.stitches):
        a, b = stitch.a, stitch.b
        if not (0 <= a.edge < edge_counts.get(a.panel, 0) and 0 <= b.edge < edge_counts.get(b.panel, 0)):
            # a side names no panel or no edge of it: _check_side says which (the common case skips it)
            out += _check_side(stitch, s, a, panels) + _check_side(stitch, s, b, panels)
            continue
        if a == b:
            out.append(_stitch_diag(stitch, s, "pattern-stitch-same-edge", f"sews edge {a.edge} of "
                                    f"{a.panel!r} to itself", panel=a.panel, edge=a.edge))
            continue
        users.setdefault((a.panel, a.edge), []).append(s)
        users.setdefault((b.panel, b.edge), []).append(s)
        side_a, side_b = outlines.get(a.panel), outlines.get(b.panel)
        if side_a is not None and side_b is not None:
            out += _check_lengths(stitch, s, side_a, side_b)
            out += _check_twist(stitch, s, _world_ends(world, side_a, a.edge), _world_ends(world, side_b, b.edge))
    for (panel, edge), stitches in users.items():
        if len(stitches) > 1:
            out.append(_edge_diag(panels[panel], edge, "pattern-edge-multiply-stitched",
                                  f"is in {len(stitches)} stitches ({stitches})", stitches=stitches))
    return out


def _stitch_pointer(index: int) -> str:
    return pointer_join("/pattern/stitches", index)


def _stitch_diag(stitch: Stitch, index: int, code: str, message: str, **ctx: Any) -> Diagnostic:
    return make(code, f"stitch {index}: {message}", _where(stitch, _stitch_pointer(index)), stitch=index, **ctx)


def _check_side(stitch: Stitch, index: int, ref: EdgeRef, panels: dict[str, Panel]) -> list[Diagnostic]:
    panel = panels.get(ref.panel)
    if panel is None:
        return [_stitch_diag(stitch, index, "pattern-stitch-unknown-panel", f"panel {ref.panel!r} does not exist",
                             panel=ref.panel, edge=ref.edge, known=sorted(panels))]
    if not 0 <= ref.edge < len(panel.edges):
        return [_stitch_diag(stitch, index, "pattern-stitch-edge-index", f"panel {ref.panel!r} has no edge "
                             f"{ref.edge} (it has {len(panel.edges)})", panel=ref.panel, edge=ref.edge,
                             edges=len(panel.edges))]
    return []


def _check_lengths(stitch: Stitch, index: int, a: _Outline, b: _Outline) -> list[Diagnostic]:
    (low_a, high_a), (low_b, high_b) = a.length_bounds(stitch.a.edge), b.length_bounds(stitch.b.edge)
    if max(high_a, high_b) <= GATHER_WARNING_RATIO * min(low_a, low_b):
        return []  # the ratio is surely within, whatever the exact lengths: they are not computed
    la, lb = a.edge_length(stitch.a.edge), b.edge_length(stitch.b.edge)
    ratio = max(la, lb) / min(la, lb)
    if not ratio > GATHER_WARNING_RATIO:  # the common case: nothing to say (NaN falls through)
        return []
    ctx = dict(value=round(ratio, 6), lengths=[la, lb], sides=[_side(stitch.a), _side(stitch.b)])
    text = f"edge lengths {la:.4g} cm and {lb:.4g} cm differ by a factor {ratio:.3g}"
    if ratio >= GATHER_ERROR_RATIO:
        return [_stitch_diag(stitch, index, "pattern-stitch-length-mismatch", text, max=GATHER_ERROR_RATIO, **ctx)]
    if ratio > GATHER_WARNING_RATIO:
        return [_stitch_diag(stitch, index, "pattern-stitch-gathered", text, max=GATHER_WARNING_RATIO, **ctx)]
    return []


def _side(ref: EdgeRef) -> dict[str, Any]:
    return {"panel": ref.panel, "edge": ref.edge}


Point3 = tuple[float, float, float]


def _world_vertices(outline: _Outline) -> list[Point3]:
    """The panel's vertices in the initial 3D placement: ``geometry.apply3(rot, (x, y, 0.0))``
    plus the translation, the same operations inline, the rotation unpacked once per panel."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = outline.rotation
    t0, t1, t2 = outline.panel.translation[0], outline.panel.translation[1], outline.panel.translation[2]
    return [(m00 * p[0] + m01 * p[1] + m02 * 0.0 + t0, m10 * p[0] + m11 * p[1] + m12 * 0.0 + t1,
             m20 * p[0] + m21 * p[1] + m22 * 0.0 + t2) for p in outline.panel.vertices]


def _world_ends(world: dict[str, list[Point3]], outline: _Outline, index: int) -> tuple[Point3, Point3]:
    """Edge ``index``'s ends in the initial 3D placement (the panel's placed vertices cached in ``world``)."""
    placed = world.get(outline.panel.name)
    if placed is None:
        placed = world[outline.panel.name] = _world_vertices(outline)
    edge = outline.panel.edges[index]
    return placed[edge.start], placed[edge.end]


def _check_twist(stitch: Stitch, index: int, ends_a: tuple[Point3, Point3],
                 ends_b: tuple[Point3, Point3]) -> list[Diagnostic]:
    (a0, a1), (b0, b1) = ends_a, ends_b
    start_to_end = math.dist(a0, b1) + math.dist(a1, b0)
    start_to_start = math.dist(a0, b0) + math.dist(a1, b1)
    chosen, other = (start_to_start, start_to_end) if stitch.right_wrong else (start_to_end, start_to_start)
    if chosen <= TWIST_RATIO * other + TWIST_SLACK_CM:
        return []
    return [_stitch_diag(stitch, index, "pattern-stitch-twisted", f"its ends lie {chosen:.4g} cm apart in the 3D "
                         f"placement, the other pairing only {other:.4g} cm", value=round(chosen, 6),
                         expected=round(other, 6), right_wrong=stitch.right_wrong,
                         sides=[_side(stitch.a), _side(stitch.b)])]
