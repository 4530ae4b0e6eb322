"""Sewing patterns: the frozen IR, lowering of evaluated panels and stitches to it, its
validation, GarmentCode's specification JSON (both ways) and the emitters (JSON, SVG, DXF),
written at a fixed precision."""
