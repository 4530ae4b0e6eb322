"""What the evaluator and the geometry kernel remember to do less work, and that remembering
changes nothing: the same bits as computing afresh, nothing carried to a compile (or an
evaluation) where it no longer holds."""

from __future__ import annotations

import math
import random

from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design
from d2gc.lang import ast
from d2gc.lang.modules import Module
from d2gc.pipeline import ProgramText, compile_design
from d2gc.runtime import evaluate as E
from d2gc.runtime import geometry as g
from d2gc.runtime import operators as ops
from d2gc.runtime import values as v
from d2gc.runtime.geometry import Curvature
from d2gc.runtime.operators import Edge


def _curves(count: int, seed: int = 5):
    """Quadratics and cubics, some with collinear or coincident controls and integer points:
    the curves whose lengths take the quadrature fallbacks or the cusp splits."""
    rng = random.Random(seed)

    def point():
        if rng.random() < 0.2:
            return (float(rng.randint(-5, 5)), float(rng.randint(-5, 5)))
        return (rng.uniform(-60, 60), rng.uniform(-60, 60))

    for _ in range(count):
        k = rng.choice((3, 4))
        ctrl = [point() for _ in range(k)]
        if rng.random() < 0.2:  # controls on the chord's line, some behind or beyond the ends
            a, b = ctrl[0], ctrl[-1]
            ctrl = [a, *((a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f)
                         for f in (rng.uniform(-0.5, 1.5) for _ in range(k - 2))), b]
        if rng.random() < 0.05:
            ctrl[1] = ctrl[0]
        yield ctrl, [rng.random() for _ in range(4)] + [1.0, 1e-9]


def test_newton_length_functions_give_the_bits_of_bezier_length():
    for ctrl, ts in _curves(1500):
        length_to, speed_at = g._length_functions(ctrl)
        for t in ts:
            assert repr(length_to(t)) == repr(g.bezier_length(ctrl, 0.0, t)), (ctrl, t)
            assert repr(speed_at(t)) == repr(g.norm(g.bezier_derivative(ctrl, t))), (ctrl, t)


def test_length_parameters_are_the_inverse_lengths_of_each_point():
    """The parameters of a sampling by arc length, set up once per curve, are what inverting
    the length of each sample alone gives."""
    for ctrl, _ in _curves(300, seed=11):
        g.clear_caches()
        total = g.bezier_length(ctrl)
        if not total > 0:
            continue
        params = g._length_params(ctrl, 10)
        alone = [g._invert_length(ctrl, total * k / 10, total) for k in range(1, 10)]
        assert [repr(t) for t in params[1:-1]] == [repr(t) for t in alone], ctrl


def test_a_repeated_curve_fit_is_the_same_curve_and_a_new_edge():
    g.clear_caches()
    first = ops.curve_from_tangents((0.0, 0.0), (10.0, 3.0), (1.0, 1.0), None, (0.5, 0.0))
    again = ops.curve_from_tangents((0.0, 0.0), (10.0, 3.0), (1.0, 1.0), None, (0.5, 0.0))
    assert again == first and again.key != first.key
    assert len(ops._FITS) == 1
    g.clear_caches()
    assert not ops._FITS, "fits are remembered for one compile"


def test_a_fit_key_tells_the_sign_of_zero_and_refuses_what_is_not_numbers():
    assert ops._fit_key((0.0, 1.0), None, (0.5, 0.0)) != ops._fit_key((-0.0, 1.0), None, (0.5, 0.0))
    assert ops._fit_key((0.0, 1.0), None, (0.5, -0.0)) != ops._fit_key((0.0, 1.0), None, (0.5, 0.0))
    assert ops._fit_key((0.0, 1.0), None, ("0.5", 0.0)) is None


