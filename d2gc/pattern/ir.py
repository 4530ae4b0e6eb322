"""The pattern IR: what the compiler produces and every emitter and the drape read.

Frozen dataclasses only: nothing here does I/O or mutates. Geometry is stored exactly as
GarmentCode's specification JSON encodes it (panel-local 2D vertices in cm, an edge loop
whose curvatures are in the edge's relative frame, a 3D translation in cm and intrinsic
XYZ Euler angles in degrees), so that IR -> JSON -> IR is the identity.

Provenance: every panel, edge and stitch may carry the ``Location`` of the program span
that made it, so that validation diagnostics point into the garment program.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from d2gc.diagnostics import Location
from d2gc.inputs.body import Body
from d2gc.inputs.design import Design

Point2 = tuple[float, float]
Point3 = tuple[float, float, float]
CurveKind = Literal["quadratic", "cubic", "circle"]


@dataclass(frozen=True, slots=True)
class Curvature:
    """An edge's curve, in GarmentCode's relative encoding.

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


@dataclass(frozen=True, slots=True)
class Edge:
    """Edge ``k`` of a panel runs from ``vertices[start]`` to ``vertices[end]``."""

    start: int
    end: int
    curvature: Curvature | None = None
    label: str | None = None
    provenance: Location | None = field(default=None, compare=False)


@dataclass(frozen=True, slots=True)
class Panel:
    """A flat piece of fabric: a closed edge loop placed in 3D around the body."""

    name: str
    vertices: tuple[Point2, ...]
    edges: tuple[Edge, ...]
    translation: Point3 = (0.0, 0.0, 0.0)
    rotation: Point3 = (0.0, 0.0, 0.0)
    label: str | None = None
    provenance: Location | None = field(default=None, compare=False)


@dataclass(frozen=True, slots=True)
class EdgeRef:
    panel: str
    edge: int


@dataclass(frozen=True, slots=True)
class Stitch:
    """Two edges sewn together. By default the start of one meets the end of the other;
    ``right_wrong`` means start meets start (GarmentCode's third stitch element)."""

    a: EdgeRef
    b: EdgeRef
    right_wrong: bool = False
    provenance: Location | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Pattern:
    """A whole sewing pattern: panels and stitches in a defined order, and what made it."""

    name: str
    panels: tuple[Panel, ...]
    stitches: tuple[Stitch, ...]
    design: Design | None = field(default=None, compare=False)
    body: Body | None = field(default=None, compare=False)

    def panel(self, name: str) -> Panel:
        for p in self.panels:
            if p.name == name:
                return p
        raise KeyError(name)
