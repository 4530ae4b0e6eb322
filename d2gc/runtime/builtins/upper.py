"""Built-ins for the upper garments (upper.md): thin wrappers over the geometry kernel.

The bodice library (``library/bodice.d2g``, ``necklines.d2g``, ``armholes.d2g``,
``collars.d2g``) builds every torso panel in one pass and needs a few kernel operators that
the core built-ins do not expose: the corner cut (upper.md §2.5), darts cut into a
possibly curved edge (upper.md §2.4), the one-tangent quadratic of the fitted back hem (§2.6), arcs by
angle (upper.md §2.2), moving the ends of a curve, and the hood's bottom curves (§2.6, solved
deterministically, see :func:`_cubic_of_length`). Rows of the one built-in registry
(:mod:`d2gc.runtime.builtins.registry`).
"""

from __future__ import annotations

import math

from d2gc.runtime import geometry as g
from d2gc.runtime import operators as ops
from d2gc.runtime.builtins.core import flat_edges
from d2gc.runtime.builtins.registry import CUT_STEPS, FIT_STEPS, BuiltinError, builtin
from d2gc.runtime.geometry import GeometryError
from d2gc.runtime.geometry import Curvature

#: the hood curve's handle search: bisection steps and the largest handle, in chord lengths
_HANDLE_STEPS = 200
_HANDLE_MAX = 50.0


@builtin("arc_by_angle", ["a: point", "b: point", "angle: angle", "right: bool = true"], "edge",
         doc="circular arc a→b that turns through `angle` (GarmentCode's from_points_angle)")
def _arc_by_angle(ctx, a, b, angle, right=True):
    return ops.Edge.arc_from_angle(a, b, math.radians(angle), right).made_at(ctx.location)


@builtin("with_ends", ["e: edge", "a: point", "b: point"], "edge",
         doc="the same relative curve between new end points (a moved panel corner)")
def _with_ends(ctx, e, a, b):
    return e.with_ends(a, b).made_at(ctx.location)


@builtin("quad_from_tangent", ["a: point", "b: point", "tangent: point"], "edge",
         doc="quadratic a→b whose start tangent has the given direction (GarmentCode's "
             "curve_from_tangents, BFGS as GarmentCode runs it)", cost=FIT_STEPS)
def _quad_from_tangent(ctx, a, b, tangent):
    return ops.curve_from_tangents(a, b, tangent).made_at(ctx.location)


@builtin("dart_into", ["e: edge", "width: length", "leg: length", "offset: length"], "[edge]",
         doc="the edge with a dart cut into it (tip on its right, centre `offset` cm along it): "
             "[piece before, leg, leg, piece after]; `leg` is the dart side length", cost=CUT_STEPS)
def _dart_into(ctx, e, width, leg, offset):
    dart = ops.add_dart(ops.dart_shape_side(width, leg), e, offset, right=True)
    return [s.made_at(ctx.location) for s in dart.cut.edges]


@builtin("cut_corner", ["shape: [edge]", "first: edge", "second: edge", "what: text = \"shape\""], "[edge]",
         doc="replace the panel corner first→second (consecutive straight edges in loop order) by the "
             "shape, translated so its ends land on the two edges: [kept part of first, shape edges "
             "in loop order, kept part of second]", cost=CUT_STEPS)
def _cut_corner(ctx, shape, first, second, what="shape"):
    segs = flat_edges(shape)
    try:
        cut = ops.cut_corner(segs, (first, second))
    except GeometryError as error:
        if error.reason == "corner-cut-does-not-fit":
            error.args = (f"the {what} does not fit into its panel corner: it would meet the edges at "
                          f"parameters {error.numbers['lower_param']:.4g} (lower edge) and "
                          f"{error.numbers['upper_param']:.4g} (upper edge), outside 0..1 "
                          "(GarmentCode crashes on this design too)",)
        raise
    return [s.made_at(ctx.location) for s in cut.edges]


@builtin("arc_radius", ["e: edge"], "length", doc="the radius of a circular-arc edge")
def _arc_radius(ctx, e):
    if e.curvature is None or e.curvature.kind != "circle":
        raise BuiltinError("arc_radius() needs a circular-arc edge")
    return float(e.curvature.params[0])


@builtin("arc_turn", ["e: edge"], "angle", doc="the angle a circular-arc edge turns through")
def _arc_turn(ctx, e):
    if e.curvature is None or e.curvature.kind != "circle":
        raise BuiltinError("arc_turn() needs a circular-arc edge")
    radius, large, _ = e.curvature.params
    chord = g.norm(g.sub(e.end, e.start))
    angle = 2 * math.asin(min(max(chord / (2 * radius), -1.0), 1.0))
    return math.degrees(2 * math.pi - angle if large else angle)


@builtin("cubic_of_length", ["a: point", "b: point", "tan0: point", "tan1: point", "length: length"],
         "edge", doc="cubic a→b leaving along tan0 and arriving along tan1, with equal handles "
                     "chosen so that its arc length is `length`", cost=FIT_STEPS)
def _cubic_of_length_builtin(ctx, a, b, tan0, tan1, length):
    return _cubic_of_length(a, b, tan0, tan1, length).made_at(ctx.location)


def _cubic_of_length(a, b, tan0, tan1, target: float) -> ops.Edge:
    """The hood's bottom curve by its design intent (upper.md §2.6/§7.4, docs/deviations.md).

    GarmentCode asks L-BFGS-B for a cubic with the given end tangents and arc length (plus a
    curvature penalty) and stops chaotically. Here the ends stay where they are, the tangents
    are met exactly by putting the controls on the tangent rays, a + k·τ0 and b − k·τ1, with
    the same handle k at both ends, and k is the unique root of length(k) = target (the arc
    length grows with k), found by bisection. Deterministic, and exact in length and tangents."""
    u0, u1 = _unit(tan0), _unit(tan1)
    chord = g.norm(g.sub(b, a))

    def curve(k: float) -> tuple:
        h = k * chord
        return (a, (a[0] + h * u0[0], a[1] + h * u0[1]), (b[0] - h * u1[0], b[1] - h * u1[1]), b)

    if target <= chord * (1 + 1e-12):
        raise GeometryError("curve-shorter-than-chord", length=target, chord=chord)
    lo, hi = 0.0, 1.0
    while g.bezier_length(curve(hi)) < target:
        lo, hi = hi, 2 * hi
        if hi > _HANDLE_MAX:
            raise GeometryError("curve-length-unreachable", length=target, chord=chord)
    for _ in range(_HANDLE_STEPS):
        mid = (lo + hi) / 2
        if g.bezier_length(curve(mid)) < target:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-13:
            break
    q = curve((lo + hi) / 2)
    return ops.Edge(a, b, Curvature.cubic(g.rel_point(a, b, q[1]), g.rel_point(a, b, q[2])))


def _unit(p) -> tuple[float, float]:
    n = g.norm(p)
    if n == 0:
        raise GeometryError("curve-fit-zero-tangent")
    return (p[0] / n, p[1] / n)
