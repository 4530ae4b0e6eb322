"""The specification writer's direct path gives the bytes of the general one
(``dumps_indented(to_spec(pattern))``, which is ``json.dumps(..., indent=2)``) on every pattern."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import given, settings, strategies as st

from d2gc.pattern import gcjson
from d2gc.pattern.ir import Curvature, Edge, EdgeRef, Panel, Pattern, Stitch

_number = st.one_of(st.floats(allow_nan=False, allow_infinity=False, width=64), st.integers(-10**6, 10**6))
_any_float = st.floats(width=64)
_name = st.text(min_size=0, max_size=6)
_label = st.one_of(st.none(), st.just(""), _name)
_curvature = st.one_of(
    st.none(),
    st.builds(lambda u, w: Curvature("quadratic", ((u, w),)), _number, _number),
    st.builds(lambda a, b: Curvature("cubic", (a, b)), st.tuples(_number, _number), st.tuples(_number, _number)),
    st.builds(lambda r, large, right: Curvature("circle", (r, large, right)), _number, st.booleans(),
              st.sampled_from([0, 1, True, False])),
    # a kind the writer does not know, with text a format string would read as its own (%, quotes)
    st.builds(lambda kind, points: Curvature(kind, tuple(points)), st.sampled_from(["50%", '%s"%d', "spline"]),
              st.lists(st.tuples(_number, _number), min_size=1, max_size=3)),
)
_edge = st.builds(Edge, st.integers(0, 40), st.integers(0, 40), _curvature, _label)
_panel = st.builds(Panel, _name, st.lists(st.tuples(_number, _number), max_size=6).map(tuple),
                   st.lists(_edge, max_size=5).map(tuple), st.tuples(_number, _number, _number),
                   st.tuples(st.floats(-180, 180), st.floats(-90, 90), st.floats(-180, 180)), _label)
_stitch = st.builds(Stitch, st.builds(EdgeRef, _name, st.integers(0, 9)), st.builds(EdgeRef, _name, st.integers(0, 9)),
                    st.booleans())
_pattern = st.builds(Pattern, _name, st.lists(_panel, max_size=4).map(tuple), st.lists(_stitch, max_size=4).map(tuple))
_marker = st.one_of(st.none(), st.just({"valid": False, "errors": ["pattern-loop-broken"]}))


def _general(pattern: Pattern, marker: dict | None) -> str:
    spec = gcjson.to_spec(pattern)
    if marker is not None:
        spec[gcjson.MARKER_KEY] = marker
    return json.dumps(spec, indent=2)


@settings(max_examples=400, deadline=None)
@given(_pattern, _marker)
def test_direct_writer_gives_the_bytes_of_json_dumps(pattern, marker):
    assert gcjson.dumps(pattern, marker=marker) == _general(pattern, marker)


def _panel_with(**changes) -> Panel:
    base = dict(name="front", vertices=((0.0, 0.0), (10.0, 0.0), (10.0, 5.0)),
                edges=(Edge(0, 1), Edge(1, 2, Curvature.circle(7.0, False, True)), Edge(2, 0)),
                translation=(1.0, 2.0, 3.0), rotation=(0.0, 0.0, 0.0))
    return Panel(**{**base, **changes})


@pytest.mark.parametrize("panels", [
    (_panel_with(translation=(math.nan, 0.0, 0.0)),),                 # NaN is written as JSON's NaN
    (_panel_with(vertices=((math.inf, 0.0), (10.0, 0.0), (1.0, 1.0))),),
    (_panel_with(vertices=((1e308, 0.0), (1e308, 0.0), (1.0, 1.0))),),  # finite, though their sum is not
    (_panel_with(edges=(Edge(0, 1, Curvature.circle(math.inf, True, False)), Edge(1, 0))),),
    (_panel_with(), _panel_with(label="second of the name")),          # the dict keeps the last panel
    (_panel_with(rotation=(200.0, 0.0, 0.0)),),                        # rewritten within GarmentCode's ranges
    (),
])
def test_patterns_the_direct_writer_leaves_to_the_general_path_are_written_alike(panels):
    pattern = Pattern("p", panels, (Stitch(EdgeRef("front", 0), EdgeRef("front", 2), True),))
    assert gcjson.dumps(pattern) == _general(pattern, None)


def test_a_vertex_that_is_not_a_pair_is_the_general_paths_error():
    pattern = Pattern("p", (_panel_with(vertices=((0.0, 0.0, 1.0), (10.0, 0.0), (10.0, 5.0))),), ())
    with pytest.raises(ValueError):
        gcjson.dumps(pattern)


def test_direct_text_covers_a_plain_pattern():
    """The general path is the exception: a finite pattern with distinct names is written directly."""
    pattern = Pattern("p", (_panel_with(label="front"), _panel_with(name="back")),
                      (Stitch(EdgeRef("front", 0), EdgeRef("back", 2)),))
    assert gcjson._direct_text(pattern, None) == _general(pattern, None)


def test_edges_and_stitches_of_the_same_shape_are_written_each_with_its_own_numbers():
    """The written texts share their layout by shape (a Bezier of n points, a stitch): each is
    filled with its own numbers and names, a kind or name with % in it written as it is."""
    edges = (Edge(0, 1, Curvature("cubic", ((0.25, 0.5), (0.75, -0.5)))),
             Edge(1, 2, Curvature("cubic", ((0.1, 0.2), (0.3, 0.4)))), Edge(2, 0, Curvature("100%", ((0.5, 0.5),))))
    panels = (_panel_with(name="f%d", edges=edges), _panel_with(name="b"))
    stitches = (Stitch(EdgeRef("f%d", 0), EdgeRef("b", 2)), Stitch(EdgeRef("b", 0), EdgeRef("f%d", 2), True))
    pattern = Pattern("p", panels, stitches)
    text = gcjson._direct_text(pattern, None)
    assert text == _general(pattern, None)
    spec = json.loads(text)["pattern"]
    assert [e["curvature"]["params"] for e in spec["panels"]["f%d"]["edges"]] == [
        [[0.25, 0.5], [0.75, -0.5]], [[0.1, 0.2], [0.3, 0.4]], [[0.5, 0.5]]]
    assert spec["panels"]["f%d"]["edges"][2]["curvature"]["type"] == "100%"
    assert spec["stitches"] == [[{"panel": "f%d", "edge": 0}, {"panel": "b", "edge": 2}],
                                [{"panel": "b", "edge": 0}, {"panel": "f%d", "edge": 2}, "right_wrong"]]
