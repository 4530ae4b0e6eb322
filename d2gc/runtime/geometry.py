"""The geometry kernel: GarmentCode's 2-D edge geometry and rotation conventions as pure math.

Everything here is a pure function of numbers (no I/O, no state) and follows
docs/construction/bottoms.md §2 and §10.3 literally, because the
compiler is measured against GarmentCode's own output:

* the **edge frame** ``abs(u, w) = s + u·d + w·perp(d)`` with ``perp(d) = (-d_y, d_x)``
  (u along the chord, w to its left, both in chord lengths) and GarmentCode's inverse ``rel``;
* **circular arcs** stored as in the IR / JSON (``Curvature.circle(radius, large_arc, right)``)
  and evaluated the way svgpathtools does (SVG endpoint parametrisation, radius scaled up to half
  the chord when too small, angle-linear parameter); GarmentCode's internal "control y" ``c`` is
  available through :func:`arc_c_from_radius` / :func:`arc_radius_from_c`;
* **Bézier** edges with control points relative to the chord, Bernstein evaluation with absolute
  controls, exact arc length (quadratic closed form of bottoms.md §2.1, cubic by adaptive Gauss-Legendre to
  ~1e-12, or to 2**-50 of the length on curves over 11 m) and the inverse arc length ("ilength");
* **rotations**: intrinsic XYZ Euler angles in degrees, composed and extracted exactly like scipy
  1.17's ``Rotation.from_euler('XYZ')`` / ``as_euler('XYZ')`` (quaternion method, bottoms.md §10.3).

Failures raise :class:`GeometryError` (one reason string + the numbers that explain it), which the
evaluator turns into diagnostics. Higher-level values and operators (``Edge``, subdivision, cuts,
darts, curve fits) live in :mod:`d2gc.runtime.operators`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Literal, Sequence

import numpy as np

Point2 = tuple[float, float]
Point3 = tuple[float, float, float]
CurveKind = Literal["quadratic", "cubic", "circle"]
Matrix3 = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]

#: GarmentCode: an edge whose ends agree within this in both coordinates is refused.
SAME_POINT_TOL = 1e-4
#: GarmentCode's circle-from-radius rule: h = 0 when |r² − ℓ0²/4| is below this (bottoms.md §2.7).
ARC_HALF_CIRCLE_TOL = 1e-3
#: Target accuracy of arc-length integration and inversion (cm).
LENGTH_TOL = 1e-12
ILENGTH_TOL = 1e-12
#: The tolerances relative to the length measured, where that is coarser: four units in the
#: last place of a length, about the rounding of the sums that estimate it. Below about
#: 1,100 cm (1e-12 / 2**-50) the absolute tolerances above are the coarser ones and apply
#: alone; on longer curves they are finer than floating point resolves, so rounding alone
#: would keep the quadrature splitting and Newton stepping.
LENGTH_REL_TOL = 2.0 ** -50
#: Most halvings of an interval in adaptive quadrature (garment curves need 4 or 5): one
#: integral evaluates at most 2**(depth + 2) - 1 rules on any input.
MAX_QUADRATURE_DEPTH = 12


@dataclass(frozen=True, slots=True)
class Curvature:
    """An edge's curve, in GarmentCode's relative encoding (the pattern IR stores it as is).

    * ``quadratic``: ``params = ((u, w),)``, one control point in the edge frame
      (u along start->end, w to the left, in units of the chord length);
    * ``cubic``: ``params = ((u1, w1), (u2, w2))``, two control points, same frame;
    * ``circle``: ``params = (radius_cm, large_arc, right)`` with the two flags as bools.
    """

    kind: CurveKind
    params: tuple

    @staticmethod
    def quadratic(u: float, w: float) -> "Curvature":
        return Curvature("quadratic", ((float(u), float(w)),))

    @staticmethod
    def cubic(c1: Point2, c2: Point2) -> "Curvature":
        return Curvature("cubic", ((float(c1[0]), float(c1[1])), (float(c2[0]), float(c2[1]))))

    @staticmethod
    def circle(radius: float, large_arc: bool, right: bool) -> "Curvature":
        return Curvature("circle", (float(radius), bool(large_arc), bool(right)))


def reversed_curvature(curvature: Curvature | None) -> Curvature | None:
    """The same curve traversed from end to start (bottoms.md §2.2): an arc flips ``right``;
    Bézier controls are taken in reverse order, (u, w) -> (1 - u, -w)."""
    if curvature is None:
        return None
    if curvature.kind == "circle":
        radius, large_arc, right = curvature.params
        return Curvature.circle(radius, large_arc, not right)
    flipped = [(1 - u, -w) for u, w in reversed(curvature.params)]
    return Curvature.quadratic(*flipped[0]) if curvature.kind == "quadratic" else Curvature.cubic(*flipped)


def reflected_curvature(curvature: Curvature | None) -> Curvature | None:
    """The curve of the mirror image of its edge (bottoms.md §2.2): an arc flips ``right``;
    Bézier controls move to the chord's other side, (u, w) -> (u, -w)."""
    if curvature is None:
        return None
    if curvature.kind == "circle":
        radius, large_arc, right = curvature.params
        return Curvature.circle(radius, large_arc, not right)
    mirrored = [(u, -w) for u, w in curvature.params]
    return Curvature.quadratic(*mirrored[0]) if curvature.kind == "quadratic" else Curvature.cubic(*mirrored)


class GeometryError(Exception):
    """A geometric operation that cannot be carried out.

    ``reason`` is a short stable kebab-case string (the lead maps reasons to diagnostic codes);
    ``numbers`` are the values that explain the failure (lengths, parameters, residuals).
    """

    def __init__(self, reason: str, **numbers: float):
        self.reason = reason
        self.numbers = dict(numbers)
        detail = ", ".join(f"{k}={_fmt(v)}" for k, v in self.numbers.items())
        super().__init__(f"{reason}: {detail}" if detail else reason)


def _fmt(value) -> str:
    return f"{value:.6g}" if isinstance(value, float) else repr(value)


# --------------------------------------------------------------------------------------
# small vector helpers (tuples, scalar math: faster than numpy for 2-vectors)


def add(a: Point2, b: Point2) -> Point2:
    return (a[0] + b[0], a[1] + b[1])


def sub(a: Point2, b: Point2) -> Point2:
    return (a[0] - b[0], a[1] - b[1])


def scale(a: Point2, k: float) -> Point2:
    return (a[0] * k, a[1] * k)


def dot(a: Point2, b: Point2) -> float:
    return a[0] * b[0] + a[1] * b[1]


def cross(a: Point2, b: Point2) -> float:
    """2-D cross product a × b = a_x·b_y − a_y·b_x."""
    return a[0] * b[1] - a[1] * b[0]


def norm(a: Point2) -> float:
    return math.hypot(a[0], a[1])


def perp(a: Point2) -> Point2:
    """Rotation by +90°: (−a_y, a_x)."""
    return (-a[1], a[0])


def lerp_point(a: Point2, b: Point2, t: float) -> Point2:
    return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))


def same_point(a: Point2, b: Point2, tol: float = SAME_POINT_TOL) -> bool:
    """GarmentCode's "start and end should differ" test: close in *both* coordinates."""
    return abs(a[0] - b[0]) < tol and abs(a[1] - b[1]) < tol


def signed_angle(v1: Point2, v2: Point2) -> float:
    """GarmentCode's ``vector_angle``: acos of the normalised dot product (no clamping, so a
    rounding overshoot gives NaN exactly as GarmentCode does), signed by the cross product when
    |cross| > 1e-5 (radians, positive = counter-clockwise from v1 to v2)."""
    cos = dot(v1, v2) / (norm(v1) * norm(v2))
    angle = math.acos(cos) if -1.0 <= cos <= 1.0 else math.nan
    c = cross(v1, v2)
    if abs(c) > 1e-5:
        angle *= math.copysign(1.0, c)
    return angle


# --------------------------------------------------------------------------------------
# the edge frame


