"""d2gc.runtime.optimize as of commit b9ba2a2, frozen: the reference that the restructured
minimiser is checked against, bit for bit (tests/runtime/test_curve_kernels_identity.py).
Not imported by d2gc."""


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
    if len(sk) == 2:
        return _inverse_hessian_update_2(hk, sk, yk, rho)
    n = range(len(sk))
    a1 = tuple([tuple([(i == j) - sk[i] * yk[j] * rho for j in n]) for i in n])
    a2 = tuple([tuple([(i == j) - yk[i] * sk[j] * rho for j in n]) for i in n])
    product = _matmul(a1, _matmul(hk, a2))
    return tuple([tuple([product[i][j] + rho * sk[i] * sk[j] for j in n]) for i in n])


def _inverse_hessian_update_2(hk: Matrix, sk: Vector, yk: Vector, rho: float) -> Matrix:
    """:func:`_inverse_hessian_update` of two variables (a curve fit's), its loops written out:
    ``(i == j) - x`` is ``1.0 - x`` or ``0.0 - x`` (not ``-x``: the sign of a zero differs), and
    each :func:`_dot` of :func:`_matmul` starts from 0.0."""
    s0, s1 = sk
    y0, y1 = yk
    (h00, h01), (h10, h11) = hk
    a00, a01 = 1.0 - s0 * y0 * rho, 0.0 - s0 * y1 * rho  # I − ρ s yᵀ
    a10, a11 = 0.0 - s1 * y0 * rho, 1.0 - s1 * y1 * rho
    b00, b01 = 1.0 - y0 * s0 * rho, 0.0 - y0 * s1 * rho  # I − ρ y sᵀ
    b10, b11 = 0.0 - y1 * s0 * rho, 1.0 - y1 * s1 * rho
    m00, m01 = 0.0 + h00 * b00 + h01 * b10, 0.0 + h00 * b01 + h01 * b11  # H (I − ρ y sᵀ)
    m10, m11 = 0.0 + h10 * b00 + h11 * b10, 0.0 + h10 * b01 + h11 * b11
    p00, p01 = 0.0 + a00 * m00 + a01 * m10, 0.0 + a00 * m01 + a01 * m11
    p10, p11 = 0.0 + a10 * m00 + a11 * m10, 0.0 + a10 * m01 + a11 * m11
    return ((p00 + rho * s0 * s0, p01 + rho * s0 * s1), (p10 + rho * s1 * s0, p11 + rho * s1 * s1))


def _gradient(fun: _Counted, x0: Vector, f0: float, step: float) -> Vector:
    """Forward differences with absolute step h, divided by the representable (x + h) − x
    (scipy's rule, coordinate by coordinate)."""
    if len(x0) == 2:
        return _gradient_2(fun, x0, f0, step)
    grad = []
    for i, xi in enumerate(x0):
        h = step
        if (xi + h) - xi == 0:  # |x| so large that h vanishes: scipy's relative step
            h = _SQRT_MACHINE_EPS * (1.0 if xi >= 0 else -1.0) * max(1.0, abs(xi))
        moved = xi + h
        x = x0[:i] + (moved,) + x0[i + 1:]
        grad.append((fun(x) - f0) / (moved - xi))
    return tuple(grad)


def _gradient_2(fun: _Counted, x0: Vector, f0: float, step: float) -> Vector:
    """:func:`_gradient` of two variables (a curve fit's), its loop written out."""
    x, y = x0
    h = step
    if (x + h) - x == 0:
        h = _SQRT_MACHINE_EPS * (1.0 if x >= 0 else -1.0) * max(1.0, abs(x))
    moved = x + h
    gx = (fun((moved, y)) - f0) / (moved - x)
    h = step
    if (y + h) - y == 0:
        h = _SQRT_MACHINE_EPS * (1.0 if y >= 0 else -1.0) * max(1.0, abs(y))
    moved = y + h
    return (gx, (fun((x, moved)) - f0) / (moved - y))


def bfgs(fun: Callable[[Vector], float], x0: Sequence[float], *, gtol: float = 1e-5,
         step: float = SQRT_EPS, maxiter: int | None = None) -> MinimizeResult:
    """Minimise ``fun`` (called with a tuple of floats) from ``x0`` the way scipy 1.17's BFGS
    does (see the module docstring)."""
    f = _Counted(fun)
    xk = tuple(float(v) for v in x0)
    n = len(xk)
    maxiter = 200 * n if maxiter is None else maxiter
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


def _line_search(f: _Counted, xk: Vector, pk: Vector, gk: Vector, f0: float, f_prev: float, step: float):
    """scipy's ``line_search_wolfe1``: strong Wolfe (c1 = 1e-4, c2 = 0.9) by MINPACK-2 dcsrch.
    Returns (alpha, f(x + alpha·p), grad(x + alpha·p)) or None on failure."""
    last_grad = [gk]

    def phi(s: float) -> float:
        return f(_axpy(xk, s, pk))

    def derphi(s: float, fval: float) -> float:
        last_grad[0] = _gradient(f, _axpy(xk, s, pk), fval, step)
        return _dot(last_grad[0], pk)

    d0 = _dot(gk, pk)
    alpha1 = 1.0
    if d0 != 0:
        alpha1 = min(1.0, 1.01 * 2 * (f0 - f_prev) / d0)
        if alpha1 < 0:
            alpha1 = 1.0
    search = _Dcsrch(ftol=1e-4, gtol=0.9, xtol=1e-14, stpmin=1e-100, stpmax=1e100)
    stp, fval, dval, task = alpha1, f0, d0, "START"
    for _ in range(100):
        stp, task = search.iterate(stp, fval, dval, task)
        if not math.isfinite(stp):
            return None
        if task != "FG":
            break
        fval = phi(stp)
        dval = derphi(stp, fval)
    else:
        return None
    if task.startswith(("ERROR", "WARN")):
        return None
    return stp, fval, last_grad[0]


