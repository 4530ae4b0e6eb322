"""A small deterministic BFGS minimiser that retraces scipy's ``minimize(method='BFGS')``.

Why: GarmentCode fits some curves with scipy's default minimiser, and for ill-posed fits (a
single target tangent, bottoms.md §2.9) the answer *is* the BFGS iterate sequence.
Following the same algorithm (forward differences with the exactly representable step, the
MINPACK-2 strong-Wolfe line search ``dcsrch``, the inverse-Hessian update, the stopping
rules) reproduces GarmentCode's control points (Appendix A test vectors) without depending
on scipy at run time.

Determinism: scipy does its dot products and matrix products with BLAS, whose kernels sum in
an order (and with or without fused multiply-adds) that depends on the numpy build and the
CPU (OPENBLAS_CORETYPE), so its iterates differ in the last bits from machine to machine and
the final point by up to the solver's tolerance. Here every vector operation is plain Python
floats, each sum taken left to right in index order (the reference BLAS order): the iterates
are the same on every machine, and equal scipy's wherever its BLAS sums that way.

Scope: unconstrained, forward-difference gradient, ``gtol`` on the ∞-norm, ``maxiter =
200·n``. scipy falls back to a second line search (Nocedal-Wright zoom) when ``dcsrch`` fails;
here a failed line search ends the iteration with ``success = False`` (GarmentCode only warns
and uses the current point in that case too).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

SQRT_EPS = 1.4901161193847656e-08  # scipy's default finite-difference step for BFGS

Vector = tuple[float, ...]
Matrix = tuple[Vector, ...]


@dataclass(frozen=True)
class MinimizeResult:
    x: tuple[float, ...]
    fun: float
    iterations: int
    evaluations: int
    success: bool


class _Counted:
    def __init__(self, fun: Callable[[Vector], float]):
        self.fun, self.calls = fun, 0

    def __call__(self, x: Vector) -> float:
        self.calls += 1
        return float(self.fun(x))


_SQRT_MACHINE_EPS = 2.0 ** -26  # sqrt(float64 epsilon), exactly


# ---- vector algebra in a fixed operation order (see the module docstring); list
# comprehensions rather than generators, and the 2-vectors of a curve fit written out: the
# same operations in the same order, without the calls (a fit is mostly this bookkeeping)

def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    if len(a) == 2 == len(b):
        return 0.0 + a[0] * b[0] + a[1] * b[1]  # the loop below: 0.0, then each product in turn
    total = 0.0
    for x, y in zip(a, b):
        total += x * y
    return total


def _axpy(x: Vector, alpha: float, p: Vector) -> Vector:
    """x + alpha·p, element by element."""
    if len(x) == 2:
        return (x[0] + alpha * p[0], x[1] + alpha * p[1])
    return tuple([xi + alpha * pi for xi, pi in zip(x, p)])


def _matvec(m: Matrix, v: Vector) -> Vector:
    return tuple([_dot(row, v) for row in m])


def _matmul(a: Matrix, b: Matrix) -> Matrix:
    columns = tuple(zip(*b))
    return tuple([tuple([_dot(row, col) for col in columns]) for row in a])


def _identity(n: int) -> Matrix:
    return tuple(tuple(1.0 if i == j else 0.0 for j in range(n)) for i in range(n))


def _inverse_hessian_update(hk: Matrix, sk: Vector, yk: Vector, rho: float) -> Matrix:
    """scipy's BFGS update H ← (I − ρ s yᵀ) H (I − ρ y sᵀ) + ρ s sᵀ, its products in its order."""
    n = range(len(sk))
    a1 = tuple([tuple([(i == j) - sk[i] * yk[j] * rho for j in n]) for i in n])
    a2 = tuple([tuple([(i == j) - yk[i] * sk[j] * rho for j in n]) for i in n])
    product = _matmul(a1, _matmul(hk, a2))
    return tuple([tuple([product[i][j] + rho * sk[i] * sk[j] for j in n]) for i in n])


