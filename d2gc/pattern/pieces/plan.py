"""The cut-and-sew model: what a pattern becomes when it is cut from fabric.

A :class:`Piece` is one panel as a pattern maker draws it: the sewing line (the panel's
outline), the cutting line (the sewing line pushed out by each edge's seam allowance),
notches, gather marks, dart points, the grainline and the label. A :class:`CutPlan` is
every piece of a pattern plus the seams' matching record and the cut list. Everything is
in the panel's own frame (cm, x right, y up) and frozen; the emitters place and draw it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from d2gc.pattern.ir import Panel

Point2 = tuple[float, float]

#: Edge kinds, as the cut list and the legend name them.
SEAM, DART, HEM, FREE = "seam", "dart", "hem", "free"


@dataclass(frozen=True)
class PrintOptions:
    """How pieces are made ready to cut. Allowances in cm.

    ``edge_allowances`` overrides single edges: ``(("panel", edge_index, cm), ...)``.
    """

    seam_allowance_cm: float = 1.0
    hem_allowance_cm: float = 3.0
    edge_allowances: tuple[tuple[str, int, float], ...] = ()
    #: about one matching notch per this many cm of seam
    notch_spacing_cm: float = 15.0
    #: a corner's cutting line is mitred up to this many allowances from the corner, then clipped
    mitre_limit: float = 3.0
    #: a left and a right piece that are mirror images are printed once, cut as a pair
    merge_mirrored: bool = True

    def override(self, panel: str, edge: int) -> float | None:
        for name, index, cm in self.edge_allowances:
            if name == panel and index == edge:
                return cm
        return None


@dataclass(frozen=True)
class PieceEdge:
    """One edge of a piece's sewing line, sampled (panel frame), with its allowance."""

    index: int
    kind: str
    allowance: float
    length: float
    points: tuple[Point2, ...]
    stitches: tuple[int, ...] = ()  # 1-based numbers of the stitches it is in
    gathered: bool = False          # longer than its partner: gathered or eased onto it


@dataclass(frozen=True)
class Notch:
    """A notch: a short cut from the cutting line towards the sewing line."""

    edge: int
    arc_cm: float       # from the edge's start, along the sewing line
    sewing: Point2      # on the sewing line
    cutting: Point2     # on the cutting line (the sewing point pushed out by the allowance)
    stitch: int         # the stitch it matches across (1-based)
    kind: str = "match"  # "match": matches a notch of the other side; "join": where two seams meet
    #: False where the cutting line does not pass there (a slit narrower than two allowances, bridged by
    #: the cut): the notch is then marked across the sewing line instead
    on_cut: bool = True


@dataclass(frozen=True)
class GatherMark:
    """A gathered or eased edge (longer than the edge it is sewn to): its sewing-line sample
    (in the ring's direction), drawn as ticks just inside it (gathered) or a note (eased)."""

    edge: int
    points: tuple[Point2, ...]
    from_cm: float      # this edge's length
    to_cm: float        # the partner's: gather or ease to this
    kind: str = "gather"  # or "ease"


@dataclass(frozen=True)
class DartMark:
    apex: Point2
    legs: tuple[int, int]


@dataclass(frozen=True)
class CutCount:
    count: int = 1
    mirrored: bool = False           # the second one is the mirror image (cut on doubled fabric)
    twin: str | None = None          # the mirror twin's panel name, printed as this piece


@dataclass(frozen=True)
class Piece:
    name: str
    panel: Panel
    sewing: tuple[Point2, ...]       # closed ring (last point not repeated), counter-clockwise
    cutting: tuple[Point2, ...]      # closed ring, counter-clockwise
    edges: tuple[PieceEdge, ...]
    notches: tuple[Notch, ...] = ()
    gathers: tuple[GatherMark, ...] = ()
    darts: tuple[DartMark, ...] = ()
    grainline: tuple[Point2, Point2] | None = None
    cut: CutCount = field(default_factory=CutCount)
    #: the ring the cutting line is offset from: the sewing line with each dart closed across its mouth
    cut_base: tuple[Point2, ...] = ()
    #: the sewing line crosses itself (validation's pattern-corner-fold): the cut follows its largest part
    crossed: bool = False

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        xs = [p[0] for p in self.cutting] or [0.0]
        ys = [p[1] for p in self.cutting] or [0.0]
        return (min(xs), min(ys), max(xs), max(ys))

    @property
    def cut_text(self) -> str:
        if self.cut.mirrored:
            return f"cut {self.cut.count} (1 pair, mirrored)"
        return f"cut {self.cut.count}"


@dataclass(frozen=True)
class SeamRecord:
    """Both sides of one stitch: their sewing-line lengths and notch positions (arc length
    from the ends that meet), so that matching can be checked."""

    stitch: int
    a: tuple[str, int]
    b: tuple[str, int]
    length_a: float
    length_b: float
    gathered: bool
    notches_a: tuple[float, ...]
    notches_b: tuple[float, ...]


@dataclass(frozen=True)
class CutPlan:
    pattern: str
    size: str                         # the body the pattern was made for
    pieces: tuple[Piece, ...]         # the pieces to print, in IR order (mirror twins merged)
    seams: tuple[SeamRecord, ...]
    options: PrintOptions
    invalid: tuple[str, ...] = ()     # error codes of a pattern written with allow-invalid
    size_code: str = ""               # the body as a short size for labels: H172 B100 W84 Hp103

    def cut_list(self) -> list[dict]:
        """One row per printed piece: plain data for tables and JSON."""
        return [{"piece": p.name, "panel": p.panel.name, "twin": p.cut.twin, "count": p.cut.count,
                 "mirrored": p.cut.mirrored, "cut": p.cut_text,
                 "seam_allowance_cm": sorted({e.allowance for e in p.edges if e.kind != HEM}),
                 "hem_allowance_cm": sorted({e.allowance for e in p.edges if e.kind == HEM}),
                 "notches": len(p.notches), "gathered_edges": [g.edge for g in p.gathers if g.kind == "gather"],
                 "eased_edges": [g.edge for g in p.gathers if g.kind == "ease"],
                 "darts": len(p.darts), "outline_crosses_itself": p.crossed} for p in self.pieces]
