"""The language's core built-ins: numbers, lists and text, points, edges, and the operations of
panel bodies (outline, interfaces, pivots) and component bodies (placement, stitching, labels).
The garment libraries' own built-ins are in :mod:`.bottoms`, :mod:`.sleeves`, :mod:`.upper` and
:mod:`.garment`; all are rows of the one registry, :mod:`.registry`.
"""

from __future__ import annotations

import math
import struct

from d2gc.runtime import geometry as g
from d2gc.runtime import values as v
from d2gc.runtime.builtins.registry import (BuiltinError, BuiltinLimit, ProgramFailure, builtin, split_at_steps,
                                            split_steps, stitch_steps)
from d2gc.runtime.geometry import Curvature
from d2gc.runtime.operators import Edge


# --- numbers -------------------------------------------------------------------------------

def _finite(x: float) -> float:
    if isinstance(x, float) and not math.isfinite(x):
        raise BuiltinError(f"the result is not a finite number ({x})")
    return x


@builtin("lerp", ["a: num", "b: num", "t: ratio"], "=blend", doc="(1 - t)·a + t·b; t must lie in 0..1")
def _lerp(ctx, a, b, t):
    if not -1e-9 <= t <= 1 + 1e-9:
        raise BuiltinError(f"lerp's t must lie in 0..1, got {t:.6g}")
    if isinstance(a, tuple):
        return tuple((1 - t) * x + t * y for x, y in zip(a, b))
    return (1 - t) * a + t * b


@builtin("min", ["a: num", "b: num"], "=join", varargs="num", doc="the smallest argument", bound="least")
def _min(ctx, *xs):
    return min(xs)


@builtin("max", ["a: num", "b: num"], "=join", varargs="num", doc="the largest argument")
def _max(ctx, *xs):
    return max(xs)


@builtin("clamp", ["x: num", "low: num", "high: num"], "=join", doc="x limited to low..high")
def _clamp(ctx, x, low, high):
    return min(max(x, low), high)


@builtin("abs", ["x: num"], "=1", doc="absolute value")
def _abs(ctx, x):
    return abs(x)


@builtin("trunc", ["x: num"], "=1", doc="integer part towards zero (GarmentCode's int())")
def _trunc(ctx, x):
    return float(math.trunc(x))


@builtin("floor", ["x: num"], "=1", doc="largest whole number not above x")
def _floor(ctx, x):
    return float(math.floor(x))


@builtin("sqrt", ["x: ratio"], "ratio", doc="square root of a ratio")
def _sqrt(ctx, x):
    if x < 0:
        raise BuiltinError(f"square root of a negative number ({x:.6g})")
    return math.sqrt(x)


@builtin("hypot", ["a: length", "b: length"], "length", doc="√(a² + b²)")
def _hypot(ctx, a, b):
    return math.hypot(a, b)


@builtin("leg", ["hyp: length", "side: length"], "length", doc="√(hyp² − side²): the other side of a right triangle")
def _leg(ctx, hyp, side):
    if abs(side) > abs(hyp):
        raise BuiltinError(f"a side ({side:.6g} cm) longer than the hypotenuse ({hyp:.6g} cm)")
    return math.sqrt(hyp * hyp - side * side)


@builtin("sin", ["a: angle"], "ratio")
def _sin(ctx, a):
    return math.sin(math.radians(a))


@builtin("cos", ["a: angle"], "ratio")
def _cos(ctx, a):
    return math.cos(math.radians(a))


@builtin("tan", ["a: angle"], "ratio")
def _tan(ctx, a):
    return _finite(math.tan(math.radians(a)))


@builtin("asin", ["x: ratio"], "angle")
def _asin(ctx, x):
    if not -1 <= x <= 1:
        raise BuiltinError(f"asin of {x:.6g} (outside -1..1)")
    return math.degrees(math.asin(x))