def abs_point(start: Point2, end: Point2, rel: Point2) -> Point2:
    """Panel point of relative coordinates ``rel = (u, w)``: ``start + u·d + w·perp(d)``, d = end − start."""
    dx, dy = end[0] - start[0], end[1] - start[1]
    u, w = rel
    return (start[0] + u * dx - w * dy, start[1] + u * dy + w * dx)


def rel_point(start: Point2, end: Point2, p: Point2) -> tuple[float, float]:
    """Inverse of :func:`abs_point`, computed as GarmentCode does:
    ``u = d·(p−s)/ℓ0²``, ``w = sign(d × (p−s))·|p − s − u·d| / ℓ0``."""
    return rel_vector(start, end, (p[0] - start[0], p[1] - start[1]))


def rel_vector(start: Point2, end: Point2, v: Point2) -> tuple[float, float]:
    """Relative coordinates of a *free* vector v in the frame of start→end, with GarmentCode's
    ``abs_to_rel_2d`` operations (dot, norm, two divisions by the chord length). The dot
    products are written out (x·x' + y·y', in that order) rather than left to BLAS, whose
    kernel may fuse or reorder them depending on the machine."""
    dx, dy = float(end[0]) - float(start[0]), float(end[1]) - float(start[1])
    vx, vy = float(v[0]), float(v[1])
    chord = math.sqrt(dx * dx + dy * dy)
    if chord == 0:
        raise GeometryError("edge-frame-degenerate", x=float(start[0]), y=float(start[1]))
    u = (dx * vx + dy * vy) / chord / chord
    ox, oy = vx - dx * u, vy - dy * u
    w = math.sqrt(ox * ox + oy * oy) / chord
    c = dx * vy - dy * vx
    w *= 1.0 if c > 0 else -1.0 if c < 0 else 0.0 if c == 0 else c  # numpy.sign(c), without the call
    return (u, w)


# --------------------------------------------------------------------------------------
# circular arcs


def arc_radius_from_c(start: Point2, end: Point2, c: float) -> tuple[float, bool, bool]:
    """GarmentCode's JSON encoding (radius, large_arc, right) of an arc stored by its
    "control y" c (bottoms.md §2.1): relative radius by Heron's formula on (0,0), (1,0), (0.5, c)."""
    if c == 0:
        raise GeometryError("arc-is-straight", c=c)
    a = 1.0
    b = math.sqrt(0.25 + c * c)
    p = (a + b + b) / 2
    rel_radius = a * b * b / (4 * math.sqrt(p * (p - a) * (p - b) * (p - b)))
    chord = norm(sub(end, start))
    return rel_radius * chord, abs(c) > rel_radius, c < 0


def arc_c_from_radius(start: Point2, end: Point2, radius: float, large_arc: bool, right: bool) -> float:
    """GarmentCode's "circle from points and radius" (bottoms.md §2.7): the control y ``c`` of the arc.
    ``h = 0`` when |r² − ℓ0²/4| < 1e-3; a radius below half the chord (beyond that tolerance)
    has no arc and is refused here (GarmentCode would produce NaN)."""
    chord = norm(sub(end, start))
    if chord == 0:  # c is in chord lengths: an arc needs two distinct ends
        raise GeometryError("arc-degenerate-chord", x=start[0], y=start[1])
    disc = radius * radius - chord * chord / 4
    if abs(disc) < ARC_HALF_CIRCLE_TOL:
        h = 0.0
    elif disc < 0:
        raise GeometryError("arc-radius-too-small", radius=radius, half_chord=chord / 2)
    else:
        h = math.sqrt(disc)
    c = (radius + h) / chord if large_arc else (radius - h) / chord
    return -c if right else c


def circle_geometry(
    start: Point2, end: Point2, radius: float, large_arc: bool, right: bool
) -> tuple[Point2, float, float, float]:
    """(centre, radius, start_angle_rad, signed_sweep_rad) of an arc in GarmentCode's encoding,
    computed with svgpathtools' SVG endpoint parametrisation (sweep flag = ``right``; positive
    sweep = counter-clockwise travel). A radius below half the chord is scaled up to it."""
    centre, r, theta, delta = _svg_arc(start, end, radius, large_arc, right)
    return centre, r, math.radians(theta), math.radians(delta)


def _svg_arc(
    start: Point2, end: Point2, radius: float, large_arc: bool, right: bool
) -> tuple[Point2, float, float, float]:
    """svgpathtools' ``Arc._parameterize`` for a circle (rx = ry, no rotation), same operation
    order so that points agree to the last bits: (centre, radius, theta_deg, delta_deg).
    Where svgpathtools would divide by zero (no chord, or a chord or radius whose square
    underflows) the arc is refused instead."""
    x1p = (start[0] - end[0]) / 2
    y1p = (start[1] - end[1]) / 2
    r = float(radius)
    if r <= 0 or not math.isfinite(r):
        raise GeometryError("arc-bad-radius", radius=r)
    r2 = r * r
    if r2 == 0:
        raise GeometryError("arc-bad-radius", radius=r)
    check = (x1p * x1p) / r2 + (y1p * y1p) / r2
    if check > 1:
        r = r * math.sqrt(check)
        r2 = r * r
    tmp = r2 * (y1p * y1p) + r2 * (x1p * x1p)
    if tmp == 0:
        raise GeometryError("arc-degenerate-chord", x=start[0], y=start[1])
    radicand = (r2 * r2 - tmp) / tmp
    radical = math.sqrt(radicand) if radicand >= 0 else 0.0
    if bool(large_arc) == bool(right):
        radical = -radical
    cpx = radical * (r * y1p / r)
    cpy = radical * -(r * x1p / r)
    center = (cpx + (start[0] + end[0]) / 2, cpy + (start[1] + end[1]) / 2)
    # the transformed end points u1, u2, each coordinate clipped to [-1, 1] (_clip, written out)
    u1x, u1y = (x1p - cpx) / r, (y1p - cpy) / r
    u2x, u2y = (-x1p - cpx) / r, (-y1p - cpy) / r
    u1x = -1.0 if u1x < -1.0 else (1.0 if u1x > 1.0 else u1x)
    u1y = -1.0 if u1y < -1.0 else (1.0 if u1y > 1.0 else u1y)
    u2x = -1.0 if u2x < -1.0 else (1.0 if u2x > 1.0 else u2x)
    u2y = -1.0 if u2y < -1.0 else (1.0 if u2y > 1.0 else u2y)
    return center, r, _svg_start_angle(u1x, u1y), _svg_sweep(u1x, u1y, u2x, u2y, bool(large_arc), bool(right))


def _clip(x: float) -> float:
    return -1.0 if x < -1.0 else (1.0 if x > 1.0 else x)


def _svg_start_angle(ux: float, uy: float) -> float:
    """Polar angle (degrees) of the transformed start point, svgpathtools' case analysis."""
    if uy > 0:
        return math.degrees(math.acos(ux))
    if uy < 0:
        return -math.degrees(math.acos(ux))
    return 0.0 if ux > 0 else 180.0


def _svg_sweep(u1x: float, u1y: float, u2x: float, u2y: float, large_arc: bool, sweep: bool) -> float:
    """Signed angular extent (degrees) between the transformed end points, svgpathtools' rules."""
    det = u1x * u2y - u1y * u2x
    cos = _clip(u1x * u2x + u1y * u2y)
    if det > 0:
        delta = math.degrees(math.acos(cos))
    elif det < 0:
        delta = -math.degrees(math.acos(cos))
    else:
        delta = 0.0 if u1x * u2x + u1y * u2y > 0 else 180.0
    if not sweep and delta >= 0:
        delta -= 360.0
    elif large_arc and delta <= 0:
        delta += 360.0
    return delta


def arc_angle(start: Point2, end: Point2, radius: float, large_arc: bool) -> float:
    """Unsigned subtended angle θ of the arc (GarmentCode's length formula of bottoms.md §2.1)."""
    return _arc_radius_angle(start, end, radius, large_arc)[1]


