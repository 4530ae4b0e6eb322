"""Patterns ready to cut and sew: seam allowances, notches, gather marks, darts, grainlines,
mirrored pairs and the cut list (docs/print.md). :func:`build_cut_plan` turns a pattern IR
into a :class:`CutPlan`; the SVG, PDF and DXF-AAMA emitters draw it."""

from d2gc.pattern.pieces.build import build_cut_plan, size_code, size_label
from d2gc.pattern.pieces.plan import (DART, FREE, HEM, SEAM, CutCount, CutPlan, DartMark, GatherMark, Notch, Piece,
                                       PieceEdge, PrintOptions, SeamRecord)

__all__ = ["CutCount", "CutPlan", "DART", "DartMark", "FREE", "GatherMark", "HEM", "Notch", "Piece", "PieceEdge",
           "PrintOptions", "SEAM", "SeamRecord", "build_cut_plan", "size_code", "size_label"]
