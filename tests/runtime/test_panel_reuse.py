"""What the panel and interface kernels reuse instead of computing again gives, bit for bit, what
computing it again gives: the interface projection's lengths kept up to date split by split (not
measured again after each split), a loop of lines and arcs turned back by autonorm (its earlier
edges again), autonorm asked twice for the same outline, rotation and translation, the mirrored
rotation by the bits of the rotation, the cut's centre point."""

from __future__ import annotations

import math
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from d2gc.runtime import geometry as g
from d2gc.runtime import operators as ops
from d2gc.runtime import values as v
from d2gc.runtime.geometry import Curvature, GeometryError
from d2gc.runtime.operators import Edge


# --- the interface projection ------------------------------------------------------------------

def _reference_project(interface: v.Interface, targets, tol: float) -> None:
    """bottoms.md §4.3 as it reads: the fractions measured again after every split."""
    a = b = 0
    ci = ca = 0.0
    current = interface.fractions()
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
            pieces = v.subdivide_by_length(entry.edge, [x, 1 - x])
            entry.panel.splice(entry.held, pieces)
            interface.substitute(b, pieces)
            current = interface.fractions()
            ci, ca = ci + current[b], na
            a, b = a + 1, b + 1
    if a != len(targets):
        raise GeometryError("interface-projection-failed", placed=a, wanted=len(targets))


def _reference_rule(a: v.Interface, b: v.Interface) -> v.Rule:
    a, b = a.copy(), b.copy()
    fa, fb = a.fractions(), b.fractions()
    if not (len(fa) == len(fb) and all(abs(x - y) <= v.MATCH_ATOL + 1e-5 * abs(y) for x, y in zip(fa, fb))):
        tol = min(0.01, min(fa + fb) / 2)
        _reference_project(a, fb, tol)
        _reference_project(b, fa, tol)
    return v.Rule(a, b)


def _side_panel(rng: random.Random, name: str, table: v.EdgeTable) -> tuple[v.Panel, list[Edge]]:
    """A panel whose bottom is a chain of lines and arcs (the edges an interface runs along)."""
    count = rng.randint(1, 5)
    xs = sorted(rng.sample(range(1, 60), count - 1))
    points = [(0.0, 0.0)] + [(float(x) + rng.random(), rng.uniform(-2, 2)) for x in xs] + [(70.0, 0.0)]
    side = []
    for p, q in zip(points, points[1:]):
        if rng.random() < 0.4:
            side.append(Edge.arc(p, q, math.dist(p, q) * rng.uniform(0.6, 3.0), False, rng.random() < 0.5))
        else:
            side.append(Edge(p, q))
    closing = [Edge((70.0, 0.0), (70.0, 40.0)), Edge((70.0, 40.0), (0.0, 40.0)), Edge((0.0, 40.0), (0.0, 0.0))]
    panel = v.Panel(name=name, table=table)
    panel.replace_edges(side + closing)
    return panel, side


def _interface(rng: random.Random, panel: v.Panel, side: list[Edge]) -> v.Interface:
    ruffle = 1.0 if rng.random() < 0.5 else [rng.choice([1.0, 1.0, 1.5, 0.7]) for _ in side]
    iface = v.Interface.make(panel, side, ruffle)
    if rng.random() < 0.4:
        iface = iface.reversed(rng.random() < 0.7)
    if rng.random() < 0.3 and len(side) > 1:
        cut = rng.randint(1, len(side) - 1)
        iface = v.Interface.join([v.Interface(iface.entries[:cut], [[1.0, 0, cut]]),
                                  v.Interface(iface.entries[cut:], [[1.2, 0, len(iface.entries) - cut]])])
    return iface


def _build(seed: int):
    rng = random.Random(seed)
    table = v.EdgeTable()
    left, left_side = _side_panel(rng, "left", table)
    right, right_side = _side_panel(rng, "right", table)
    return (left, right), _interface(rng, left, left_side), _interface(rng, right, right_side)


