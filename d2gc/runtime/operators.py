"""The runtime edge and GarmentCode's edge/chain operators, as immutable values.

:class:`Edge` is the one edge type of the evaluator (the frozen IR has its own,
:class:`d2gc.pattern.ir.Edge`, indexing the panel's vertex list). An edge is immutable and carries
a ``key``: a panel that moves, reverses, mirrors or relabels its outline replaces each edge by a
new value with the same key, and everything that refers to an edge (interfaces, stitches, the
lowering) does so by key (:class:`d2gc.runtime.values.EdgeTable` holds the current value of each).
Operations that make a different edge (a copy, a piece, a fitted curve) give it a fresh key.

GarmentCode mutates shared vertex cells; here every operation returns new values and a chain is a
tuple of :class:`Edge` whose consecutive ends are *equal* (``chain[i].end == chain[i+1].start``).
"Moving a cell" (GarmentCode changing a vertex that an edge references) is :meth:`Edge.with_ends`:
the curve keeps its *relative* shape (Bézier control points relative to the chord, an arc's
control-y ``c``), exactly what GarmentCode's curves do when their end cells move.

API (all pure; failures raise :class:`~d2gc.runtime.geometry.GeometryError`):

* ``Edge(start, end, curvature=None, label=None, span=None)`` with ``Edge.line / quadratic / cubic /
  arc / arc_from_c / arc_from_angle / arc_through`` constructors and methods ``reversed, reflected,
  translated, rotated, moved, mirrored, with_ends, with_label, made_at, copied, length, point,
  derivative, tangent, split, split_at, linearize, interior, interior_points, arc_c``;
* chains: ``chain_from_verts, close_loop, reverse_chain, translate_chain, snap_chain,
  rotate_chain, reflect_chain, extend_chain, chain_cells, chain_linearized, chain_length,
  side_with_cut, dart_shape_side, dart_shape_depth``;
* operators: ``cut_into_edge`` (bottoms.md §2.8) -> :class:`EdgeCut`, ``add_dart`` (§3.4) ->
  :class:`Dart`, ``cut_corner`` (upper.md §2.5) -> :class:`CornerCut`, ``curve_from_tangents``
  (bottoms.md §2.9), ``curve_match_tangents`` (upper.md §2.6 / sleeves.md §4.3).

Section references (``bottoms.md §2.8``) point into docs/construction/.
"""

from __future__ import annotations

import itertools
import math
import struct
from dataclasses import dataclass, field
from typing import Any, Callable, Literal, Sequence

from d2gc.runtime.geometry import (
    SAME_POINT_TOL,
    Curvature,
    GeometryError,
    Point2,
    abs_point,
    add,
    arc_c_from_radius,
    arc_from_three_points,
    arc_radius_from_c,
    bezier_controls,
    bezier_derivative,
    bezier_length,
    bezier_second_derivative,
    circle_geometry,
    cross,
    dot,
    edge_derivative,
    edge_inverse_length,
    edge_length,
    edge_point,
    edge_tangent,
    norm,
    per_compile_memo,
    reflected_curvature,
    rel_point,
    sample_edge,
    rel_vector,
    reversed_curvature,
    same_point,
    scale,
    signed_angle,
    sub,
)
from d2gc.runtime.optimize import bfgs

SplitMode = Literal["length", "param"]

#: Tolerance of GarmentCode's subdivision check: Σ|f_i| must be within this of 1 (bottoms.md §2.5).
SPLIT_SUM_TOL = 1e-4
#: cut_into_edge tolerance: offset range slack, parameter snapping and bound slack (bottoms.md §2.8).
CUT_TOL = 0.01
#: cut_into_edge fails when the placement residual reaches this (bottoms.md §2.8 step 5).
CUT_RESIDUAL_MAX = 0.01


#: interior sample points of a curve in :meth:`Edge.interior` (GarmentCode's default n of ``lin``)
CURVE_SAMPLES = 9

#: every edge made gets the next key; an edge transformed in place of another keeps that one's
_KEYS = itertools.count()


def _pt(p: Sequence[float]) -> Point2:
    return (float(p[0]), float(p[1]))


# ======================================================================================
# Edge: one immutable edge


