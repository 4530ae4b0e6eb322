"""The kernel's written-out fast paths give the bits of the plain definitions they stand for."""

import math
import random

from d2gc.runtime import geometry as g
from d2gc.runtime.builtins.core import flat_edges
from d2gc.runtime.geometry import Curvature
from d2gc.runtime.operators import Edge


def _coordinate(rng: random.Random) -> float:
    kind = rng.random()
    if kind < 0.2:
        return float(rng.randint(-30, 30))
    if kind < 0.3:
        return rng.choice([0.0, -0.0])
    return rng.uniform(-1, 1) * 10 ** rng.randint(-3, 3)


def test_bezier_controls_are_abs_point_of_each_control():
    rng = random.Random(7)
    for _ in range(3000):
        start, end = (_coordinate(rng), _coordinate(rng)), (_coordinate(rng), _coordinate(rng))
        params = tuple((_coordinate(rng), _coordinate(rng)) for _ in range(rng.choice((1, 2))))
        curvature = Curvature("quadratic" if len(params) == 1 else "cubic", params)
        expected = (start, *(g.abs_point(start, end, p) for p in params), end)
        assert repr(g.bezier_controls(start, end, curvature)) == repr(expected)


def test_line_length_and_point_are_the_chord_formulas():
    rng = random.Random(11)
    for _ in range(3000):
        start, end = (_coordinate(rng), _coordinate(rng)), (_coordinate(rng), _coordinate(rng))
        t = rng.random()
        assert repr(g.edge_length(start, end, None)) == repr(g.norm(g.sub(end, start)))
        assert repr(g.edge_point(start, end, None, t)) == repr(g.lerp_point(start, end, t))


def test_cubic_quadrature_kernel_matches_the_ten_point_rule_on_random_intervals():
    rng = random.Random(5)
    for _ in range(2000):
        ctrl = tuple((_coordinate(rng), _coordinate(rng)) for _ in range(4))
        a = rng.choice([0.0, rng.random()])
        b = rng.choice([1.0, a + (1 - a) * rng.random()])
        generic = g._gauss(lambda t, ctrl=ctrl: g.norm(g.bezier_derivative(ctrl, t)), a, b)
        fast = g._cubic_gauss(g._cubic_differences(ctrl), a, b)
        assert repr(fast) == repr(generic) or (math.isnan(fast) and math.isnan(generic))


def test_flat_edges_keeps_the_order_of_nested_lists():
    e = [Edge((0.0, 0.0), (float(k + 1), 0.0)) for k in range(5)]
    assert flat_edges(e[0]) == [e[0]]
    assert flat_edges([e[0], [e[1], [e[2]], []], e[3], [[e[4]]]]) == e
    assert flat_edges([]) == []


def _reference_cubic_gauss(d, a, b):
    """geometry._cubic_gauss as the loop over the Gauss-Legendre table it writes out."""
    d0x, d0y, d1x, d1y, d2x, d2y = d
    half, mid = (b - a) / 2, (a + b) / 2
    values = []
    for x, w in g._GL_NODES:
        t = mid + half * x
        s = 1.0 - t
        p, q, r = 3.0 * s * s, 6.0 * s * t, 3.0 * t * t
        values.append(w * math.hypot(p * d0x + q * d1x + r * d2x, p * d0y + q * d1y + r * d2y))
    return half * sum(values)


def test_the_written_out_cubic_rule_is_the_tables():
    rnd = random.Random(25)
    specials = [(0.0,) * 6, (1.0, -0.0, 0.0, 0.0, -1.0, 0.0), (1e-300, 1e300, -1e300, 5.0, 0.0, -7.5)]
    for k in range(3000):
        d = specials[k] if k < len(specials) else tuple(rnd.uniform(-80, 80) for _ in range(6))
        a = rnd.random()
        b = a + rnd.random() * (1 - a)
        assert repr(g._cubic_gauss(d, a, b)) == repr(_reference_cubic_gauss(d, a, b)), (d, a, b)
        assert repr(g._cubic_gauss(d, 0.0, 1.0)) == repr(_reference_cubic_gauss(d, 0.0, 1.0))
