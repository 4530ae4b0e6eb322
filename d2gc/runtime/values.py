"""Runtime values of garment programs: panels, interfaces and components while they are being
built, with GarmentCode's placement semantics.

These are the evaluator's working objects. Their edges are immutable
(:class:`d2gc.runtime.operators.Edge`), but GarmentCode's edges are shared mutable objects: a
pivot moves a panel's edges, a translation reverses its loop, a stitch's interface matching splits
edges, and every interface or variable that holds one of those edges sees the change. Here a panel
replaces its outline's edges by new values with the same keys (:meth:`Panel.replace_edges`, the
one place an outline changes), an :class:`EdgeTable` shared by the panels of one evaluation holds
the current value of every edge key that has been in an outline, and whatever holds an edge value
reads it through the table: interfaces through their panel, the evaluator where a program uses an
edge. An edge that leaves an outline (split by a stitch, replaced by a cut) keeps its last value.
Nothing outside the evaluator and :mod:`d2gc.pattern.lower` sees these objects; the output is
the frozen IR.

All curve math comes from the geometry kernel (:mod:`d2gc.runtime.geometry`); this module
adds what GarmentCode does *with* panels (bottoms.md §2.3-§2.4, §3, §4, §5):
linearisation, bounding boxes, the panel normal and autonorm, pivots with integer truncation,
translation, rotation, mirroring, placement by interface, interface projection and matching.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field
from typing import Iterable, Sequence

from d2gc.runtime import geometry as g
from d2gc.runtime.geometry import GeometryError
from d2gc.runtime.operators import CURVE_SAMPLES, Edge
from d2gc.lang.ast import Span

Point2 = tuple[float, float]
Vec3 = tuple[float, float, float]
IDENTITY: g.Matrix3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))

#: interior sample points of every edge for the panel centre
CENTER_SAMPLES = 3
#: numpy.allclose(atol=0.05) is how GarmentCode decides two interfaces already match
MATCH_ATOL = 0.05


# --- edges ---------------------------------------------------------------------------------

class EdgeTable:
    """The current value of every edge key that is or was in an outline, and the panel whose
    outline holds it now; shared by the panels of one evaluation."""

    __slots__ = ("current", "home")

    def __init__(self):
        self.current: dict[int, Edge] = {}
        self.home: dict[int, "Panel"] = {}

    def resolve(self, edge: Edge) -> Edge:
        """The current value of ``edge`` (itself when its key never was in an outline)."""
        return self.current.get(edge.key, edge)

    def resolved(self, value):
        """``value`` with every edge in it (it, or in lists, at any depth) at its current value;
        the same object when nothing changed."""
        current = self.current
        if type(value) is Edge:
            return current.get(value.key, value)
        if type(value) is not list:
            return value
        out = None
        for k, item in enumerate(value):
            kind = type(item)
            if kind is Edge:
                now = current.get(item.key, item)
            elif kind is list:
                now = self.resolved(item)
            else:
                continue
            if now is not item:
                if out is None:
                    out = list(value)
                out[k] = now
        return value if out is None else out

    def outlines_of(self, edges: Iterable[Edge]) -> list["Panel"]:
        """The panels whose outlines hold some of these edges now (each once)."""
        found: dict[int, Panel] = {}
        for edge in edges:
            panel = self.home.get(edge.key)
            if panel is not None:
                found.setdefault(id(panel), panel)
        return list(found.values())

    def relabel(self, edges: Sequence[Edge], label: str) -> None:
        """Give the edges (wherever they are held) a label: each outline that holds some of them
        is replaced once."""
        changed: dict[int, Edge] = {}
        for edge in edges:
            changed[edge.key] = self.resolve(edge).with_label(label)
        for panel in self.outlines_of(edges):
            panel._replace_keeping_keys(tuple([changed.get(e.key, e) for e in panel.edges]))
        self.current.update(changed)


def chain_gap(edges: Sequence[Edge]) -> tuple[int, float] | None:
    """The first place (index of the later edge, distance) where a closed chain breaks."""
    for k, edge in enumerate(edges):
        following = edges[(k + 1) % len(edges)]
        if not g.same_point(edge.end, following.start):
            return (k + 1) % len(edges), g.norm(g.sub(edge.end, following.start))
    return None


def subdivide_by_length(edge: Edge, fractions: Sequence[float]) -> list[Edge]:
    """Split an edge into chained pieces (new edges, unlabelled, made where the edge was made) of
    the given length fractions (bottoms.md §2.5)."""
    total = sum(abs(f) for f in fractions)
    if abs(total - 1) > 1e-4:
        raise GeometryError("subdivision-fractions-do-not-sum-to-one", total=total)
    if edge.curvature is not None:
        return [p.made_at(edge.span) for p in edge.split(list(fractions), by="length")]
    d = g.sub(edge.end, edge.start)
    points = [edge.start]
    for f in fractions[:-1]:
        points.append(g.add(points[-1], g.scale(d, f)))
    points.append(edge.end)
    return [Edge(a, b, None, None, edge.span) for a, b in zip(points, points[1:])]


# --- panels ----------------------------------------------------------------------------------

@dataclass(eq=False)
class Panel:
    name: str
    edges: tuple[Edge, ...] = ()
    table: EdgeTable = field(default_factory=EdgeTable, repr=False)
    span: Span | None = None
    file: str | None = None
    translation: Vec3 = (0.0, 0.0, 0.0)
    rotation: g.Matrix3 = IDENTITY
    label: str | None = None
    interfaces: dict[str, "Interface"] = field(default_factory=dict)
    members: dict[str, object] = field(default_factory=dict)
    rules: list["Rule"] = field(default_factory=list)
    _keys: tuple | None = field(default=None, repr=False)  # (outline, its keys), made by holds()
    _box_points: tuple | None = field(default=None, repr=False)  # (outline, its _bpoints)
    _rotated: tuple | None = field(default=None, repr=False)  # (_bpoints, rotation, _rotated_bpoints)
    _settled: tuple | None = field(default=None, repr=False)  # (outline, rotation, translation) autonorm kept
    _reversal: tuple | None = field(default=None, repr=False)  # (reversed outline, outline, its _box_points)

    kind = "panel"

    # the outline
    def replace_edges(self, edges: Iterable[Edge]) -> None:
        """The one way the outline changes: it becomes ``edges``, each the current value of its
        key. An edge key the outline no longer holds keeps its last value in the table and stops
        following the panel."""
        new = tuple(edges)
        home = self.table.home
        if [e.key for e in new] != [e.key for e in self.edges]:
            kept = {e.key for e in new}
            for e in self.edges:
                if e.key not in kept and home.get(e.key) is self:
                    del home[e.key]
        self._replace_keeping_keys(new)

    def _replace_keeping_keys(self, new: tuple[Edge, ...]) -> None:
        """:meth:`replace_edges` by edges with the keys of the outline's (in any order): no key
        leaves the outline, so none is dropped from the table."""
        current, home = self.table.current, self.table.home
        for e in new:
            key = e.key
            current[key] = e
            home[key] = self
        self.edges = new

    def holds(self, edge: Edge) -> bool:
        """Whether the outline has this edge (by key) now."""
        keys = self._keys
        if keys is None or keys[0] is not self.edges:
            keys = self._keys = (self.edges, frozenset(e.key for e in self.edges))
        return edge.key in keys[1]

    def splice(self, old: Edge, new: Sequence[Edge]) -> None:
        """Put ``new`` in the outline where ``old`` (by key) is."""
        for k, edge in enumerate(self.edges):
            if edge.key == old.key:
                self.replace_edges(self.edges[:k] + tuple(new) + self.edges[k + 1:])
                return
        raise GeometryError("edge-not-in-panel", panel=self.name)

    # geometry in the panel plane
    def to_world(self, q: Point2) -> Vec3:
        # geometry.apply3 of (x, y, 0.0), then the translation: the same operations, written out
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = self.rotation
        x, y = q[0], q[1]
        tx, ty, tz = self.translation
        return (r00 * x + r01 * y + r02 * 0.0 + tx, r10 * x + r11 * y + r12 * 0.0 + ty,
                r20 * x + r21 * y + r22 * 0.0 + tz)

    def to_world_all(self, points: Iterable[Point2]) -> list[Vec3]:
        """:meth:`to_world` of each point (the same operations, the matrix unpacked once)."""
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = self.rotation
        tx, ty, tz = self.translation
        return [(r00 * x + r01 * y + r02 * 0.0 + tx, r10 * x + r11 * y + r12 * 0.0 + ty,
                 r20 * x + r21 * y + r22 * 0.0 + tz) for x, y in points]

    def linearised(self, n: int | None = None) -> list[Point2]:
        points: list[Point2] = []
        for edge in self.edges:
            points.append(edge.start)
            points.extend(edge.interior_points(n))
        return points

    def bbox2d(self) -> tuple[float, float, float, float]:
        pts = self._extreme_candidates()  # the same box: the points left out are inside it
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        return min(xs), min(ys), max(xs), max(ys)

    def center2d(self) -> Point2:
        pts = self.linearised(CENTER_SAMPLES)
        return (sum([p[0] for p in pts]) / len(pts), sum([p[1] for p in pts]) / len(pts))

    def length(self) -> float:
        _, y0, _, y1 = self.bbox2d()
        return y1 - y0

    def bbox3d(self) -> tuple[Vec3, Vec3]:
        # the box of every sample in 3D, the samples that cannot be extremes there left out
        return _bbox(self.to_world_all(self._extreme_candidates(self.to_world_all, _flat_axes(self.rotation))))

    def pivot3d(self) -> Vec3:
        return self.translation

    def panels(self) -> list["Panel"]:
        return [self]

    # orientation
    def _bpoints(self) -> tuple[Point2, ...]:
        """The points of the outline that the normal is computed from. They lie in the panel's
        plane, so they depend on the outline only: autonorm, which runs after every placement,
        reuses them until the outline is replaced."""
        known = self._box_points
        if known is not None and known[0] is self.edges:
            return known[1]
        kept = tuple(self._outline_bpoints())
        self._box_points = (self.edges, kept)
        return kept

    def _outline_bpoints(self) -> list[Point2]:
        pts = self._extreme_candidates()
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
        kept = [p for p in pts if p[0] in (x0, x1) or p[1] in (y0, y1)]
        if len(kept) == 2:
            corner = (x0, y0) if (x0, y0) not in kept else (x0, y1)
            kept = [kept[0], corner, kept[1]]
        return kept

    def _extreme_candidates(self, coords=None, constant_axes: Sequence[int] = ()) -> list[Point2]:
        """:meth:`linearised` less the samples that cannot be extremes of its bounding box
        (of the panel points, or of their images ``coords(points)``: in 3D, say).

        A Bézier lies in the convex hull of its controls, and an affine image of it in the hull
        of their images. When every control's coordinates are strictly inside the range of the
        vertices' (by far more than rounding), none of its sample points is a minimum or a
        maximum, or equal to one: a bounding box, or :meth:`_bpoints`, comes out the same
        (same points, same order) without them, and the curve need not be sampled (by arc
        length, the costly part) just to place or orient the panel. Most curves end at a vertex
        that is an extreme, though: for them :func:`_samples_inside` bounds the samples themselves
        (they lie a tenth of the curve away from its ends). ``constant_axes``: axes on which every
        image has the same value (a box's extent there does not depend on which points it is
        taken over: the first, a vertex, gives it). With a coordinate that is not finite (``min``
        and ``max`` then depend on order) everything is kept."""
        vertices = [e.start for e in self.edges]
        if coords is not None:
            vertices = coords(vertices)
        if not vertices or not math.isfinite(sum(map(sum, vertices))):
            return self.linearised()
        free = box = None  # made at the first Bézier (an outline of lines needs no box)
        points: list[Point2] = []
        for edge in self.edges:
            points.append(edge.start)
            curvature = edge.curvature
            if curvature is None:
                continue
            if curvature.kind == "circle":
                if not math.isfinite(curvature.params[0]):
                    return self.linearised()
            else:
                plane = g.bezier_controls(edge.start, edge.end, curvature)
                ctrl = plane if coords is None else coords(plane)
                if not math.isfinite(sum(map(sum, ctrl))):
                    return self.linearised()
                if box is None:
                    free = [i for i in range(len(vertices[0])) if i not in constant_axes]
                    box = _box_of(vertices)
                if _samples_inside(plane, ctrl, box, free):
                    continue
            points.extend(edge.interior_points())
        return points

    def _rotated_bpoints(self) -> tuple[list[float], list[float], list[float]]:
        """:meth:`to_world_all` of :meth:`_bpoints` before the translation is added, per axis:
        each world coordinate is this plus the translation's, the same sum in the same order.
        It depends on the outline and the rotation only, so autonorm after a translation (most
        placements) reuses it."""
        points, rotation = self._bpoints(), self.rotation
        known = self._rotated
        if known is not None and known[0] is points and known[1] is rotation:
            return known[2]
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation
        parts = ([r00 * x + r01 * y + r02 * 0.0 for x, y in points],
                 [r10 * x + r11 * y + r12 * 0.0 for x, y in points],
                 [r20 * x + r21 * y + r22 * 0.0 for x, y in points])
        self._rotated = (points, rotation, parts)
        return parts

    def normal(self) -> Vec3:
        rxs, rys, rzs = self._rotated_bpoints()
        tx, ty, tz = self.translation
        xs, ys, zs = [x + tx for x in rxs], [y + ty for y in rys], [z + tz for z in rzs]  # to_world_all
        count = len(xs)
        cx, cy, cz = sum(xs) / count, sum(ys) / count, sum(zs) / count
        # the unit vector of (p − c) × (q − c), each point p and the next q (as _normalise: nan
        # where 0), kept per axis so that each mean is one sum over a list
        rel = [(x - cx, y - cy, z - cz) for x, y, z in zip(xs, ys, zs)]
        nxs, nys, nzs = [], [], []
        sqrt, nan = math.sqrt, math.nan
        for (ax, ay, az), (bx, by, bz) in zip(rel, rel[1:] + rel[:1]):
            nx, ny, nz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
            size = sqrt(nx * nx + ny * ny + nz * nz)
            if size != 0:
                nxs.append(nx / size)
                nys.append(ny / size)
                nzs.append(nz / size)
            else:
                nxs.append(nan)
                nys.append(nan)
                nzs.append(nan)
        mx, my, mz = sum(nxs) / count, sum(nys) / count, sum(nzs) / count
        if sqrt(mx * mx + my * my + mz * mz) < 1e-4:  # _norm3 of the mean
            mx, my, mz = nxs[0], nys[0], nzs[0]
        size = sqrt(mx * mx + my * my + mz * mz)  # _normalise, written out
        if size == 0:
            return (nan, nan, nan)
        mx, my, mz = mx / size, my / size, mz / size
        return (0.0 if abs(mx) < 1e-8 else mx, 0.0 if abs(my) < 1e-8 else my, 0.0 if abs(mz) < 1e-8 else mz)

    def autonorm(self) -> None:
        # the normal is a function of the outline, the rotation and the translation: where
        # autonorm kept the loop for these very values (mirror asks twice), it keeps it again
        edges, rotation, t = self.edges, self.rotation, self.translation
        settled = self._settled
        if settled is not None and settled[0] is edges and settled[1] is rotation and settled[2] is t:
            return
        n = self.normal()
        if n[0] != n[0] or n[1] != n[1] or n[2] != n[2]:  # a nan: no orientation to keep
            self._settled = (edges, rotation, t)
            return
        if sum([n[0] * t[0], n[1] * t[1], n[2] * t[2]]) < 0:
            self.reverse_loop()
        else:
            self._settled = (edges, rotation, t)

    def reverse_loop(self) -> None:
        """Reverse the loop. Reversing a line or an arc twice gives back its very values (the
        ends swapped back, an arc's ``right`` flipped back; a Bézier's (1 − (1 − u)) need not be
        u): a loop of those that autonorm turns back gets its earlier edges again, with what they
        measured and the points its normal came from."""
        old = self.edges
        back = self._reversal
        if back is not None and back[0] is old:
            new, box = back[1], back[2]
        else:
            new, box = tuple(edge.reversed() for edge in reversed(old)), None
        known = self._box_points
        self._replace_keeping_keys(new)
        if box is not None:
            self._box_points = box
        if all(e.curvature is None or e.curvature.kind == "circle" for e in old):
            self._reversal = (new, old, known if known is not None and known[0] is old else None)
        else:
            self._reversal = None

    # placement (every one followed by autonorm, as in GarmentCode)
    def translate_by(self, v: Vec3) -> None:
        t = self.translation
        self.translation = (t[0] + v[0], t[1] + v[1], t[2] + v[2])
        self.autonorm()

    def translate_to(self, p: Vec3) -> None:
        self.translation = (float(p[0]), float(p[1]), float(p[2]))
        self.autonorm()

    def rotate_by(self, q: g.Matrix3) -> None:
        self.rotation = g.matmul3(q, self.rotation)
        self.autonorm()

    def rotate_to(self, q: g.Matrix3) -> None:
        self.rotation = q
        self.autonorm()

    def mirror(self) -> None:
        self._replace_keeping_keys(tuple(edge.mirrored(_mirror_x) for edge in self.edges))
        t = self.translation
        self.translation = (-t[0], t[1], t[2])
        self.rotate_to(_mirrored_rotation(self.rotation))
        self.autonorm()

    def set_pivot(self, p: Point2, replicate: bool = False) -> None:
        if replicate:
            self.translation = self.to_world(p)
        shift = (-float(math.trunc(p[0])), -float(math.trunc(p[1])))
        if shift == (0.0, 0.0):
            return
        dx, dy = shift
        self._replace_keeping_keys(tuple([edge._same_edge((edge.start[0] + dx, edge.start[1] + dy),
                                                          (edge.end[0] + dx, edge.end[1] + dy), edge.curvature,
                                                          edge.label)
                                          for edge in self.edges]))

    def top_center_pivot(self) -> None:
        pts = [e.start for e in self.edges]
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
        mx, my = (x0 + x1) / 2, (y0 + y1) / 2
        candidates = [(mx, y1), (mx, y0), (x1, my), (x0, my)]
        heights = [self.to_world(c)[1] for c in candidates]
        self.set_pivot(candidates[heights.index(max(heights))])

    def center_x(self) -> None:
        t = self.translation
        self.translation = (t[0] - self.to_world(self.center2d())[0], t[1], t[2])

    def set_label(self, label: str, overwrite: bool) -> None:
        if overwrite or not self.label:
            self.label = label


def _mirror_x(p: Point2) -> Point2:
    return (-p[0], p[1])


#: the rotation a mirrored panel gets, by the exact bits of the one it had (mirrored panels of a
#: garment mostly share one): matrix_to_euler_xyz and back cost more than the lookup
_MIRRORED: dict[bytes, g.Matrix3] = g.per_compile_memo()
_NINE_DOUBLES = struct.Struct("9d").pack


def _mirrored_rotation(rotation: g.Matrix3) -> g.Matrix3:
    """The rotation of a panel mirrored left-right (x -> -x): the Euler angles (a, b, c) of its
    rotation become (a, -b, -c)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation
    if not all(type(x) is float for x in (r00, r01, r02, r10, r11, r12, r20, r21, r22)):
        a, b, c = g.matrix_to_euler_xyz(rotation)
        return g.euler_xyz_to_matrix(a, -b, -c)
    key = _NINE_DOUBLES(r00, r01, r02, r10, r11, r12, r20, r21, r22)
    mirrored = _MIRRORED.get(key)
    if mirrored is None:
        a, b, c = g.matrix_to_euler_xyz(rotation)
        mirrored = _MIRRORED[key] = g.euler_xyz_to_matrix(a, -b, -c)
    return mirrored