def test_a_relabelled_edge_keeps_what_was_measured_of_its_curve():
    edge = Edge((0.0, 0.0), (10.0, 0.0), Curvature.quadratic(0.4, 0.3))
    points, length = edge.interior(), edge.length()
    twin = edge.with_label("hem")
    assert twin.__dict__["_length"] == length and twin.interior() == points
    fresh = Edge((0.0, 0.0), (10.0, 0.0), Curvature.quadratic(0.4, 0.3), "hem")
    assert fresh.interior() == points and fresh.length() == length


def _triangle() -> v.Panel:
    panel = v.Panel(name="t")
    panel.replace_edges([Edge((0.0, 0.0), (10.0, 0.0), Curvature.quadratic(0.5, -0.4)),
                         Edge((10.0, 0.0), (5.0, 8.0)), Edge((5.0, 8.0), (0.0, 0.0))])
    return panel


def test_the_normal_follows_the_outline_it_is_computed_from():
    panel = _triangle()
    before = panel.normal()
    panel.reverse_loop()  # a new outline: the points of the normal are taken again
    assert panel.normal() == tuple(-x for x in before)
    assert panel._bpoints() == tuple(panel._outline_bpoints())


def test_a_moved_panel_reuses_its_points_and_gets_its_normal_from_the_new_placement():
    panel = _triangle()
    points = panel._bpoints()
    panel.rotation = g.euler_xyz_to_matrix(0.0, 90.0, 0.0)
    assert panel._bpoints() is points
    fresh = _triangle()
    fresh.rotation = panel.rotation
    assert panel.normal() == fresh.normal()


_CONSTANT_OF_THE_DESIGN = """const WIDTH = 20 cm + design.skirt.length * 10 cm
panel square(name: text) {
  outline(polygon((0 cm, 0 cm), (WIDTH, 0 cm), (WIDTH, 10 cm), (0 cm, 10 cm)))
}
component Garment() {
  let p = square("p")
}"""


def test_a_constant_that_reads_the_design_is_evaluated_again_for_each_design():
    """Names bound to declarations and built-ins are remembered from one evaluation to the
    next; a constant is not: it depends on the design."""
    program = ProgramText(_CONSTANT_OF_THE_DESIGN, "width.d2g")
    design = default_design()
    widths = []
    for length in (0.2, 0.5, 0.2):
        result = compile_design(design.with_values({"skirt.length": length}), default_body(), program=program,
                                validate=False)
        assert result.pattern is not None, result.diagnostics
        (panel,) = result.pattern.panels
        widths.append(max(p[0] for p in panel.vertices) - min(p[0] for p in panel.vertices))
    assert math.isclose(widths[0], 22.0) and math.isclose(widths[1], 25.0) and widths[2] == widths[0]


_OPERANDS = [0, 1, -3, 7, 2 ** 62, 2 ** 63 - 1, 0.0, -0.0, 1.5, -2.25, 1e308, -1e308, float("inf"), float("nan"),
             True, False, "ab", [1], (1.0, 2.0), None]
_OPERATORS = ["+", "-", "*", "/", "%", "==", "!=", "<", "<=", ">", ">="]


def _outcome(evaluator: E.Evaluator, op: str, a, b):
    frame = E.Frame(_MODULE, "fn")
    frame.vars.update(a=a, b=b)
    node = ast.Binary(op, ast.Name("a", ast.NO_SPAN), ast.Name("b", ast.NO_SPAN), ast.NO_SPAN)
    try:
        value = evaluator.eval(node, frame)
    except E.EvalAbort as abort:
        return ("abort", abort.diagnostic.code, abort.diagnostic.message)
    return ("value", type(value).__name__, repr(value))


_MODULE = Module(ast.Program("ops.d2g", ()), "ops.d2g")


