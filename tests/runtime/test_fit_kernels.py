"""The curve fit's written-out pieces (d2gc.runtime.optimize's two-variable paths, the fit's
objective) against their general formulation: the same operations, so the same bits."""

from __future__ import annotations

import math
import random

import reference_optimize as ref_opt  # tests/runtime is on sys.path: the test file's folder
from hypothesis import given, settings
from hypothesis import strategies as st

from d2gc.runtime import operators as ops
from d2gc.runtime import optimize as opt
from d2gc.runtime.geometry import GeometryError

_value = st.one_of(st.floats(-50, 50, allow_nan=False), st.floats(-1e12, 1e12, allow_nan=False),
                   st.sampled_from([0.0, -0.0, 1e9, -1e9, 3e8]))
_pair = st.tuples(_value, _value)


def _reference_gradient(fun, x0, f0, step):
    """optimize._gradient's loop, for any number of variables."""
    grad = []
    for i, xi in enumerate(x0):
        h = step
        if (xi + h) - xi == 0:
            h = opt._SQRT_MACHINE_EPS * (1.0 if xi >= 0 else -1.0) * max(1.0, abs(xi))
        moved = xi + h
        x = x0[:i] + (moved,) + x0[i + 1:]
        grad.append((fun(x) - f0) / (moved - xi))
    return tuple(grad)


def _bowl(p):
    return (p[0] - 1.25) ** 2 + 3.0 * (p[1] + 0.5) ** 2 + math.sin(p[0] * p[1])


@settings(max_examples=300, deadline=None)
@given(x=_pair, step=st.sampled_from([opt.SQRT_EPS, 1e-8, 1e-3]))
def test_the_two_variable_gradient_is_the_loops(x, step):
    """Large coordinates included, where the absolute step vanishes and scipy's relative step is used."""
    calls = []

    def fun(p):
        calls.append(p)
        return _bowl(p)

    f0 = _bowl(x)
    fast = opt._gradient_2(fun, x[0], x[1], f0, step)
    seen, calls[:] = list(calls), []
    assert repr(fast) == repr(_reference_gradient(fun, x, f0, step))
    assert repr(seen) == repr(calls)  # the same points, in the same order


@settings(max_examples=300, deadline=None)
@given(x=_pair, alpha=_value, p=_pair)
def test_the_two_variable_axpy_is_the_loops(x, alpha, p):
    assert repr(opt._axpy(x, alpha, p)) == repr(tuple([xi + alpha * pi for xi, pi in zip(x, p)]))


def _reference_objective(tau0, tau1):
    """curve_from_tangents' objective with each target made again at every call."""
    def objective(p):
        total = 0.0
        if tau0 is not None:
            d = complex(2 * p[0], 2 * p[1])
            total += abs(d / abs(d) - complex(*tau0)) ** 2
        if tau1 is not None:
            d = complex(2 * (1 - p[0]), 2 * (0 - p[1]))
            total += abs(d / abs(d) - complex(*tau1)) ** 2
        return total
    return objective


_coordinate = st.floats(-60, 60, allow_nan=False)
_direction = st.tuples(st.floats(-1, 1, allow_nan=False), st.floats(-1, 1, allow_nan=False))


@settings(max_examples=150, deadline=None)
@given(start=st.tuples(_coordinate, _coordinate), end=st.tuples(_coordinate, _coordinate),
       tan0=st.one_of(st.none(), _direction), tan1=st.one_of(st.none(), _direction),
       guess=st.tuples(st.floats(0.1, 0.9), st.floats(-0.4, 0.4)))
def test_a_curve_fit_is_the_minimum_of_garmentcodes_objective(start, end, tan0, tan1, guess):
    ops._FITS.clear()
    try:
        edge = ops.curve_from_tangents(start, end, tan0, tan1, guess)
    except (GeometryError, ZeroDivisionError):
        return
    tau0, tau1 = ops._unit_rel(start, end, tan0), ops._unit_rel(start, end, tan1)
    expected = opt.bfgs(_reference_objective(tau0, tau1), guess).x
    assert repr(edge.curvature) == repr(ops.Curvature.quadratic(*expected))


