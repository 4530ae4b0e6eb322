"""GarmentCode's panel order (bottoms.md §10.4) as d2gc computes it gives, bit for bit, what the
formula written plainly gives: each panel's highest bounding-box side midpoint in the world (the
first of the highest), then the fuzzy sort."""

from __future__ import annotations

import math

from hypothesis import given, settings, strategies as st

from d2gc.pattern import gcjson
from d2gc.pattern.ir import Edge, Panel, Pattern


def _reference_translation(panel: Panel) -> tuple:
    """The plain formula: max() over the four side midpoints by (height, -index), each placed in
    the world by the reader rotation, row by row."""
    if not panel.vertices:
        return tuple(float(v) for v in panel.translation)
    xs, ys = [v[0] for v in panel.vertices], [v[1] for v in panel.vertices]
    mid_x, mid_y = (max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2
    sides = ((mid_x, max(ys)), (mid_x, min(ys)), (max(xs), mid_y), (min(xs), mid_y))
    rot = gcjson.reader_rotation(panel.rotation)
    heights = [float(rot[1][0] * x + rot[1][1] * y + panel.translation[1]) for x, y in sides]
    x, y = sides[max(range(4), key=lambda i: (heights[i], -i))]
    return tuple(float(rot[i][0] * x + rot[i][1] * y + panel.translation[i]) for i in range(3))


_coordinate = st.one_of(st.floats(-200, 200), st.sampled_from([0.0, -0.0, 1.5, 10.0, math.nan, math.inf]),
                        st.integers(-50, 50))
_angle = st.one_of(st.sampled_from([0.0, 90.0, -90.0, 180.0, 45.0]), st.floats(-180, 180))


@st.composite
def _panels(draw, name: str) -> Panel:
    vertices = tuple(draw(st.lists(st.tuples(_coordinate, _coordinate), min_size=0, max_size=5)))
    edges = tuple(Edge(k, (k + 1) % len(vertices)) for k in range(len(vertices)))
    return Panel(name, vertices, edges, draw(st.tuples(_coordinate, _coordinate, _coordinate)),
                 draw(st.tuples(_angle, _angle, _angle)))


@settings(max_examples=400, deadline=None)
@given(st.lists(st.sampled_from("abcdef"), min_size=1, max_size=6, unique=True).flatmap(
    lambda names: st.tuples(*[_panels(n) for n in names])))
def test_panel_order_is_the_plain_formulas(panels):
    for panel in panels:
        assert repr(gcjson._universal_translation(panel)) == repr(_reference_translation(panel))
    pattern = Pattern("p", tuple(panels), ())
    location = {p.name: _reference_translation(p) for p in panels}
    if all(not any(map(math.isnan, location[p.name])) for p in panels):  # NaN has no order to compare
        assert gcjson.panel_order(pattern) == gcjson._fuzzy_sort([p.name for p in panels], location, 0)