@dataclass(frozen=True, init=False)
class Edge:
    """An edge from ``start`` to ``end``; ``curvature`` in the IR's (GarmentCode JSON) encoding;
    ``label`` the name a program gave it, ``span`` the program location that made it, ``key``
    which edge it is (kept by the transforms a panel applies to its outline, see the module
    docstring). Two edges are equal when their geometry and label are.

    Construction refuses ends that agree within 1e-4 in both coordinates, as GarmentCode does
    ("Start and end of an edge should differ")."""

    start: Point2
    end: Point2
    curvature: Curvature | None = None
    label: str | None = None
    span: Any = field(default=None, compare=False, repr=False)
    key: int = field(default=0, compare=False, repr=False)

    def __init__(self, start: Point2, end: Point2, curvature: Curvature | None = None, label: str | None = None,
                 span: Any = None, key: int | None = None):
        sx, sy, ex, ey = float(start[0]), float(start[1]), float(end[0]), float(end[1])
        if abs(sx - ex) < SAME_POINT_TOL and abs(sy - ey) < SAME_POINT_TOL:  # same_point
            raise GeometryError("edge-ends-coincide", x=sx, y=sy)
        # the fields stored one by one (a frozen instance's dict, in field order): a quarter of
        # the time of a dict.update with keywords, and edges are made by the thousand
        fields = self.__dict__
        fields["start"] = (sx, sy)
        fields["end"] = (ex, ey)
        fields["curvature"] = curvature
        fields["label"] = label
        fields["span"] = span
        fields["key"] = next(_KEYS) if key is None else key

    def _same_edge(self, start: Point2, end: Point2, curvature: Curvature | None,
                   label: str | None) -> "Edge":
        """This edge (same key and span) with new geometry or label, without the construction
        check: a rigid motion of a valid edge keeps its ends apart."""
        twin = object.__new__(Edge)
        fields = twin.__dict__  # as in __init__
        fields["start"] = start
        fields["end"] = end
        fields["curvature"] = curvature
        fields["label"] = label
        fields["span"] = self.span
        fields["key"] = self.key
        return twin

    # ------------------------------------------------------------------ constructors

    @staticmethod
    def line(start: Point2, end: Point2, label: str | None = None) -> "Edge":
        """A straight edge."""
        return Edge(start, end, None, label)

    @staticmethod
    def quadratic(start: Point2, end: Point2, control: Point2, *, relative: bool = True,
                  label: str | None = None) -> "Edge":
        """Quadratic Bézier; ``control`` relative to the chord (GarmentCode's storage) or absolute."""
        rel = control if relative else rel_point(start, end, control)
        return Edge(start, end, Curvature.quadratic(*rel), label)

    @staticmethod
    def cubic(start: Point2, end: Point2, c1: Point2, c2: Point2, *, relative: bool = True,
              label: str | None = None) -> "Edge":
        """Cubic Bézier; controls relative to the chord (GarmentCode's storage) or absolute."""
        if not relative:
            c1, c2 = rel_point(start, end, c1), rel_point(start, end, c2)
        return Edge(start, end, Curvature.cubic(c1, c2), label)

    @staticmethod
    def arc_from_c(start: Point2, end: Point2, c: float, label: str | None = None) -> "Edge":
        """Arc through ``abs(0.5, c)`` (GarmentCode's CircleEdge storage); JSON radius by Heron."""
        return Edge(start, end, Curvature.circle(*arc_radius_from_c(start, end, c)), label)

    @staticmethod
    def arc(start: Point2, end: Point2, radius: float, large_arc: bool = False, right: bool = True,
            label: str | None = None) -> "Edge":
        """GarmentCode's "circle from points and radius" (bottoms.md §2.7), stored through its control y
        so the written radius is GarmentCode's (Heron) value."""
        return Edge.arc_from_c(start, end, arc_c_from_radius(start, end, radius, large_arc, right), label)

    @staticmethod
    def arc_from_angle(start: Point2, end: Point2, angle: float, right: bool = True,
                       label: str | None = None) -> "Edge":
        """GarmentCode's ``from_points_angle`` (upper.md §2.2); ``angle`` in radians, ≠ 0."""
        if angle == 0:
            raise GeometryError("arc-angle-zero", angle=angle)
        sign = -1.0
        if angle > math.pi:
            angle, sign = 2 * math.pi - angle, 1.0
        rel_radius = 1 / (2 * math.sin(angle / 2))
        h = 1 / (2 * math.tan(angle / 2))
        c = rel_radius + sign * h
        return Edge.arc_from_c(start, end, -c if right else c, label)

    @staticmethod
    def arc_through(start: Point2, end: Point2, q: Point2, *, relative: bool = False,
                    label: str | None = None) -> "Edge":
        """GarmentCode's "circle from three points" (bottoms.md §2.7): the arc start→end through q."""
        if relative:
            q = abs_point(start, end, q)
        r, large, right = arc_from_three_points(start, end, q).params
        return Edge.arc(start, end, r, large, right, label)

    # ------------------------------------------------------------------ geometry

    @property
    def kind(self) -> str:
        return "line" if self.curvature is None else self.curvature.kind

    def length(self) -> float:
        """Arc length (chord, r·θ, or Bézier arc length), measured once per edge value (kept in
        the instance dict as ``_length``, as a cached property would be, without its lock)."""
        known = self.__dict__.get("_length")
        if known is None:
            known = self.__dict__["_length"] = edge_length(self.start, self.end, self.curvature)
        return known

    def point(self, t: float) -> Point2:
        """Point at curve parameter t (extrapolates outside [0, 1])."""
        return edge_point(self.start, self.end, self.curvature, t)

    def derivative(self, t: float) -> Point2:
        return edge_derivative(self.start, self.end, self.curvature, t)

    def tangent(self, t: float) -> Point2:
        """Unit tangent at t."""
        return edge_tangent(self.start, self.end, self.curvature, t)

    def param_at_length(self, s: float) -> float:
        """Inverse arc length ("ilength")."""
        return edge_inverse_length(self.start, self.end, self.curvature, s)

    def arc_c(self) -> float:
        """GarmentCode's control y of an arc edge (bottoms.md §2.7 from its radius and flags)."""
        if self.kind != "circle":
            raise GeometryError("not-an-arc", kind=self.kind)
        return arc_c_from_radius(self.start, self.end, *self.curvature.params)

    def controls(self) -> tuple[Point2, ...]:
        """Absolute Bézier control polygon (start, c1, [c2,] end)."""
        if self.kind not in ("quadratic", "cubic"):
            raise GeometryError("not-a-bezier", kind=self.kind)
        return bezier_controls(self.start, self.end, self.curvature)

    # ------------------------------------------------------------------ transforms

    def with_label(self, label: str | None) -> "Edge":
        twin = self._same_edge(self.start, self.end, self.curvature, label)
        for known in ("_length", "_interiors"):  # the same geometry: what was measured still holds
            if known in self.__dict__:
                twin.__dict__[known] = self.__dict__[known]
        return twin

    def made_at(self, span: Any) -> "Edge":
        """A new edge (fresh key, no label) with this geometry, made by the program at ``span``:
        a label names an edge the program wrote, not one an operator made."""
        return Edge(self.start, self.end, self.curvature, None, span)

    def copied(self, span: Any = None) -> "Edge":
        """A new edge (fresh key) with this geometry and label, made at ``span`` (default: this one's)."""
        return Edge(self.start, self.end, self.curvature, self.label, self.span if span is None else span)

    def moved(self, fn: Callable[[Point2], Point2]) -> "Edge":
        """The same edge with both ends moved by ``fn`` (a translation: the curve is relative to
        the ends, so it follows)."""
        return self._same_edge(fn(self.start), fn(self.end), self.curvature, self.label)

    def mirrored(self, fn: Callable[[Point2], Point2]) -> "Edge":
        """The same edge with both ends moved by the mirror ``fn`` and the curve's features
        reflected (bottoms.md §2.2)."""
        return self._same_edge(fn(self.start), fn(self.end), reflected_curvature(self.curvature), self.label)

    def _moved_to(self, start: Point2, end: Point2, curvature: Curvature | None) -> "Edge":
        """This edge (same key, label and span) between new ends, checked as a new edge is."""
        return Edge(start, end, curvature, self.label, self.span, self.key)

    def with_ends(self, start: Point2, end: Point2) -> "Edge":
        """Same relative curve between new end points (GarmentCode moving the end cells):
        Bézier controls stay relative, an arc keeps its control y c."""
        if self.kind == "circle":
            return self._moved_to(start, end, Curvature.circle(*arc_radius_from_c(start, end, self.arc_c())))
        return self._moved_to(start, end, self.curvature)

    def reversed(self) -> "Edge":
        """Swap start and end (bottoms.md §2.2): arc flips ``right``; Bézier controls reversed, (u, w) -> (1-u, -w)."""
        return self._same_edge(self.end, self.start, reversed_curvature(self.curvature), self.label)

    def reflected(self, a: Point2, b: Point2) -> "Edge":
        """Mirror about the line through a and b: vertices mirrored and features reflected (bottoms.md §2.2)."""
        return self._moved_to(reflect_point(self.start, a, b), reflect_point(self.end, a, b),
                              reflected_curvature(self.curvature))

    def translated(self, v: Point2) -> "Edge":
        start, end, dx, dy = self.start, self.end, v[0], v[1]  # geometry.add of each end, written out
        return Edge((start[0] + dx, start[1] + dy), (end[0] + dx, end[1] + dy), self.curvature, self.label,
                    self.span, self.key)

    def rotated(self, angle: float, about: Point2 = (0.0, 0.0)) -> "Edge":
        """Rigid rotation by ``angle`` radians (counter-clockwise) about ``about``: rotate_point of
        each end, written out with the cosine and sine taken once."""
        c, s = math.cos(angle), math.sin(angle)
        ax, ay = about[0], about[1]
        vx, vy = self.start[0] - ax, self.start[1] - ay
        wx, wy = self.end[0] - ax, self.end[1] - ay
        return Edge((c * vx - s * vy + ax, s * vx + c * vy + ay), (c * wx - s * wy + ax, s * wx + c * wy + ay),
                    self.curvature, self.label, self.span, self.key)

    # ------------------------------------------------------------------ subdivision

    def split(self, fractions: Sequence[float], by: SplitMode = "length") -> tuple["Edge", ...]:
        """GarmentCode's subdivide (bottoms.md §2.5): len(fractions) chained, *unlabelled* pieces.
        ``by="length"``: fractions of arc length; ``"param"``: of the curve parameter
        (identical for lines and arcs)."""
        total = sum(abs(f) for f in fractions)
        if abs(total - 1) > SPLIT_SUM_TOL:
            raise GeometryError("split-fractions-do-not-sum-to-one", total=total)
        if by not in ("length", "param"):
            raise GeometryError("unknown-split-mode", mode=by)
        if self.kind == "line":
            return self._split_line(fractions)
        if self.kind == "circle":
            return self._split_arc(fractions)
        return self._split_bezier(fractions, by)

    def split_at(self, t: float) -> tuple["Edge", "Edge"]:
        """Split by parameter into [0, t] and [t, 1] (GarmentCode ``subdivide_param([t, 1-t])``)."""
        first, second = self.split((t, 1 - t), by="param")
        return first, second

    def _split_line(self, fractions: Sequence[float]) -> tuple["Edge", ...]:
        d = sub(self.end, self.start)
        verts = [self.start]
        for f in fractions[:-1]:
            verts.append(add(verts[-1], scale(d, f)))
        verts.append(self.end)
        return tuple(Edge(a, b) for a, b in zip(verts, verts[1:]))

    def _split_arc(self, fractions: Sequence[float]) -> tuple["Edge", ...]:
        _, r, _, sweep = circle_geometry(self.start, self.end, *self.curvature.params)
        right = self.curvature.params[2]
        cum, verts, larges = 0.0, [self.start], []
        # the last point is the arc's end; it is not computed where an earlier point was (its
        # computation could fail only as theirs would: the arc's geometry does not depend on t)
        last, computed = len(fractions) - 1, False
        for k, f in enumerate(fractions):
            prev, cum = cum, cum + f
            larges.append(abs(math.degrees(sweep) * (cum - prev)) > 180)
            if k < last or not computed:
                verts.append(self.point(cum))
                computed = computed or (cum != 0 and cum != 1)  # edge_point's exact ends
            else:
                verts.append(self.end)
        verts[-1] = self.end
        return tuple(Edge.arc(a, b, r, large, right) for a, b, large in zip(verts, verts[1:], larges))

    def _split_bezier(self, fractions: Sequence[float], by: SplitMode) -> tuple["Edge", ...]:
        cum, params = 0.0, []
        total = self.length()
        for f in fractions[:-1]:
            cum += f
            params.append(self.param_at_length(cum * total) if by == "length" else cum)
        pieces, rest, done = [], list(self.controls()), 0.0
        for t in params:
            local = (t - done) / (1 - done)
            left, rest = _de_casteljau(rest, local)
            pieces.append(left)
            done = t
        pieces.append(rest)
        pieces[0][0], pieces[-1][-1] = self.start, self.end
        for a, b in zip(pieces, pieces[1:]):
            b[0] = a[-1]
        return tuple(_bezier_seg(p) for p in pieces)

    # ------------------------------------------------------------------ linearisation

    def linearize(self, n: int | None = None) -> tuple[Point2, ...]:
        """The ``n`` interior sample points (bottoms.md §2.3): lines default 0, curves 9; lines and arcs at
        t = k/(n+1), Béziers at arc-length-uniform parameters computed on the relative curve."""
        if n is None:
            n = 0 if self.kind == "line" else 9
        ts = [k * (1 / (n + 1)) for k in range(1, n + 1)]
        if self.kind in ("quadratic", "cubic"):
            unit = Edge((0.0, 0.0), (1.0, 0.0), self.curvature)
            total = unit.length()
            ts = [unit.param_at_length(t * total) for t in ts]
        return tuple(self.point(t) for t in ts)

    def interior(self, n: int | None = None) -> list[Point2]:
        """GarmentCode's ``lin(e, n)`` as a panel's bounding box and normal use it: n interior
        points (9 on curves, 0 on lines by default), arc-length uniform on Béziers, angle uniform
        on arcs. Computed once per edge value and n (autonorm asks again after every placement)."""
        return list(self.interior_points(n))

    def interior_points(self, n: int | None = None) -> tuple[Point2, ...]:
        """:meth:`interior` as the tuple kept for this edge value (not to be changed)."""
        curvature = self.curvature
        if n is None:
            if curvature is None:
                return ()
            n = CURVE_SAMPLES
        elif n <= 0:
            return ()
        cache = self.__dict__.get("_interiors")
        if cache is None:
            cache = self.__dict__["_interiors"] = {}
        points = cache.get(n)
        if points is None:
            by_length = curvature is not None and curvature.kind != "circle"
            points = cache[n] = tuple(sample_edge(self.start, self.end, curvature, n + 1,
                                                  by_length=by_length)[1:-1])
        return points