def _arc_radius_angle(start: Point2, end: Point2, radius: float, large_arc: bool) -> tuple[float, float]:
    """(r, θ) of GarmentCode's arc length r·θ: r = ``max(radius, chord / 2)`` and θ =
    ``2·asin(min(max(chord / (2r), -1), 1))`` (or 2π − that for the large arc); ``b if b > a
    else a`` is ``max(a, b)`` and ``b if b < a else a`` is ``min(a, b)``, without the calls."""
    chord = _hypot(end[0] - start[0], end[1] - start[1])  # norm(sub(end, start))
    half, r = chord / 2, float(radius)
    r = half if half > r else r
    ratio = chord / (2 * r)
    ratio = -1.0 if -1.0 > ratio else ratio
    ratio = 1.0 if 1.0 < ratio else ratio
    theta = 2 * math.asin(ratio)
    return r, (2 * math.pi - theta if large_arc else theta)


def arc_from_three_points(start: Point2, end: Point2, q: Point2) -> Curvature:
    """GarmentCode's "circle from three points" (bottoms.md §2.7): the arc from start to end through q."""
    x, y, z = complex(*start), complex(*q), complex(*end)
    if y == x:
        raise GeometryError("arc-collinear-points", qx=q[0], qy=q[1])
    w = (z - x) / (y - x)
    if w.imag == 0:
        raise GeometryError("arc-collinear-points", qx=q[0], qy=q[1])
    centre_shift = (x - y) * (w - abs(w) ** 2) / (2j * w.imag) - x
    radius = abs(centre_shift + x)
    mid = ((start[0] + end[0]) / 2, (start[1] + end[1]) / 2)
    large = norm(sub(q, mid)) > radius
    right = signed_angle(sub(q, start), sub(end, start)) > 0
    return Curvature.circle(radius, large, right)


# --------------------------------------------------------------------------------------
# Bézier helpers


def bezier_controls(start: Point2, end: Point2, curvature: Curvature) -> tuple[Point2, ...]:
    """Absolute control polygon [start, c1, (c2,) end] of a Bézier edge."""
    params = curvature.params
    # abs_point of each control, the chord vector taken once (the same operations)
    sx, sy = start[0], start[1]
    dx, dy = end[0] - sx, end[1] - sy
    if len(params) == 1:
        u, w = params[0]
        return (start, (sx + u * dx - w * dy, sy + u * dy + w * dx), end)
    if len(params) == 2:
        (u, w), (u2, w2) = params
        return (start, (sx + u * dx - w * dy, sy + u * dy + w * dx),
                (sx + u2 * dx - w2 * dy, sy + u2 * dy + w2 * dx), end)
    return (start, *(abs_point(start, end, p) for p in params), end)


def bezier_point(ctrl: Sequence[Point2], t: float) -> Point2:
    """Bernstein evaluation (quadratic or cubic) at t."""
    s = 1.0 - t
    if len(ctrl) == 3:
        a, b, c = s * s, 2 * s * t, t * t
        return (a * ctrl[0][0] + b * ctrl[1][0] + c * ctrl[2][0], a * ctrl[0][1] + b * ctrl[1][1] + c * ctrl[2][1])
    a, b, c, d = s * s * s, 3 * s * s * t, 3 * s * t * t, t * t * t
    return (
        a * ctrl[0][0] + b * ctrl[1][0] + c * ctrl[2][0] + d * ctrl[3][0],
        a * ctrl[0][1] + b * ctrl[1][1] + c * ctrl[2][1] + d * ctrl[3][1],
    )


def bezier_derivative(ctrl: Sequence[Point2], t: float) -> Point2:
    """dB/dt of a quadratic or cubic Bézier."""
    s = 1.0 - t
    if len(ctrl) == 3:
        d0, d1 = sub(ctrl[1], ctrl[0]), sub(ctrl[2], ctrl[1])
        return (2 * (s * d0[0] + t * d1[0]), 2 * (s * d0[1] + t * d1[1]))
    d0, d1, d2 = sub(ctrl[1], ctrl[0]), sub(ctrl[2], ctrl[1]), sub(ctrl[3], ctrl[2])
    a, b, c = 3 * s * s, 6 * s * t, 3 * t * t
    return (a * d0[0] + b * d1[0] + c * d2[0], a * d0[1] + b * d1[1] + c * d2[1])


def bezier_second_derivative(ctrl: Sequence[Point2], t: float) -> Point2:
    """d²B/dt² of a quadratic or cubic Bézier."""
    if len(ctrl) == 3:
        return (2 * (ctrl[0][0] - 2 * ctrl[1][0] + ctrl[2][0]), 2 * (ctrl[0][1] - 2 * ctrl[1][1] + ctrl[2][1]))
    s = 1.0 - t
    a0 = (ctrl[0][0] - 2 * ctrl[1][0] + ctrl[2][0], ctrl[0][1] - 2 * ctrl[1][1] + ctrl[2][1])
    a1 = (ctrl[1][0] - 2 * ctrl[2][0] + ctrl[3][0], ctrl[1][1] - 2 * ctrl[2][1] + ctrl[3][1])
    return (6 * (s * a0[0] + t * a1[0]), 6 * (s * a0[1] + t * a1[1]))


def quadratic_length(ctrl: Sequence[Point2], t0: float = 0.0, t1: float = 1.0) -> float:
    """svgpathtools' closed-form arc length of a quadratic Bézier over [t0, t1] (bottoms.md §2.1)."""
    p0, p1, p2 = ctrl
    a = (p0[0] - 2 * p1[0] + p2[0], p0[1] - 2 * p1[1] + p2[1])
    b = (2 * (p1[0] - p0[0]), 2 * (p1[1] - p0[1]))
    if norm(a) < 1e-12:
        return norm(b) * (t1 - t0)
    c2 = 4 * dot(a, a)
    c1 = 4 * dot(a, b)
    c0 = dot(b, b)
    beta = c1 / (2 * c2)
    gamma = c0 / c2 - beta * beta
    q0 = math.sqrt(max(c2 * t0 * t0 + c1 * t0 + c0, 0.0))
    q1 = math.sqrt(max(c2 * t1 * t1 + c1 * t1 + c0, 0.0))
    sc = math.sqrt(c2)
    num, den = sc * (t1 + beta) + q1, sc * (t0 + beta) + q0
    if num > 0 and den > 0 and abs(gamma) > 1e-15:
        value = 0.5 * ((t1 + beta) * q1 - (t0 + beta) * q0 + gamma * sc * math.log(num / den))
        if math.isfinite(value):
            return value
    # control point collinear with the chord: the log form breaks down; integrate instead,
    # split where the speed |b + 2at| is least: if the curve turns back on its line there the
    # speed has a kink, which Gauss-Legendre nodes can straddle without seeing
    speed = lambda t: norm(bezier_derivative(ctrl, t))  # noqa: E731 - a one-line integrand
    turn = -dot(a, b) / (2 * dot(a, a))
    if t0 < turn < t1:
        return _integrate(speed, t0, turn, LENGTH_TOL) + _integrate(speed, turn, t1, LENGTH_TOL)
    return _integrate(speed, t0, t1, LENGTH_TOL)


_GL_NODES = (
    (-0.9739065285171717, 0.0666713443086881),
    (-0.8650633666889845, 0.1494513491505806),
    (-0.6794095682990244, 0.2190863625159820),
    (-0.4333953941292472, 0.2692667193099963),
    (-0.1488743389816312, 0.2955242247147529),
    (0.1488743389816312, 0.2955242247147529),
    (0.4333953941292472, 0.2692667193099963),
    (0.6794095682990244, 0.2190863625159820),
    (0.8650633666889845, 0.1494513491505806),
    (0.9739065285171717, 0.0666713443086881),
)


def _gauss(f: Callable[[float], float], a: float, b: float) -> float:
    half, mid = (b - a) / 2, (a + b) / 2
    return half * sum(w * f(mid + half * x) for x, w in _GL_NODES)