@builtin("acos", ["x: ratio"], "angle")
def _acos(ctx, x):
    if not -1 <= x <= 1:
        raise BuiltinError(f"acos of {x:.6g} (outside -1..1)")
    return math.degrees(math.acos(x))


@builtin("atan2", ["y: num", "x: num"], "angle", doc="angle of the vector (x, y)")
def _atan2(ctx, y, x):
    return math.degrees(math.atan2(y, x))


@builtin("to_count", ["x: ratio"], "count", doc="a ratio rounded down to a whole count")
def _to_count(ctx, x):
    return int(math.floor(x))


@builtin("text", ["x: any"], "text", doc="a value written as text (for panel names): a number, text, "
         "a point, or a list of them")
def _text(ctx, x):
    if isinstance(x, str):
        return x
    limit = ctx.evaluator.limits.text_size
    if _text_size(x, limit) > limit:
        raise BuiltinLimit(f"text() of this value would be longer than {limit} characters", limit)
    if isinstance(x, float) and x.is_integer():
        return str(int(x))
    return str(x)


#: the most characters str() writes for a number, a truth value or none
_NUMBER_TEXT = 32


def _text_size(x, limit: int) -> int:
    """An upper bound of len(str(x)), found without writing it (given up past ``limit``);
    refuses values that are not plain data (their Python text says nothing to a reader)."""
    size, stack = 0, [x]
    while stack and size <= limit:
        item = stack.pop()
        if isinstance(item, str):
            size += 2 + 4 * len(item)  # quotes, and an escape for every character at most
        elif isinstance(item, (list, tuple)):
            size += 2 + 2 * len(item)
            stack.extend(item)
        elif item is None or isinstance(item, (int, float)):
            size += _NUMBER_TEXT
        else:
            what = "an edge" if isinstance(item, Edge) else getattr(item, "kind", None) or type(item).__name__
            raise BuiltinError(f"text() writes numbers, text, points and lists of them, not {what}")
    return size


@builtin("fail", ["message: text"], "any", doc="stop: this design cannot be built (eval-failed)",
         diverges=True)
def _fail(ctx, message):
    raise ProgramFailure(message)


@builtin("len", ["xs: [any]"], "count", doc="number of items in a list", bound="items")
def _len(ctx, xs):
    return len(xs)


@builtin("first", ["xs: [any]"], "=elem")
def _first(ctx, xs):
    if not xs:
        raise BuiltinError("first() of an empty list")
    return xs[0]


@builtin("last", ["xs: [any]"], "=elem")
def _last(ctx, xs):
    if not xs:
        raise BuiltinError("last() of an empty list")
    return xs[-1]


@builtin("sublist", ["xs: [any]", "start: count", "stop: count"], "=1",
         doc="the items start..stop-1 of a list (negative stop counts from the end)")
def _sublist(ctx, xs, start, stop):
    return list(xs[start:stop])


# --- points ----------------------------------------------------------------------------------

@builtin("distance", ["a: point", "b: point"], "length")
def _distance(ctx, a, b):
    return g.norm(g.sub(a, b))


@builtin("rotate_point", ["p: point", "about: point", "angle: angle"], "point",
         doc="p turned counter-clockwise about a point")
def _rotate_point(ctx, p, about, angle):
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
    dx, dy = p[0] - about[0], p[1] - about[1]
    return (about[0] + c * dx - s * dy, about[1] + s * dx + c * dy)


@builtin("along", ["e: edge", "t: ratio"], "point", doc="the point at curve parameter t of an edge")
def _along(ctx, e, t):
    return e.point(t)


@builtin("rotation", ["x: angle", "y: angle", "z: angle"], "rotation",
         doc="a rotation from intrinsic XYZ Euler angles (GarmentCode's convention)")
def _rotation(ctx, x, y, z):
    if type(x) is float and type(y) is float and type(z) is float:
        key = _THREE_DOUBLES(x, y, z)
        rotation = _ROTATIONS.get(key)
        if rotation is None:
            rotation = _ROTATIONS[key] = g.euler_xyz_to_matrix(x, y, z)
        return rotation
    return g.euler_xyz_to_matrix(x, y, z)


