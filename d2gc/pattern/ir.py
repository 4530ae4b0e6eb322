"""The pattern IR: what the compiler produces and every emitter and the drape read.

Frozen dataclasses only: nothing here does I/O or mutates. Geometry is stored exactly as
GarmentCode's specification JSON encodes it (panel-local 2D vertices in cm, an edge loop
whose curvatures are in the edge's relative frame, a 3D translation in cm and intrinsic
XYZ Euler angles in degrees), so that IR -> JSON -> IR is the identity.
The curve encoding, :class:`Curvature`, is the geometry kernel's
(:mod:`d2gc.runtime.geometry`); pattern users take it from here.

Provenance: every panel, edge and stitch may carry the ``Location`` of the program span
that made it, so that validation diagnostics point into the garment program.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from d2gc.diagnostics import Location
from d2gc.inputs.body import Body
from d2gc.inputs.design import Design
from d2gc.runtime.geometry import Curvature, Point2, Point3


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
