"""The curve fit's written-out pieces (d2gc.runtime.optimize's two-variable paths, the fit's
objective) against their general formulation: the same operations, so the same bits."""

from __future__ import annotations

import math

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
    fast = opt._gradient(fun, x, f0, step)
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