#: Rotations and arcs through three points by the bits of their arguments (a zero's sign kept),
#: for one compile: repeated panels (a skirt's gores, say) ask for the same ones again, and the
#: values are immutable, so one can serve every call.
_ROTATIONS: dict[bytes, g.Matrix3] = g.per_compile_memo()
_ARCS_THROUGH: dict[bytes, Curvature] = g.per_compile_memo()
_THREE_DOUBLES = struct.Struct("3d").pack
_SIX_DOUBLES = struct.Struct("6d").pack


# --- edges -----------------------------------------------------------------------------------

def _edge(ctx, a, b, curvature=None):
    return Edge(a, b, curvature, None, ctx.location)


@builtin("line", ["a: point", "b: point"], "edge", doc="a straight edge")
def _line(ctx, a, b):
    return _edge(ctx, a, b)


@builtin("quad", ["a: point", "b: point", "control: point"], "edge",
         doc="quadratic Bézier with an absolute control point")
def _quad(ctx, a, b, control):
    return _edge(ctx, a, b, Curvature("quadratic", (g.rel_point(a, b, control),)))


@builtin("quad_rel", ["a: point", "b: point", "control: pair"], "edge",
         doc="quadratic Bézier, control (u, w) in chord lengths along and left of a→b")
def _quad_rel(ctx, a, b, control):
    return _edge(ctx, a, b, Curvature.quadratic(*control))


@builtin("cubic", ["a: point", "b: point", "c1: point", "c2: point"], "edge",
         doc="cubic Bézier with absolute control points")
def _cubic(ctx, a, b, c1, c2):
    return _edge(ctx, a, b, Curvature.cubic(g.rel_point(a, b, c1), g.rel_point(a, b, c2)))


@builtin("cubic_rel", ["a: point", "b: point", "c1: pair", "c2: pair"], "edge",
         doc="cubic Bézier with relative control points")
def _cubic_rel(ctx, a, b, c1, c2):
    return _edge(ctx, a, b, Curvature.cubic(c1, c2))


@builtin("arc", ["a: point", "b: point", "radius: length", "large: bool = false", "right: bool = true"],
         "edge", doc="circular arc by radius and flags (right: bulges right of a→b)")
def _arc(ctx, a, b, radius, large=False, right=True):
    c = g.arc_c_from_radius(a, b, radius, large, right)
    r, la, rt = g.arc_radius_from_c(a, b, c)
    return _edge(ctx, a, b, Curvature.circle(r, la, rt))


@builtin("arc_through", ["a: point", "b: point", "through: point"], "edge",
         doc="circular arc from a to b through a third point")
def _arc_through(ctx, a, b, through):
    coordinates = (*a, *b, *through)
    if len(coordinates) != 6 or len(a) != 2 or len(b) != 2 or any(type(c) is not float for c in coordinates):
        return _edge(ctx, a, b, g.arc_from_three_points(a, b, through))
    key = _SIX_DOUBLES(*coordinates)
    curvature = _ARCS_THROUGH.get(key)
    if curvature is None:  # three points on a line raise each time, as they do without the memo
        curvature = _ARCS_THROUGH[key] = g.arc_from_three_points(a, b, through)
    return _edge(ctx, a, b, curvature)


@builtin("polyline", ["p0: point", "p1: point"], "[edge]", varargs="point",
         doc="straight edges through the points in order")
def _polyline(ctx, *points):
    return [_edge(ctx, a, b) for a, b in zip(points, points[1:])]


@builtin("polygon", ["p0: point", "p1: point", "p2: point"], "[edge]", varargs="point",
         doc="a closed loop of straight edges through the points")
def _polygon(ctx, *points):
    return [_edge(ctx, a, b) for a, b in zip(points, points[1:] + points[:1])]