def _box_of(points: Sequence[Sequence[float]]) -> tuple[list[float], list[float], float]:
    """(lows, highs, margin) of finite points: a margin far above rounding, far below a cm."""
    columns = [[p[i] for p in points] for i in range(len(points[0]))]
    lows = [min(column) for column in columns]
    highs = [max(column) for column in columns]
    return lows, highs, 1e-9 * (1.0 + max(max(map(abs, lows)), max(map(abs, highs))))


def _flat_axes(rotation) -> list[int]:
    """The axes a rotation maps a panel's plane to nothing of: there every point of the panel is
    0·x + 0·y + 0·0 + t, one value (or a zero of either sign, where t is 0)."""
    return [i for i, row in enumerate(rotation) if row[0] == 0.0 and row[1] == 0.0]


_BERNSTEIN_LEAST = {
    2: lambda t: (t * t, 2.0 * t * (1.0 - t), t * t),
    3: lambda t: (t * t * t, 3.0 * t * t * (1.0 - t), 3.0 * t * t * (1.0 - t), t * t * t),
}


def _samples_inside(plane: Sequence[Point2], ctrl: Sequence[Sequence[float]], box, axes) -> bool:
    """Whether every sample of :meth:`Edge.interior` of a Bézier lies strictly inside the box
    ``(lows, highs, margin)``, by more than the margin on each of ``axes``; ``plane``: its
    controls in the panel's plane, ``ctrl``: their images (the box's coordinates).

    A sample at parameter t is Σ b_k(t)·P_k (Bernstein weights). Its ends lie in the box (are
    vertices or on them), and so must its inner controls (both checked); then it is inside by at
    least Σ b_k(t)·(the distance of control k inside), and by at least q(t)·(the least distance
    of an inner one), where q(t) = 1 − (1−t)ⁿ − tⁿ is the inner controls' weight. The samples are
    a tenth of the arc length away from the ends, the speed is at most n·(the longest control
    leg) and the arc is at least the chord: so t ≥ τ = chord / (10 n leg) (halved here, for the
    quadrature's tolerance), and on [τ, 1 − τ] each b_k, and q, is least at an end. Rounding
    moves a computed sample by some 1e-15 of the coordinates, far less than the margin."""
    lows, highs, margin = box
    if _hull_inside(ctrl, lows, highs, margin, axes):
        return True
    n = len(plane) - 1
    leg = max(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(plane, plane[1:]))
    first, last = plane[0], plane[-1]
    tau = 0.5 * math.hypot(last[0] - first[0], last[1] - first[1]) / ((CURVE_SAMPLES + 1) * n * leg)
    weight = 1.0 - (1.0 - tau) ** n - tau ** n
    if not weight > 0.0:
        return False
    # each b_k's least on [τ, 1 − τ] (τ ≤ 1/(20 n): the chord is at most n legs)
    weights = _BERNSTEIN_LEAST[n](tau)
    for i in axes:
        low, high = lows[i], highs[i]
        for gaps in ([c[i] - low for c in ctrl], [high - c[i] for c in ctrl]):
            if min(gaps) < 0.0:
                return False
            if weight * min(gaps[1:-1]) <= 2.0 * margin and \
                    sum(w * d for w, d in zip(weights, gaps)) <= 2.0 * margin:
                return False
    return True


