"""The runtime edge: one immutable type; a panel's transforms keep an edge's key, whatever holds
it reads its current value through the panel's edge table; one rule for reversing and mirroring
a curve."""

from __future__ import annotations

import pytest

from d2gc.runtime import geometry as g
from d2gc.runtime import values
from d2gc.runtime.geometry import Curvature
from d2gc.runtime.operators import Edge

START, END = (1.0, 2.0), (9.0, -1.0)
CURVES = [
    None,
    Curvature.quadratic(0.3, 0.4),
    Curvature.cubic((0.2, -0.3), (0.7, 0.5)),
    Curvature.circle(6.0, False, True),
    Curvature.circle(6.0, True, False),
]


def _flat(curve: Curvature) -> list[float]:
    return [float(x) for p in curve.params for x in (p if isinstance(p, tuple) else (p,))]


@pytest.mark.parametrize("curve", CURVES)
def test_the_reversed_curve_runs_the_same_points_backwards(curve):
    back = g.reversed_curvature(curve)
    for t in (0.0, 0.25, 0.6, 1.0):
        assert g.edge_point(END, START, back, t) == pytest.approx(g.edge_point(START, END, curve, 1 - t), abs=1e-9)
    twice = g.reversed_curvature(back)
    if curve is None:
        assert twice is None
    else:
        assert twice.kind == curve.kind and _flat(twice) == pytest.approx(_flat(curve), abs=1e-15)


@pytest.mark.parametrize("curve", CURVES)
def test_the_reflected_curve_is_the_mirror_image_of_the_edge(curve):
    # an edge on the x axis, mirrored about it: same ends, every point's y negated
    a, b = (0.0, 0.0), (10.0, 0.0)
    mirrored = g.reflected_curvature(curve)
    for t in (0.2, 0.5, 0.9):
        x, y = g.edge_point(a, b, curve, t)
        assert g.edge_point(a, b, mirrored, t) == pytest.approx((x, -y), abs=1e-9)
    assert g.reflected_curvature(mirrored) == curve


@pytest.mark.parametrize("curve", CURVES)
def test_a_panel_transform_keeps_the_edge_and_its_label(curve):
    edge = Edge(START, END, curve, label="hem", span="here")
    for moved in (edge.reversed(), edge.moved(lambda p: (p[0] + 1, p[1])), edge.mirrored(lambda p: (-p[0], p[1])),
                  edge.with_label("waist")):
        assert moved.key == edge.key and moved.span == "here"
    assert edge.reversed().curvature == g.reversed_curvature(curve)
    assert edge.mirrored(lambda p: (-p[0], p[1])).curvature == g.reflected_curvature(curve)
    assert edge.reversed().label == "hem" and edge.with_label("waist").label == "waist"
    assert edge.label == "hem"  # immutable: the original is unchanged


@pytest.mark.parametrize("curve", CURVES)
def test_an_edge_an_operator_made_is_a_new_unlabelled_edge(curve):
    edge = Edge(START, END, curve, label="hem", span="there")
    made = edge.with_ends((0.0, 0.0), END).made_at("here")
    assert (made.start, made.end, made.span, made.label) == ((0.0, 0.0), END, "here", None)
    assert made.key != edge.key
    assert made.length() == pytest.approx(edge.with_ends((0.0, 0.0), END).length())
    twin = edge.copied()
    assert twin.key != edge.key and (twin.label, twin.span) == ("hem", "there") and twin == edge


def _square(table: values.EdgeTable) -> values.Panel:
    panel = values.Panel("p", table=table)
    corners = [(0.5, 0.5), (10.5, 0.5), (10.5, 10.5), (0.5, 10.5)]
    panel.replace_edges(Edge(a, b) for a, b in zip(corners, corners[1:] + corners[:1]))
    return panel


def test_what_holds_an_edge_sees_the_panel_move_it():
    table = values.EdgeTable()
    panel = _square(table)
    held = panel.edges[0]
    interface = values.Interface.make(panel, [held])
    panel.set_pivot((0.5, 0.5))  # truncated to whole cm: nothing moves
    assert interface.edges()[0].start == (0.5, 0.5)
    panel.set_pivot((1.7, 0.2))
    assert table.resolve(held).start == (-0.5, 0.5)
    assert interface.edges()[0].start == (-0.5, 0.5)
    assert table.resolved([[held]])[0][0].start == (-0.5, 0.5)
    assert held.start == (0.5, 0.5)  # the value itself is immutable


def test_an_edge_split_out_of_the_outline_keeps_its_last_value():
    table = values.EdgeTable()
    panel = _square(table)
    bottom = panel.edges[0]
    pieces = values.subdivide_by_length(bottom, [0.5, 0.5])
    panel.splice(bottom, pieces)
    assert [len(panel.edges), panel.holds(bottom), panel.holds(pieces[0])] == [5, False, True]
    panel.mirror()
    assert table.resolve(bottom).start == (0.5, 0.5)  # left the outline before the mirror
    assert table.resolve(pieces[0]).start[0] == -0.5


def test_a_label_reaches_the_outline_through_any_holder():
    table = values.EdgeTable()
    panel = _square(table)
    table.relabel([panel.edges[2]], "top")
    assert [e.label for e in panel.edges] == [None, None, "top", None]