@builtin("split", ["e: edge", "fractions: [ratio]"], "[edge]",
         doc="an edge cut into pieces of the given fractions of its length (they sum to 1)", cost=split_steps)
def _split(ctx, e, fractions):
    return [piece.made_at(ctx.location) for piece in v.subdivide_by_length(e, fractions)]


@builtin("split_at", ["e: edge", "at: length"], "[edge]", doc="an edge cut in two at a length from its start",
         cost=split_at_steps)
def _split_at(ctx, e, at):
    total = e.length()
    if not 0 < at < total:
        raise BuiltinError(f"split_at {at:.6g} cm is not inside the edge (length {total:.6g} cm)")
    return _split(ctx, e, [at / total, 1 - at / total])


@builtin("reversed", ["x: any", "flip: bool = true"], "=1",
         doc="edge: the same curve run backwards; list: reversed order, each edge reversed; "
             "interface: entries in reverse order (flip marks them reversed for matching)")
def _reversed(ctx, x, flip=True):
    if isinstance(x, Edge):
        return x.copied().reversed()
    if isinstance(x, v.Interface):
        return x.reversed(flip)
    if isinstance(x, list):
        out = []
        for item in reversed(x):
            out.append(_reversed(ctx, item, flip))
        return out
    raise BuiltinError("reversed() takes an edge, a list of edges or an interface")


@builtin("reflect", ["edges: edges", "a: point", "b: point"], "[edge]",
         doc="copies of the edges mirrored about the line through a and b")
def _reflect(ctx, edges, a, b):
    d = g.sub(b, a)
    length = g.norm(d)
    if length == 0:
        raise BuiltinError("reflect needs two different points")
    x, y = d[0] / length, d[1] / length
    m = ((1 - 2 * y * y, 2 * x * y), (2 * x * y, -1 + 2 * y * y))

    def mirror(p):
        q = (p[0] - a[0], p[1] - a[1])
        return (a[0] + m[0][0] * q[0] + m[0][1] * q[1], a[1] + m[1][0] * q[0] + m[1][1] * q[1])
    return [e.copied(ctx.location).mirrored(mirror) for e in flat_edges(edges)]


@builtin("shifted", ["edges: edges", "by: point"], "[edge]", doc="copies of the edges moved by a vector")
def _shifted(ctx, edges, by):
    return [e.copied().moved(lambda p: (p[0] + by[0], p[1] + by[1])) for e in flat_edges(edges)]


@builtin("length", ["x: any"], "length",
         doc="edge: its arc length; list of edges: the sum; panel: its height; component: its length")
def _length(ctx, x):
    if isinstance(x, Edge):
        return x.length()
    if isinstance(x, list):
        return sum(e.length() for e in flat_edges(x))
    if isinstance(x, v.Interface):
        return sum(e.length() for e in x.edges())
    if isinstance(x, (v.Panel, v.Component)):
        return x.length()
    raise BuiltinError("length() takes an edge, edges, an interface, a panel or a component")


def flat_edges(x) -> list:
    """The edges of an edge or of nested lists of edges, in order."""
    if isinstance(x, Edge):
        return [x]
    out = []
    for item in x:
        if isinstance(item, Edge):  # the common case, without a call and a list per edge
            out.append(item)
        else:
            out.extend(flat_edges(item))
    return out


# --- panel bodies ----------------------------------------------------------------------------

@builtin("outline", ["edges: edges"], "none", context="panel", varargs="edges",
         doc="the panel's closed edge loop, edges in order")
def _outline(ctx, *parts):
    edges = flat_edges(list(parts))
    ctx.set_outline(edges)


@builtin("iface", ["edges: edges", "ruffle: any = 1", "right_wrong: bool = false"], "interface",
         context="panel", doc="an interface over edges of this panel (ruffle: gathering factor "
                              "or one per edge)")
