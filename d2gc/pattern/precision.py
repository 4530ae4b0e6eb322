"""The precision of emitted numbers: the same design gives the same bytes on any machine.

The compiler's arithmetic is IEEE doubles, but a few of its last bits depend on the machine
(libm's trigonometry, numpy's SIMD loops): two machines may build patterns that differ by
~1e-13 cm. Every emitter therefore writes the pattern rounded to a fixed number of decimal
places, far below anything a sewing or cutting tool can see and far above the round-off, and
the compiler validates that rounded pattern (so that its diagnostics do not depend on the
machine either) while it returns the exact one (the constructions' own checks use it):

* positions and lengths in cm (vertices, translations, circle radii): ``CM_PLACES`` (1e-6 cm);
* rotations in degrees: ``DEGREE_PLACES`` (1e-6°); the DXF's arc angles: ``ARC_DEGREE_PLACES``
  (1e-9°, so that an arc meets its neighbours within its centre's and radius' rounding);
* Bézier controls in the edge's relative frame (units of the chord length):
  ``RELATIVE_PLACES`` (1e-9, i.e. 1e-7 cm on a 100 cm edge).

Rounding is idempotent, so a written file read back and written again gives the same bytes.
Values the drawings derive from the rounded pattern (the SVG's path, the DXF's arc centres
and angles) are rounded when written, by the SVG and DXF emitters (see their docs).
"""

from __future__ import annotations

import math
from dataclasses import replace
from itertools import chain

from d2gc.pattern.ir import Curvature, Edge, Panel, Pattern

CM_PLACES = 6
DEGREE_PLACES = 6
ARC_DEGREE_PLACES = 9
RELATIVE_PLACES = 9


def rounded(value: float, places: int) -> float:
    """``value`` to ``places`` decimals (correctly rounded; never ``-0.0``; non-finite kept)."""
    if not math.isfinite(value):
        return float(value)
    return round(float(value), places) + 0.0


def _points(points, places: int) -> tuple:
    """Each point's coordinates rounded (a pattern has a few hundred)."""
    try:
        coordinates = list(map(float, chain.from_iterable(points)))
    except (TypeError, ValueError):  # not numbers: the point by point path raises its error
        coordinates = ()
    if len(coordinates) == 2 * len(points) and math.isfinite(sum(coordinates)):  # finite pairs: one pass
        values = [round(c, places) + 0.0 for c in coordinates]
        return tuple(zip(values[0::2], values[1::2]))
    return tuple([tuple([rounded(c, places) for c in p]) for p in points])


def _values(values, places: int) -> tuple:
    return tuple([rounded(v, places) for v in values])


def _curvature(curvature: Curvature | None) -> Curvature | None:
    if curvature is None:
        return None
    if curvature.kind == "circle":
        radius, large_arc, right = curvature.params
        return Curvature(curvature.kind, (rounded(radius, CM_PLACES), large_arc, right))
    return Curvature(curvature.kind, _points(curvature.params, RELATIVE_PLACES))


def _edge(edge: Edge) -> Edge:
    if edge.curvature is None:  # a straight edge has no number to round: the (frozen) edge itself
        return edge
    return Edge(edge.start, edge.end, _curvature(edge.curvature), edge.label, edge.provenance)


def _panel(panel: Panel, plan: tuple | None = None, batch: "_Batch | None" = None) -> Panel:
    """The panel rounded: its numbers taken from ``batch`` where ``plan`` put them, or, without a
    plan, rounded one by one."""
    if plan is None:
        return Panel(
            name=panel.name,
            vertices=_points(panel.vertices, CM_PLACES),
            edges=tuple([_edge(e) for e in panel.edges]),
            translation=_values(panel.translation, CM_PLACES),
            rotation=_values(panel.rotation, DEGREE_PLACES),
            label=panel.label,
            provenance=panel.provenance,
        )
    vertices, translation, rotation, curves = plan
    coordinates = batch.take(vertices)
    edges = list(panel.edges)
    for k, params in curves:
        edge, values = edges[k], batch.take(params)
        curvature = edge.curvature
        if curvature.kind == "circle":
            rounded_curve = Curvature(curvature.kind, (values[0], *curvature.params[1:]))
        else:
            rounded_curve = Curvature(curvature.kind, tuple(zip(values[0::2], values[1::2])))
        edges[k] = Edge(edge.start, edge.end, rounded_curve, edge.label, edge.provenance)
    return Panel(
        name=panel.name,
        vertices=tuple(zip(coordinates[0::2], coordinates[1::2])),
        edges=tuple(edges),
        translation=tuple(batch.take(translation)),
        rotation=tuple(batch.take(rotation)),
        label=panel.label,
        provenance=panel.provenance,
    )


