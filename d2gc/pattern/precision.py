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
    isfinite = math.isfinite  # rounded(c, places), inline: a pattern has a few hundred coordinates
    return tuple([tuple([round(float(c), places) + 0.0 if isfinite(c) else float(c) for c in p]) for p in points])


def _curvature(curvature: Curvature | None) -> Curvature | None:
    if curvature is None:
        return None
    if curvature.kind == "circle":
        radius, large_arc, right = curvature.params
        return replace(curvature, params=(rounded(radius, CM_PLACES), large_arc, right))
    return replace(curvature, params=_points(curvature.params, RELATIVE_PLACES))


def _edge(edge: Edge) -> Edge:
    if edge.curvature is None:  # a straight edge has no number to round: the (frozen) edge itself
        return edge
    return replace(edge, curvature=_curvature(edge.curvature))


def _panel(panel: Panel) -> Panel:
    return replace(
        panel,
        vertices=_points(panel.vertices, CM_PLACES),
        edges=tuple(_edge(e) for e in panel.edges),
        translation=tuple(rounded(v, CM_PLACES) for v in panel.translation),
        rotation=tuple(rounded(v, DEGREE_PLACES) for v in panel.rotation),
    )


#: the last pattern rounded and its rounding: the compile's validation, the written files'
#: validation and each emitter round the same (frozen) pattern
_LAST: tuple[Pattern, Pattern] | None = None


def emitted_pattern(pattern: Pattern) -> Pattern:
    """The pattern as every emitter writes it: its numbers at the documented precision."""
    global _LAST
    last = _LAST
    if last is not None and last[0] is pattern:
        return last[1]
    rounded_pattern = replace(pattern, panels=tuple(_panel(p) for p in pattern.panels))
    _LAST = (pattern, rounded_pattern)
    return rounded_pattern