def _hessian_update_2(h00: float, h01: float, h10: float, h11: float, s0: float, s1: float,
                      y0: float, y1: float, rho: float) -> tuple[float, float, float, float]:
    """:func:`_inverse_hessian_update` of two variables, its loops written out, the matrices
    as their entries (row by row): ``(i == j) - x`` is ``1.0 - x`` or ``0.0 - x`` (not ``-x``:
    the sign of a zero differs), and each :func:`_dot` of :func:`_matmul` starts from 0.0."""
    a00, a01 = 1.0 - s0 * y0 * rho, 0.0 - s0 * y1 * rho  # I − ρ s yᵀ
    a10, a11 = 0.0 - s1 * y0 * rho, 1.0 - s1 * y1 * rho
    b00, b01 = 1.0 - y0 * s0 * rho, 0.0 - y0 * s1 * rho  # I − ρ y sᵀ
    b10, b11 = 0.0 - y1 * s0 * rho, 1.0 - y1 * s1 * rho
    m00, m01 = 0.0 + h00 * b00 + h01 * b10, 0.0 + h00 * b01 + h01 * b11  # H (I − ρ y sᵀ)
    m10, m11 = 0.0 + h10 * b00 + h11 * b10, 0.0 + h10 * b01 + h11 * b11
    p00, p01 = 0.0 + a00 * m00 + a01 * m10, 0.0 + a00 * m01 + a01 * m11
    p10, p11 = 0.0 + a10 * m00 + a11 * m10, 0.0 + a10 * m01 + a11 * m11
    return (p00 + rho * s0 * s0, p01 + rho * s0 * s1, p10 + rho * s1 * s0, p11 + rho * s1 * s1)


def _gradient(fun: Callable[[Vector], float], x0: Vector, f0: float, step: float) -> Vector:
    """Forward differences with absolute step h, divided by the representable (x + h) − x
    (scipy's rule, coordinate by coordinate)."""
    grad = []
    for i, xi in enumerate(x0):
        h = step
        if (xi + h) - xi == 0:  # |x| so large that h vanishes: scipy's relative step
            h = _SQRT_MACHINE_EPS * (1.0 if xi >= 0 else -1.0) * max(1.0, abs(xi))
        moved = xi + h
        x = x0[:i] + (moved,) + x0[i + 1:]
        grad.append((fun(x) - f0) / (moved - xi))
    return tuple(grad)


def _gradient_2(fun: Callable[[Vector], float], x: float, y: float, f0: float, step: float) -> Vector:
    """:func:`_gradient` at (x, y), its loop written out; ``fun`` is called with each moved point
    as :func:`_gradient` calls it, and its value taken as a float as :class:`_Counted` does."""
    h = step
    if (x + h) - x == 0:
        h = _SQRT_MACHINE_EPS * (1.0 if x >= 0 else -1.0) * max(1.0, abs(x))
    moved = x + h
    gx = (float(fun((moved, y))) - f0) / (moved - x)
    h = step
    if (y + h) - y == 0:
        h = _SQRT_MACHINE_EPS * (1.0 if y >= 0 else -1.0) * max(1.0, abs(y))
    moved = y + h
    return (gx, (float(fun((x, moved))) - f0) / (moved - y))


def bfgs(fun: Callable[[Vector], float], x0: Sequence[float], *, gtol: float = 1e-5,
         step: float = SQRT_EPS, maxiter: int | None = None) -> MinimizeResult:
    """Minimise ``fun`` (called with a tuple of floats) from ``x0`` the way scipy 1.17's BFGS
    does (see the module docstring)."""
    xk = tuple(float(v) for v in x0)
    n = len(xk)
    maxiter = 200 * n if maxiter is None else maxiter
    if n == 2:
        return _bfgs_2(fun, xk[0], xk[1], gtol, step, maxiter)
    f = _Counted(fun)
    fk = f(xk)
    gk = _gradient(f, xk, fk, step)
    hk = _identity(n)
    f_prev = fk + math.sqrt(_dot(gk, gk)) / 2  # scipy: initial step guess dx ~ 1
    k, success = 0, True
    gnorm = max(abs(g) for g in gk)
    while gnorm > gtol and k < maxiter:
        pk = tuple([-v for v in _matvec(hk, gk)])
        search = _line_search(f, xk, pk, gk, fk, f_prev, step)
        if search is None:
            success = False
            break
        alpha, f_new, g_new = search
        sk = tuple([alpha * p for p in pk])
        xk = tuple([x + s for x, s in zip(xk, sk)])
        yk = tuple([a - b for a, b in zip(g_new, gk)])
        gk = g_new
        f_prev, fk = fk, f_new
        k += 1
        gnorm = max(abs(g) for g in gk)
        if gnorm <= gtol:
            break
        if not math.isfinite(fk):
            success = False
            break
        rho_inv = _dot(yk, sk)
        rho = 1000.0 if rho_inv == 0.0 else 1.0 / rho_inv
        hk = _inverse_hessian_update(hk, sk, yk, rho)
    if k >= maxiter:
        success = False
    return MinimizeResult(xk, float(fk), k, f.calls, success)


