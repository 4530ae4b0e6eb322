"""The evaluator's edges and the operators' segments: one conversion each way, one rule for
reversing and mirroring a curve."""

from __future__ import annotations

import pytest

from d2gc.runtime import geometry as g
from d2gc.runtime import values
from d2gc.runtime.geometry import Curvature
from d2gc.runtime.operators import Seg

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
def test_evaluator_edges_and_operator_segments_flip_curves_alike(curve):
    edge = values.Edge(START, END, curve)
    edge.reverse()
    seg = Seg(START, END, curve).reversed()
    assert (edge.start, edge.end, edge.curvature) == (seg.start, seg.end, seg.curvature)
    edge = values.Edge(START, END, curve)
    edge.reflect_features()
    assert edge.curvature == g.reflected_curvature(curve)


@pytest.mark.parametrize("curve", CURVES)
def test_an_edge_converts_to_a_segment_and_back_with_its_geometry(curve):
    span = object()  # any provenance: it is carried, never read here
    edge = values.Edge(START, END, curve, label="hem", span=span)
    seg = edge.seg()
    assert (seg.start, seg.end, seg.curvature, seg.label) == (START, END, curve, "hem")
    back = values.Edge.from_seg(seg.with_ends((0.0, 0.0), END), span)
    assert (back.start, back.end, back.span) == ((0.0, 0.0), END, span)
    assert back.label is None  # an edge an operator made is not the edge the label named
    assert back.length() == pytest.approx(seg.with_ends((0.0, 0.0), END).length())