class _Batch:
    """Numbers waiting to be rounded, by their places: :meth:`add` says where they wait, and
    after :meth:`round` (every list at once, :func:`_round_finite`) :meth:`take` gives them back."""

    def __init__(self):
        self.waiting: dict[int, list[float]] = {}
        self.done: dict[int, list[float]] = {}

    def add(self, values: list[float], places: int) -> tuple[int, int, int]:
        bucket = self.waiting.setdefault(places, [])
        start = len(bucket)
        bucket += values
        return places, start, len(bucket)

    def round(self) -> None:
        self.done = {places: _round_finite(values, places) for places, values in self.waiting.items()}

    def take(self, where: tuple[int, int, int]) -> list[float]:
        places, start, end = where
        return self.done[places][start:end]


def _finite_numbers(values) -> list[float] | None:
    """The values as floats when every one is a finite number; None otherwise."""
    try:
        numbers = list(map(float, values))
    except (TypeError, ValueError, OverflowError):
        return None
    return numbers if math.isfinite(sum(numbers)) else None


def _plan(panel: Panel, batch: _Batch) -> tuple | None:
    """Put the panel's numbers in ``batch``; where they are (for :func:`_panel`), or None when
    one is not a finite number, a vertex or control point not a pair, or an arc's parameters
    not (radius, large_arc, right): such a panel is rounded number by number."""
    vertices = _finite_numbers(chain.from_iterable(panel.vertices))
    translation, rotation = _finite_numbers(panel.translation), _finite_numbers(panel.rotation)
    if vertices is None or len(vertices) != 2 * len(panel.vertices) or translation is None or rotation is None:
        return None
    curves = []
    for k, edge in enumerate(panel.edges):
        curvature = edge.curvature
        if curvature is None:
            continue
        if curvature.kind == "circle":
            params = _finite_numbers(curvature.params[:1]) if len(curvature.params) == 3 else None
            places = CM_PLACES
        else:
            params = _finite_numbers(chain.from_iterable(curvature.params))
            params = params if params is not None and len(params) == 2 * len(curvature.params) else None
            places = RELATIVE_PLACES
        if params is None:
            return None
        curves.append((k, params, places))
    return (batch.add(vertices, CM_PLACES), batch.add(translation, CM_PLACES), batch.add(rotation, DEGREE_PLACES),
            [(k, batch.add(params, places)) for k, params, places in curves])


#: beyond this a double is not an exact integer count of its last digit's units any more
_EXACT_INTEGERS = 2.0 ** 52


def _round_finite(values: list[float], places: int) -> list[float]:
    """``[round(v, places) + 0.0 for v in values]`` of finite floats, bit for bit, as array
    operations. ``v * 10**places`` is within half an ulp of the exact product; when that is
    surely closer than a half to the nearest integer n (the margin is four times the error),
    n is the integer Python's round picks too, and ``n / 10**places`` (an exact integer divided
    by an exact power of ten, correctly rounded) is the double nearest to the decimal it
    returns. The few values near a half (and any too large to scale) are left to ``round``."""
    if not values:
        return []
    import numpy as np  # the emitters' rounding only: `d2gc --version` stays light

    scale = float(10 ** places)
    numbers = np.array(values, dtype=float)
    with np.errstate(over="ignore", invalid="ignore"):
        scaled = numbers * scale
        whole = np.rint(scaled)
        size = np.abs(scaled)
        sure = (np.abs(scaled - whole) < 0.5 - size * 2.0 ** -51) & (size < _EXACT_INTEGERS)
    out = (whole / scale + 0.0).tolist()
    if not sure.all():
        for i in np.flatnonzero(~sure).tolist():
            out[i] = round(values[i], places) + 0.0
    return out


