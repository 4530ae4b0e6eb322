"""Built-ins the bottoms library needs (skirts, pants, cuffs): thin wrappers over the kernel.

Rows of the one built-in registry (:mod:`d2gc.runtime.builtins.registry`). Section references
point into docs/construction/bottoms.md.

* ``curve_from_tangents`` (bottoms.md §2.9): a quadratic Bézier fitted to end tangents (the kernel's
  BFGS port, bit-identical to GarmentCode even for the ill-posed single-tangent fits);
* ``cut_into`` (bottoms.md §2.8): cut an open shape into an edge value, e.g. darts and slits while a
  panel is being built; ``cut_panel``: the same on an edge of an already built panel (the
  panel's loop is updated in place, as GarmentCode does when it cuts a placed panel);
* ``stitch_inside``: a panel's internal stitching rule (a dart's two sides, bottoms.md §3.4);
* ``iface_of``: an interface over edges of a built panel (component bodies);
* ``iface_edges``, ``flip_edges``, ``box_low``, ``box_high``, ``origin``,
  ``as_number``: small accessors the components read GarmentCode's state through.

A cut returns ``[new edges, shape edges, leftover pieces]`` (three edge lists): the new edges
replace the base edge in the loop, in order; the shape edges are the ones stitched (dart sides,
godet cut sides); the leftovers are the pieces of the base edge (0, 1 or 2) that stay in the
interface the base edge belonged to.
"""

from __future__ import annotations

import math

from d2gc.runtime import operators as ops
from d2gc.runtime import values as v
from d2gc.runtime.builtins.core import flat_edges
from d2gc.runtime.builtins.registry import CUT_STEPS, FIT_STEPS, BuiltinError, builtin, stitch_steps
from d2gc.runtime.geometry import GeometryError


def _direction(x, what: str):
    if x is None:
        return None
    if not (isinstance(x, tuple) and len(x) == 2 and all(isinstance(c, (int, float)) for c in x)):
        raise BuiltinError(f"{what} must be a direction (x, y) or none")
    if x[0] == 0 and x[1] == 0:
        raise BuiltinError(f"{what} is the zero vector: it has no direction")
    return (float(x[0]), float(x[1]))


@builtin("curve_from_tangents", ["a: point", "b: point", "start_tangent: any = none", "end_tangent: any = none",
                                 "guess: pair = (0.5, 0)"], "edge",
         doc="quadratic Bézier a→b whose ends follow the given directions (either may be none); "
             "guess: the starting control point (u, w), which decides the curve when only one "
             "direction is given (GarmentCode's BFGS fit, bottoms.md §2.9)", cost=FIT_STEPS)
def _curve_from_tangents(ctx, a, b, start_tangent=None, end_tangent=None, guess=(0.5, 0.0)):
    tan0 = _direction(start_tangent, "start_tangent")
    tan1 = _direction(end_tangent, "end_tangent")
    if tan0 is None and tan1 is None:
        raise BuiltinError("curve_from_tangents needs a start_tangent, an end_tangent or both")
    seg = ops.curve_from_tangents(a, b, tan0, tan1, (float(guess[0]), float(guess[1])))
    return seg.made_at(ctx.location)


def _cut(ctx, edge, shape, offset, right, strict):
    edges = flat_edges(shape)
    if not edges:
        raise BuiltinError("the shape to cut in has no edges")
    chain = list(edges)
    for k, (first, second) in enumerate(zip(chain, chain[1:])):
        if first.end != second.start and not _close(first.end, second.start):
            raise BuiltinError(f"the shape to cut in is not a chain: edge {k + 1} does not start where "
                               f"edge {k} ends")
    try:
        cut = ops.cut_into_edge(chain, edge, float(offset), bool(right))
    except GeometryError:
        if strict:
            raise
        return None
    segs = list(cut.edges)
    # cut.edges is (start piece?) + shape + (end piece?), holding the very shape segments
    n_before = next(k for k, s in enumerate(segs) if s is cut.shape[0])
    n_after = len(segs) - n_before - len(cut.shape)
    # Where the opening snapped to an end of the base edge, GarmentCode uses the base's own
    # vertex as the shape's end (the shape is not scaled, so its own end can be up to 1 % of
    # the edge away): the loop stays closed.
    base = edge
    if n_before == 0:
        segs[0] = segs[0].with_ends(base.start, segs[0].end)
    if n_after == 0:
        segs[-1] = segs[-1].with_ends(segs[-1].start, base.end)
    new = [s.made_at(ctx.location) for s in segs]
    shape_edges = new[n_before:n_before + len(cut.shape)]
    leftovers = new[:n_before] + new[n_before + len(cut.shape):]
    return [new, shape_edges, leftovers]