def _bezier_seg(ctrl: Sequence[Point2]) -> Edge:
    start, end = ctrl[0], ctrl[-1]
    rel = [rel_point(start, end, p) for p in ctrl[1:-1]]
    curv = Curvature.quadratic(*rel[0]) if len(rel) == 1 else Curvature.cubic(*rel)
    return Edge(start, end, curv)


def _de_casteljau(ctrl: Sequence[Point2], t: float) -> tuple[list[Point2], list[Point2]]:
    """Split a Bézier polygon at t into the two sub-polygons."""
    left, right, pts = [ctrl[0]], [ctrl[-1]], list(ctrl)
    while len(pts) > 1:
        pts = [(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])) for a, b in zip(pts, pts[1:])]
        left.append(pts[0])
        right.append(pts[-1])
    return left, right[::-1]


def reflect_point(p: Point2, a: Point2, b: Point2) -> Point2:
    """Mirror p about the line through a and b with GarmentCode's matrix
    [[1−2y², 2xy], [2xy, −1+2y²]] of the unit direction (x, y)."""
    d = sub(b, a)
    length = norm(d)
    if length == 0:
        raise GeometryError("reflection-line-degenerate", x=a[0], y=a[1])
    x, y = d[0] / length, d[1] / length
    v = sub(p, a)
    return ((1 - 2 * y * y) * v[0] + 2 * x * y * v[1] + a[0], 2 * x * y * v[0] + (-1 + 2 * y * y) * v[1] + a[1])