def _integrate(f: Callable[[float], float], a: float, b: float, tol: float, depth: int = 0,
               whole: float | None = None) -> float:
    """Adaptive 10-point Gauss-Legendre: split until the two halves agree with the whole.
    ``whole`` is the rule over [a, b] when the caller has it already (a half of the level
    above): the same numbers as recomputing it, a third less work."""
    if whole is None:
        whole = _gauss(f, a, b)
        tol = _resolvable(tol, whole)
    mid = (a + b) / 2
    left, right = _gauss(f, a, mid), _gauss(f, mid, b)
    if abs(left + right - whole) <= tol or depth >= MAX_QUADRATURE_DEPTH:
        return left + right
    return _integrate(f, a, mid, tol / 2, depth + 1, left) + _integrate(f, mid, b, tol / 2, depth + 1, right)


def _resolvable(tol: float, estimate: float) -> float:
    """``tol``, or :data:`LENGTH_REL_TOL` of the length ``estimate`` where that is coarser (a
    NaN estimate keeps ``tol``): the split test of the rules' difference is then one that
    rounding lets pass on a curve of any size."""
    floor = LENGTH_REL_TOL * abs(estimate)
    return floor if floor > tol else tol


def _cubic_gauss(d: tuple[float, ...], a: float, b: float) -> float:
    """:func:`_gauss` of the speed |B'(t)| of a cubic whose control differences are
    ``d = (d0x, d0y, d1x, d1y, d2x, d2y)``: the same operations in the same order as
    ``norm(bezier_derivative(ctrl, t))`` at each node of :data:`_GL_NODES` (written out here,
    node by node, with its abscissa and weight), so the same bits, without the calls and the
    loop (the kernel's hottest code). ``3.0``, not ``3``: the same product (the int is
    converted exactly), by the float-by-float fast path. The nodes come in pairs ±x:
    ``mid + half·(−x)`` is ``mid − half·x`` exactly (a product's rounding is symmetric in
    sign, and subtracting is adding the negation), so each pair's ``half·x`` is taken once.
    The weighted values are added in node order as they come, which is what ``sum`` of them
    does (from ``0 + v0``, and ``0 + v0`` is ``v0``: a weighted speed is never ``-0.0``), with
    no tuple and no call."""
    d0x, d0y, d1x, d1y, d2x, d2y = d
    hypot = _hypot
    half, mid = (b - a) / 2, (a + b) / 2
    h0 = half * 0.9739065285171717
    h1 = half * 0.8650633666889845
    h2 = half * 0.6794095682990244
    h3 = half * 0.4333953941292472
    h4 = half * 0.1488743389816312
    t = mid - h0
    s = 1.0 - t
    p, q, r = 3.0 * s * s, 6.0 * s * t, 3.0 * t * t
    total = 0.0666713443086881 * hypot(p * d0x + q * d1x + r * d2x, p * d0y + q * d1y + r * d2y)
    t = mid - h1
    s = 1.0 - t
    p, q, r = 3.0 * s * s, 6.0 * s * t, 3.0 * t * t
    total += 0.1494513491505806 * hypot(p * d0x + q * d1x + r * d2x, p * d0y + q * d1y + r * d2y)
    t = mid - h2
    s = 1.0 - t
    p, q, r = 3.0 * s * s, 6.0 * s * t, 3.0 * t * t
    total += 0.2190863625159820 * hypot(p * d0x + q * d1x + r * d2x, p * d0y + q * d1y + r * d2y)
    t = mid - h3
    s = 1.0 - t
    p, q, r = 3.0 * s * s, 6.0 * s * t, 3.0 * t * t
    total += 0.2692667193099963 * hypot(p * d0x + q * d1x + r * d2x, p * d0y + q * d1y + r * d2y)
    t = mid - h4
    s = 1.0 - t
    p, q, r = 3.0 * s * s, 6.0 * s * t, 3.0 * t * t
    total += 0.2955242247147529 * hypot(p * d0x + q * d1x + r * d2x, p * d0y + q * d1y + r * d2y)
    t = mid + h4
    s = 1.0 - t
    p, q, r = 3.0 * s * s, 6.0 * s * t, 3.0 * t * t
    total += 0.2955242247147529 * hypot(p * d0x + q * d1x + r * d2x, p * d0y + q * d1y + r * d2y)
    t = mid + h3
    s = 1.0 - t
    p, q, r = 3.0 * s * s, 6.0 * s * t, 3.0 * t * t
    total += 0.2692667193099963 * hypot(p * d0x + q * d1x + r * d2x, p * d0y + q * d1y + r * d2y)
    t = mid + h2
    s = 1.0 - t
    p, q, r = 3.0 * s * s, 6.0 * s * t, 3.0 * t * t
    total += 0.2190863625159820 * hypot(p * d0x + q * d1x + r * d2x, p * d0y + q * d1y + r * d2y)
    t = mid + h1
    s = 1.0 - t
    p, q, r = 3.0 * s * s, 6.0 * s * t, 3.0 * t * t
    total += 0.1494513491505806 * hypot(p * d0x + q * d1x + r * d2x, p * d0y + q * d1y + r * d2y)
    t = mid + h0
    s = 1.0 - t
    p, q, r = 3.0 * s * s, 6.0 * s * t, 3.0 * t * t
    total += 0.0666713443086881 * hypot(p * d0x + q * d1x + r * d2x, p * d0y + q * d1y + r * d2y)
    return half * total


def _cubic_integrate(d: tuple[float, ...], a: float, b: float, tol: float, depth: int = 0,
                     whole: float | None = None) -> float:
    """:func:`_integrate` specialised to :func:`_cubic_gauss` (same splitting, same bits)."""
    if whole is None:
        whole = _cubic_gauss(d, a, b)
        floor = LENGTH_REL_TOL * abs(whole)  # _resolvable, written out in the hottest code
        if floor > tol:
            tol = floor
    mid = (a + b) / 2
    left, right = _cubic_gauss(d, a, mid), _cubic_gauss(d, mid, b)
    both = left + right
    if abs(both - whole) <= tol or depth >= MAX_QUADRATURE_DEPTH:
        return both
    return (_cubic_integrate(d, a, mid, tol / 2, depth + 1, left)
            + _cubic_integrate(d, mid, b, tol / 2, depth + 1, right))


def _cubic_integrate_from_zero(d: tuple[float, ...], b: float, tol: float, starts: dict) -> float:
    """:func:`_cubic_integrate` over [0, b], with the rules over [0, x] kept in ``starts`` (the
    curve's memo, :func:`_rules_from_zero`): Newton's iterates and the curve's total length
    integrate from 0 again and again, and an interval [0, x] of one call is often the whole or
    a left half of another's (t and t/2 when inverting at k/n and 2k/n). The same rule over
    the same interval is the same number, so the memo changes no bit."""
    whole = starts.get(b)
    if whole is None:
        whole = _remembered(starts, b, _cubic_gauss(d, 0.0, b))
    floor = LENGTH_REL_TOL * abs(whole)
    if floor > tol:
        tol = floor
    return _cubic_spine(d, b, tol, 0, whole, starts)


def _cubic_spine(d: tuple[float, ...], b: float, tol: float, depth: int, whole: float, starts: dict) -> float:
    """:func:`_cubic_integrate` ``(d, 0.0, b, tol, depth, whole)``, its left halves (which start at
    0 too) looked up in ``starts``. ``b / 2`` is ``(0.0 + b) / 2``: adding 0.0 changes no
    number but -0.0, and b is never zero (zero-length intervals are not integrated)."""
    mid = b / 2
    left = starts.get(mid)
    if left is None:
        left = _remembered(starts, mid, _cubic_gauss(d, 0.0, mid))
    right = _cubic_gauss(d, mid, b)
    both = left + right
    if abs(both - whole) <= tol or depth >= MAX_QUADRATURE_DEPTH:
        return both
    return (_cubic_spine(d, mid, tol / 2, depth + 1, left, starts)
            + _cubic_integrate(d, mid, b, tol / 2, depth + 1, right))


