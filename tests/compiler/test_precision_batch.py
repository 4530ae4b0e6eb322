"""The emitters' rounding, done for a whole pattern in array operations, gives the bits Python's
``round`` gives number by number: on random and on awkward values (halves, ties, huge numbers,
negative zeros), and on whole patterns against the number-by-number path."""

from __future__ import annotations

import math
import struct

from hypothesis import given, settings, strategies as st

from d2gc.pattern import precision
from d2gc.pattern.ir import Curvature, Edge, Panel, Pattern


def _bits(values) -> list[bytes]:
    return [struct.pack("<d", v) for v in values]


_AWKWARD = [0.0, -0.0, 1 / 128, -1 / 128, 0.0000005, -0.0000005, 2.5e-6, 1e-9, -1e-9, 0.5e-9, 1.0000005,
            12.3456785, 1e4, -1e4, 1e15, 4.5e15, 1e300, -1e300, 5e-324, 0.1, 0.7, 1.5e-6]
_value = st.one_of(st.floats(allow_nan=False, allow_infinity=False, width=64), st.floats(-100, 100),
                   st.sampled_from(_AWKWARD),
                   st.integers(-10**7, 10**7).map(lambda k: (k + 0.5) / 10**6),   # near a half at 1e-6
                   st.integers(-10**7, 10**7).map(lambda k: (k + 0.5) / 10**9))   # near a half at 1e-9


@settings(max_examples=400, deadline=None)
@given(st.lists(_value, max_size=40), st.sampled_from([precision.CM_PLACES, precision.RELATIVE_PLACES, 0, 3]))
def test_array_rounding_is_pythons_round_bit_for_bit(values, places):
    assert _bits(precision._round_finite(values, places)) == _bits([round(v, places) + 0.0 for v in values])


def test_awkward_values_are_rounded_as_python_does():
    for places in (precision.CM_PLACES, precision.RELATIVE_PLACES):
        assert _bits(precision._round_finite(_AWKWARD, places)) == _bits([round(v, places) + 0.0 for v in _AWKWARD])


_coordinate = st.one_of(st.floats(-200, 200), st.sampled_from(_AWKWARD),
                        st.sampled_from([math.nan, math.inf]), st.integers(-50, 50))
_curvature = st.one_of(
    st.none(),
    st.tuples(_coordinate, _coordinate).map(lambda c: Curvature("quadratic", (c,))),
    st.tuples(st.tuples(_coordinate, _coordinate), st.tuples(_coordinate, _coordinate)).map(
        lambda cs: Curvature("cubic", cs)),
    st.tuples(_coordinate, st.booleans(), st.booleans()).map(lambda a: Curvature("circle", a)),
)


@st.composite
def _panels(draw, name: str) -> Panel:
    n = draw(st.integers(2, 6))
    vertices = tuple(draw(st.tuples(_coordinate, _coordinate)) for _ in range(n))
    edges = tuple(Edge(k, (k + 1) % n, draw(_curvature)) for k in range(n))
    return Panel(name, vertices, edges, draw(st.tuples(_coordinate, _coordinate, _coordinate)),
                 draw(st.tuples(_coordinate, _coordinate, _coordinate)))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from("abcd"), min_size=1, max_size=4).flatmap(
    lambda names: st.tuples(*[_panels(n) for n in names])))
def test_a_pattern_rounded_together_is_each_panel_rounded_alone(panels):
    pattern = Pattern("p", tuple(panels), ())
    together = precision.emitted_pattern(pattern)
    alone = tuple(precision._panel(p) for p in panels)  # no plan: number by number
    assert repr(together.panels) == repr(alone)
    for a, b in zip(together.panels, alone):
        assert _bits(v for point in a.vertices for v in point) == _bits(v for point in b.vertices for v in point)
        assert _bits(a.translation + a.rotation) == _bits(b.translation + b.rotation)


def _odd_panel(name: str, vertices, translation=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0), curvature=None) -> Panel:
    edges = tuple(Edge(k, (k + 1) % len(vertices), curvature if k == 0 else None) for k in range(len(vertices)))
    return Panel(name, tuple(vertices), edges, translation, rotation)


_SQUARE = ((0.1234567891, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))


def test_panels_the_whole_pattern_rounding_cannot_take_are_rounded_as_each_panel_alone():
    """A point that is not a pair, a translation that is not a triple, an arc without its flags:
    a neighbouring panel that compensates the count must not shift the numbers of either."""
    odd = [_odd_panel("b", _SQUARE, translation=(1.0, 2.0)),
           _odd_panel("c", _SQUARE, rotation=(1.0, 2.0, 3.0, 4.0)),
           _odd_panel("d", _SQUARE, curvature=Curvature("circle", (2.00000049,))),
           _odd_panel("e", _SQUARE, curvature=Curvature("cubic", ((0.5, 0.1, 0.2), (0.6, 0.7)))),
           _odd_panel("f", _SQUARE, curvature=Curvature("quadratic", ((0.5, "x"),)))]
    plain = _odd_panel("g", _SQUARE, curvature=Curvature("quadratic", ((0.5, 0.1234567891234),)))
    for panel in odd:
        pattern = Pattern("p", (plain, panel), ())
        assert precision._plain_panels(pattern.panels) is None
        try:
            alone = tuple(precision._panel(p) for p in pattern.panels)
        except (TypeError, ValueError):  # a number that is no number: the pattern cannot be rounded either
            continue
        assert repr(precision.emitted_pattern(pattern).panels) == repr(alone)
    # points of three and one coordinates that add up to pairs are read as pairs, as panel by panel
    uneven = _odd_panel("a", ((0.12345678, 1.0, 2.0), (3.0,), (1.0, 1.0)))
    assert repr(precision._plain_panels((plain, uneven))) == repr(tuple(map(precision._panel, (plain, uneven))))
    together = precision._plain_panels((plain, plain))
    assert together is not None and repr(together) == repr((precision._panel(plain),) * 2)