def _bfgs_2(fun: Callable[[Vector], float], x: float, y: float, gtol: float, step: float,
            maxiter: int) -> MinimizeResult:
    """:func:`bfgs` of two variables (a curve fit's): the point, gradient, search direction and
    inverse Hessian as separate floats, each vector operation written out in the order of the
    general loop (:func:`_dot` starts from 0.0; ``b if b > a else a`` is ``max(a, b)``, the
    first of equal values, without the call). ``fun`` is called at the same points in the same
    order; its calls are counted here (three per point: the value and the two differences)."""
    fk = float(fun((x, y)))
    gx, gy = _gradient_2(fun, x, y, fk, step)
    evaluations = 3
    px = py = 0.0

    def evaluate(s: float) -> tuple[float, float, Vector]:
        """φ(s), φ'(s) and the gradient at (x, y) + s·(px, py), as :func:`_line_search` makes them."""
        nonlocal evaluations
        evaluations += 3
        qx, qy = x + s * px, y + s * py
        fval = float(fun((qx, qy)))
        grad = _gradient_2(fun, qx, qy, fval, step)
        return fval, 0.0 + grad[0] * px + grad[1] * py, grad

    h00, h01, h10, h11 = 1.0, 0.0, 0.0, 1.0
    f_prev = fk + math.sqrt(0.0 + gx * gx + gy * gy) / 2  # scipy: initial step guess dx ~ 1
    k, success = 0, True
    ax, ay = abs(gx), abs(gy)
    gnorm = ay if ay > ax else ax
    while gnorm > gtol and k < maxiter:
        px, py = -(0.0 + h00 * gx + h01 * gy), -(0.0 + h10 * gx + h11 * gy)
        d0 = 0.0 + gx * px + gy * py
        search = _dcsrch(evaluate, _first_step(fk, f_prev, d0), fk, d0)
        if search is None:
            success = False
            break
        alpha, f_new, (nx, ny) = search
        sx, sy = alpha * px, alpha * py
        x, y = x + sx, y + sy
        yx, yy = nx - gx, ny - gy
        gx, gy = nx, ny
        f_prev, fk = fk, f_new
        k += 1
        ax, ay = abs(gx), abs(gy)
        gnorm = ay if ay > ax else ax
        if gnorm <= gtol:
            break
        if not math.isfinite(fk):
            success = False
            break
        rho_inv = 0.0 + yx * sx + yy * sy
        rho = 1000.0 if rho_inv == 0.0 else 1.0 / rho_inv
        h00, h01, h10, h11 = _hessian_update_2(h00, h01, h10, h11, sx, sy, yx, yy, rho)
    if k >= maxiter:
        success = False
    return MinimizeResult((x, y), float(fk), k, evaluations, success)


def _first_step(f0: float, f_prev: float, d0: float) -> float:
    """scipy's initial trial step of a line search: 1, or less after a small decrease
    (``v if v < 1.0 else 1.0`` is ``min(1.0, v)``)."""
    alpha1 = 1.0
    if d0 != 0:
        alpha1 = 1.01 * 2 * (f0 - f_prev) / d0
        alpha1 = alpha1 if alpha1 < 1.0 else 1.0
        if alpha1 < 0:
            alpha1 = 1.0
    return alpha1


def _line_search(f: _Counted, xk: Vector, pk: Vector, gk: Vector, f0: float, f_prev: float, step: float):
    """scipy's ``line_search_wolfe1``: strong Wolfe (c1 = 1e-4, c2 = 0.9) by MINPACK-2 dcsrch.
    Returns (alpha, f(x + alpha·p), grad(x + alpha·p)) or None on failure."""
    def evaluate(s: float) -> tuple[float, float, Vector]:
        x = _axpy(xk, s, pk)
        fval = f(x)
        grad = _gradient(f, x, fval, step)
        return fval, _dot(grad, pk), grad

    d0 = _dot(gk, pk)
    return _dcsrch(evaluate, _first_step(f0, f_prev, d0), f0, d0)