def _remembered(starts: dict, end: float, rule: float) -> float:
    if len(starts) >= _CACHE_LIMIT:
        starts.clear()
    starts[end] = rule
    return rule


def _rules_from_zero(d: tuple[float, ...]) -> dict | None:
    """The memo of rules over [0, x] of the cubic with control differences ``d``, for one
    compile; None unless the differences are floats (numpy scalars compare and hash as the
    floats they equal but compute numpy scalars: a memo shared with them would hand a caller
    the other type). Callers use it only for float ends, for the same reason."""
    if {*map(type, d)} != _FLOAT_ONLY:
        return None
    starts = _STARTS.get(d)
    if starts is None:
        if len(_STARTS) >= _CACHE_LIMIT:
            _STARTS.clear()
        starts = _STARTS[d] = {}
    return starts


#: A local minimum of the speed narrower than this (in t: the speed over its curvature there)
#: is a (near-)cusp: a kink or a needle-thin dip, which the ten nodes of both levels of the
#: adaptive rule can straddle, so that they agree on a wrong value (a curve that runs back
#: along its chord lost 7e-6 of its length that way). Lengths are integrated piecewise between
#: such points. Wider dips are resolved by the plain rule (3,000 random cubics agree with the
#: piecewise integral to 5e-16), and curves without a narrow one keep its bits.
_CUSP_WIDTH = 1e-3


def _cubic_cusps(d: tuple[float, ...]) -> tuple[float, ...]:
    """Parameters in (0, 1) of the cubic's near-cusps (see :data:`_CUSP_WIDTH`).

    With B'(t)/3 = A t² + 2B t + C, the speed's critical points are the roots of the cubic
    g(t) = (A t² + 2B t + C)·(A t + B); g is monotone between the roots of g', so each sign
    change from - to + (a minimum) is found by bisection."""
    cached = _CUSPS.get(d)
    if cached is not None:
        return cached
    d0x, d0y, d1x, d1y, d2x, d2y = d
    ax, ay = d0x - 2 * d1x + d2x, d0y - 2 * d1y + d2y
    bx, by = d1x - d0x, d1y - d0y
    k3, k2 = ax * ax + ay * ay, 3 * (ax * bx + ay * by)
    k1, k0 = 2 * (bx * bx + by * by) + ax * d0x + ay * d0y, bx * d0x + by * d0y

    def g(t: float) -> float:
        return ((k3 * t + k2) * t + k1) * t + k0

    def width(t: float) -> float:  # |B'| / |B''| at t
        speed = math.hypot((ax * t + 2 * bx) * t + d0x, (ay * t + 2 * by) * t + d0y)
        bend = math.hypot(ax * t + bx, ay * t + by)
        return speed / (2 * bend) if bend > 0 else math.inf

    knots = [0.0, *sorted(r for r in _quadratic_roots(3 * k3, 2 * k2, k1) if 0 < r < 1), 1.0]
    cusps = []
    for lo, hi in zip(knots, knots[1:]):
        if not g(lo) < 0 < g(hi):
            continue
        for _ in range(60):  # bisection on g, its Horner form written out
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if ((k3 * mid + k2) * mid + k1) * mid + k0 < 0 else (lo, mid)
        t = (lo + hi) / 2
        if width(t) < _CUSP_WIDTH:
            cusps.append(t)
    result = tuple(cusps)
    if len(_CUSPS) >= _CACHE_LIMIT:
        _CUSPS.clear()
    _CUSPS[d] = result
    return result


def _quadratic_roots(a: float, b: float, c: float) -> tuple[float, ...]:
    """Real roots of a t² + b t + c (of b t + c when a is 0)."""
    if a == 0:
        return () if b == 0 else (-c / b,)
    disc = b * b - 4 * a * c
    if disc < 0:
        return ()
    q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
    return (q / a, c / q) if q != 0 else (0.0,)


def _cubic_differences(ctrl: Sequence[Point2]) -> tuple[float, ...]:
    c0, c1, c2, c3 = ctrl
    return (c1[0] - c0[0], c1[1] - c0[1], c2[0] - c1[0], c2[1] - c1[1], c3[0] - c2[0], c3[1] - c2[1])


_hypot = math.hypot

#: Memo of cubic arc lengths by (controls, t0, t1), emptied per compile (:func:`clear_caches`).
#: Keys compare by value: a length does not depend on the sign of a zero coordinate, and an
#: int control equals its float in every operation above, so equal keys give equal bits.
_LENGTHS: dict[tuple, float] = {}
#: Memo of :func:`sample_edge` results, keyed by the ``repr`` of the inputs (points can carry
#: the sign of a zero, so only identical inputs share an entry).
_SAMPLES: dict[tuple, tuple[Point2, ...]] = {}
#: Memo of :func:`_cubic_cusps` by control differences.
_CUSPS: dict[tuple, tuple[float, ...]] = {}
#: Memo of the ten-point rules over [0, x] of each cubic (by control differences), by x.
_STARTS: dict[tuple, dict[float, float]] = {}
_CACHE_LIMIT = 200_000


#: Memos of other runtime modules that live for one compile, as this module's do
#: (:func:`per_compile_memo`).
_MEMOS: list[dict] = []


def per_compile_memo() -> dict:
    """A dict that :func:`clear_caches` empties with this module's memos: results of pure
    functions are kept for one compile only, so memory stays bounded by what one compile makes."""
    memo: dict = {}
    _MEMOS.append(memo)
    return memo


def clear_caches() -> None:
    """Forget memoised lengths and samples (the compiler calls this once per compile)."""
    _LENGTHS.clear()
    _SAMPLES.clear()
    _PARAMS.clear()
    _CUSPS.clear()
    _STARTS.clear()
    for memo in _MEMOS:
        memo.clear()


def _cubic_length(ctrl: Sequence[Point2], t0: float, t1: float) -> float:
    key = (ctrl[0], ctrl[1], ctrl[2], ctrl[3], t0, t1)
    try:
        value = _LENGTHS.get(key)
    except TypeError:  # end points given as lists (any sequence of two numbers is a point)
        key = (*map(tuple, ctrl), t0, t1)
        value = _LENGTHS.get(key)
    if value is None:
        d = _cubic_differences(ctrl)
        knots = [t0, *(t for t in _cubic_cusps(d) if t0 < t < t1), t1]
        if len(knots) > 2:
            value = sum(_cubic_integrate(d, a, b, LENGTH_TOL) for a, b in zip(knots, knots[1:]))
        elif t0 == 0 and type(t0) is float and type(t1) is float \
                and (starts := _rules_from_zero(d)) is not None:  # -0.0 computes as 0.0 here
            value = _cubic_integrate_from_zero(d, t1, LENGTH_TOL, starts)
        else:
            value = _cubic_integrate(d, t0, t1, LENGTH_TOL)
        if len(_LENGTHS) >= _CACHE_LIMIT:
            _LENGTHS.clear()
        _LENGTHS[key] = value
    return value


def bezier_length(ctrl: Sequence[Point2], t0: float = 0.0, t1: float = 1.0) -> float:
    """Arc length of a quadratic (closed form) or cubic (quadrature to ~1e-12, see
    :data:`LENGTH_REL_TOL`) over [t0, t1]."""
    if t1 == t0:
        return 0.0
    if len(ctrl) == 3:
        return quadratic_length(ctrl, t0, t1)
    return _cubic_length(ctrl, t0, t1)


# --------------------------------------------------------------------------------------
# edges given as (start, end, curvature)


def _check_curvature(curvature: Curvature | None) -> None:
    if curvature is not None and curvature.kind not in ("quadratic", "cubic", "circle"):
        raise GeometryError("unknown-curve-kind", kind=curvature.kind)