def _picture(panels, rule: v.Rule):
    outlines = [[(e.start, e.end, e.curvature) for e in p.edges] for p in panels]
    sides = [[(e.edge.start, e.edge.end, e.edge.curvature, e.flip) for e in i.entries] for i in (rule.a, rule.b)]
    return repr((outlines, sides, rule.a.sections, rule.b.sections, rule.a.fractions(), rule.b.fractions()))


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1))
def test_a_rule_splits_its_interfaces_as_measuring_them_after_each_split_does(seed):
    panels, a, b = _build(seed)
    twins, ta, tb = _build(seed)
    try:
        rule = v.make_rule(a, b, None, None)
    except GeometryError as error:
        with pytest.raises(GeometryError) as again:
            _reference_rule(ta, tb)
        assert (again.value.reason, again.value.numbers) == (error.reason, error.numbers)
        return
    assert _picture(panels, rule) == _picture(twins, _reference_rule(ta, tb))


def test_the_projected_place_of_an_entry_follows_the_sections_order():
    """projected_lengths runs section by section: a reversed interface's sections run from its
    end, so its first entries come last."""
    table = v.EdgeTable()
    panel = v.Panel(name="p", table=table)
    square = [Edge((0.0, 0.0), (10.0, 0.0)), Edge((10.0, 0.0), (10.0, 20.0)),
              Edge((10.0, 20.0), (0.0, 20.0)), Edge((0.0, 20.0), (0.0, 0.0))]
    panel.replace_edges(square)
    iface = v.Interface.make(panel, square[:3], [2.0, 1.0, 1.0]).reversed()
    order = iface.projected_lengths()
    for index, entry in enumerate(iface.entries):
        place, coeff = iface._projected_place(index)
        assert order[place] == entry.edge.length() / (coeff if abs(coeff - 1) >= 1e-3 else 1.0)


# --- autonorm ----------------------------------------------------------------------------------

_corner = st.tuples(st.floats(-60, 60, allow_nan=False), st.floats(-60, 60, allow_nan=False))
_arc_or_line = st.one_of(st.none(), st.tuples(st.floats(0.6, 4.0), st.booleans()))


def _loop(corners, kinds) -> v.Panel:
    edges = []
    for p, q, kind in zip(corners, corners[1:] + corners[:1], kinds):
        if kind is None:
            edges.append(Edge(p, q))
        else:
            edges.append(Edge.arc(p, q, math.dist(p, q) * kind[0], False, kind[1]))
    panel = v.Panel(name="p")
    panel.replace_edges(edges)
    return panel


@settings(max_examples=200, deadline=None)
@given(corners=st.lists(_corner, min_size=3, max_size=6, unique=True),
       kinds=st.lists(_arc_or_line, min_size=6, max_size=6),
       turns=st.lists(st.tuples(st.floats(-7, 7), st.floats(-7, 7), st.floats(-7, 7)), min_size=1, max_size=4),
       shift=st.tuples(_corner, st.floats(-60, 60, allow_nan=False)))
def test_a_loop_turned_back_has_the_edges_and_points_reversing_it_again_gives(corners, kinds, turns, shift):
    try:
        panel = _loop(corners, kinds)
    except GeometryError:  # corners closer than an edge may be
        return
    panel.translate_to((shift[0][0], shift[0][1], shift[1]))
    for turn in turns:
        panel.rotate_by(g.euler_xyz_to_matrix(*turn))
        panel.reverse_loop()
        panel.reverse_loop()  # back: the earlier edges again
        fresh = tuple(e.reversed() for e in reversed(tuple(e.reversed() for e in reversed(panel.edges))))
        assert [(e.start, e.end, e.curvature, e.key) for e in panel.edges] == \
            [(e.start, e.end, e.curvature, e.key) for e in fresh]
        assert repr(panel._bpoints()) == repr(tuple(panel._outline_bpoints()))
        assert all(panel.table.current[e.key] is e for e in panel.edges)