def rotate_point(p: Point2, angle: float, about: Point2 = (0.0, 0.0)) -> Point2:
    """Rotate p by ``angle`` radians counter-clockwise about ``about``."""
    c, s = math.cos(angle), math.sin(angle)
    v = sub(p, about)
    return (c * v[0] - s * v[1] + about[0], s * v[0] + c * v[1] + about[1])


# ======================================================================================
# chains (tuples of Edge with equal consecutive ends)

Chain = tuple[Edge, ...]


def chain_from_verts(points: Sequence[Point2], loop: bool = False) -> Chain:
    """Straight edges p0→p1→…→pk, plus pk→p0 if ``loop`` (bottoms.md §2.6 from_verts)."""
    pts = [_pt(p) for p in points]
    if loop:
        pts.append(pts[0])
    return tuple(Edge(a, b) for a, b in zip(pts, pts[1:]))


def close_loop(chain: Sequence[Edge]) -> Chain:
    """Append a straight closing edge when the last end is not the first start (bottoms.md §2.6)."""
    chain = tuple(chain)
    if chain[-1].end != chain[0].start:
        chain += (Edge(chain[-1].end, chain[0].start),)
    return chain


def reverse_chain(chain: Sequence[Edge]) -> Chain:
    """Reverse the order and every edge."""
    return tuple(s.reversed() for s in reversed(chain))


def translate_chain(chain: Sequence[Edge], v: Point2) -> Chain:
    return tuple(s.translated(v) for s in chain)


def snap_chain(chain: Sequence[Edge], p: Point2) -> Chain:
    """Translate so that the first start is at p."""
    return translate_chain(chain, sub(p, chain[0].start))


def rotate_chain(chain: Sequence[Edge], angle: float) -> Chain:
    """Rotate by ``angle`` radians about the first start (via snap to the origin, as GarmentCode)."""
    origin = chain[0].start
    at_zero = snap_chain(chain, (0.0, 0.0))
    return snap_chain(tuple(s.rotated(angle) for s in at_zero), origin)


def reflect_chain(chain: Sequence[Edge], a: Point2, b: Point2) -> Chain:
    """Mirror every vertex about the line through a, b and reflect every edge's features."""
    return tuple(s.reflected(a, b) for s in chain)


def extend_chain(chain: Sequence[Edge], r: float) -> Chain:
    """GarmentCode's ``EdgeSequence.extend(r)`` (sleeves.md §7.2): every vertex P becomes
    P − (1 − r)·((P − P0)·ĉ)·ĉ (stretch along the unit chord ĉ about the first vertex P0);
    relative curve shapes are kept."""
    p0 = chain[0].start
    chord = sub(chain[-1].end, p0)
    c = scale(chord, 1 / norm(chord))

    def move(p: Point2) -> Point2:
        return sub(p, scale(c, (1 - r) * dot(sub(p, p0), c)))

    return tuple(s.with_ends(move(s.start), move(s.end)) for s in chain)