def _hull_inside(ctrl, lows, highs, margin: float, axes) -> bool:
    """Whether every control lies inside the box by more than the margin on each of ``axes``
    (then so does the whole hull of the controls)."""
    for i in axes:
        low, high = lows[i] + margin, highs[i] - margin
        for c in ctrl:
            if not low < c[i] < high:
                return False
    return True


def _inside_unsampled(edge: Edge, panel: Panel, box) -> bool:
    """Whether the samples of ``edge`` of ``panel`` lie inside ``box`` in 3D (see
    :func:`_samples_inside`; arcs are sampled)."""
    curvature = edge.curvature
    if curvature is None:
        return True
    if curvature.kind == "circle":
        return False
    plane = g.bezier_controls(edge.start, edge.end, curvature)
    ctrl = [panel.to_world(p) for p in plane]
    if not math.isfinite(sum(map(sum, ctrl))):
        return False
    flat = _flat_axes(panel.rotation)
    return _samples_inside(plane, ctrl, box, [i for i in range(3) if i not in flat])


# --- components -----------------------------------------------------------------------------

@dataclass(eq=False)
class Component:
    name: str
    span: Span | None = None
    children: list[object] = field(default_factory=list)
    interfaces: dict[str, "Interface"] = field(default_factory=dict)
    members: dict[str, object] = field(default_factory=dict)
    rules: list["Rule"] = field(default_factory=list)

    kind = "component"

    def panels(self) -> list[Panel]:
        out: list[Panel] = []
        for child in self.children:
            out.extend(child.panels())
        return out

    def bbox3d(self) -> tuple[Vec3, Vec3]:
        if not self.children:
            inf = float("inf")
            return (inf, inf, inf), (-inf, -inf, -inf)
        boxes = [c.bbox3d() for c in self.children]
        lo = tuple(min([b[0][i] for b in boxes]) for i in range(3))
        hi = tuple(max([b[1][i] for b in boxes]) for i in range(3))
        return lo, hi  # type: ignore[return-value]

    def pivot3d(self) -> Vec3:
        lo, hi = self.bbox3d()
        return ((lo[0] + hi[0]) / 2, hi[1], (lo[2] + hi[2]) / 2)

    def length(self) -> float:
        if "length" in self.members and isinstance(self.members["length"], (int, float)):
            return float(self.members["length"])
        return sum(c.length() for c in self.children)

    def translate_by(self, v: Vec3) -> None:
        for child in self.children:
            child.translate_by(v)

    def rotate_by(self, q: g.Matrix3) -> None:
        c = self.pivot3d()
        for child in self.children:
            r = _sub3(child.pivot3d(), c)
            child.rotate_by(q)
            child.translate_by(_sub3(g.apply3(q, r), r))

    def mirror(self) -> None:
        for child in self.children:
            child.mirror()

    def set_label(self, label: str, overwrite: bool) -> None:
        for child in self.children:
            child.set_label(label, overwrite)


