"""Measuring the neck, the shoulders and the arms of a body mesh (Y up, facing +Z, metres).

:func:`d2gc.sim.bodymesh.measure_body` measures the height and the torso girths by horizontal
slices; this module adds the measurements that live on the arms and the neck, found from the
geometry alone (no vertex indices), so they work on any body mesh:

* the **arm line** of each side: centroids of the arm's cross-sections by planes x = const
  beyond the shoulder, fitted by a line;
* the **shoulder point** (GarmentCode's ``shoulder_left/right``): where the top outline (front
  view) of the sloping shoulder line turns 1.5 times steeper, rounding over the arm;
* the **wrist**: the narrowest cross-section perpendicular to the arm line on the distal part of
  the arm (the forearm tapers into it, the hand widens after it);
* the **neck**: the narrowest horizontal girth between the shoulders and the head;
* ``arm_length`` is the straight distance shoulder point -> wrist centre, ``arm_pose_angle``
  the angle of that line below the horizontal, ``shoulder_w`` the distance between the two
  shoulder points; a measurement with two sides is averaged over both.

A mesh whose arms or neck cannot be found gets NaN for the limb measurements. The shoulder
point needs the arms held well down (an A-pose; at 10 degrees the outline has no turn to find).

GarmentCode measures with fixed landmark vertices of its body model; ``docs/drape.md`` says how,
and lists how far these definitions land from GarmentCode's own numbers on ``mean_all.obj``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from d2gc.sim.bodymesh import BodyMesh, hull_perimeter, measure_body, slice_loops

TORSO_MEASUREMENTS = ("height", "bust", "underbust", "waist", "hips", "leg_circ")
LIMB_MEASUREMENTS = ("neck_w", "wrist", "arm_length", "shoulder_w", "arm_pose_angle")
SIDES = {"left": 1.0, "right": -1.0}  # sign of x on that side of the body

_STEP_M = 0.005
# The neck is searched between these fractions of the body height (shoulders ~0.82, chin ~0.88).
NECK_WINDOW = (0.80, 0.89)
# The arm line is fitted over this part of the reach (shoulder to fingertip), clear of both ends.
ARM_LINE_SPAN = (0.20, 0.60)
# Vertices this close (metres) to the arm line belong to the arm (the hand included).
ARM_RADIUS_M = 0.10
# The wrist is searched over this part of the reach: past the forearm's bulk, before the palm.
WRIST_SPAN = (0.62, 0.85)
# The shoulder outline is fitted this far (metres) out from the side of the neck.
SHOULDER_FIT_M = (0.01, 0.25)
# The shoulder ends where the outline gets this many times steeper than the shoulder line,
# searched from this far inside the middle of the deltoid's round (metres).
STEEPER_BY = 1.5
ROUND_HALF_WIDTH_M = 0.03


class _NotFound(Exception):
    """The geometry searched for (an arm, a shoulder outline) is not where a body has it."""


@dataclass(frozen=True)
class ArmGeometry:
    """One arm, in metres: where its measurements were taken (for checks and pictures)."""

    side: str
    shoulder: np.ndarray  # (3,) shoulder point on the top outline
    wrist: np.ndarray  # (3,) centre of the wrist cross-section
    axis: np.ndarray  # (3,) unit direction of the arm line, shoulder -> hand
    wrist_girth: float

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.wrist - self.shoulder))

    @property
    def pose_angle(self) -> float:
        """Degrees the shoulder -> wrist line hangs below the horizontal (GarmentCode's arm_pose_angle)."""
        d = self.wrist - self.shoulder
        return float(np.degrees(np.arctan2(-d[1], np.hypot(d[0], d[2]))))


def plane_frame(normal) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(u, n, w): a right-handed orthonormal frame whose second axis is the plane normal."""
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    seed = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    u = seed - n * (seed @ n)
    u /= np.linalg.norm(u)
    return u, n, np.cross(u, n)


def plane_loops(body: BodyMesh, origin, normal) -> list[np.ndarray]:
    """The closed curves where the plane through ``origin`` with ``normal`` cuts the mesh, as
    (k, 3) world points: the mesh is turned so that the normal is +Y and sliced horizontally."""
    origin = np.asarray(origin, dtype=float)
    u, n, w = plane_frame(normal)
    d = body.vertices - origin
    local = BodyMesh(np.stack([d @ u, d @ n, d @ w], axis=1), body.triangles, body.source)
    return [origin + p[:, :1] * u + p[:, 1:] * w for p in slice_loops(local, 0.0)]


def loop_girth(loop: np.ndarray, normal) -> float:
    """Convex-hull perimeter of a planar loop of world points (a tape around it)."""
    u, _, w = plane_frame(normal)
    return hull_perimeter(np.stack([loop @ u, loop @ w], axis=1)) if len(loop) >= 3 else 0.0


def _hull_centre(loop: np.ndarray, normal) -> np.ndarray:
    """Centre of the loop's convex hull (robust to the uneven spacing of the cut points)."""
    from scipy.spatial import ConvexHull

    u, n, w = plane_frame(normal)
    flat = np.stack([loop @ u, loop @ w], axis=1)
    ring = flat[ConvexHull(flat).vertices]
    x, y = ring[:, 0], ring[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    area = cross.sum() / 2
    cx = ((x + np.roll(x, -1)) * cross).sum() / (6 * area)
    cy = ((y + np.roll(y, -1)) * cross).sum() / (6 * area)
    return cx * u + cy * w + (loop @ n).mean() * n


def neck_girth(body: BodyMesh) -> tuple[float, float]:
    """(girth, height) of the narrowest horizontal neck cross-section, metres."""
    floor = float(body.vertices[:, 1].min())
    best = (np.inf, floor)
    for y in np.arange(floor + NECK_WINDOW[0] * body.height, floor + NECK_WINDOW[1] * body.height, _STEP_M):
        centre = _central_loop(slice_loops(body, y))
        if centre is not None:
            best = min(best, (hull_perimeter(centre), float(y)))
    return best if np.isfinite(best[0]) else (0.0, floor)


def _central_loop(loops: list[np.ndarray]) -> np.ndarray | None:
    """The body's own cross-section in a horizontal slice: the largest loop that spans x = 0
    (small loops inside the head, such as a mouth cavity, or beside it, such as the arms, are
    not it); the loop nearest x = 0 when none spans it."""
    loops = [p for p in loops if len(p) >= 3]
    if not loops:
        return None
    spanning = [p for p in loops if p[:, 0].min() <= 0.0 <= p[:, 0].max()]
    if spanning:
        return max(spanning, key=hull_perimeter)
    return min(loops, key=lambda p: abs(float(np.median(p[:, 0]))))


def _x_sections(body: BodyMesh, sign: float, xs: np.ndarray) -> list[list[np.ndarray]]:
    return [plane_loops(body, (sign * x, 0.0, 0.0), (1.0, 0.0, 0.0)) for x in xs]


def _hinge_x(xs: np.ndarray, ys: np.ndarray) -> float:
    """The break x of the continuous two-segment line that fits (xs, ys) best (least squares)."""
    best = (np.inf, float(xs[len(xs) // 2]))
    for k in range(3, len(xs) - 3):
        a = np.stack([np.ones_like(xs), xs - xs[k], np.maximum(xs - xs[k], 0.0)], axis=1)
        coef, *_ = np.linalg.lstsq(a, ys, rcond=None)
        best = min(best, (float(np.sum((a @ coef - ys) ** 2)), float(xs[k])))
    return best[1]


def _top_outline(body: BodyMesh, sign: float, xs: np.ndarray, below_y: float) -> np.ndarray:
    """The highest surface point of each x-plane section below ``below_y`` (the front-view top outline)."""
    tops = []
    for x, loops in zip(xs, _x_sections(body, sign, xs)):
        pts = np.concatenate(loops) if loops else np.zeros((0, 3))
        pts = pts[pts[:, 1] < below_y]
        tops.append(pts[np.argmax(pts[:, 1])] if len(pts) else np.array([sign * x, np.nan, 0.0]))
    tops = np.array(tops)
    return tops[np.isfinite(tops[:, 1])]


def shoulder_point(body: BodyMesh, sign: float, neck_y: float, neck_half_width: float) -> np.ndarray:
    """The shoulder point of one side (the collarbone's end): where the top outline (front view)
    leaves the straight shoulder line to round over the arm.

    The outline from the neck down the arm is two near-straight pieces, the shoulder line and the
    top of the arm, joined by the round of the deltoid. A two-piece fit finds the middle of that
    round; the shoulder line is fitted inside it, and the shoulder point is the first outline point
    near the round where the outline is STEEPER_BY times steeper than the shoulder line."""
    xs = np.arange(neck_half_width + SHOULDER_FIT_M[0], neck_half_width + SHOULDER_FIT_M[1], _STEP_M)
    tops = _top_outline(body, sign, xs, neck_y)
    if len(tops) < 10:
        raise _NotFound("no shoulder outline")
    ax = np.abs(tops[:, 0])
    kink = _hinge_x(ax, tops[:, 1])
    inner = (ax >= ax[0] + 0.01) & (ax <= kink - ROUND_HALF_WIDTH_M)
    if inner.sum() < 3:
        return tops[np.argmin(np.abs(ax - kink))]
    threshold = STEEPER_BY * np.polyfit(ax[inner], tops[inner, 1], 1)[0]
    # The local slope, smoothed over three samples, and the first place past the round's inner
    # side where it crosses the threshold, interpolated between samples so that the point
    # moves continuously with the body's shape (the fit differentiates it numerically).
    gradient = np.convolve(np.gradient(tops[:, 1], ax), np.ones(3) / 3, mode="same")
    search = np.flatnonzero(ax > kink - ROUND_HALF_WIDTH_M)
    steep = [i for i in search[1:] if gradient[i] < threshold]
    if not steep:
        return tops[np.argmin(np.abs(ax - kink))]
    i = steep[0]
    rise = gradient[i] - gradient[i - 1]
    f = float(np.clip((threshold - gradient[i - 1]) / rise, 0.0, 1.0)) if rise != 0 else 1.0
    return tops[i - 1] + f * (tops[i] - tops[i - 1])


def _arm_line(body: BodyMesh, sign: float, shoulder: np.ndarray) -> tuple[np.ndarray, float]:
    """(unit axis shoulder -> hand, reach in metres) of one arm, from x-plane cross-sections."""
    reach_x = float(np.max(sign * body.vertices[:, 0])) - abs(shoulder[0])
    xs = abs(shoulder[0]) + reach_x * np.linspace(*ARM_LINE_SPAN, 12)
    centres = []
    for loops in _x_sections(body, sign, xs):
        loops = [p for p in loops if len(p) >= 3]
        if loops:  # the arm: the cross-section nearest the shoulder's height
            arm = min(loops, key=lambda p: abs(float(p[:, 1].mean()) - shoulder[1]))
            centres.append(_hull_centre(arm, (1.0, 0.0, 0.0)))
    if len(centres) < 3:
        raise _NotFound("no arm beside the shoulder")
    centres = np.array(centres)
    axis = np.linalg.svd(centres - centres.mean(axis=0))[2][0]
    axis = axis if axis[0] * sign > 0 else -axis
    # The reach ends at the fingertips: the farthest vertex along the axis close to the arm line
    # (the legs, also beyond the shoulder's x when the arms hang low, are far from it).
    rel = centres.mean(axis=0)
    along = (body.vertices - rel) @ axis
    off_line = np.linalg.norm(body.vertices - rel - along[:, None] * axis, axis=1)
    on_arm = (sign * body.vertices[:, 0] > abs(shoulder[0])) & (off_line < ARM_RADIUS_M)
    reach = float(np.max((body.vertices[on_arm] - shoulder) @ axis))
    return axis, reach


def measure_arm(body: BodyMesh, side: str, neck_y: float, neck_half_width: float) -> ArmGeometry:
    sign = SIDES[side]
    shoulder = shoulder_point(body, sign, neck_y, neck_half_width)
    axis, reach = _arm_line(body, sign, shoulder)
    # The line through the arm's centres passes below the shoulder point (which sits on top).
    centre_line = _arm_centre_origin(body, sign, shoulder, axis)
    rings = []  # (girth, centre) of the arm's cross-section at each step along the axis
    for t in np.arange(WRIST_SPAN[0] * reach, WRIST_SPAN[1] * reach, _STEP_M):
        foot = centre_line + axis * t
        loops = [p for p in plane_loops(body, foot, axis) if len(p) >= 3]
        if loops:
            ring = min(loops, key=lambda p: float(np.linalg.norm(p.mean(axis=0) - foot)))
            rings.append((loop_girth(ring, axis), _hull_centre(ring, axis)))
    if not rings:
        return ArmGeometry(side, shoulder, shoulder, axis, float("nan"))
    girth, centre = _refined_minimum(np.array([g for g, _ in rings]), np.array([c for _, c in rings]))
    return ArmGeometry(side, shoulder, centre, axis, girth)


def _refined_minimum(values: np.ndarray, points: np.ndarray) -> tuple[float, np.ndarray]:
    """The minimum of sampled values and where it lies, refined by a parabola through the lowest
    sample and its neighbours (so that it moves continuously as the body changes)."""
    i = int(np.argmin(values))
    if i == 0 or i == len(values) - 1:
        return float(values[i]), points[i]
    a, b, c = values[i - 1], values[i], values[i + 1]
    curvature = a - 2 * b + c
    shift = float(np.clip(0.5 * (a - c) / curvature, -0.5, 0.5)) if curvature > 0 else 0.0
    value = b - 0.25 * (a - c) * shift
    side = i + 1 if shift > 0 else i - 1
    return float(value), points[i] + abs(shift) * (points[side] - points[i])


def _arm_centre_origin(body: BodyMesh, sign: float, shoulder: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """The point of the arm's centre line level with the shoulder point along the axis."""
    reach_x = float(np.max(sign * body.vertices[:, 0])) - abs(shoulder[0])
    x = abs(shoulder[0]) + reach_x * ARM_LINE_SPAN[0]
    loops = [p for p in plane_loops(body, (sign * x, 0.0, 0.0), (1.0, 0.0, 0.0)) if len(p) >= 3]
    if not loops:
        raise _NotFound("no arm beside the shoulder")
    arm = min(loops, key=lambda p: abs(float(p[:, 1].mean()) - shoulder[1]))
    centre = _hull_centre(arm, (1.0, 0.0, 0.0))
    return centre - axis * float((centre - shoulder) @ axis)


def measure_limbs(body: BodyMesh) -> tuple[dict[str, float], dict[str, ArmGeometry]]:
    """Neck, wrist, arm length, shoulder width (cm) and the arm pose angle (degrees), averaged
    over both sides where a measurement has two; and the arms' geometry (NaN values and no
    geometry when the mesh has no recognisable arms)."""
    from scipy.spatial import QhullError

    try:
        return _measure_limbs(body)
    except (_NotFound, QhullError):
        return {k: float("nan") for k in LIMB_MEASUREMENTS}, {}


def _measure_limbs(body: BodyMesh) -> tuple[dict[str, float], dict[str, ArmGeometry]]:
    girth, neck_y = neck_girth(body)
    neck = _central_loop(slice_loops(body, neck_y))
    if neck is None:
        raise _NotFound("no neck")
    half_width = float(np.ptp(neck[:, 0])) / 2
    arms = {side: measure_arm(body, side, neck_y, half_width) for side in SIDES}
    values = {
        # GarmentCode's neck_w is the back half of its neck ring; d2gc takes half the neck girth.
        "neck_w": girth * 50,
        "wrist": float(np.mean([a.wrist_girth for a in arms.values()])) * 100,
        "arm_length": float(np.mean([a.length for a in arms.values()])) * 100,
        "shoulder_w": float(np.linalg.norm(arms["left"].shoulder - arms["right"].shoulder)) * 100,
        "arm_pose_angle": float(np.mean([a.pose_angle for a in arms.values()])),
    }
    return values, arms


def measure_all(body: BodyMesh) -> dict[str, float]:
    """Every measurement d2gc takes on a body: the torso's (``measure_body``) and the limbs'."""
    return {**measure_body(body), **measure_limbs(body)[0]}


# d2gc's measure minus GarmentCode's value on GarmentCode's own mean_all.obj (cm; degrees for
# the angle): how far the tape-measure definitions above land from GarmentCode's landmark ones.
# tests/sim/test_fitted_body_measure.py measures mean_all.obj again and checks these numbers.
GARMENTCODE_OFFSET = {
    "height": 0.00,  # 171.99 measured, 171.99 in mean_all.yaml
    "bust": 2.49,  # 102.33 vs 99.84: the fullest slice below the armpits, not at the bust points
    "underbust": 2.70,  # 88.95 vs 86.25: 10 cm below that slice
    "waist": -0.28,  # 84.06 vs 84.33
    "hips": 0.35,  # 103.83 vs 103.48
    "leg_circ": -0.63,  # 59.57 vs 60.20
    "neck_w": 0.68,  # 19.61 vs 18.93: half the narrowest neck girth vs the back of the neck ring
    "wrist": -0.34,  # 16.25 vs 16.59
    "arm_length": -0.40,  # 53.57 vs 53.97: straight shoulder point -> wrist centre vs a geodesic
    "shoulder_w": 1.05,  # 37.51 vs 36.46
    "arm_pose_angle": 2.48,  # 47.96 vs 45.48 degrees: from the top of the shoulder, not the joint
}


def is_watertight(body: BodyMesh) -> bool:
    """Every edge is shared by exactly two triangles, consistently oriented (a closed surface)."""
    t = body.triangles
    directed = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    undirected = np.sort(directed, axis=1)
    _, counts = np.unique(undirected, axis=0, return_counts=True)
    if not np.all(counts == 2):
        return False
    _, directed_counts = np.unique(directed, axis=0, return_counts=True)
    return bool(np.all(directed_counts == 1))
