"""Runtime component tree -> the frozen pattern IR (:mod:`d2gc.pattern.ir`).

Each panel is serialised as GarmentCode's ``Panel.assembly`` does (bottoms.md §3.6):
the origin moves to the loop's first vertex (the translation gets the exact point, the
vertices are shifted by its integer part only), vertices are listed along the loop, and an
edge's index in that list is the id stitches refer to. Panels come in construction order
(depth first), stitches as each component's children's stitches followed by its own rules
(GarmentCode's order is arbitrary; ours is defined). Every panel, edge and stitch carries
the program location that made it.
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
    first = runtime.edges[0].start
    runtime.set_pivot(first, replicate=True)
    vertices, endpoints = _loop(runtime.edges)
    if not _all_finite([*chain.from_iterable(vertices), *runtime.translation]):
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
        translation=tuple(map(float, runtime.translation)),
        rotation=_euler_angles(runtime.rotation),
        label=runtime.label or None,
        provenance=runtime.span,
    )


def _loop(edges) -> tuple[list[tuple[float, float]], list[tuple[int, int]]]:
    """The vertices along the outline and each edge's (start, end) indices into them: an edge
    that starts where the previous one ended shares its vertex (the previous edge's end is
    kept), and a loop that closes on its first vertex ends there."""
    vertices: list[tuple[float, float]] = [edges[0].start]
    endpoints: list[tuple[int, int]] = []
    for edge in edges:
        if vertices[-1] != edge.start:
            vertices.append(edge.start)
        vertices.append(edge.end)
        endpoints.append((len(vertices) - 2, len(vertices) - 1))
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
        for ea, eb in zip(rule.a.entries, rule.b.entries):
            refs = []
            for entry in (ea, eb):
                ref = ids.get(entry.edge.key)
                if ref is None:
                    diagnostics.append(make(
                        "stitch-edge-missing", f"a stitch uses an edge of panel {entry.panel.name!r} that is not "
                        "in its outline", rule.span, panel=entry.panel.name))
                refs.append(ref)
            if None in refs:
                continue
            for ref in refs:
                if ref in used:
                    diagnostics.append(make(
                        "stitch-edge-twice", f"edge {ref[1]} of panel {ref[0]!r} is stitched twice",
                        rule.span, panel=ref[0], edge=ref[1], first=_loc_json(used[ref])))
                used[ref] = rule.span
            stitches.append(Stitch(EdgeRef(*refs[0]), EdgeRef(*refs[1]), ea.right_wrong or eb.right_wrong,
                                   rule.span))
    return stitches


def _loc_json(location: Location | None):
    return location.to_json() if location is not None else None