def test_a_loop_turned_back_twice_gets_its_very_edges_and_their_samples_again():
    panel = _loop([(0.0, 0.0), (30.0, 0.0), (15.0, 25.0)], [(1.5, True), None, None])
    first = panel.edges
    points = panel._bpoints()
    panel.reverse_loop()
    assert panel.edges is not first and panel._bpoints() != points
    panel.reverse_loop()
    assert panel.edges is first and panel._bpoints() is points


def test_a_loop_with_a_bezier_is_reversed_afresh():
    """Reversing a Bézier twice need not give its controls back (1 − (1 − u) ≠ u)."""
    panel = v.Panel(name="p")
    panel.replace_edges([Edge((0.0, 0.0), (30.0, 0.0), Curvature.quadratic(0.1, 0.3)),
                         Edge((30.0, 0.0), (15.0, 25.0)), Edge((15.0, 25.0), (0.0, 0.0))])
    first = panel.edges
    panel.reverse_loop()
    panel.reverse_loop()
    assert panel.edges is not first
    assert panel.edges[0].curvature == g.reversed_curvature(g.reversed_curvature(first[0].curvature))


def test_autonorm_asked_again_for_the_same_state_computes_nothing(monkeypatch):
    panel = _loop([(0.0, 0.0), (0.0, 10.0), (10.0, 10.0), (10.0, 0.0)], [None] * 4)
    panel.translate_to((0.0, 0.0, -5.0))  # clockwise seen from +z, translated to -z: kept
    calls = []
    monkeypatch.setattr(v.Panel, "normal", lambda self: calls.append(1) or (0.0, 0.0, -1.0))
    panel.autonorm()
    assert calls == []
    panel.translate_by((0.0, 0.0, 0.0))  # a new translation value: asked again
    assert calls == [1]


def test_a_mirror_asks_autonorm_once_more_only_where_the_first_one_turned_the_loop(monkeypatch):
    normals = []
    real = v.Panel.normal
    monkeypatch.setattr(v.Panel, "normal", lambda self: normals.append(1) or real(self))
    facing = _loop([(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)], [None] * 4)
    facing.translate_to((3.0, 0.0, 5.0))
    normals.clear()
    facing.mirror()  # the mirrored loop faces -z at z = +5: turned, and the turned loop asked again
    assert len(normals) == 2
    assert facing.normal()[2] > 0
    centred = _loop([(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)], [None] * 4)
    normals.clear()
    centred.mirror()  # at the origin no facing is wrong: kept, and the second one has nothing to do
    assert len(normals) == 1
    assert [e.start for e in centred.edges] == [(-0.0, 0.0), (-10.0, 0.0), (-10.0, 10.0), (-0.0, 10.0)]


@settings(max_examples=300, deadline=None)
@given(angles=st.tuples(st.floats(-400, 400), st.floats(-400, 400), st.floats(-400, 400)))
def test_the_mirrored_rotation_is_the_euler_round_trip_of_the_rotation(angles):
    rotation = g.euler_xyz_to_matrix(*angles)
    a, b, c = g.matrix_to_euler_xyz(rotation)
    expected = repr(g.euler_xyz_to_matrix(a, -b, -c))
    assert repr(v._mirrored_rotation(rotation)) == expected
    assert repr(v._mirrored_rotation(tuple(tuple(row) for row in rotation))) == expected  # by the bits