def edge_point(start: Point2, end: Point2, curvature: Curvature | None, t: float) -> Point2:
    """Point of the edge at parameter t (line: linear; arc: angle-linear as svgpathtools,
    exact ends at t = 0 and 1; Bézier: Bernstein with absolute controls). t outside [0, 1]
    extrapolates with the same formula (GarmentCode's cut placement relies on it)."""
    if curvature is None:
        return (start[0] + t * (end[0] - start[0]), start[1] + t * (end[1] - start[1]))  # lerp_point
    kind = curvature.kind
    if kind == "circle":
        if t == 0:
            return (float(start[0]), float(start[1]))
        if t == 1:
            return (float(end[0]), float(end[1]))
        centre, r, theta, delta = _svg_arc(start, end, *curvature.params)
        angle = math.radians(theta + t * delta)
        return (r * math.cos(angle) + centre[0], r * math.sin(angle) + centre[1])
    if kind != "quadratic" and kind != "cubic":
        raise GeometryError("unknown-curve-kind", kind=kind)  # _check_curvature's refusal
    return bezier_point(bezier_controls(start, end, curvature), t)


def edge_derivative(start: Point2, end: Point2, curvature: Curvature | None, t: float) -> Point2:
    """dP/dt of the edge at parameter t."""
    _check_curvature(curvature)
    if curvature is None:
        return sub(end, start)
    if curvature.kind == "circle":
        _, r, phi0, sweep = circle_geometry(start, end, *curvature.params)
        angle = phi0 + t * sweep
        return (-r * sweep * math.sin(angle), r * sweep * math.cos(angle))
    return bezier_derivative(bezier_controls(start, end, curvature), t)


def edge_tangent(start: Point2, end: Point2, curvature: Curvature | None, t: float) -> Point2:
    """Unit tangent of the edge at parameter t (direction of travel)."""
    d = edge_derivative(start, end, curvature, t)
    n = norm(d)
    if n == 0:
        raise GeometryError("tangent-undefined", t=t)
    return (d[0] / n, d[1] / n)


def edge_length(start: Point2, end: Point2, curvature: Curvature | None) -> float:
    """Length of the edge: chord, r·θ for arcs (bottoms.md §2.1), exact arc length for Béziers."""
    if curvature is None:
        return _hypot(end[0] - start[0], end[1] - start[1])  # norm(sub(end, start))
    kind = curvature.kind
    if kind == "circle":
        radius, large, _ = curvature.params
        r, theta = _arc_radius_angle(start, end, radius, large)
        return r * theta
    if kind != "quadratic" and kind != "cubic":
        raise GeometryError("unknown-curve-kind", kind=kind)  # _check_curvature's refusal
    return bezier_length(bezier_controls(start, end, curvature))


def edge_length_between(start: Point2, end: Point2, curvature: Curvature | None, t0: float, t1: float) -> float:
    """Arc length of the edge between parameters t0 ≤ t1."""
    _check_curvature(curvature)
    if curvature is None or curvature.kind == "circle":
        return (t1 - t0) * edge_length(start, end, curvature)
    return bezier_length(bezier_controls(start, end, curvature), t0, t1)


def edge_inverse_length(start: Point2, end: Point2, curvature: Curvature | None, s: float) -> float:
    """GarmentCode's "ilength": the parameter where the arc length from the start equals s.
    Exactly 0 for s = 0 and 1 for s = length; GeometryError outside [0, length]."""
    return _inverse_length(start, end, curvature, s, edge_length(start, end, curvature))


def _inverse_length(start: Point2, end: Point2, curvature: Curvature | None, s: float, total: float) -> float:
    if s == 0:
        return 0.0
    if s == total:
        return 1.0
    if s < 0 or s > total:
        raise GeometryError("length-outside-edge", length=s, edge_length=total)
    if curvature is None or curvature.kind == "circle":
        return s / total
    ctrl = bezier_controls(start, end, curvature)
    return _invert_length(ctrl, s, total)


def _invert_length(ctrl: Sequence[Point2], s: float, total: float, curve: tuple | None = None) -> float:
    """Safeguarded Newton on L(t) − s = 0 (monotone L), bracketed by bisection. ``curve`` is
    :func:`_length_functions` of ``ctrl`` where the caller inverts the same curve again."""
    length_to, speed_at = _length_functions(ctrl) if curve is None else curve
    tol = _resolvable(ILENGTH_TOL, total)
    lo, hi = 0.0, 1.0
    t = s / total
    for _ in range(100):
        err = length_to(t) - s
        if abs(err) <= tol:
            return t
        if err > 0:
            hi = t
        else:
            lo = t
        speed = speed_at(t)
        step = t - err / speed if speed > 0 else -1.0
        t = step if lo < step < hi else (lo + hi) / 2
        if hi - lo < 1e-16:
            return t
    return t


def _length_functions(ctrl: Sequence[Point2]) -> tuple[Callable[[float], float], Callable[[float], float]]:
    """``t -> bezier_length(ctrl, 0.0, t)`` and ``t -> norm(bezier_derivative(ctrl, t))`` of a
    quadratic or cubic, with what does not depend on t computed once (the same operations on
    the same numbers, so the same bits): Newton asks for both at every iterate."""
    if len(ctrl) == 4:
        return _cubic_length_to(ctrl), _cubic_speed(ctrl)
    return _quadratic_length_to(ctrl), _quadratic_speed(ctrl)


def _cubic_length_to(ctrl: Sequence[Point2]) -> Callable[[float], float]:
    """:func:`bezier_length` ``(ctrl, 0.0, t)`` of a cubic (the branches of :func:`_cubic_length`,
    unmemoised: Newton's iterates are new parameters)."""
    d = _cubic_differences(ctrl)
    cusps = _cubic_cusps(d)
    starts = _rules_from_zero(d)

    def length_to(t: float) -> float:
        if t == 0.0:
            return 0.0
        inside = [c for c in cusps if 0.0 < c < t] if cusps else cusps
        if not inside:
            if starts is not None and type(t) is float:
                return _cubic_integrate_from_zero(d, t, LENGTH_TOL, starts)
            return _cubic_integrate(d, 0.0, t, LENGTH_TOL)
        knots = [0.0, *inside, t]
        return sum(_cubic_integrate(d, a, b, LENGTH_TOL) for a, b in zip(knots, knots[1:]))

    return length_to


def _quadratic_length_to(ctrl: Sequence[Point2]) -> Callable[[float], float]:
    """:func:`quadratic_length` ``(ctrl, 0.0, t)`` with the terms of t0 = 0 computed once; where the
    closed form does not apply the integral is :func:`quadratic_length`'s own."""
    p0, p1, p2 = ctrl
    a = (p0[0] - 2 * p1[0] + p2[0], p0[1] - 2 * p1[1] + p2[1])
    b = (2 * (p1[0] - p0[0]), 2 * (p1[1] - p0[1]))
    if norm(a) < 1e-12:
        chord_speed = norm(b)
        return lambda t: 0.0 if t == 0.0 else chord_speed * (t - 0.0)
    c2 = 4 * dot(a, a)
    c1 = 4 * dot(a, b)
    c0 = dot(b, b)
    beta = c1 / (2 * c2)
    gamma = c0 / c2 - beta * beta
    q0 = math.sqrt(max(c2 * 0.0 * 0.0 + c1 * 0.0 + c0, 0.0))
    sc = math.sqrt(c2)
    den = sc * (0.0 + beta) + q0
    start_term = (0.0 + beta) * q0
    gamma_sc = gamma * sc
    closed = den > 0 and abs(gamma) > 1e-15
    sqrt, log, isfinite = math.sqrt, math.log, math.isfinite

    def length_to(t: float) -> float:
        if t == 0.0:
            return 0.0
        q1 = sqrt(max(c2 * t * t + c1 * t + c0, 0.0))
        num = sc * (t + beta) + q1
        if closed and num > 0:
            value = 0.5 * ((t + beta) * q1 - start_term + gamma_sc * log(num / den))
            if isfinite(value):
                return value
        return quadratic_length(ctrl, 0.0, t)

    return length_to