def chain_cells(chain: Sequence[Edge]) -> tuple[Point2, ...]:
    """The vertex list of a chain (bottoms.md §0.1); a closed loop lists each vertex once."""
    cells = [chain[0].start]
    for s in chain:
        if s.start != cells[-1]:
            cells.append(s.start)
        cells.append(s.end)
    if len(cells) > 1 and cells[-1] == cells[0]:
        cells.pop()
    return tuple(cells)


def chain_linearized(chain: Sequence[Edge], n: int | None = None) -> tuple[Point2, ...]:
    """Linearised vertex list (bottoms.md §2.3): each edge's start, its interior points, ...; closing duplicate dropped."""
    pts = [chain[0].start]
    for s in chain:
        if s.start != pts[-1]:
            pts.append(s.start)
        pts.extend(s.linearize(n))
        pts.append(s.end)
    if len(pts) > 1 and pts[-1] == pts[0]:
        pts.pop()
    return tuple(pts)


def chain_length(chain: Sequence[Edge]) -> float:
    return sum(s.length() for s in chain)


def side_with_cut(start: Point2, end: Point2, start_cut: float = 0.0, end_cut: float = 0.0) -> Chain:
    """Straight chain start→end with extra vertices at start + start_cut·d and end − end_cut·d (bottoms.md §2.6)."""
    d = sub(end, start)
    pts = [start]
    if start_cut > 0:
        pts.append(add(start, scale(d, start_cut)))
    if end_cut > 0:
        pts.append(sub(end, scale(d, end_cut)))
    pts.append(end)
    return chain_from_verts(pts)


def dart_shape_side(width: float, side_len: float) -> Chain:
    """GarmentCode's ``dart_shape(width, side_len)``: (0,0) → (w/2, −δ) → (w, 0) with
    δ = √(side_len² − (w/2)²). GarmentCode's callers pass what they call the dart *depth* as
    ``side_len`` (bottoms.md §2.6 note): use this variant to reproduce them."""
    if width / 2 > side_len:
        raise GeometryError("dart-not-a-triangle", width=width, side_length=side_len)
    depth = math.sqrt(side_len * side_len - (width / 2) ** 2)
    return chain_from_verts([(0.0, 0.0), (width / 2, -depth), (width, 0.0)])


def dart_shape_depth(width: float, depth: float) -> Chain:
    """Dart (or slit) of a true perpendicular depth: (0,0) → (w/2, −depth) → (w, 0)."""
    return chain_from_verts([(0.0, 0.0), (width / 2, -depth), (width, 0.0)])


# ======================================================================================
# cut_into_edge and darts (bottoms.md §2.8, §3.4)


@dataclass(frozen=True)
class EdgeCut:
    """Result of :func:`cut_into_edge`: ``edges`` replaces the base edge (start piece, shape,
    end piece), ``shape`` are the placed shape edges, ``leftovers`` the 0-2 base pieces."""

    edges: Chain
    shape: Chain
    leftovers: Chain
    residual: float


def cut_into_edge(shape: Sequence[Edge], base: Edge, offset: float, right: bool = True,
                  tol: float = CUT_TOL) -> EdgeCut:
    """Insert an open chain into ``base`` with the centre of its opening at arc length
    ``offset`` from base's start, on the ``right`` (or left) side of base (bottoms.md §2.8)."""
    shape = snap_chain(shape, (0.0, 0.0))
    width = norm(sub(shape[-1].end, shape[0].start))
    total = base.length()
    if offset < width / 2 - tol or offset > total - width / 2 + tol:
        raise GeometryError("cut-offset-outside-edge", offset=offset, opening=width, edge_length=total)
    t0 = base.param_at_length(min(max(offset, 0.0), total))
    (s1, s2), residual = _solve_cut_params(base, t0, width, total)
    if residual >= CUT_RESIDUAL_MAX:
        raise GeometryError("cut-does-not-fit", residual=residual, offset=offset, opening=width)
    if t0 + s1 > 1 + tol or t0 - s2 < -tol:
        raise GeometryError("cut-outside-edge", t_start=t0 - s2, t_end=t0 + s1)
    snap_start, snap_end = t0 - s2 <= tol, t0 + s1 >= 1 - tol
    ins = base.start if snap_start else base.point(t0 - s2)
    fin = base.end if snap_end else base.point(t0 + s1)
    placed = _place_shape(shape, ins, fin, right)
    before, after = (), ()
    if not snap_start:
        piece = base.split_at(t0 - s2)[0]
        before = (piece.with_ends(piece.start, placed[0].start),)
    if not snap_end:
        piece = base.split_at(t0 + s1)[1]
        after = (piece.with_ends(placed[-1].end, piece.end),)
    return EdgeCut(before + placed + after, placed, before + after, residual)


def _cut_residuals(base: Edge, centre: Point2, t0: float, width: float, s1: float, s2: float
                   ) -> tuple[float, float]:
    """The two residuals of the cut's equations; ``centre``: base's point at t0."""
    fwd, back = base.point(t0 + s1), base.point(t0 - s2)
    return norm(sub(fwd, back)) - width, norm(sub(fwd, centre)) - norm(sub(back, centre))