def _iface(ctx, edges, ruffle=1.0, right_wrong=False):
    panel = ctx.current_panel()
    edges = flat_edges(edges)
    if isinstance(ruffle, list) and len(ruffle) != len(edges):
        raise BuiltinError(f"iface got {len(ruffle)} ruffle factors for {len(edges)} edges")
    return v.Interface.make(panel, edges, ruffle, right_wrong)


@builtin("pivot", ["p: point"], "none", context="panel",
         doc="move the panel's origin to p (truncated to whole cm, as GarmentCode does)")
def _pivot(ctx, p):
    ctx.current_panel().set_pivot(p)


@builtin("pivot_top_center", [], "none", context="panel",
         doc="origin at the top middle of the panel's box (whole cm)")
def _pivot_top_center(ctx):
    ctx.current_panel().top_center_pivot()


@builtin("center_x", [], "none", context="panel", doc="centre the panel on x = 0 in 3D")
def _center_x(ctx):
    ctx.current_panel().center_x()


# --- component bodies ------------------------------------------------------------------------

def _placeable(x):
    if not isinstance(x, (v.Panel, v.Component)):
        raise BuiltinError("expected a panel or a component")
    return x


@builtin("translate", ["x: placeable", "by: vec3"], "none", context="component", doc="move by a 3D vector")
def _translate(ctx, x, by):
    _placeable(x).translate_by(by)


@builtin("move_to", ["x: placeable", "to: vec3"], "none", context="component",
         doc="put a panel's origin at a 3D point (a component: move by the difference of its pivot)")
def _move_to(ctx, x, to):
    if isinstance(x, v.Panel):
        x.translate_to(to)
    else:
        p = _placeable(x).pivot3d()
        x.translate_by((to[0] - p[0], to[1] - p[1], to[2] - p[2]))


@builtin("rotate", ["x: placeable", "by: rotation"], "none", context="component",
         doc="rotate about the pivot, after any rotation it has")
def _rotate(ctx, x, by):
    _placeable(x).rotate_by(by)


@builtin("mirror", ["x: placeable"], "none", context="component", doc="mirror left-right (x -> -x)")
def _mirror(ctx, x):
    _placeable(x).mirror()


@builtin("place", ["x: placeable", "own: interface", "to: interface", "gap: length = 0", "align: text = \"center\""],
         "none", context="component",
         doc="move x so that its interface `own` sits against `to`, gap cm away")
def _place(ctx, x, own, to, gap=0.0, align="center"):
    if align not in ("center", "left", "right", "top", "bottom"):
        raise BuiltinError(f"align must be center, left, right, top or bottom, not {align!r}")
    v.place_by_interface(_placeable(x), own, to, gap, align)


@builtin("place_below", ["x: placeable", "other: placeable", "gap: length = 2"], "none", context="component")
def _place_below(ctx, x, other, gap=2.0):
    v.place_below(_placeable(x), _placeable(other), gap)


@builtin("stitch", ["a: interface", "b: interface"], "none", context="component",
         doc="sew two interfaces together (edges are subdivided to match, as GarmentCode does)",
         cost=stitch_steps)
def _stitch(ctx, a, b):
    ctx.add_rule(a, b)


@builtin("label", ["x: placeable", "label: text", "overwrite: bool = false"], "none", context="component",
         doc="label the panel(s): body, arm, leg ... (kept if one is set, unless overwrite)")
def _label(ctx, x, label, overwrite=False):
    _placeable(x).set_label(label, overwrite)


@builtin("label_edges", ["edges: any", "label: text"], "none", context="builder",
         doc="label edges (an interface's or a list): lower_interface, armholes, collars ...")
def _label_edges(ctx, edges, label):
    targets = edges.edges() if isinstance(edges, v.Interface) else flat_edges(edges)
    table = ctx.evaluator.edges
    ctx.evaluator.charge_outlines(table.outlines_of(targets), ctx.location)  # each is rebuilt
    table.relabel(targets, label)


@builtin("join", ["a: interface"], "interface", varargs="interface",
         doc="one interface from several, in order")
def _join(ctx, *parts):
    return v.Interface.join(parts)