# MINPACK-2 dcsrch's settings in scipy's line_search_wolfe1 (c1, c2, xtol, step bounds) and
# its constants (extrapolation bounds, bisection factor, required shrink of the bracket)
_FTOL, _GTOL, _XTOL, _STPMIN, _STPMAX = 1e-4, 0.9, 1e-14, 1e-100, 1e100
_XTRAPL, _XTRAPU, _P5, _P66 = 1.1, 4.0, 0.5, 0.66
#: dcsrch's evaluations before it gives up (scipy's maxiter of the line search, 100 passes
#: through its loop, the first of which only starts the search)
_SEARCH_POINTS = 100


def _dcsrch(evaluate: Callable[[float], tuple], stp: float, finit: float, ginit: float):
    """Moré-Thuente line search (MINPACK-2 ``dcsrch``) from the step ``stp``, for φ(0) = finit,
    φ'(0) = ginit: ``evaluate(s)`` gives (φ(s), φ'(s), extra). Returns (s, φ(s), extra) at a
    point of sufficient decrease and curvature, or None where dcsrch reports an error or a
    warning, or gives up. The search state lives in local variables, one pass of dcsrch's
    reverse-communication loop per evaluation, the same tests and updates in the same order."""
    if not math.isfinite(stp) or stp < _STPMIN or stp > _STPMAX or ginit >= 0:
        return None
    brackt, stage = False, 1
    gtest = _FTOL * ginit
    curvature_bound = _GTOL * (-ginit)
    width = _STPMAX - _STPMIN
    width1 = width / _P5
    stx, fx, gx = 0.0, finit, ginit
    sty, fy, gy = 0.0, finit, ginit
    stmin, stmax = 0.0, stp + _XTRAPU * stp
    for _ in range(_SEARCH_POINTS - 1):
        f, g, extra = evaluate(stp)
        ftest = finit + stp * gtest
        if stage == 1 and f <= ftest and g >= 0:
            stage = 2
        if f <= ftest and abs(g) <= curvature_bound:
            return stp, f, extra
        if _search_warning(stp, f, g, ftest, gtest, brackt, stmin, stmax):
            return None
        if stage == 1 and f <= fx and f > ftest:
            # modified function psi(stp) = f − f0 − stp·gtest until a Wolfe point is bracketed
            gt = gtest
            fm, fxm, fym = f - stp * gt, fx - stx * gt, fy - sty * gt
            gm, gxm, gym = g - gt, gx - gt, gy - gt
            stx, fxm, gxm, sty, fym, gym, stp, brackt = _dcstep(
                stx, fxm, gxm, sty, fym, gym, stp, fm, gm, brackt, stmin, stmax)
            fx, fy = fxm + stx * gt, fym + sty * gt
            gx, gy = gxm + gt, gym + gt
        else:
            stx, fx, gx, sty, fy, gy, stp, brackt = _dcstep(
                stx, fx, gx, sty, fy, gy, stp, f, g, brackt, stmin, stmax)
        if brackt:
            if abs(sty - stx) >= _P66 * width1:
                stp = stx + _P5 * (sty - stx)
            width1 = width
            width = abs(sty - stx)
            stmin, stmax = (sty if sty < stx else stx), (sty if sty > stx else stx)
        else:
            stmin = stp + _XTRAPL * (stp - stx)
            stmax = stp + _XTRAPU * (stp - stx)
        stp = _STPMIN if _STPMIN > stp else stp  # min(max(stp, stpmin), stpmax)
        stp = _STPMAX if _STPMAX < stp else stp
        if brackt and (stp <= stmin or stp >= stmax or stmax - stmin <= _XTOL * stmax):
            stp = stx
        if not math.isfinite(stp):
            return None
    evaluate(stp)  # dcsrch's last point, which it never examines (scipy evaluates it too)
    return None