def release(root: Component) -> None:
    """Break the reference cycles of a component tree that is read no more (once it is lowered):
    a panel's interfaces, members and rules name the panel again through their entries, and the
    edge table names the panel of each outline. Reference counting then frees the tree at once;
    left in cycles, it and all it holds would wait for the cyclic collector, whose passes walk
    every object they find on the way."""
    panels = root.panels()
    for table in {id(p.table): p.table for p in panels}.values():
        release_table(table)
    _release_panels(panels)


def release_table(table: EdgeTable) -> None:
    """:func:`release` of the panels whose outlines an edge table holds (those of an evaluation
    that stopped, say), and of the table itself."""
    panels = list({id(p): p for p in table.home.values()}.values())
    table.home.clear()
    _release_panels(panels)


def _release_panels(panels: Iterable[Panel]) -> None:
    for panel in panels:
        panel.interfaces.clear()
        panel.members.clear()
        panel.rules.clear()


def place_below(moved, other, gap: float) -> None:
    dy = other.bbox3d()[0][1] - moved.bbox3d()[1][1] - gap
    moved.translate_by((0.0, dy, 0.0))


_ALIGN_AXIS = {"left": (0, 1), "right": (0, 0), "top": (1, 1), "bottom": (1, 0)}


def place_by_interface(moved, own: "Interface", other: "Interface", gap: float, align: str = "center") -> None:
    """bottoms.md §5.3: bring ``own``'s centre next to ``other``'s, ``gap`` away towards the outside."""
    (slo, shi), (olo, ohi) = own.bbox3d(), other.bbox3d()
    ps = [(a + b) / 2 for a, b in zip(slo, shi)]
    po = [(a + b) / 2 for a, b in zip(olo, ohi)]
    centre = ps[:]
    if align in _ALIGN_AXIS:
        axis, use_max = _ALIGN_AXIS[align]
        po[axis] = ohi[axis] if use_max else olo[axis]
        ps[axis] = shi[axis] if use_max else slo[axis]
    mlo, mhi = moved.bbox3d()
    direction = [centre[i] - (mlo[i] + mhi[i]) / 2 for i in range(3)]
    length = _norm3(direction)
    if length == 0:
        raise GeometryError("placement-direction-undefined")
    offset = [gap * d / length for d in direction]
    moved.translate_by(tuple(po[i] - (ps[i] + offset[i]) for i in range(3)))