def _quadratic_speed(ctrl: Sequence[Point2]) -> Callable[[float], float]:
    """``norm(bezier_derivative(ctrl, t))`` of a quadratic with the differences taken once."""
    d0x, d0y = ctrl[1][0] - ctrl[0][0], ctrl[1][1] - ctrl[0][1]
    d1x, d1y = ctrl[2][0] - ctrl[1][0], ctrl[2][1] - ctrl[1][1]

    def speed(t: float) -> float:
        s = 1.0 - t
        return _hypot(2 * (s * d0x + t * d1x), 2 * (s * d0y + t * d1y))

    return speed


def _cubic_speed(ctrl: Sequence[Point2]) -> Callable[[float], float]:
    """``norm(bezier_derivative(ctrl, t))`` of a cubic with the differences taken once."""
    d0x, d0y, d1x, d1y, d2x, d2y = _cubic_differences(ctrl)

    def speed(t: float) -> float:
        s = 1.0 - t
        a = 3.0 * s * s
        b = 6.0 * s * t
        c = 3.0 * t * t
        return _hypot(a * d0x + b * d1x + c * d2x, a * d0y + b * d1y + c * d2y)

    return speed


def sample_edge(
    start: Point2, end: Point2, curvature: Curvature | None, n: int, *, by_length: bool = False
) -> tuple[Point2, ...]:
    """n+1 points from start to end inclusive along the true curve, uniform in the curve
    parameter (angle for arcs) or, with ``by_length``, uniform in arc length."""
    if n < 1:
        raise GeometryError("sample-count-too-small", n=n)
    if curvature is None:
        sx, sy, dx, dy = start[0], start[1], end[0] - start[0], end[1] - start[1]
        points = [(sx + t * dx, sy + t * dy) for t in [k / n for k in range(n + 1)]]  # lerp_point
        points[0], points[-1] = (float(start[0]), float(start[1])), (float(end[0]), float(end[1]))
        return tuple(points)
    key = (_sample_key(start, end, curvature), n, by_length)
    points = _SAMPLES.get(key)
    if points is None:
        points = _sample_curve(start, end, curvature, n, by_length)
        if len(_SAMPLES) >= _CACHE_LIMIT:
            _SAMPLES.clear()
        _SAMPLES[key] = points
    return points


_SIGNS = (1.0,) * 8
_FLOAT_ONLY = {float}


def _sample_key(start: Point2, end: Point2, curvature: Curvature) -> tuple | str:
    """What the samples of a curve depend on, exactly: the numbers, with the sign of each where
    one is zero (so that 0.0 and -0.0 differ: equal floats of equal sign have the same bits),
    the kind and the arc's flags. Anything else (ints, numpy scalars, parameters not of the kind's shape) is
    keyed by the ``repr`` of the inputs, which keeps types apart too (and costs some twenty
    times as much)."""
    kind, params = curvature.kind, curvature.params
    try:
        corners = (start[0], start[1], end[0], end[1])
        if kind == "circle":
            radius, large, right = params
            numbers, flags = (*corners, radius), (large, right)
        elif kind == "cubic":
            (u, w), (u2, w2) = params
            numbers, flags = (*corners, u, w, u2, w2), ()
        elif kind == "quadratic":
            ((u, w),) = params
            numbers, flags = (*corners, u, w), ()
        else:
            numbers = ()
    except (TypeError, ValueError, IndexError):
        numbers = ()
    if not numbers or {*map(type, numbers)} != _FLOAT_ONLY:
        return repr((start, end, kind, params))
    signs = tuple(map(math.copysign, _SIGNS, numbers)) if 0.0 in numbers else None  # a zero's sign is not in its value
    return (kind, numbers, signs, flags)


def _sample_curve(start: Point2, end: Point2, curvature: Curvature, n: int, by_length: bool
                  ) -> tuple[Point2, ...]:
    """:func:`sample_edge` of a curve: the points :func:`edge_point` gives at the same
    parameters, with the arc (or the control polygon) set up once instead of per point."""
    _check_curvature(curvature)
    if curvature.kind == "circle":
        return _sample_arc(start, end, curvature, n)
    ctrl = bezier_controls(start, end, curvature)
    ts = _length_params(ctrl, n) if by_length else [k / n for k in range(n + 1)]
    points = [bezier_point(ctrl, t) for t in ts]
    points[0], points[-1] = (float(start[0]), float(start[1])), (float(end[0]), float(end[1]))
    return tuple(points)


#: ``math.radians(x)`` is ``x * (pi / 180)`` in CPython, the same product bit for bit
_RADIANS_PER_DEGREE = math.pi / 180.0


def _sample_arc(start: Point2, end: Point2, curvature: Curvature, n: int) -> tuple[Point2, ...]:
    """The n+1 points of an arc at parameters k/n, as :func:`edge_point` computes each one
    (angle-linear from the same set-up, the same operations in the same order), with the
    exact ends; the set-up is made once and only the n-1 inner points are computed (an arc
    of one segment needs no set-up: edge_point never makes it for the ends)."""
    first, last = (float(start[0]), float(start[1])), (float(end[0]), float(end[1]))
    if n == 1:
        return (first, last)
    (cx, cy), r, theta, delta = _svg_arc(start, end, *curvature.params)
    cos, sin, per_degree = math.cos, math.sin, _RADIANS_PER_DEGREE
    angles = [(theta + k / n * delta) * per_degree for k in range(1, n)]
    return (first, *[(r * cos(a) + cx, r * sin(a) + cy) for a in angles], last)


def arc_setup(start: Point2, end: Point2, curvature: Curvature) -> tuple[Point2, float, float, float]:
    """What :func:`sample_edge` computes an arc's points from: (centre, radius, start angle,
    signed sweep), the angles in degrees; the point at parameter t is at the angle
    ``(start + t * sweep) * (pi / 180)`` radians (validation samples many arcs at once)."""
    return _svg_arc(start, end, *curvature.params)


#: Memo of arc-length-uniform parameters by curve shape (see :func:`_shape_key`), per compile.
_PARAMS: dict[tuple, tuple[float, ...]] = {}


def _shape_key(ctrl: Sequence[Point2]) -> tuple:
    """What the arc length L(t) of a Bézier depends on, up to mirroring.

    A cubic's L(t) is computed from the control differences only, and negating every x (or
    every y) difference negates each sum of products exactly (IEEE rounding is symmetric) and
    leaves hypot unchanged: a curve and its mirror image get the same parameters, bit for bit.
    The x and y differences are turned so that the first non-zero one is positive. A
    quadratic's L(t) is computed from a = p0 − 2·p1 + p2 and b = 2·(p1 − p0) (closed form) and
    from the differences p1 − p0, p2 − p1 (speed, and the quadrature fallback), through dot
    products and hypot only: the same symmetry holds for the four of them together."""
    if len(ctrl) == 3:
        p0, p1, p2 = ctrl
        xs = (p0[0] - 2 * p1[0] + p2[0], 2 * (p1[0] - p0[0]), p1[0] - p0[0], p2[0] - p1[0])
        ys = (p0[1] - 2 * p1[1] + p2[1], 2 * (p1[1] - p0[1]), p1[1] - p0[1], p2[1] - p1[1])
        if (xs[0] or xs[1] or xs[2] or xs[3]) < 0:
            xs = tuple(-x for x in xs)
        if (ys[0] or ys[1] or ys[2] or ys[3]) < 0:
            ys = tuple(-y for y in ys)
        return ("quadratic", xs, ys)
    d0x, d0y, d1x, d1y, d2x, d2y = _cubic_differences(ctrl)
    if (d0x or d1x or d2x) < 0:
        d0x, d1x, d2x = -d0x, -d1x, -d2x
    if (d0y or d1y or d2y) < 0:
        d0y, d1y, d2y = -d0y, -d1y, -d2y
    return ("cubic", d0x, d0y, d1x, d1y, d2x, d2y)