def _frozen_objective(start, end, tan0, tan1):
    """curve_from_tangents' objective as of commit b9ba2a2, frozen (reference_optimize)."""
    return ref_opt.fit_objective(ops._unit_rel(start, end, tan0), ops._unit_rel(start, end, tan1))


def _outcome(fun, p):
    try:
        return repr(fun(p))
    except ZeroDivisionError as error:
        return f"ZeroDivisionError: {error}"


_TANGENT_CASES = ((True, False), (False, True), (True, True))
_AWKWARD = (0.0, -0.0, 1.0, -1.0, 0.5, 1.0 + 2.0 ** -52, 1.0 - 2.0 ** -53, 1e-300, -1e-300, 5e-324,
            2.2250738585072014e-308, 1e300, -1e300, 2.0 ** 1022, 2.0 ** 1023, -(2.0 ** 1023), 1.7e308,
            math.inf, -math.inf, math.nan)


def test_the_fit_objective_is_the_frozen_one_bit_for_bit():
    """Thousands of random fits, each evaluated at random and awkward points (zero derivative,
    subnormals, overflow to infinity, NaN): the same value or the same error."""
    rng = random.Random(20261224)
    for case in range(3000):
        use0, use1 = _TANGENT_CASES[case % 3]
        start = (rng.uniform(-60, 60), rng.uniform(-60, 60))
        end = (rng.uniform(-60, 60), rng.uniform(-60, 60))
        tan0 = (rng.uniform(-1, 1), rng.uniform(-1, 1)) if use0 else None
        tan1 = (rng.uniform(-1, 1), rng.uniform(-1, 1)) if use1 else None
        try:
            tau0, tau1 = ops._unit_rel(start, end, tan0), ops._unit_rel(start, end, tan1)
        except GeometryError:
            continue
        fast, frozen = ops._fit_objective(tau0, tau1), _frozen_objective(start, end, tan0, tan1)
        points = [(rng.uniform(-2, 2), rng.uniform(-2, 2)) for _ in range(8)]
        if case < 150:  # every pair of awkward coordinates
            points += [(x, y) for x in _AWKWARD for y in _AWKWARD]
        points += [(rng.choice(_AWKWARD), rng.choice(_AWKWARD)) for _ in range(4)]
        points += [(rng.choice(_AWKWARD), rng.uniform(-2, 2)), (rng.uniform(-2, 2), rng.choice(_AWKWARD))]
        points += [(1.0, 0.0), (0.0, 0.0), (rng.gauss(0, 1e-9), rng.gauss(0, 1e-9))]
        for p in points:
            assert _outcome(fast, p) == _outcome(frozen, p), (tau0, tau1, p)


def test_curve_fits_are_those_of_the_frozen_objective_bit_for_bit():
    """Whole fits (every point the minimiser asks for) against the frozen objective."""
    rng = random.Random(1056)
    for case in range(1500):
        use0, use1 = _TANGENT_CASES[case % 3]
        start, end = (rng.uniform(-60, 60), rng.uniform(-60, 60)), (rng.uniform(-60, 60), rng.uniform(-60, 60))
        tan0 = (rng.uniform(-1, 1), rng.uniform(-1, 1)) if use0 else None
        tan1 = (rng.uniform(-1, 1), rng.uniform(-1, 1)) if use1 else None
        guess = (rng.uniform(0.1, 0.9), rng.uniform(-0.4, 0.4))
        ops._FITS.clear()
        try:
            edge = ops.curve_from_tangents(start, end, tan0, tan1, guess)
        except (GeometryError, ZeroDivisionError) as error:
            edge = type(error).__name__
        try:
            expected = ops.Curvature.quadratic(*opt.bfgs(_frozen_objective(start, end, tan0, tan1), guess).x)
        except (GeometryError, ZeroDivisionError) as error:
            expected = type(error).__name__
        got = edge if isinstance(edge, str) else edge.curvature
        assert repr(got) == repr(expected)
    ops._FITS.clear()