def _search_warning(stp: float, f: float, g: float, ftest: float, gtest: float, brackt: bool,
                    stmin: float, stmax: float) -> bool:
    """Whether dcsrch stops with a warning at this point (rounding errors prevent progress,
    the bracket is within xtol, or the step is pinned at a bound)."""
    if brackt and (stp <= stmin or stp >= stmax or stmax - stmin <= _XTOL * stmax):
        return True
    if stp == _STPMAX and f <= ftest and g <= gtest:
        return True
    return stp == _STPMIN and (f > ftest or g >= gtest)


def _dcstep(stx, fx, dx, sty, fy, dy, stp, fp, dp, brackt, stpmin, stpmax):
    """MINPACK-2 ``dcstep``: safeguarded cubic/quadratic step and bracket update."""
    sgnd = dp * (dx / abs(dx))
    if fp > fx:  # higher value: the minimum is bracketed
        theta = 3.0 * (fx - fp) / (stp - stx) + dx + dp
        s = max(abs(theta), abs(dx), abs(dp))
        gamma = s * math.sqrt((theta / s) ** 2 - (dx / s) * (dp / s))
        if stp < stx:
            gamma = -gamma
        p = (gamma - dx) + theta
        q = ((gamma - dx) + gamma) + dp
        stpc = stx + (p / q) * (stp - stx)
        stpq = stx + ((dx / ((fx - fp) / (stp - stx) + dx)) / 2.0) * (stp - stx)
        stpf = stpc if abs(stpc - stx) < abs(stpq - stx) else stpc + (stpq - stpc) / 2.0
        brackt = True
    elif sgnd < 0:  # lower value, derivatives of opposite sign
        theta = 3.0 * (fx - fp) / (stp - stx) + dx + dp
        s = max(abs(theta), abs(dx), abs(dp))
        gamma = s * math.sqrt((theta / s) ** 2 - (dx / s) * (dp / s))
        if stp > stx:
            gamma = -gamma
        p = (gamma - dp) + theta
        q = ((gamma - dp) + gamma) + dx
        stpc = stp + (p / q) * (stx - stp)
        stpq = stp + (dp / (dp - dx)) * (stx - stp)
        stpf = stpc if abs(stpc - stp) > abs(stpq - stp) else stpq
        brackt = True
    elif abs(dp) < abs(dx):  # lower value, same sign, derivative magnitude decreases
        theta = 3.0 * (fx - fp) / (stp - stx) + dx + dp
        s = max(abs(theta), abs(dx), abs(dp))
        gamma = s * math.sqrt(max(0.0, (theta / s) ** 2 - (dx / s) * (dp / s)))
        if stp > stx:
            gamma = -gamma
        p = (gamma - dp) + theta
        q = (gamma + (dx - dp)) + gamma
        r = p / q
        if r < 0 and gamma != 0:
            stpc = stp + r * (stx - stp)
        elif stp > stx:
            stpc = stpmax
        else:
            stpc = stpmin
        stpq = stp + (dp / (dp - dx)) * (stx - stp)
        if brackt:
            stpf = stpc if abs(stpc - stp) < abs(stpq - stp) else stpq
            if stp > stx:
                stpf = min(stp + 0.66 * (sty - stp), stpf)
            else:
                stpf = max(stp + 0.66 * (sty - stp), stpf)
        else:
            stpf = stpc if abs(stpc - stp) > abs(stpq - stp) else stpq
            stpf = max(stpmin, min(stpmax, stpf))
    else:  # lower value, same sign, derivative magnitude does not decrease
        if brackt:
            theta = 3.0 * (fp - fy) / (sty - stp) + dy + dp
            s = max(abs(theta), abs(dy), abs(dp))
            gamma = s * math.sqrt((theta / s) ** 2 - (dy / s) * (dp / s))
            if stp > sty:
                gamma = -gamma
            p = (gamma - dp) + theta
            q = ((gamma - dp) + gamma) + dy
            stpf = stp + (p / q) * (sty - stp)
        elif stp > stx:
            stpf = stpmax
        else:
            stpf = stpmin
    if fp > fx:
        sty, fy, dy = stp, fp, dp
    else:
        if sgnd < 0:
            sty, fy, dy = stx, fx, dx
        stx, fx, dx = stp, fp, dp
    return stx, fx, dx, sty, fy, dy, stpf, brackt
