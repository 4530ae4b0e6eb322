"""The restructured curve kernels against their previous formulation, frozen in
``reference_optimize`` (and ``reference_geometry``): over thousands of random inputs, the same
results bit for bit, and the objective called at the same points in the same order."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
import reference_geometry as ref_geo  # tests/runtime is on sys.path: the test file's folder
import reference_optimize as ref_opt

from d2gc.runtime import geometry as geo
from d2gc.runtime import optimize as opt


def _unit(rng: random.Random):
    angle = rng.uniform(-math.pi, math.pi)
    return (math.cos(angle), math.sin(angle))


def _random_fit(rng: random.Random):
    kind = rng.randrange(3)
    tau0 = _unit(rng) if kind != 2 else None
    tau1 = _unit(rng) if kind != 1 else None
    return ref_opt.fit_objective(tau0, tau1), (rng.uniform(0.05, 0.95), rng.uniform(-0.5, 0.5))


def _random_smooth(rng: random.Random, n: int):
    """A smooth, possibly ill-conditioned or unbounded-below function of n variables."""
    centre = [rng.uniform(-3, 3) for _ in range(n)]
    weights = [10 ** rng.uniform(-3, 3) for _ in range(n)]
    twist = rng.uniform(-2, 2)
    power = rng.choice((2, 4))
    slope = rng.choice((0.0, 0.0, 0.0, -0.5))  # sometimes no minimum: the search runs off

    def fun(p):
        value = sum(w * (x - c) ** power for w, x, c in zip(weights, p, centre))
        return value + twist * math.sin(p[0] * p[-1]) + slope * p[0] ** 3
    return fun, tuple(rng.uniform(-4, 4) for _ in range(n))


def _traced(fun):
    calls = []

    def traced(p):
        calls.append(repr(p))
        return fun(p)
    return traced, calls


def _same_run(fun, x0, **options):
    new_fun, new_calls = _traced(fun)
    old_fun, old_calls = _traced(fun)
    outcomes = []
    for minimise, traced in ((opt.bfgs, new_fun), (ref_opt.bfgs, old_fun)):
        try:
            outcomes.append(repr(minimise(traced, x0, **options)))
        except (ZeroDivisionError, OverflowError, ValueError) as error:
            outcomes.append(type(error).__name__)
    assert outcomes[0] == outcomes[1]
    assert new_calls == old_calls


def test_curve_fits_are_the_previous_minimiser_bit_for_bit():
    rng = random.Random(25)
    for _ in range(2000):
        fun, guess = _random_fit(rng)
        _same_run(fun, guess)


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_general_minimisation_is_the_previous_minimiser_bit_for_bit(n):
    rng = random.Random(n)
    for _ in range(400 if n <= 2 else 150):
        fun, x0 = _random_smooth(rng, n)
        options = rng.choice(({}, {"gtol": 1e-5, "step": 1e-8}, {"maxiter": 3}, {"gtol": 1e-9}))
        _same_run(fun, x0, **options)


def test_searches_that_fail_fail_the_same_way():
    """Objectives with NaN, infinities, a flat region or a kink: the line search's warnings,
    errors and give-ups end the minimisation at the same point."""
    cases = [
        (lambda p: math.nan if p[0] > 1 else (p[0] - 2) ** 2 + p[1] ** 2, (0.0, 0.5)),
        (lambda p: -math.inf if p[0] > 3 else -p[0] + p[1] ** 2, (0.0, 0.0)),
        (lambda p: 1.0, (0.3, 0.3)),
        (lambda p: abs(p[0]) + abs(p[1] - 1), (0.7, -0.2)),
        (lambda p: -(p[0] ** 2) - p[1] ** 2, (0.1, 0.1)),
        (lambda p: 1e300 * (p[0] ** 2 + p[1] ** 2), (1e10, -1e10)),
        (lambda p: (p[0] - 1e12) ** 2 + p[1] ** 2, (1e12 + 3e5, 0.0)),
        (lambda p: math.floor(p[0] * 1e6) + p[1] ** 2, (0.5, 0.5)),
    ]
    for fun, x0 in cases:
        _same_run(fun, x0)
        _same_run(lambda p, f=fun: f((p[0], p[1])) + p[2] ** 2, (*x0, 0.25))


# ---- geometry

def _outcome(function, *args, **options):
    """The result's repr, or the error's kind and reason: what a caller can observe."""
    try:
        return repr(function(*args, **options))
    except (geo.GeometryError, ref_geo.GeometryError) as error:
        return ("GeometryError", error.reason, repr(error.numbers))
    except (ZeroDivisionError, ValueError, OverflowError, TypeError) as error:
        return type(error).__name__, str(error)


#: Where the previous arc set-up (svgpathtools' parametrisation) divided by zero, the arc is now
#: refused (no chord, or a chord or radius whose square underflows): the functions built on it
#: and the reasons they may refuse for instead.
_ARC_SETUP_USERS = {"_svg_arc", "circle_geometry", "edge_point", "edge_derivative", "sample_edge"}
_DIVISION_NOW_REFUSED = {"arc-degenerate-chord", "arc-bad-radius"}
#: The previous cubic length memo could not key end points given as lists.
_UNHASHABLE = ("TypeError", "unhashable type: 'list'")


def _tuples(args):
    return tuple(tuple(a) if isinstance(a, list) else a for a in args)


def _same(name, *args, **options):
    new = _outcome(getattr(geo, name), *args, **options)
    old = _outcome(getattr(ref_geo, name), *args, **options)
    if old[0] == "ZeroDivisionError" and name in _ARC_SETUP_USERS:  # now a diagnostic, not a crash
        assert new[0] == "GeometryError" and new[1] in _DIVISION_NOW_REFUSED, (name, args, new)
        return
    if old == _UNHASHABLE:  # now the result of the same points given as tuples
        old = _outcome(getattr(ref_geo, name), *_tuples(args), **options)
    assert new == old, (name, args)


def _coordinate(rng: random.Random) -> float:
    kind = rng.random()
    if kind < 0.15:
        return float(rng.randint(-30, 30))
    if kind < 0.25:
        return rng.choice([0.0, -0.0])
    return rng.uniform(-1, 1) * 10 ** rng.randint(-3, 3)


def _point(rng: random.Random):
    return (_coordinate(rng), _coordinate(rng))


def _arc(rng: random.Random):
    start, end = _point(rng), _point(rng)
    if rng.random() < 0.1:
        end = (start[0] + rng.choice([0.0, 1e-9]), start[1])  # (nearly) no chord
    chord = math.hypot(end[0] - start[0], end[1] - start[1])
    radius = rng.choice([chord / 2, chord / 2 * (1 - 1e-12), chord * rng.uniform(0.1, 5), 0.0, -1.0,
                         math.inf, math.nan, 1e-300, rng.uniform(0, 100)])
    return start, end, geo.Curvature.circle(radius, rng.random() < 0.4, rng.random() < 0.5)


def test_arcs_are_the_previous_kernels_bit_for_bit():
    rng = random.Random(2025)
    for _ in range(4000):
        start, end, curvature = _arc(rng)
        radius, large, right = curvature.params
        _same("_svg_arc", start, end, radius, large, right)
        _same("circle_geometry", start, end, radius, large, right)
        _same("arc_angle", start, end, radius, large)
        _same("edge_length", start, end, curvature)
        _same("edge_length_between", start, end, curvature, 0.25, 0.75)
        _same("edge_point", start, end, curvature, rng.choice([0.0, 1.0, 0.5, rng.uniform(-0.5, 1.5)]))
        _same("edge_derivative", start, end, curvature, rng.random())
        geo.clear_caches()
        ref_geo.clear_caches()
        _same("sample_edge", start, end, curvature, rng.choice([1, 2, 7, 10]))
        _same("sample_edge", start, end, None, rng.choice([1, 2, 7, 10]))


def test_unknown_curve_kinds_are_refused_the_same_way():
    odd = geo.Curvature("spline", ((0.5, 0.1),))
    _same("edge_length", (0.0, 0.0), (1.0, 0.0), odd)
    _same("edge_point", (0.0, 0.0), (1.0, 0.0), odd, 0.5)


def _angle(rng: random.Random) -> float:
    return rng.choice([0.0, -0.0, 90.0, -90.0, 180.0, -180.0, 107.03, rng.uniform(-360, 360),
                       rng.uniform(-1e-9, 1e-9)])


def test_rotations_are_the_previous_kernels_bit_for_bit():
    rng = random.Random(10)
    for _ in range(4000):
        angles = (_angle(rng), _angle(rng), _angle(rng))
        _same("euler_xyz_quat", *angles)
        _same("euler_xyz_to_matrix", *angles)
        m = geo.euler_xyz_to_matrix(*angles)
        other = geo.euler_xyz_to_matrix(_angle(rng), _angle(rng), _angle(rng))
        _same("matmul3", m, other)
        _same("matmul3", [list(row) for row in other], m)
        _same("matrix_to_quat", m)
        _same("matrix_to_euler_xyz", m)
        _same("matrix_to_euler_xyz", geo.matmul3(m, other))
        quat = tuple(rng.uniform(-1, 1) for _ in range(4))
        _same("quat_to_matrix", quat)
        _same("_quat_mul", quat, geo.euler_xyz_quat(*angles))
        axis = rng.randrange(3)
        _same("_axis_quat", axis, math.radians(angles[axis]))


def _garment_point(rng: random.Random):
    """A point of a garment's size (cm): the absolute 1e-12 tolerance of the length quadrature
    is met there (on curves thousands of metres long rounding alone exceeds it)."""
    return tuple(rng.choice([0.0, -0.0, float(rng.randint(-60, 60)), rng.uniform(-60, 60)]) for _ in range(2))


def _bezier(rng: random.Random):
    start, end = _garment_point(rng), _garment_point(rng)
    params = tuple((rng.uniform(-1, 2), rng.uniform(-1, 1)) for _ in range(rng.choice((1, 2))))
    if rng.random() < 0.2:  # a control on the chord, or both controls equal: cusps, turns
        params = tuple((rng.uniform(-0.5, 1.5), 0.0) for _ in params)
    kind = "quadratic" if len(params) == 1 else "cubic"
    return start, end, geo.Curvature(kind, params)


def test_bezier_lengths_and_their_inverses_are_the_previous_kernels_bit_for_bit():
    rng = random.Random(77)
    for _ in range(800):
        start, end, curvature = _bezier(rng)
        geo.clear_caches()
        ref_geo.clear_caches()
        _same("edge_length", start, end, curvature)
        t0 = rng.random()
        _same("edge_length_between", start, end, curvature, t0, t0 + (1 - t0) * rng.random())
        total = geo.edge_length(start, end, curvature)
        if math.isfinite(total):
            _same("edge_inverse_length", start, end, curvature, total * rng.random())
        _same("sample_edge", start, end, curvature, rng.choice([2, 10]), by_length=True)
        _same("sample_edge", start, end, curvature, 5)


def test_cubic_gauss_rule_is_the_previous_rule_bit_for_bit():
    """The written-out ten-point rule of a cubic's speed against the frozen rule and against
    the general rule of ``norm(bezier_derivative)``, over intervals anywhere in [0, 1] and
    control differences of any size (zeros, huge and tiny ones, overflow to inf)."""
    rng = random.Random(12)
    for k in range(20000):
        scale = 10.0 ** rng.uniform(-300, 300) if k % 4 == 0 else 10.0 ** rng.uniform(-3, 3)
        d = tuple(rng.choice([0.0, -0.0, rng.uniform(-1, 1) * scale]) for _ in range(6))
        a = rng.random()
        b = a + (1 - a) * rng.random() ** rng.choice([1, 8])
        controls = ((0.0, 0.0), (d[0], d[1]), (d[0] + d[2], d[1] + d[3]),
                    (d[0] + d[2] + d[4], d[1] + d[3] + d[5]))
        new = geo._cubic_gauss(d, a, b)
        assert new.hex() == ref_geo._cubic_gauss(d, a, b).hex(), (d, a, b)
        if all(math.isfinite(v) for c in controls for v in c) and _differences(controls) == d:
            def speed(t, controls=controls):
                return ref_geo.norm(ref_geo.bezier_derivative(controls, t))
            general = ref_geo._gauss(speed, a, b)
            assert new.hex() == general.hex(), (d, a, b)


def _differences(controls):
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = controls
    return (x1 - x0, y1 - y0, x2 - x1, y2 - y1, x3 - x2, y3 - y2)


def test_cubic_cusps_are_the_previous_search_bit_for_bit():
    """Control differences of cubics that run back along their chord (cusps, needle-thin dips)
    and of ordinary ones."""
    rng = random.Random(3)
    for k in range(3000):
        if k % 2:
            d = tuple(rng.uniform(-20, 20) for _ in range(6))
        else:  # nearly collinear controls: the speed dips close to zero between them
            a, b, c = rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-20, 20)
            eps = rng.choice([0.0, 1e-9, 1e-5, 1e-3])
            d = (a, eps * rng.random(), b, -eps * rng.random(), c, eps * rng.random())
        geo.clear_caches()
        ref_geo.clear_caches()
        _same("_cubic_cusps", d)


def _variants(rng: random.Random, value: float):
    """Numbers equal to ``value`` that a memo keyed by equality would confuse with it."""
    out = [value, -value if value == 0 else value]
    if math.isfinite(value) and value == int(value):
        out.append(int(value))
    out.append(np.float64(value))
    return rng.choice(out)


def test_lengths_from_zero_are_the_previous_kernels_with_the_memos_kept():
    """Lengths from 0, their inverses and arc-length samples of a few cubics, asked again and
    again at related parameters (t, t/2, k/n) without clearing the memos between calls, with
    numpy scalars and ints mixed in: the results and their types are the previous kernels'."""
    rng = random.Random(21)
    geo.clear_caches()
    ref_geo.clear_caches()
    shapes = [_bezier(rng) for _ in range(40)]
    shapes = [s for s in shapes if s[2].kind == "cubic"][:12]
    for _ in range(3000):
        start, end, curvature = rng.choice(shapes)
        if rng.random() < 0.2:
            start = tuple(_variants(rng, v) for v in start)
        n = rng.choice([2, 4, 5, 8, 10, 20])
        k = rng.randint(1, n)
        t = rng.choice([k / n, k / (2 * n), rng.random(), 1.0])
        t = rng.choice([t, t, t, np.float64(t)])
        _same("edge_length_between", start, end, curvature, rng.choice([0.0, -0.0, 0, np.float64(0.0)]), t)
        total = geo.edge_length(start, end, curvature)
        if math.isfinite(total):
            _same("edge_inverse_length", start, end, curvature, total * k / n)
        _same("sample_edge", start, end, curvature, n, by_length=True)


def test_memoised_samples_are_those_of_the_inputs_given():
    """sample_edge's memo lives for a compile: calls whose inputs are equal but not the same
    (0.0 and -0.0, 1 and 1.0, numpy scalars, lists for tuples) get their own samples, as the
    memo keyed by repr gave them; the caches are not cleared between calls here."""
    rng = random.Random(4)
    geo.clear_caches()
    ref_geo.clear_caches()
    shapes = [_arc(rng) for _ in range(30)] + [_bezier(rng) for _ in range(30)]
    for _ in range(3000):
        start, end, curvature = rng.choice(shapes)
        start = tuple(_variants(rng, v) for v in start)
        end = rng.choice([tuple, list])(_variants(rng, v) for v in end)
        if curvature.kind == "circle":
            radius, large, right = curvature.params
            params = (_variants(rng, radius), rng.choice([large, int(large)]), right)
        else:
            params = tuple(tuple(_variants(rng, v) for v in p) for p in curvature.params)
        curvature = geo.Curvature(curvature.kind, params)
        n, by_length = rng.choice([1, 3, 10]), rng.random() < 0.5
        _same("sample_edge", start, end, curvature, n, by_length=by_length)