def _solve_cut_params(base: Edge, t0: float, width: float, total: float) -> tuple[tuple[float, float], float]:
    """σ = (σ1, σ2) with |P(t0+σ1) − P(t0−σ2)| = w and equal chords to P(t0): closed form on
    lines, 2-D Newton (finite-difference Jacobian) on curves. Returns (σ, objective f)."""
    guess = width / (2 * total)
    if base.kind == "line":
        return (guess, guess), 0.0
    s = [guess, guess]
    centre = base.point(t0)  # the same point at every residual
    for _ in range(50):
        g = _cut_residuals(base, centre, t0, width, *s)
        if max(abs(g[0]), abs(g[1])) < 1e-13:
            break
        h = 1e-7
        j = [[0.0, 0.0], [0.0, 0.0]]
        for k in range(2):
            sp = list(s)
            sp[k] += h
            gp = _cut_residuals(base, centre, t0, width, *sp)
            j[0][k], j[1][k] = (gp[0] - g[0]) / h, (gp[1] - g[1]) / h
        det = j[0][0] * j[1][1] - j[0][1] * j[1][0]
        if det == 0:
            break
        d0 = (g[0] * j[1][1] - g[1] * j[0][1]) / det
        d1 = (j[0][0] * g[1] - j[1][0] * g[0]) / det
        s = [min(max(s[0] - d0, 0.0), 1.0), min(max(s[1] - d1, 0.0), 1.0)]
    g = _cut_residuals(base, centre, t0, width, *s)
    return (s[0], s[1]), g[0] ** 2 + g[1] ** 2


def _place_shape(shape: Chain, ins: Point2, fin: Point2, right: bool) -> Chain:
    """Rotate the shape (first cell at the origin) onto I→F, translate to I, and mirror it about
    its opening when it lies on the wrong side (bottoms.md §2.8 steps 7-8)."""
    opening = sub(shape[-1].end, shape[0].start)
    angle = signed_angle(opening, sub(fin, ins))
    placed = _turned_and_snapped(shape, angle, ins)
    cells = chain_cells(placed)
    mean = (sum(p[0] for p in cells) / len(cells), sum(p[1] for p in cells) / len(cells))
    side = cross(sub(fin, ins), sub(mean, placed[0].start))
    on_right = side < 0
    if on_right != right:
        placed = reflect_chain(placed, placed[0].start, placed[-1].end)
    return placed


def _turned_and_snapped(chain: Chain, angle: float, p: Point2) -> Chain:
    """``snap_chain(rotate_chain(chain, angle), p)`` without the edges of the steps between:
    the same sums and products of the ends in the same order, and each step's ends checked in
    the order the edges it made would check them (the first pair that coincides is reported)."""
    origin = chain[0].start
    dx, dy = 0.0 - origin[0], 0.0 - origin[1]  # snap_chain to (0, 0): sub((0, 0), origin)
    ends = _checked([(s.start[0] + dx, s.start[1] + dy, s.end[0] + dx, s.end[1] + dy) for s in chain])
    c, s = math.cos(angle), math.sin(angle)  # Edge.rotated about (0, 0)
    ends = _checked([(c * (sx - 0.0) - s * (sy - 0.0) + 0.0, s * (sx - 0.0) + c * (sy - 0.0) + 0.0,
                      c * (ex - 0.0) - s * (ey - 0.0) + 0.0, s * (ex - 0.0) + c * (ey - 0.0) + 0.0)
                     for sx, sy, ex, ey in ends])
    dx, dy = origin[0] - ends[0][0], origin[1] - ends[0][1]  # snap_chain back to the origin
    ends = _checked([(sx + dx, sy + dy, ex + dx, ey + dy) for sx, sy, ex, ey in ends])
    dx, dy = p[0] - ends[0][0], p[1] - ends[0][1]  # snap_chain to p: Edge.translated of each
    return tuple(Edge((sx + dx, sy + dy), (ex + dx, ey + dy), e.curvature, e.label, e.span, e.key)
                 for (sx, sy, ex, ey), e in zip(ends, chain))


def _checked(ends: list[tuple[float, float, float, float]]) -> list[tuple[float, float, float, float]]:
    """The ends (sx, sy, ex, ey) of a chain, refused as :class:`Edge` refuses ends that coincide."""
    for sx, sy, ex, ey in ends:
        if abs(sx - ex) < SAME_POINT_TOL and abs(sy - ey) < SAME_POINT_TOL:  # same_point
            raise GeometryError("edge-ends-coincide", x=sx, y=sy)
    return ends


@dataclass(frozen=True)
class Dart:
    """A dart cut into an edge: ``cut`` as :class:`EdgeCut`; ``sides`` are the two dart legs
    (stitched to each other by the panel's internal stitching rule, bottoms.md §3.4)."""

    cut: EdgeCut

    @property
    def sides(self) -> tuple[Edge, Edge]:
        return self.cut.shape[0], self.cut.shape[1]


def add_dart(shape: Sequence[Edge], base: Edge, offset: float, right: bool = True) -> Dart:
    """GarmentCode's ``add_dart`` geometry (bottoms.md §3.4): cut the dart shape into ``base``."""
    return Dart(cut_into_edge(shape, base, offset, right))


# ======================================================================================
# cut_corner (upper.md §2.5, sleeves.md §14.1)


@dataclass(frozen=True)
class CornerCut:
    """Result of :func:`cut_corner`.

    ``edges`` replaces the two corner edges in panel-loop order: [kept part of the first edge,
    shape edges (in loop direction), kept part of the second edge]; ``shape`` are the inserted
    shape edges (loop direction); ``kept`` are the two remainders aligned with the *input*
    order of the corner edges (kept[i] replaces corner[i]); ``params`` = (l_lower, l_upper)."""

    edges: Chain
    shape: Chain
    kept: tuple[Edge, Edge]
    params: tuple[float, float]