def test_a_mirrored_rotation_with_a_negative_zero_is_not_the_one_with_a_positive_zero():
    plus = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    minus = ((1.0, -0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    for rotation in (plus, minus, plus):
        a, b, c = g.matrix_to_euler_xyz(rotation)
        assert repr(v._mirrored_rotation(rotation)) == repr(g.euler_xyz_to_matrix(a, -b, -c))


# --- edges -------------------------------------------------------------------------------------

def test_interior_points_are_the_interior_and_kept_once_per_edge():
    edge = Edge((0.0, 0.0), (10.0, 0.0), Curvature.cubic((0.2, 0.4), (0.7, -0.3)))
    assert list(edge.interior_points()) == edge.interior() and len(edge.interior()) == ops.CURVE_SAMPLES
    assert edge.interior_points() is edge.interior_points()
    assert list(edge.interior_points(3)) == edge.interior(3) and edge.interior_points(0) == ()
    line = Edge((0.0, 0.0), (10.0, 0.0))
    assert line.interior_points() == () and list(line.interior_points(2)) == line.interior(2)


@settings(max_examples=200, deadline=None)
@given(u=st.floats(0.05, 0.95), w=st.floats(-0.6, 0.6), offset=st.floats(0.2, 0.8), width=st.floats(0.5, 6.0))
def test_the_cut_solves_with_the_centre_point_of_every_residual(u, w, offset, width):
    base = Edge((0.0, 0.0), (40.0, 0.0), Curvature.quadratic(u, w))
    total = base.length()
    t0 = base.param_at_length(offset * total)
    centre = base.point(t0)
    s = [width / (2 * total)] * 2
    for _ in range(3):  # the residuals are those of the point at t0, however often they are taken
        fwd, back = base.point(t0 + s[0]), base.point(t0 - s[1])
        expected = (g.norm(g.sub(fwd, back)) - width, g.norm(g.sub(fwd, centre)) - g.norm(g.sub(back, centre)))
        assert ops._cut_residuals(base, centre, t0, width, *s) == expected
        s = [s[0] * 1.1, s[1] * 0.9]


_end = st.tuples(st.floats(-90, 90, allow_nan=False), st.floats(-90, 90, allow_nan=False))


def _placed_or_error(fn):
    try:
        return [(e.start, e.end, e.curvature, e.label, e.span, e.key) for e in fn()]
    except GeometryError as error:
        return (error.reason, error.numbers)


@settings(max_examples=300, deadline=None)
@given(points=st.lists(_end, min_size=2, max_size=5, unique=True), angle=st.floats(-7, 7),
       target=_end, bend=st.floats(-0.5, 0.5))
def test_a_shape_is_turned_and_placed_as_rotating_and_snapping_its_chain_places_it(points, angle, target, bend):
    try:
        chain = ops.chain_from_verts(points)
    except GeometryError:  # two points closer than an edge may be
        return
    chain = (chain[0].copied(), *(Edge(e.start, e.end, Curvature.quadratic(0.5, bend), "side", "made here")
                                  for e in chain[1:]))
    assert _placed_or_error(lambda: ops._turned_and_snapped(chain, angle, target)) == \
        _placed_or_error(lambda: ops.snap_chain(ops.rotate_chain(chain, angle), target))


def test_a_turn_that_brings_the_ends_of_a_short_edge_together_is_refused_as_the_turned_edge_is():
    chain = (Edge((0.0, 0.0), (1.2e-4, 0.0)), Edge((1.2e-4, 0.0), (5.0, 0.0)))
    expected = _placed_or_error(lambda: ops.snap_chain(ops.rotate_chain(chain, math.pi / 4), (3.0, 4.0)))
    assert expected[0] == "edge-ends-coincide"
    assert _placed_or_error(lambda: ops._turned_and_snapped(chain, math.pi / 4, (3.0, 4.0))) == expected


# --- built-ins that remember what repeated panels ask again --------------------------------------

class _Here:
    """The call context the edge built-ins read (where the call is)."""

    location = "here"


@settings(max_examples=200, deadline=None)
@given(angles=st.tuples(st.floats(-400, 400), st.floats(-400, 400), st.floats(-400, 400)))
def test_a_rotation_is_the_euler_matrix_of_its_angles_however_often_it_is_asked(angles):
    from d2gc.runtime.builtins import core

    expected = repr(g.euler_xyz_to_matrix(*angles))
    assert repr(core._rotation(_Here(), *angles)) == expected
    assert repr(core._rotation(_Here(), *angles)) == expected


def test_rotations_of_angles_that_differ_in_a_zeros_sign_are_each_their_own():
    from d2gc.runtime.builtins import core

    for angles in ((0.0, -90.0, 0.0), (-0.0, -90.0, 0.0), (0.0, -90.0, -0.0), (0, -90, 0), (0.0, -90.0, 0.0)):
        assert repr(core._rotation(_Here(), *angles)) == repr(g.euler_xyz_to_matrix(*angles))


def _outcome(fn):
    try:
        return repr(fn())
    except Exception as error:  # noqa: BLE001 - whatever the kernel raises, the built-in raises
        return (type(error).__name__, str(error))


@settings(max_examples=300, deadline=None)
@given(a=_end, b=_end, through=_end)
def test_an_arc_through_three_points_is_the_geometry_kernels_arc_each_time(a, b, through):
    from d2gc.runtime.builtins import core

    if max(abs(a[0] - b[0]), abs(a[1] - b[1])) < 1e-3:  # ends closer than an edge may be
        return
    expected = _outcome(lambda: g.arc_from_three_points(a, b, through))
    edges = []
    for _ in range(2):
        assert _outcome(lambda: edges.append(core._arc_through(_Here(), a, b, through)) or edges[-1].curvature) \
            == expected
    if len(edges) == 2:
        assert edges[0].key != edges[1].key and edges[0].span == edges[1].span == "here"


def test_an_arc_through_collinear_points_is_refused_each_time():
    from d2gc.runtime.builtins import core

    for _ in range(2):
        with pytest.raises(GeometryError, match="arc-collinear-points"):
            core._arc_through(_Here(), (0.0, 0.0), (10.0, 0.0), (5.0, 0.0))


def test_a_fit_is_keyed_by_the_bits_of_its_inputs():
    key = ops._fit_key
    assert key((1.0, 0.0), None, (0.5, 0.0)) == key((1.0, 0.0), None, (0.5, 0.0))
    assert key((1.0, 0.0), None, (0.5, 0.0)) != key((1.0, -0.0), None, (0.5, 0.0))
    assert key((1.0, 0.0), None, (0.5, 0.0)) != key(None, (1.0, 0.0), (0.5, 0.0))
    assert key((1.0, 0.0), None, (0.5, 0.0)) != key((1.0, 0.0), None, (0.5, -0.0))
    assert key((1.0, 0.0), None, (1, 0)) != key((1.0, 0.0), None, (1.0, 0.0))
    assert key((1.0, 0.0), None, "guess") is None


def _reference_arc_pieces(edge: Edge, fractions):
    """Edge._split_arc as it reads: every point computed, the last one replaced by the end."""
    _, r, _, sweep = g.circle_geometry(edge.start, edge.end, *edge.curvature.params)
    right = edge.curvature.params[2]
    cum, verts, larges = 0.0, [edge.start], []
    for f in fractions:
        prev, cum = cum, cum + f
        larges.append(abs(math.degrees(sweep) * (cum - prev)) > 180)
        verts.append(edge.point(cum))
    verts[-1] = edge.end
    return tuple(Edge.arc(a, b, r, large, right) for a, b, large in zip(verts, verts[1:], larges))


@settings(max_examples=300, deadline=None)
@given(start=_end, end=_end, bulge=st.floats(0.51, 5.0), large=st.booleans(), right=st.booleans(),
       cuts=st.lists(st.floats(0.0, 1.0), min_size=0, max_size=3))
def test_an_arc_splits_into_the_pieces_computing_every_point_gives(start, end, bulge, large, right, cuts):
    try:
        arc = Edge.arc(start, end, math.dist(start, end) * bulge, large, right)
    except (GeometryError, ValueError, ZeroDivisionError):
        return
    marks = sorted(cuts)
    fractions = [b - a for a, b in zip([0.0] + marks, marks + [1.0])]
    assert _outcome(lambda: [(e.start, e.end, e.curvature) for e in arc._split_arc(fractions)]) == \
        _outcome(lambda: [(e.start, e.end, e.curvature) for e in _reference_arc_pieces(arc, fractions)])