# --- interfaces and stitching rules ----------------------------------------------------------

@dataclass(eq=False, slots=True)  # slots: interfaces are copied entry by entry for every stitch
class Entry:
    """One edge of an interface: ``held`` is the edge as it was given (read through the panel's
    table, :attr:`edge` is its current value)."""

    held: Edge
    panel: Panel
    flip: bool = False
    right_wrong: bool = False

    @property
    def edge(self) -> Edge:
        return self.panel.table.resolve(self.held)


@dataclass(eq=False)
class Interface:
    entries: list[Entry]
    sections: list[list]  # [coeff, a, b): ruffle coefficient over entries a..b-1

    kind = "interface"

    @staticmethod
    def make(panel: Panel, edges: Sequence[Edge], ruffle: float | Sequence[float] = 1.0,
             right_wrong: bool = False) -> "Interface":
        entries = [Entry(e, panel, False, right_wrong) for e in edges]
        if isinstance(ruffle, (int, float)):
            sections = [[float(ruffle), 0, len(entries)]]
        else:
            sections = []
            for k, coeff in enumerate(ruffle):
                if sections and sections[-1][0] == coeff:
                    sections[-1][2] = k + 1
                else:
                    sections.append([float(coeff), k, k + 1])
        return Interface(entries, sections)

    def copy(self) -> "Interface":
        return Interface([Entry(e.held, e.panel, e.flip, e.right_wrong) for e in self.entries],
                         [list(s) for s in self.sections])

    def reversed(self, with_flip: bool = True) -> "Interface":
        n = len(self.entries)
        rws = [e.right_wrong for e in self.entries]  # GarmentCode keeps this list unreversed
        entries = [Entry(e.held, e.panel, (not e.flip) if with_flip else e.flip, rw)
                   for e, rw in zip(reversed(self.entries), rws)]
        return Interface(entries, [[c, n - b, n - a] for c, a, b in self.sections])

    @staticmethod
    def join(parts: Iterable["Interface"]) -> "Interface":
        entries: list[Entry] = []
        sections: list[list] = []
        for part in parts:
            shift = len(entries)
            entries.extend(Entry(e.held, e.panel, e.flip, e.right_wrong) for e in part.entries)
            sections.extend([c, a + shift, b + shift] for c, a, b in part.sections)
        return Interface(entries, sections)

    def edges(self) -> list[Edge]:
        return [e.panel.table.current.get(e.held.key, e.held) for e in self.entries]  # each Entry.edge

    def projected_lengths(self) -> list[float]:
        out = []
        for coeff, a, b in self.sections:
            ruffled = abs(coeff - 1) >= 1e-3
            for entry in self.entries[a:b]:
                held = entry.held
                length = entry.panel.table.current.get(held.key, held).length()  # Entry.edge's
                out.append(length / coeff if ruffled else length)
        return out

    def fractions(self) -> list[float]:
        return _fractions_of(self.projected_lengths())

    def _projected_place(self, index: int) -> tuple[int, float] | None:
        """Where entry ``index`` is in :meth:`projected_lengths` (which runs section by section,
        in the sections' order), and its section's coefficient; None where no section holds it."""
        place, count = 0, len(self.entries)
        for coeff, a, b in self.sections:
            if a <= index < b:
                return place + index - a, coeff
            place += len(range(min(a, count), min(b, count)))  # len(self.entries[a:b])
        return None

    def bbox3d(self) -> tuple[Vec3, Vec3]:
        """The box of every entry's ends and samples in 3D; a curve whose samples cannot be
        extremes (:func:`_samples_inside`, in the box of the ends) is not sampled. On an axis
        its panel is flat in, its samples have its ends' value, and come after its start."""
        held = [(e.panel, e.edge) for e in self.entries]
        ends = [p for panel, edge in held for p in panel.to_world_all([edge.start, edge.end])]
        box = _box_of(ends) if ends and math.isfinite(sum(map(sum, ends))) else None
        pts = []
        for panel, edge in held:
            inner = () if box is not None and _inside_unsampled(edge, panel, box) else edge.interior_points()
            pts += panel.to_world_all([edge.start, *inner, edge.end])
        return _bbox(pts)

    def substitute(self, index: int, new_edges: Sequence[Edge]) -> None:
        old = self.entries[index]
        ordered = list(reversed(new_edges)) if old.flip else list(new_edges)
        self.entries[index:index + 1] = [Entry(e, old.panel, old.flip, old.right_wrong) for e in ordered]
        for section in self.sections:
            if section[1] > index:
                section[1] += len(new_edges) - 1
            if section[2] > index:
                section[2] += len(new_edges) - 1