def cut_corner(shape: Sequence[Edge], corner: tuple[Edge, Edge]) -> CornerCut:
    """Fit ``shape`` (a chain) into the panel corner formed by two consecutive edges, without
    scaling or rotating it: its low end lands on the lower edge and its high end on the upper
    edge. Fails with ``corner-cut-does-not-fit`` when a cut point is not strictly inside its edge
    (GarmentCode then crashes on a zero-length edge)."""
    shape = tuple(shape)
    if shape[0].start[1] > shape[-1].end[1]:
        shape = reverse_chain(shape)
    shape = snap_chain(shape, (0.0, 0.0))
    v = sub(shape[-1].end, shape[0].start)
    first, second = corner
    input_swapped = first.start == second.end and first.end != second.start
    if input_swapped:
        first, second = second, first
    if first.end != second.start:
        raise GeometryError("corner-edges-not-adjacent")
    high_first = first.start[1] > second.end[1]
    lower, upper = (second, first) if high_first else (first, second)
    l_low, l_up = _solve_corner(lower, upper, v)
    if not (0 < l_low < 1 and 0 < l_up < 1):
        raise GeometryError("corner-cut-does-not-fit", lower_param=l_low, upper_param=l_up)
    p1 = lower.point(l_low)
    placed = snap_chain(shape, p1)
    p2 = placed[-1].end
    if high_first:  # loop runs upper -> corner -> lower: shape goes high -> low
        kept_first = _piece_before(upper, l_up, p2)
        kept_second = _piece_after(lower, l_low, p1)
        inserted = reverse_chain(placed)
    else:
        kept_first = _piece_before(lower, l_low, p1)
        kept_second = _piece_after(upper, l_up, p2)
        inserted = placed
    kept = (kept_second, kept_first) if input_swapped else (kept_first, kept_second)
    return CornerCut((kept_first,) + inserted + (kept_second,), inserted, kept, (l_low, l_up))


def _piece_before(edge: Edge, t: float, new_end: Point2) -> Edge:
    piece = edge.split_at(t)[0]
    return piece.with_ends(piece.start, new_end).with_label(None)


def _piece_after(edge: Edge, t: float, new_start: Point2) -> Edge:
    piece = edge.split_at(t)[1]
    return piece.with_ends(new_start, piece.end).with_label(None)


def _solve_corner(lower: Edge, upper: Edge, v: Point2) -> tuple[float, float]:
    """(l0, l1) with upper(l1) − lower(l0) = v: a 2×2 linear solve for straight edges, Newton
    otherwise (unbounded, so that out-of-range solutions are reported, not clamped)."""
    def resid(l0: float, l1: float) -> Point2:
        return sub(sub(upper.point(l1), lower.point(l0)), v)

    l0, l1 = 0.5, 0.5
    for _ in range(60):
        g = resid(l0, l1)
        if max(abs(g[0]), abs(g[1])) < 1e-12:
            break
        d0, d1 = lower.derivative(l0), upper.derivative(l1)
        # J = [-d0 | d1]
        det = -d0[0] * d1[1] + d1[0] * d0[1]
        if det == 0:
            raise GeometryError("corner-edges-parallel")
        step0 = (g[0] * d1[1] - d1[0] * g[1]) / det
        step1 = (-d0[0] * g[1] + d0[1] * g[0]) / det
        l0, l1 = l0 - step0, l1 - step1
        if lower.kind == "line" and upper.kind == "line":
            break
    return l0, l1


# ======================================================================================
# curve fits (bottoms.md §2.9, upper.md §2.6, sleeves.md §4.3)


def curve_from_tangents(start: Point2, end: Point2, target_tan0: Point2 | None = None,
                        target_tan1: Point2 | None = None, initial_guess: Point2 = (0.5, 0.0)) -> Edge:
    """Quadratic Bézier start→end whose end tangents match the targets (bottoms.md §2.9).

    GarmentCode's objective minimised with a port of scipy's BFGS (forward-difference gradient,
    strong-Wolfe line search) from the initial guess: bit-identical to GarmentCode on the
    Appendix A vectors, including single-tangent fits whose optimum is a whole ray and is
    decided by the iterates. (With two tangents the result is the tangent-ray intersection up
    to the solver's ~1e-6; :func:`tangent_ray_intersection` gives the exact one.)"""
    if target_tan0 is None and target_tan1 is None:
        raise GeometryError("curve-fit-without-tangents")
    tau0 = _unit_rel(start, end, target_tan0)
    tau1 = _unit_rel(start, end, target_tan1)
    key = _fit_key(tau0, tau1, initial_guess)
    control = _FITS.get(key) if key is not None else None
    if control is None:
        control = bfgs(_fit_objective(tau0, tau1), initial_guess).x
        if key is not None:
            _FITS[key] = control
    return Edge(start, end, Curvature.quadratic(*control))


def _fit_objective(tau0: Point2 | None, tau1: Point2 | None) -> Callable[[Sequence[float]], float]:
    """GarmentCode's ``_fit_tangents`` objective for the unit targets (at least one given), on
    svgpathtools complex numbers: the unit tangent B'(t)/|B'(t)| at each end and |τ − τ*|² by
    complex abs (libm hypot), term by term in the same order, the sum from 0.0.

    Specialised per fit (a fit evaluates it dozens of times): the targets made complex once,
    no test per call of which are given. The derivative B'(0) = 2·(x, y) of the relative control
    is made as ``2.0 * x + 2j * y`` and B'(1) = 2·((1, 0) − (x, y)) as ``2.0 - B'(0)``, without
    the costly ``complex()`` call: each component is the same float (2·(1 − x) is 2 − 2·x, the
    doubling exact) up to the sign of a zero, which neither |d| nor d/|d| − τ* then |·| can see;
    where a component is not finite the term is NaN either way. Any further coordinates of ``p``
    are ignored, as GarmentCode's objective ignores them."""
    if tau1 is None:
        return _start_tangent_objective(complex(*tau0))
    if tau0 is None:
        return _end_tangent_objective(complex(*tau1))
    return _two_tangent_objective(complex(*tau0), complex(*tau1))


def _start_tangent_objective(target0: complex) -> Callable[[Sequence[float]], float]:
    def objective(p: Sequence[float]) -> float:
        d = 2.0 * p[0] + 2j * p[1]  # B'(0)
        return 0.0 + abs(d / abs(d) - target0) ** 2.0
    return objective


def _end_tangent_objective(target1: complex) -> Callable[[Sequence[float]], float]:
    def objective(p: Sequence[float]) -> float:
        d = 2.0 - (2.0 * p[0] + 2j * p[1])  # B'(1)
        return 0.0 + abs(d / abs(d) - target1) ** 2.0
    return objective