def test_operators_on_plain_numbers_agree_with_the_checked_path(monkeypatch):
    """The shortcut for numbers gives what the checked path gives: the same value (type and
    bits) or the same diagnostic, for every pair of operands and the same step count."""
    design, body = default_design(), default_body()
    fast, checked = E.Evaluator(design, body), E.Evaluator(design, body)
    expected = {}
    with monkeypatch.context() as patch:
        patch.setattr(E, "_PLAIN_OPS", {})
        for op in _OPERATORS:
            for a in _OPERANDS:
                for b in _OPERANDS:
                    expected[op, repr(a), repr(b)] = _outcome(checked, op, a, b)
    for op in _OPERATORS:
        for a in _OPERANDS:
            for b in _OPERANDS:
                assert _outcome(fast, op, a, b) == expected[op, repr(a), repr(b)], (op, a, b)
    assert fast.steps == checked.steps


def test_the_cubic_quadrature_kernel_is_the_generic_rule_on_the_speed():
    """The hand-written kernel gives the bits of the 10-point rule on |B'(t)|."""
    for ctrl, ts in _curves(800, seed=23):
        if len(ctrl) != 4:
            continue
        d = g._cubic_differences(ctrl)
        for a, b in ((0.0, 1.0), (0.0, ts[0]), (ts[1] * ts[2], ts[1])):
            generic = g._gauss(lambda t: g.norm(g.bezier_derivative(ctrl, t)), a, b)
            assert repr(g._cubic_gauss(d, a, b)) == repr(generic), (ctrl, a, b)


def test_memo_keys_tell_apart_what_equality_does_not():
    key = E._memo_key
    distinct = [key(1, [1.5], {}), key(1, [1], {}), key(1, [1.0], {}), key(1, [True], {}), key(1, [0.0], {}),
                key(1, [-0.0], {}), key(1, [(0.0, 1.0)], {}), key(1, [(-0.0, 1.0)], {}), key(2, [1.5], {})]
    assert len(set(distinct)) == len(distinct)
    assert key(1, [1.5], {"a": 1.0, "b": "x"}) == key(1, [1.5], {"b": "x", "a": 1.0})
    assert key(1, [1.5, [1.0]], {}) is None and key(1, [1.5], {"a": [1.0]}) is None


def test_points_placed_together_are_placed_as_one_by_one():
    rng = random.Random(31)
    panel = _triangle()
    for _ in range(200):
        panel.rotation = g.euler_xyz_to_matrix(*(rng.choice((0.0, 90.0, -180.0, rng.uniform(-180, 180)))
                                                 for _ in range(3)))
        panel.translation = tuple(rng.choice((0.0, -0.0, rng.uniform(-90, 90))) for _ in range(3))
        points = [(rng.uniform(-50, 50), rng.choice((0.0, -0.0, rng.uniform(-50, 50)))) for _ in range(8)]
        assert repr(panel.to_world_all(points)) == repr([panel.to_world(p) for p in points])


def test_an_arc_is_sampled_at_the_points_edge_point_gives():
    """The samples of an arc, set up once, are edge_point's at k/n bit for bit (exact ends),
    whatever the radius (below half the chord: scaled up), the flags and the count."""
    rng = random.Random(3)
    for _ in range(2000):
        start = (rng.choice((0.0, -0.0, 0, rng.uniform(-80, 80))), rng.uniform(-80, 80))
        end = (rng.uniform(-80, 80), rng.choice((0.0, rng.uniform(-80, 80))))
        half_chord = math.dist(start, end) / 2
        radius = rng.choice((half_chord * rng.uniform(0.3, 1.0), half_chord * rng.uniform(1.0, 30.0), half_chord))
        if radius <= 0:
            continue
        arc = Curvature.circle(radius, rng.random() < 0.5, rng.random() < 0.5)
        n = rng.choice((1, 2, 7, 10, 64, rng.randint(1, 200)))
        g.clear_caches()
        samples = g.sample_edge(start, end, arc, n)
        expected = tuple(g.edge_point(start, end, arc, k / n) for k in range(n + 1))
        assert repr(samples) == repr(expected), (start, end, arc, n)
