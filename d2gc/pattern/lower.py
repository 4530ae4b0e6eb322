"""Runtime component tree -> the frozen pattern IR (:mod:`d2gc.pattern.ir`).

Each panel is serialised as GarmentCode's ``Panel.assembly`` does (bottoms.md §3.6):
the origin moves to the loop's first vertex (the translation gets the exact point, the
vertices are shifted by its integer part only), vertices are listed along the loop, and an
edge's index in that list is the id stitches refer to. Panels come in construction order
(depth first), stitches as each component's children's stitches followed by its own rules
(GarmentCode's order is arbitrary; ours is defined). Every panel, edge and stitch carries
the program location that made it. Lowering reads the component tree and changes nothing in it.
"""

from __future__ import annotations

import math
import struct
from itertools import chain

from d2gc.runtime import geometry as g
from d2gc.runtime import values as v
from d2gc.pattern.ir import Edge, EdgeRef, Panel, Pattern, Stitch
from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.inputs.body import Body
from d2gc.inputs.design import Design


def lower(root: v.Component, name: str, design: Design | None = None, body: Body | None = None
          ) -> tuple[Pattern | None, list[Diagnostic]]:
    diagnostics: list[Diagnostic] = []
    panels: list[Panel] = []
    ids: dict[int, tuple[str, int]] = {}  # edge key -> (panel name, edge index)
    seen: dict[str, v.Panel] = {}
    for runtime in _unique_panels(root):
        if runtime.name in seen:
            diagnostics.append(make("duplicate-panel-name", f"two panels are named {runtime.name!r}",
                                    runtime.span, name=runtime.name, first=_loc_json(seen[runtime.name].span)))
            continue
        seen[runtime.name] = runtime
        panel = _panel(runtime, ids)
        if panel is None:
            diagnostics.append(make("eval-error", f"panel {runtime.name!r} has a coordinate that is not finite",
                                    runtime.span, panel=runtime.name))
            continue
        panels.append(panel)
    stitches = _stitches(root, ids, diagnostics)
    if any(d.is_error for d in diagnostics):
        return None, diagnostics
    return Pattern(name=name, panels=tuple(panels), stitches=tuple(stitches), design=design, body=body), diagnostics


def _unique_panels(root: v.Component) -> list[v.Panel]:
    out, ids = [], set()
    for panel in root.panels():
        if id(panel) not in ids:
            ids.add(id(panel))
            out.append(panel)
    return out


def _panel(runtime: v.Panel, ids: dict[int, tuple[str, int]]) -> Panel | None:
    translation, ends = _pivoted(runtime)
    vertices, endpoints = _loop(ends)
    if not _all_finite([*chain.from_iterable(vertices), *translation]):
        return None
    name = runtime.name
    edges = []
    for k, (edge, (a, b)) in enumerate(zip(runtime.edges, endpoints)):
        ids[edge.key] = (name, k)
        edges.append(Edge(a, b, edge.curvature, edge.label, edge.span))
    return Panel(
        name=name,
        vertices=tuple(vertices),
        edges=tuple(edges),
        translation=tuple(map(float, translation)),
        rotation=_euler_angles(runtime.rotation),
        label=runtime.label or None,
        provenance=runtime.span,
    )


def _pivoted(runtime: v.Panel) -> tuple[tuple[float, float, float], list[tuple[tuple, tuple]]]:
    """The panel's translation and its edges' (start, end) once the origin is moved to the first
    vertex, as ``runtime.set_pivot(first, replicate=True)`` moves them (the translation is the
    first vertex in the world, the outline shifts by the vertex's integer part, the same
    operations), without changing the runtime panel or making its edges again."""
    edges = runtime.edges
    first = edges[0].start
    translation = runtime.to_world(first)
    dx, dy = -float(math.trunc(first[0])), -float(math.trunc(first[1]))
    if (dx, dy) == (0.0, 0.0):
        return translation, [(e.start, e.end) for e in edges]
    return translation, [((e.start[0] + dx, e.start[1] + dy), (e.end[0] + dx, e.end[1] + dy)) for e in edges]


def _loop(ends: list[tuple[tuple, tuple]]) -> tuple[list[tuple[float, float]], list[tuple[int, int]]]:
    """The vertices along the outline and each edge's (start, end) indices into them, from each
    edge's ends: an edge that starts where the previous one ended shares its vertex (the previous
    edge's end is kept), and a loop that closes on its first vertex ends there."""
    vertices: list[tuple[float, float]] = [ends[0][0]]
    endpoints: list[tuple[int, int]] = []
    last = 0  # the index of vertices[-1]
    for start, end in ends:
        if vertices[-1] != start:
            vertices.append(start)
            last += 1
        vertices.append(end)
        last += 1
        endpoints.append((last - 1, last))
    if len(vertices) > 1 and vertices[-1] == vertices[0]:
        vertices.pop()
        endpoints[-1] = (endpoints[-1][0], 0)
    return vertices, endpoints


def _all_finite(values: list[float]) -> bool:
    try:
        if math.isfinite(sum(values)):  # no NaN or infinity among them (the common case, one call)
            return True
    except OverflowError:
        pass
    return all(math.isfinite(x) for x in values)  # an infinite sum of finite numbers, or one that is not


#: Euler angles by the bits of the rotation matrix: a garment's panels share a few rotations
_EULER: dict[bytes, tuple[float, float, float]] = {}
_MATRIX_BITS = struct.Struct("<9d").pack


def _euler_angles(rotation: g.Matrix3) -> tuple[float, float, float]:
    """``g.matrix_to_euler_xyz(rotation)``, each distinct matrix converted once."""
    (a, b, c), (d, e, f), (h, i, j) = rotation
    key = _MATRIX_BITS(a, b, c, d, e, f, h, i, j)
    found = _EULER.get(key)
    if found is None:
        if len(_EULER) >= 4096:
            _EULER.clear()
        found = _EULER[key] = g.matrix_to_euler_xyz(rotation)
    return found


def _rules(part) -> list[v.Rule]:
    out: list[v.Rule] = []
    for child in getattr(part, "children", ()):
        out.extend(_rules(child))
    out.extend(part.rules)
    return out


def _stitches(root: v.Component, ids: dict[int, tuple[str, int]], diagnostics: list[Diagnostic]) -> list[Stitch]:
    stitches: list[Stitch] = []
    used: dict[tuple[str, int], Location | None] = {}
    for rule in _rules(root):
        span = rule.span
        for ea, eb in zip(rule.a.entries, rule.b.entries):
            # an entry's edge is the current value of the edge it holds, which has that edge's key
            ref_a, ref_b = ids.get(ea.held.key), ids.get(eb.held.key)
            if ref_a is None or ref_b is None:
                for entry, ref in ((ea, ref_a), (eb, ref_b)):
                    if ref is None:
                        diagnostics.append(make(
                            "stitch-edge-missing", f"a stitch uses an edge of panel {entry.panel.name!r} that is "
                            "not in its outline", span, panel=entry.panel.name))
                continue
            for ref in (ref_a, ref_b):
                if ref in used:
                    diagnostics.append(make(
                        "stitch-edge-twice", f"edge {ref[1]} of panel {ref[0]!r} is stitched twice",
                        span, panel=ref[0], edge=ref[1], first=_loc_json(used[ref])))
                used[ref] = span
            stitches.append(Stitch(EdgeRef(*ref_a), EdgeRef(*ref_b), ea.right_wrong or eb.right_wrong, span))
    return stitches


def _loc_json(location: Location | None):
    return location.to_json() if location is not None else None