def _two_tangent_objective(target0: complex, target1: complex) -> Callable[[Sequence[float]], float]:
    def objective(p: Sequence[float]) -> float:
        d0 = 2.0 * p[0] + 2j * p[1]
        d1 = 2.0 - d0
        return 0.0 + abs(d0 / abs(d0) - target0) ** 2.0 + abs(d1 / abs(d1) - target1) ** 2.0
    return objective


#: Fitted relative controls of :func:`curve_from_tangents` by :func:`_fit_key`, for one compile:
#: the fit depends on the unit tangents in the edge frame and the initial guess only, and mirrored
#: or repeated panels ask for the same fit again.
_FITS: dict[object, tuple[float, ...]] = per_compile_memo()

_TWO_DOUBLES = struct.Struct("2d").pack


def _fit_key(tau0: Point2 | None, tau1: Point2 | None, guess):
    """The exact inputs of a fit, or None where the guess is not plain numbers (the fit then runs
    and reports as it does). Each pair of floats is keyed by its bits (a zero's sign kept); a guess
    of other numbers by its ``repr`` (which tells 1 from 1.0)."""
    if not isinstance(guess, (tuple, list)) or any(type(x) not in (int, float) for x in guess):
        return None
    if len(guess) == 2 and type(guess[0]) is float and type(guess[1]) is float:
        return (_pair_bits(tau0), _pair_bits(tau1), _TWO_DOUBLES(guess[0], guess[1]))
    return repr((tau0, tau1, tuple(guess)))


def _pair_bits(p: Point2 | None) -> bytes | None:
    """The bits of a unit tangent (two floats: :func:`_unit_rel` makes them), None for none."""
    return None if p is None else _TWO_DOUBLES(p[0], p[1])


def _unit_rel(start: Point2, end: Point2, v: Point2 | None) -> Point2 | None:
    """Target tangent in the edge frame, normalised by its Euclidean norm as GarmentCode does
    (sqrt of x·x + y·y, written out so that no BLAS kernel decides the rounding)."""
    if v is None:
        return None
    rx, ry = rel_vector(start, end, v)
    n = math.sqrt(rx * rx + ry * ry)
    if n == 0:
        raise GeometryError("curve-fit-zero-tangent")
    return (rx / n, ry / n)


def tangent_ray_intersection(start: Point2, end: Point2, tan0: Point2, tan1: Point2) -> Point2 | None:
    """Exact optimum of a two-tangent fit: the relative control point p = λ·τ0 = (1, 0) − μ·τ1
    with λ, μ > 0 (tangents in panel coordinates), or None when the rays do not meet in front."""
    return _ray_intersection(_unit_rel(start, end, tan0), _unit_rel(start, end, tan1))


def _ray_intersection(tau0: Point2, tau1: Point2) -> Point2 | None:
    det = cross(tau0, tau1)
    if abs(det) < 1e-12:
        return None
    lam = cross((1.0, 0.0), tau1) / det
    mu = cross(tau0, (1.0, 0.0)) / det
    if lam <= 0 or mu <= 0:
        return None
    return (lam * tau0[0], lam * tau0[1])


def curve_match_tangents(curve: Edge, target_tan0: Point2, target_tan1: Point2,
                         target_len: float | None = None) -> Edge:
    """GarmentCode's ``curve_match_tangents`` (sleeves.md §4.3): move the two inner controls
    freely and the end along the unit chord to minimise (len − target)² + tangent mismatches
    + (max curvature over 70 samples)² + 0.001·s4². GarmentCode's result is chaotic in round-off
    (sleeves.md §4.6), so this deterministic BFGS solution agrees with it to millimetres only."""
    if curve.kind != "cubic":
        raise GeometryError("curve-match-needs-cubic", kind=curve.kind)
    p0, p1, p2, p3 = curve.controls()
    chord = sub(p3, p0)
    u = scale(chord, 1 / norm(chord))
    tau0 = scale(target_tan0, 1 / norm(target_tan0))
    tau1 = scale(target_tan1, 1 / norm(target_tan1))
    target = curve.length() if target_len is None else target_len
    samples = [k / 69 for k in range(70)]

    def candidate(s: Sequence[float]) -> tuple[Point2, Point2, Point2, Point2]:
        return (p0, (p1[0] + s[0], p1[1] + s[1]), (p2[0] + s[2], p2[1] + s[3]),
                (p3[0] + s[4] * u[0], p3[1] + s[4] * u[1]))

    def objective(s: Sequence[float]) -> float:
        q = candidate(s)
        if same_point(q[0], q[3], 1e-9):
            return 1e6
        length = _cubic_length(q)
        t0, t1 = sub(q[1], q[0]), sub(q[3], q[2])
        n0, n1 = norm(t0), norm(t1)
        if n0 == 0 or n1 == 0:
            return 1e6
        value = (length - target) ** 2
        value += (t0[0] / n0 - tau0[0]) ** 2 + (t0[1] / n0 - tau0[1]) ** 2
        value += (t1[0] / n1 - tau1[0]) ** 2 + (t1[1] / n1 - tau1[1]) ** 2
        value += max(_cubic_curvature(q, t) for t in samples) ** 2
        return value + 0.001 * s[4] ** 2

    result = bfgs(objective, (0.0, 0.0, 0.0, 0.0, 0.0), gtol=1e-5, step=1e-8)
    q = candidate(result.x)
    return Edge.cubic(q[0], q[3], q[1], q[2], relative=False, label=curve.label)


def _cubic_length(q: Sequence[Point2]) -> float:
    return bezier_length(q)


def _cubic_curvature(q: Sequence[Point2], t: float) -> float:
    d1 = bezier_derivative(q, t)
    d2 = bezier_second_derivative(q, t)
    speed = math.hypot(d1[0], d1[1])
    if speed == 0:
        return 0.0
    return abs(d1[0] * d2[1] - d1[1] * d2[0]) / speed ** 3