def _close(p, q, tol=1e-9):
    return abs(p[0] - q[0]) < tol and abs(p[1] - q[1]) < tol


@builtin("cut_into", ["e: edge", "shape: [edge]", "offset: length", "right: bool = true", "strict: bool = true"],
         "[[edge]]",
         doc="cut an open chain of edges into an edge, the middle of its opening `offset` along "
             "the edge, on its right (or left) side; gives [new edges, shape edges, leftover pieces]. "
             "strict: false gives [] instead of failing when the shape does not fit",
         cost=CUT_STEPS)
def _cut_into(ctx, e, shape, offset, right=True, strict=True):
    result = _cut(ctx, e, shape, offset, right, strict)
    return [] if result is None else result


@builtin("cut_panel", ["p: panel", "e: edge", "shape: [edge]", "offset: length", "right: bool = true"],
         "[[edge]]", context="component",
         doc="cut_into on an edge of a built panel (in its current direction): the panel's outline "
             "gets the new edges in place of e", cost=CUT_STEPS)
def _cut_panel(ctx, p, e, shape, offset, right=True):
    if not isinstance(p, v.Panel):
        raise BuiltinError("cut_panel cuts into a panel")
    if not p.holds(e):
        raise BuiltinError(f"the edge to cut is not in the outline of panel {p.name!r}")
    new, shape_edges, leftovers = _cut(ctx, e, shape, offset, right, strict=True)
    p.splice(e, new)
    return [new, shape_edges, leftovers]


@builtin("stitch_inside", ["a: interface", "b: interface"], "none", context="panel",
         doc="an internal stitch of the panel being built (a dart's two sides)",
         cost=stitch_steps)
def _stitch_inside(ctx, a, b):
    panel = ctx.current_panel()
    ctx.evaluator.count_stitch(ctx.location)
    panel.rules.append(v.make_rule(a, b, ctx.location, ctx.location.file))


@builtin("iface_of", ["p: panel", "edges: edges", "ruffle: any = 1"], "interface", context="component",
         doc="an interface over edges of a built panel")
def _iface_of(ctx, p, edges, ruffle=1.0):
    if not isinstance(p, v.Panel):
        raise BuiltinError("iface_of takes a panel")
    edges = flat_edges(edges)
    for e in edges:
        if not p.holds(e):
            raise BuiltinError(f"an edge of the interface is not in the outline of panel {p.name!r}")
    return v.Interface.make(p, edges, ruffle)


@builtin("iface_edges", ["i: interface"], "[edge]", doc="the edges of an interface, in order")
def _iface_edges(ctx, i):
    if not isinstance(i, v.Interface):
        raise BuiltinError("iface_edges takes an interface")
    return i.edges()


@builtin("flip_edges", ["i: interface"], "interface",
         doc="the interface with every entry's flip mark inverted (GarmentCode's flip_edges)")
def _flip_edges(ctx, i):
    if not isinstance(i, v.Interface):
        raise BuiltinError("flip_edges takes an interface")
    twin = i.copy()
    for entry in twin.entries:
        entry.flip = not entry.flip
    return twin


@builtin("box_low", ["x: placeable"], "vec3", doc="the low corner of the 3D bounding box")
def _box_low(ctx, x):
    return tuple(float(c) for c in _placed(x).bbox3d()[0])


@builtin("box_high", ["x: placeable"], "vec3", doc="the high corner of the 3D bounding box")
def _box_high(ctx, x):
    return tuple(float(c) for c in _placed(x).bbox3d()[1])


@builtin("origin", ["p: panel"], "vec3", doc="a panel's 3D translation")
def _origin(ctx, p):
    if not isinstance(p, v.Panel):
        raise BuiltinError("origin takes a panel")
    return tuple(float(c) for c in p.translation)


def _placed(x):
    if not isinstance(x, (v.Panel, v.Component)):
        raise BuiltinError("expected a panel or a component")
    if isinstance(x, v.Component) and not x.panels():
        raise BuiltinError(f"component {x.name!r} has no panels, so no bounding box")
    return x


@builtin("as_number", ["x: any"], "ratio", doc="a numeric option of a select parameter as a number")
def _as_number(ctx, x):
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        raise BuiltinError(f"{x!r} is not a number")
    return x
