"""The panel and edge kernels written out for speed (Panel.normal, to_world, set_pivot, autonorm;
Edge.rotated, translated; the interface lengths) give, bit for bit, what the formulations they
replace give: geometry.apply3, rotate_point and add of each end, the per-point normals averaged
with one sum per axis, Entry.edge per entry."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from d2gc.runtime import geometry as g
from d2gc.runtime import values as v
from d2gc.runtime.geometry import Curvature, GeometryError
from d2gc.runtime.operators import Edge, rotate_point

_coordinate = st.floats(-80, 80, allow_nan=False)
_point = st.tuples(_coordinate, _coordinate)
_angle = st.floats(-7, 7, allow_nan=False)
_curvature = st.one_of(st.none(), st.tuples(st.floats(-0.3, 1.3), st.floats(-0.8, 0.8))
                       .map(lambda c: Curvature.quadratic(*c)))


def _reference_normal(panel: v.Panel):
    """Panel.normal as the mean of the per-point normals over generators (the formulation
    the written-out one must match)."""
    world = [panel_point_world(panel, p) for p in panel._bpoints()]
    c = tuple(sum(p[i] for p in world) / len(world) for i in range(3))
    rel = [tuple(p[i] - c[i] for i in range(3)) for p in world]
    normals = []
    for k, a in enumerate(rel):
        b = rel[(k + 1) % len(rel)]
        n = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
        size = math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
        normals.append(tuple(x / size for x in n) if size != 0 else (math.nan,) * 3)
    mean = tuple(sum(n[i] for n in normals) / len(normals) for i in range(3))
    if v._norm3(mean) < 1e-4:
        mean = normals[0]
    return tuple(0.0 if abs(x) < 1e-8 else x for x in v._normalise(mean))


def panel_point_world(panel: v.Panel, q):
    x, y, z = g.apply3(panel.rotation, (q[0], q[1], 0.0))
    t = panel.translation
    return (x + t[0], y + t[1], z + t[2])


def _panel(corners, curves, angles, shift):
    edges = [Edge(a, b, c) for a, b, c in zip(corners, corners[1:] + corners[:1], curves)]
    panel = v.Panel(name="p")
    panel.replace_edges(edges)
    panel.rotation = g.euler_xyz_to_matrix(*angles)
    panel.translation = shift
    return panel


@settings(max_examples=200, deadline=None)
@given(corners=st.lists(_point, min_size=3, max_size=6, unique=True),
       curves=st.lists(_curvature, min_size=6, max_size=6),
       angles=st.tuples(_angle, _angle, _angle), shift=st.tuples(_coordinate, _coordinate, _coordinate))
def test_the_normal_and_the_world_points_are_those_of_the_reference(corners, curves, angles, shift):
    try:
        panel = _panel(corners, curves, angles, shift)
    except GeometryError:  # two corners closer than an edge may be
        return
    for q in corners:
        assert repr(panel.to_world(q)) == repr(panel_point_world(panel, q))
    assert repr(panel.normal()) == repr(_reference_normal(panel))
    assert repr(panel.bbox3d()) == repr(v._bbox([panel_point_world(panel, p) for p in panel.linearised()]))


@settings(max_examples=100, deadline=None)
@given(corners=st.lists(_point, min_size=3, max_size=6, unique=True),
       curves=st.lists(_curvature, min_size=6, max_size=6),
       angles=st.tuples(_angle, _angle, _angle), shifts=st.lists(st.tuples(_coordinate, _coordinate, _coordinate),
                                                                min_size=1, max_size=4),
       turn=st.tuples(_angle, _angle, _angle))
def test_the_normal_stays_the_references_as_the_panel_moves(corners, curves, angles, shifts, turn):
    """The rotated points the normal reuses across translations (Panel._rotated_bpoints) are
    made again after a rotation and after the outline changes."""
    try:
        panel = _panel(corners, curves, angles, shifts[0])
    except GeometryError:
        return
    for shift in shifts:
        panel.translate_by(shift)
        assert repr(panel.normal()) == repr(_reference_normal(panel))
    panel.rotate_by(g.euler_xyz_to_matrix(*turn))
    assert repr(panel.normal()) == repr(_reference_normal(panel))
    panel.reverse_loop()
    assert repr(panel.normal()) == repr(_reference_normal(panel))
    panel.translate_to(shifts[-1])
    assert repr(panel.normal()) == repr(_reference_normal(panel))


def test_a_degenerate_outline_keeps_the_reference_nan_normal_and_is_not_reversed():
    """Collinear points: every per-point normal is nan, and so is the mean; autonorm leaves the loop."""
    panel = _panel([(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)], [None] * 3, (0.0, 0.0, 0.0), (0.0, 0.0, -5.0))
    before = panel.edges
    assert repr(panel.normal()) == repr(_reference_normal(panel)) == repr((math.nan,) * 3)
    panel.autonorm()
    assert panel.edges is before


def test_autonorm_reverses_a_loop_whose_normal_points_against_its_translation():
    square = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]  # counter-clockwise: normal +z
    panel = _panel(square, [None] * 4, (0.0, 0.0, 0.0), (0.0, 0.0, -5.0))
    panel.autonorm()
    assert [e.start for e in panel.edges] == [(0.0, 0.0), (0.0, 10.0), (10.0, 10.0), (10.0, 0.0)]
    panel.autonorm()  # now it faces away from the origin: kept
    assert [e.start for e in panel.edges] == [(0.0, 0.0), (0.0, 10.0), (10.0, 10.0), (10.0, 0.0)]


@settings(max_examples=200, deadline=None)
@given(a=_point, b=_point, about=_point, angle=_angle, by=_point, curvature=_curvature)
def test_rotated_and_translated_edges_are_the_reference_moves_of_their_ends(a, b, about, angle, by, curvature):
    try:
        edge = Edge(a, b, curvature, "side")
        turned = edge.rotated(angle, about)
        moved = edge.translated(by)
    except GeometryError:
        return
    assert (turned.start, turned.end) == (rotate_point(a, angle, about), rotate_point(b, angle, about))
    assert (moved.start, moved.end) == (g.add(edge.start, by), g.add(edge.end, by))
    for twin in (turned, moved):
        assert (twin.key, twin.label, twin.curvature) == (edge.key, "side", curvature)


def test_set_pivot_shifts_every_end_by_the_truncated_pivot_and_keeps_the_keys():
    panel = _panel([(0.5, 0.25), (20.75, 0.5), (10.0, 30.5)], [None] * 3, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    keys = [e.key for e in panel.edges]
    panel.set_pivot((10.9, -3.7))
    assert [e.start for e in panel.edges] == [(0.5 - 10.0, 0.25 + 3.0), (20.75 - 10.0, 0.5 + 3.0),
                                              (10.0 - 10.0, 30.5 + 3.0)]
    assert [e.key for e in panel.edges] == keys
    assert all(panel.table.current[e.key] is e for e in panel.edges)


def test_interface_lengths_read_each_edge_at_its_current_value():
    panel = _panel([(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)], [None] * 3, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    first, second, _ = panel.edges
    iface = v.Interface.make(panel, [first, second], [2.0, 1.0])
    panel.set_pivot((5.0, 0.0))  # new values, same keys
    assert iface.edges() == [e.edge for e in iface.entries] == list(panel.edges[:2])
    assert iface.projected_lengths() == [10.0 / 2.0, 10.0]
    assert iface.fractions() == [5.0 / 15.0, 10.0 / 15.0]