def _length_params(ctrl: Sequence[Point2], n: int) -> list[float]:
    """Parameters 0, t_1 .. t_{n-1}, 1 where the arc length is k/n of the total (ilength)."""
    key = (_shape_key(ctrl), n)
    cached = _PARAMS.get(key)
    if cached is None:
        total = bezier_length(ctrl)
        curve = _length_functions(ctrl)
        cached = (0.0, *(_ctrl_inverse_length(ctrl, total * k / n, total, curve) for k in range(1, n)), 1.0)
        if len(_PARAMS) >= _CACHE_LIMIT:
            _PARAMS.clear()
        _PARAMS[key] = cached
    return list(cached)


def _ctrl_inverse_length(ctrl: Sequence[Point2], s: float, total: float, curve: tuple | None = None) -> float:
    """:func:`_inverse_length` of a Bézier given by its controls (same branches); ``curve`` as
    for :func:`_invert_length`."""
    if s == 0:
        return 0.0
    if s == total:
        return 1.0
    if s < 0 or s > total:
        raise GeometryError("length-outside-edge", length=s, edge_length=total)
    return _invert_length(ctrl, s, total, curve)


# --------------------------------------------------------------------------------------
# rotations (intrinsic XYZ Euler angles in degrees, scipy's quaternion conventions)

Quat = tuple[float, float, float, float]  # scalar last: (x, y, z, w)


def _quat_mul(p: Quat, q: Quat) -> Quat:
    """Hamilton product p·q (scalar last), as scipy composes rotations."""
    p0, p1, p2, p3 = p
    q0, q1, q2, q3 = q
    cx = p1 * q2 - p2 * q1
    cy = p2 * q0 - p0 * q2
    cz = p0 * q1 - p1 * q0
    return (
        p3 * q0 + q3 * p0 + cx,
        p3 * q1 + q3 * p1 + cy,
        p3 * q2 + q3 * p2 + cz,
        p3 * q3 - p0 * q0 - p1 * q1 - p2 * q2,
    )


def _axis_quat(axis: int, angle_rad: float) -> Quat:
    half = angle_rad / 2
    if axis == 0:
        return (math.sin(half), 0.0, 0.0, math.cos(half))
    if axis == 1:
        return (0.0, math.sin(half), 0.0, math.cos(half))
    return (0.0, 0.0, math.sin(half), math.cos(half))


def quat_to_matrix(q: Quat) -> Matrix3:
    """Rotation matrix of a unit quaternion (scalar last)."""
    x, y, z, w = q
    x2, y2, z2, w2 = x * x, y * y, z * z, w * w
    xy, zw, xz, yw, yz, xw = x * y, z * w, x * z, y * w, y * z, x * w
    return (  # 2.0, not 2: the same product (the int is converted exactly), by the float fast path
        (x2 - y2 - z2 + w2, 2.0 * (xy - zw), 2.0 * (xz + yw)),
        (2.0 * (xy + zw), -x2 + y2 - z2 + w2, 2.0 * (yz - xw)),
        (2.0 * (xz - yw), 2.0 * (yz + xw), -x2 - y2 + z2 + w2),
    )


def matrix_to_quat(m: Sequence[Sequence[float]]) -> Quat:
    """Unit quaternion of a rotation matrix (Shepperd's method, scipy's branch choice)."""
    trace = m[0][0] + m[1][1] + m[2][2]
    decision = (m[0][0], m[1][1], m[2][2], trace)
    choice = max(range(4), key=lambda i: (decision[i], -i))
    q = [0.0, 0.0, 0.0, 0.0]
    if choice != 3:
        i = choice
        j, k = (i + 1) % 3, (i + 2) % 3
        q[i] = 1 - trace + 2 * m[i][i]
        q[j] = m[j][i] + m[i][j]
        q[k] = m[k][i] + m[i][k]
        q[3] = m[k][j] - m[j][k]
    else:
        q = [m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1], 1 + trace]
    q0, q1, q2, q3 = q
    n = math.sqrt(sum((q0 * q0, q1 * q1, q2 * q2, q3 * q3)))  # a tuple's sum: the same additions
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


def euler_xyz_quat(rx: float, ry: float, rz: float) -> Quat:
    """Quaternion of intrinsic XYZ Euler angles (degrees): qx·qy·qz."""
    qx = _axis_quat(0, math.radians(rx))
    qy = _axis_quat(1, math.radians(ry))
    qz = _axis_quat(2, math.radians(rz))
    return _quat_mul(_quat_mul(qx, qy), qz)


def euler_xyz_to_matrix(rx: float, ry: float, rz: float) -> Matrix3:
    """R = Rx(rx)·Ry(ry)·Rz(rz) for angles in degrees (scipy ``from_euler('XYZ', degrees=True)``)."""
    return quat_to_matrix(euler_xyz_quat(rx, ry, rz))


def _wrap(angle: float) -> float:
    """scipy's (Cython backend) wrap into [-π, π]: a single conditional ±2π, so that ±π and
    -0.0 survive unchanged (identity -> -0.0, y-rotation 107.03° -> (-180, 72.97, 180))."""
    if angle < -math.pi:
        return angle + 2 * math.pi
    if angle > math.pi:
        return angle - 2 * math.pi
    return angle


def matrix_to_euler_xyz(m: Sequence[Sequence[float]]) -> tuple[float, float, float]:
    """Intrinsic XYZ Euler angles (degrees) of a rotation matrix, extracted exactly as scipy
    1.17's ``as_euler('XYZ')`` does for numpy input (bottoms.md §10.3): identity -> (-0.0, 0.0, 0.0)."""
    x, y, z, w = matrix_to_quat(m)
    alpha, beta, gamma, delta = w - y, z - x, y + w, -x - z
    half_sum = math.atan2(beta, alpha)
    half_diff = math.atan2(delta, gamma)
    # libm's hypot (numpy), not Python's correctly rounded math.hypot: scipy's bits differ otherwise
    theta2 = 2 * math.atan2(float(np.hypot(gamma, delta)), float(np.hypot(alpha, beta)))
    if abs(theta2) <= 1e-7:
        a, c = -2 * half_sum, 0.0
    elif abs(theta2 - math.pi) <= 1e-7:
        a, c = -2 * half_diff, 0.0
    else:
        a, c = -(half_sum + half_diff), half_sum - half_diff
    b = theta2 - math.pi / 2
    return tuple(math.degrees(_wrap(v)) for v in (a, b, c))  # type: ignore[return-value]


def matmul3(a: Sequence[Sequence[float]], b: Sequence[Sequence[float]]) -> Matrix3:
    """3×3 matrix product a·b: entry (i, j) is ``sum((a_i0·b_0j, a_i1·b_1j, a_i2·b_2j))``,
    written out entry by entry (the same products and the same ``sum``, without the loops)."""
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = a
    (b00, b01, b02), (b10, b11, b12), (b20, b21, b22) = b
    return (
        (sum((a00 * b00, a01 * b10, a02 * b20)), sum((a00 * b01, a01 * b11, a02 * b21)),
         sum((a00 * b02, a01 * b12, a02 * b22))),
        (sum((a10 * b00, a11 * b10, a12 * b20)), sum((a10 * b01, a11 * b11, a12 * b21)),
         sum((a10 * b02, a11 * b12, a12 * b22))),
        (sum((a20 * b00, a21 * b10, a22 * b20)), sum((a20 * b01, a21 * b11, a22 * b21)),
         sum((a20 * b02, a21 * b12, a22 * b22))),
    )


def apply3(m: Sequence[Sequence[float]], v: Sequence[float]) -> tuple[float, float, float]:
    """m·v for a 3×3 matrix and a 3-vector."""
    x, y, z = v
    m0, m1, m2 = m
    return (m0[0] * x + m0[1] * y + m0[2] * z, m1[0] * x + m1[1] * y + m1[2] * z, m2[0] * x + m2[1] * y + m2[2] * z)