@dataclass(eq=False)
class Rule:
    """A stitching rule between two interfaces (matched when the rule is made, bottoms.md §4.2)."""

    a: Interface
    b: Interface
    span: Span | None = None
    file: str | None = None


def _fractions_of(lengths: list[float]) -> list[float]:
    """:meth:`Interface.fractions` of its projected lengths."""
    total = sum(lengths)
    if total <= 0:
        raise GeometryError("interface-without-length")
    return [x / total for x in lengths]


def make_rule(a: Interface, b: Interface, span: Span | None, file: str | None) -> Rule:
    a, b = a.copy(), b.copy()
    if not a.entries or not b.entries:
        raise GeometryError("interface-empty", left=len(a.entries), right=len(b.entries))
    la = a.projected_lengths()
    fa = _fractions_of(la)
    lb = b.projected_lengths()
    fb = _fractions_of(lb)
    if not (len(fa) == len(fb) and all(abs(x - y) <= MATCH_ATOL + 1e-5 * abs(y) for x, y in zip(fa, fb))):
        tol = min(0.01, min(fa + fb) / 2)
        # each projection reads the other's fractions as they were: splitting one interface's
        # edges leaves every edge value the other reads (a split edge keeps its last value)
        _project(a, fb, tol, la)
        _project(b, fa, tol, lb)
    return Rule(a, b, span, file)


