"""Validation's shortcuts say what the long way says: each is switched off (monkeypatched to the
long way) and the diagnostics compared, on random panels and stitches that hit every check."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from d2gc.runtime import geometry
from d2gc.pattern import validate
from d2gc.pattern.ir import Curvature, Edge, EdgeRef, Panel, Pattern, Stitch


def _summary(diagnostics) -> list:
    return [(d.code, d.message, d.location, repr(d.ctx)) for d in diagnostics]


_coordinate = st.floats(-60, 60, allow_nan=False)
_control = st.tuples(st.floats(-1.5, 2.5), st.floats(-1.5, 1.5))
_curvature = st.one_of(
    st.none(), st.none(),
    _control.map(lambda c: Curvature.quadratic(*c)),
    st.tuples(_control, _control).map(lambda cs: Curvature.cubic(*cs)),
    st.tuples(st.floats(5, 80), st.booleans(), st.booleans()).map(lambda a: Curvature.circle(*a)),
)


@st.composite
def _panels(draw, name: str = "p") -> Panel:
    """A loop of 3..7 edges over random vertices: simple or crossing, either winding."""
    n = draw(st.integers(3, 7))
    vertices = tuple(draw(st.tuples(_coordinate, _coordinate)) for _ in range(n))
    edges = tuple(Edge(k, (k + 1) % n, draw(_curvature)) for k in range(n))
    translation = draw(st.tuples(st.floats(-40, 40), st.floats(-40, 120), st.floats(-40, 40)))
    rotation = draw(st.sampled_from([(0.0, 0.0, 0.0), (0.0, 180.0, 0.0), (-0.0, 90.0, 0.0), (10.0, -30.0, 5.0)]))
    return Panel(name, vertices, edges, translation, rotation)


@st.composite
def _patterns(draw) -> Pattern:
    panels = (draw(_panels("a")), draw(_panels("b")))
    stitches = tuple(Stitch(EdgeRef("a", draw(st.integers(0, 2))), EdgeRef("b", draw(st.integers(0, 2))),
                            draw(st.booleans())) for _ in range(draw(st.integers(0, 3))))
    return Pattern("random", panels, stitches)


def _validate(pattern: Pattern) -> list:
    return _summary(validate._validate(pattern))


@settings(max_examples=150, deadline=None)
@given(_patterns())
def test_bezier_samples_and_length_bounds_change_no_diagnostic(pattern):
    fast = _validate(pattern)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(validate, "_curve_samples", lambda curves: [np.array(geometry.sample_edge(
            s, e, c, validate.CURVE_SAMPLES), dtype=float) for s, e, c in curves])
        mp.setattr(validate._Outline, "length_bounds", lambda self, i: (0.0, math.inf))  # always measure
        mp.setattr(validate, "_meeting_pairs", _every_pair)  # always ask GEOS
        assert _validate(pattern) == fast


def _every_pair(bounds) -> list:
    return [(i, j) for i in range(len(bounds)) for j in range(i + 1, len(bounds))]


def _crossings_one_by_one(outline) -> list:
    """The crossings as GEOS reports them asked one line and one pair at a time."""
    from shapely.geometry import LineString

    if outline.simple:
        return []
    lines = [LineString(outline.polyline(k)) for k in range(len(outline.panel.edges))]
    found = []
    for i, line in enumerate(lines):
        if not line.is_simple:
            found.append((i, i, validate._representative(validate._self_crossing_point(line))))
        for j in range(i + 1, len(lines)):
            point = validate._pair_crossing(outline, lines, i, j)
            if point is not None:
                found.append((i, j, point))
    if not found:
        ring = list(map(tuple, outline.ring.tolist()))
        found.append((0, 0, validate._representative(validate._validity_point(ring))))
    return found


@settings(max_examples=200, deadline=None)
@given(_panels())
def test_crossings_asked_in_bulk_are_those_asked_pair_by_pair(panel):
    if not validate._check_panel(panel)[1]:  # not sound: its outline is not sampled
        return
    (outline,) = validate._sample_outlines([panel])
    assert list(validate._crossings(outline)) == _crossings_one_by_one(outline)


_number = st.one_of(st.floats(), st.integers(-10**400, 10**400), st.booleans(), st.floats(-1e4, 1e4).map(np.float64),
                    st.sampled_from([1e4, -1e4, 1e4 + 1e-9, 1e308, -1e308]))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(_number, _number), max_size=4), st.tuples(_number, _number, _number),
       st.tuples(_number, _number, _number))
def test_plain_number_shortcut_says_what_every_check_says(vertices, translation, rotation):
    panel = Panel("p", tuple(vertices), (), translation, rotation)

    def checked():
        try:
            return _summary(validate._check_numbers(panel))
        except (OverflowError, ValueError, TypeError) as error:  # what the long way raises, raised alike
            return type(error)

    fast = checked()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(validate, "_plain_numbers", lambda p: False)
        assert checked() == fast


@settings(max_examples=300, deadline=None)
@given(st.tuples(_coordinate, _coordinate), st.tuples(_coordinate, _coordinate), _curvature.filter(bool))
def test_vectorised_curve_samples_are_the_kernels_bit_for_bit(start, end, curvature):
    if geometry.same_point(start, end):  # a degenerate edge: validation refuses it before sampling
        return
    try:
        expected = geometry.sample_edge(start, end, curvature, validate.CURVE_SAMPLES)
    except geometry.GeometryError:
        return
    assert repr(validate._sample_curve(start, end, curvature)) == repr(expected)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.tuples(_coordinate, _coordinate), st.tuples(_coordinate, _coordinate), _curvature),
                max_size=8))
def test_curves_sampled_together_are_each_sampled_alone(curves):
    curves = [c for c in curves if c[2] is not None and not geometry.same_point(c[0], c[1])]
    try:
        alone = [geometry.sample_edge(s, e, c, validate.CURVE_SAMPLES) for s, e, c in curves]
    except geometry.GeometryError:
        return
    together = validate._curve_samples(curves)
    assert [repr(tuple(map(tuple, points.tolist()))) for points in together] == list(map(repr, alone))


def _gathered(curve_w: float) -> Pattern:
    """A 10 cm straight edge sewn to a 19 cm chord bulging by ``curve_w`` (its control polygon
    is longer than 20 cm, so only the exact length tells gathered from not)."""
    line = Panel("line", ((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)),
                 tuple(Edge(k, (k + 1) % 4) for k in range(4)), (0.0, 0.0, 30.0))
    curve = Panel("curve", ((0.0, 0.0), (19.0, 0.0), (19.0, -20.0), (0.0, -20.0)),
                  (Edge(0, 1, Curvature.quadratic(0.5, curve_w)), Edge(1, 2), Edge(2, 3), Edge(3, 0)),
                  (0.0, 0.0, 30.0))
    return Pattern("g", (line, curve), (Stitch(EdgeRef("line", 0), EdgeRef("curve", 0)),))


@pytest.mark.parametrize("curve_w, gathered", [(0.25, False), (0.3, True)])
def test_a_stitch_near_the_gathering_ratio_is_measured_exactly(curve_w, gathered):
    pattern = _gathered(curve_w)
    length = geometry.edge_length((0.0, 0.0), (19.0, 0.0), Curvature.quadratic(0.5, curve_w))
    polygon = 2 * math.hypot(9.5, 19.0 * curve_w)
    assert 19.0 < 20.0 < polygon  # the bounds straddle the ratio: the exact lengths decide
    found = [d for d in validate._validate(pattern) if d.code == "pattern-stitch-gathered"]
    assert bool(found) == gathered == (length > 20.0)
    if gathered:
        assert list(found[0].ctx["lengths"]) == [10.0, length]


_ring = st.lists(st.tuples(st.integers(-3, 3).map(float), st.integers(-3, 3).map(float)), min_size=1, max_size=7)


@settings(max_examples=200, deadline=None)
@given(st.lists(_ring, min_size=1, max_size=5))
def test_rings_asked_together_are_each_asked_alone(rings):
    """GEOS asked once for every panel's ring says what it says of each ring alone (rings of
    fewer than 3 points are not simple; closed rings and 3-point rings are closed as alone)."""
    from shapely.geometry import LinearRing

    spans, start = [], 0
    for ring in rings:
        spans.append((start, start + len(ring)))
        start += len(ring)
    together = validate._simple_rings(np.array([p for ring in rings for p in ring], dtype=float), spans)
    assert together == [len(ring) >= 3 and LinearRing(ring).is_simple for ring in rings]


_odd_curvature = st.one_of(
    _curvature,
    st.sampled_from([math.nan, math.inf, -math.inf, 0.5]).map(lambda u: Curvature.quadratic(u, 0.2)),
    st.sampled_from([0.0, -3.0, math.nan, 1e-3]).map(lambda r: Curvature.circle(r, False, True)),
)


@st.composite
def _odd_patterns(draw) -> Pattern:
    """Patterns whose panels may have curvature problems, edges out of range or a broken loop."""
    panels = []
    for name in ("a", "b"):
        n = draw(st.integers(2, 5))
        vertices = tuple(draw(st.tuples(_coordinate, _coordinate)) for _ in range(n))
        ends = [(k, (k + 1) % n) for k in range(n)]
        if draw(st.booleans()):
            k = draw(st.integers(0, n - 1))
            ends[k] = (ends[k][0], draw(st.integers(-1, n + 1)))
        edges = tuple(Edge(a, b, draw(_odd_curvature)) for a, b in ends)
        panels.append(Panel(name, vertices, edges, (0.0, 0.0, 30.0), (0.0, 0.0, 0.0)))
    stitches = tuple(Stitch(EdgeRef(draw(st.sampled_from("abc")), draw(st.integers(-1, 5))),
                            EdgeRef(draw(st.sampled_from("ab")), draw(st.integers(0, 2))))
                     for _ in range(draw(st.integers(0, 3))))
    return Pattern("odd", tuple(panels), stitches)


@settings(max_examples=300, deadline=None)
@given(st.one_of(_patterns(), _odd_patterns()))
def test_panel_outline_and_stitch_shortcuts_say_what_the_long_way_says(pattern):
    fast = _validate(pattern)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(validate, "_plain_curvatures", lambda panel: False)
        mp.setattr(validate, "_check_outline", lambda outline: list(validate._outline_problems(outline)))
        assert _validate(pattern) == fast


_summand = st.one_of(st.floats(-1e6, 1e6), st.sampled_from([0.0, -0.0, 0.1, 1e16, -1e16, 1e-300, 3.0]))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.lists(st.tuples(_summand, _summand, _summand), min_size=1, max_size=30), min_size=1, max_size=6))
def test_ring_sums_in_arrays_are_pythons_sums_bit_for_bit(rings):
    values = np.array([row for ring in rings for row in ring], dtype=float).reshape(-1, 3)
    spans, start = [], 0
    for ring in rings:
        spans.append((start, start + len(ring)))
        start += len(ring)
    columns = values.T.tolist()
    expected = [[sum(column[a:b]) for column in columns] for a, b in spans]
    assert repr(validate._ring_sums(values, spans)) == repr(expected)