class _Dcsrch:
    """Moré-Thuente line search (MINPACK-2 ``dcsrch``), driven by reverse communication."""

    XTRAPL, XTRAPU, P5, P66 = 1.1, 4.0, 0.5, 0.66

    def __init__(self, ftol: float, gtol: float, xtol: float, stpmin: float, stpmax: float):
        self.ftol, self.gtol, self.xtol = ftol, gtol, xtol
        self.stpmin, self.stpmax = stpmin, stpmax

    def iterate(self, stp: float, f: float, g: float, task: str) -> tuple[float, str]:
        if task == "START":
            return self._start(stp, f, g)
        ftest = self.finit + stp * self.gtest
        if self.stage == 1 and f <= ftest and g >= 0:
            self.stage = 2
        task = self._warning(stp, f, g, ftest)
        if f <= ftest and abs(g) <= self.gtol * (-self.ginit):
            task = "CONVERGENCE"
        if task.startswith(("WARN", "CONV")):
            return stp, task
        self._step(stp, f, g, ftest)
        return self._next_step(), "FG"

    def _start(self, stp: float, f: float, g: float) -> tuple[float, str]:
        if stp < self.stpmin or stp > self.stpmax or g >= 0:
            return stp, "ERROR"
        self.brackt, self.stage = False, 1
        self.finit, self.ginit = f, g
        self.gtest = self.ftol * self.ginit
        self.width = self.stpmax - self.stpmin
        self.width1 = self.width / self.P5
        self.stx, self.fx, self.gx = 0.0, f, g
        self.sty, self.fy, self.gy = 0.0, f, g
        self.stmin, self.stmax = 0.0, stp + self.XTRAPU * stp
        self.stp = stp
        return stp, "FG"

    def _warning(self, stp: float, f: float, g: float, ftest: float) -> str:
        task = "FG"
        if self.brackt and (stp <= self.stmin or stp >= self.stmax):
            task = "WARNING: ROUNDING ERRORS PREVENT PROGRESS"
        if self.brackt and self.stmax - self.stmin <= self.xtol * self.stmax:
            task = "WARNING: XTOL TEST SATISFIED"
        if stp == self.stpmax and f <= ftest and g <= self.gtest:
            task = "WARNING: STP = STPMAX"
        if stp == self.stpmin and (f > ftest or g >= self.gtest):
            task = "WARNING: STP = STPMIN"
        return task

    def _step(self, stp: float, f: float, g: float, ftest: float) -> None:
        self.stp = stp
        if self.stage == 1 and f <= self.fx and f > ftest:
            # modified function psi(stp) = f − f0 − stp·gtest until a Wolfe point is bracketed
            gt = self.gtest
            fm, fxm, fym = f - stp * gt, self.fx - self.stx * gt, self.fy - self.sty * gt
            gm, gxm, gym = g - gt, self.gx - gt, self.gy - gt
            self.stx, fxm, gxm, self.sty, fym, gym, self.stp, self.brackt = _dcstep(
                self.stx, fxm, gxm, self.sty, fym, gym, stp, fm, gm, self.brackt, self.stmin, self.stmax)
            self.fx, self.fy = fxm + self.stx * gt, fym + self.sty * gt
            self.gx, self.gy = gxm + gt, gym + gt
        else:
            self.stx, self.fx, self.gx, self.sty, self.fy, self.gy, self.stp, self.brackt = _dcstep(
                self.stx, self.fx, self.gx, self.sty, self.fy, self.gy, stp, f, g, self.brackt,
                self.stmin, self.stmax)

    def _next_step(self) -> float:
        if self.brackt:
            if abs(self.sty - self.stx) >= self.P66 * self.width1:
                self.stp = self.stx + self.P5 * (self.sty - self.stx)
            self.width1 = self.width
            self.width = abs(self.sty - self.stx)
            self.stmin, self.stmax = min(self.stx, self.sty), max(self.stx, self.sty)
        else:
            self.stmin = self.stp + self.XTRAPL * (self.stp - self.stx)
            self.stmax = self.stp + self.XTRAPU * (self.stp - self.stx)
        self.stp = min(max(self.stp, self.stpmin), self.stpmax)
        if (self.brackt and (self.stp <= self.stmin or self.stp >= self.stmax)) or (
                self.brackt and self.stmax - self.stmin <= self.xtol * self.stmax):
            self.stp = self.stx
        return self.stp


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


def fit_objective(tau0, tau1):
    """curve_from_tangents' objective as of commit b9ba2a2 (GarmentCode's _fit_tangents): one
    closure for every case, the targets tested at each call."""
    target0 = complex(*tau0) if tau0 is not None else None
    target1 = complex(*tau1) if tau1 is not None else None

    def objective(p):
        total = 0.0
        if target0 is not None:
            d = complex(2 * p[0], 2 * p[1])
            total += abs(d / abs(d) - target0) ** 2
        if target1 is not None:
            d = complex(2 * (1 - p[0]), 2 * (0 - p[1]))
            total += abs(d / abs(d) - target1) ** 2
        return total
    return objective