def _project(interface: Interface, targets: Sequence[float], tol: float, lengths: list[float]) -> None:
    """bottoms.md §4.3: split entries of ``interface`` so that it has boundaries at ``targets``' sums.
    ``lengths``: its :meth:`~Interface.projected_lengths`, kept up to date here as entries are
    split (only the split entry's changes), so that each split does not measure them all again."""
    a = b = 0
    ci = ca = 0.0
    lengths = list(lengths)
    current = _fractions_of(lengths)
    while b < len(interface.entries) and a < len(targets):
        ni, na = min(ci + current[b], 1.0), min(ca + targets[a], 1.0)
        if abs(ni - na) < tol:
            a, b, ci, ca = a + 1, b + 1, ni, na
        elif ni < na:
            b, ci = b + 1, ni
        else:
            x = (current[b] - (ni - na)) / current[b]
            entry = interface.entries[b]
            if entry.flip:
                x = 1 - x
            pieces = subdivide_by_length(entry.edge, [x, 1 - x])
            entry.panel.splice(entry.held, pieces)
            place = interface._projected_place(b)
            interface.substitute(b, pieces)
            if place is None:
                lengths = interface.projected_lengths()
            else:
                # the pieces take the entry's place, in the order substitute puts them, each
                # measured as projected_lengths measures it (a piece is the current value of its key)
                at, coeff = place
                ruffled = abs(coeff - 1) >= 1e-3
                ordered = reversed(pieces) if entry.flip else pieces
                lengths[at:at + 1] = [p.length() / coeff if ruffled else p.length() for p in ordered]
            current = _fractions_of(lengths)
            ci, ca = ci + current[b], na
            a, b = a + 1, b + 1
    if a != len(targets):
        raise GeometryError("interface-projection-failed", placed=a, wanted=len(targets))


# --- small 3-vector helpers ---------------------------------------------------------------------

def _sub3(a: Sequence[float], b: Sequence[float]) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _norm3(a: Sequence[float]) -> float:
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def _normalise(a: Sequence[float]) -> Vec3:
    n = _norm3(a)
    if n == 0:
        return (float("nan"),) * 3  # type: ignore[return-value]
    return (a[0] / n, a[1] / n, a[2] / n)


def _bbox(points: Sequence[Vec3]) -> tuple[Vec3, Vec3]:
    xs, ys, zs = [p[0] for p in points], [p[1] for p in points], [p[2] for p in points]
    return (min(xs), min(ys), min(zs)), (max(xs), max(ys), max(zs))