#: the last pattern rounded and its rounding: the compile's validation, the written files'
#: validation and each emitter round the same (frozen) pattern
_LAST: tuple[Pattern, Pattern] | None = None


def emitted_pattern(pattern: Pattern) -> Pattern:
    """The pattern as every emitter writes it: its numbers at the documented precision (every
    panel's rounded together: :func:`_plain_panels`, else :class:`_Batch`)."""
    global _LAST
    last = _LAST
    if last is not None and last[0] is pattern:
        return last[1]
    panels = _plain_panels(pattern.panels)
    if panels is None:  # a number that is not finite, a point not a pair: panel by panel
        batch = _Batch()
        plans = [_plan(p, batch) for p in pattern.panels]
        batch.round()
        panels = tuple(_panel(p, plan, batch) for p, plan in zip(pattern.panels, plans))
    rounded_pattern = replace(pattern, panels=panels)
    _LAST = (pattern, rounded_pattern)
    return rounded_pattern


def _plain_panels(panels: tuple[Panel, ...]) -> tuple[Panel, ...] | None:
    """The panels rounded, every number of the pattern in one list per precision (the centimetres
    and degrees in one: ``CM_PLACES == DEGREE_PLACES``), or None when one is not a finite number,
    a vertex or control point not a pair, a translation or rotation not a triple, or an arc's
    parameters not (radius, large_arc, right): :func:`_plan` then rounds panel by panel. The
    same numbers as :func:`_plan`'s batch, with a few calls per pattern instead of per number list."""
    cm: list = []  # per panel: its vertices, translation and rotation, then its arcs' radii
    relative: list = []  # every Bezier control point's coordinates
    for panel in panels:
        start = len(cm)
        cm.extend(chain.from_iterable(panel.vertices))
        cm.extend(panel.translation)
        cm.extend(panel.rotation)
        if len(cm) - start != 2 * len(panel.vertices) + 6 or len(panel.translation) != 3:
            return None  # a point not a pair, a translation or rotation not a triple
        for edge in panel.edges:
            curvature = edge.curvature
            if curvature is None:
                continue
            params = curvature.params
            if curvature.kind == "circle":
                if len(params) != 3:
                    return None
                cm.append(params[0])
                continue
            start = len(relative)
            relative.extend(chain.from_iterable(params))
            if len(relative) - start != 2 * len(params):
                return None
    cm, relative = _finite_numbers(cm), _finite_numbers(relative)
    if cm is None or relative is None:
        return None
    cm, relative = _round_finite(cm, CM_PLACES), _round_finite(relative, RELATIVE_PLACES)
    out, at, at_relative = [], 0, 0
    for panel in panels:
        end = at + 2 * len(panel.vertices)
        vertices = tuple(zip(cm[at:end:2], cm[at + 1:end:2]))
        translation, rotation, at = tuple(cm[end:end + 3]), tuple(cm[end + 3:end + 6]), end + 6
        edges = list(panel.edges)
        for k, edge in enumerate(edges):
            curvature = edge.curvature
            if curvature is None:
                continue
            if curvature.kind == "circle":
                rounded_curve = Curvature(curvature.kind, (cm[at], *curvature.params[1:]))
                at += 1
            else:
                stop = at_relative + 2 * len(curvature.params)
                rounded_curve = Curvature(curvature.kind, tuple(zip(relative[at_relative:stop:2],
                                                                    relative[at_relative + 1:stop:2])))
                at_relative = stop
            edges[k] = Edge(edge.start, edge.end, rounded_curve, edge.label, edge.provenance)
        out.append(Panel(name=panel.name, vertices=vertices, edges=tuple(edges), translation=translation,
                         rotation=rotation, label=panel.label, provenance=panel.provenance))
    return tuple(out)
