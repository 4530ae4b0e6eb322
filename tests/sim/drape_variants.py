"""Patterns built to fail, made from the corpus skirt (a front, a back, a waistband)."""

from __future__ import annotations

from dataclasses import replace

from d2gc.pattern.ir import EdgeRef, Pattern, Stitch


def _swap_panel(pattern: Pattern, name: str, **changes) -> Pattern:
    return replace(pattern, panels=tuple(replace(p, **changes) if p.name == name else p for p in pattern.panels))


def stitch_across_body(skirt: Pattern) -> Pattern:
    """The side seams join the front's right side to the back's left side and vice versa."""
    crossed = (Stitch(EdgeRef("skirt_front", 3), EdgeRef("skirt_back", 2)),
               Stitch(EdgeRef("skirt_front", 1), EdgeRef("skirt_back", 0)))
    return replace(skirt, stitches=crossed + skirt.stitches[2:])


def panel_inside_body(skirt: Pattern) -> Pattern:
    """The skirt front is placed through the middle of the hips instead of in front of them."""
    front = skirt.panel("skirt_front")
    x, y, _ = front.translation
    return _swap_panel(skirt, "skirt_front", translation=(x, y, 0.0))


def twisted_stitch(skirt: Pattern) -> Pattern:
    """One side seam sewn start-to-start: the seam is twisted half a turn."""
    first = replace(skirt.stitches[0], right_wrong=not skirt.stitches[0].right_wrong)
    return replace(skirt, stitches=(first,) + skirt.stitches[1:])


def gathered_three_to_one(skirt: Pattern) -> Pattern:
    """The skirt front is three times as wide as the waistband front it is sewn to."""
    wb_len = skirt.panel("wb_front").vertices[1][0] - skirt.panel("wb_front").vertices[0][0]
    front = skirt.panel("skirt_front")
    width = front.vertices[1][0] - front.vertices[0][0]
    k = 3 * wb_len / width
    verts = tuple((vx * k, vy) for vx, vy in front.vertices)
    x, y, z = front.translation
    return _swap_panel(skirt, "skirt_front", vertices=verts, translation=(x - (k - 1) * width / 2, y, z))


VARIANTS = {
    "stitch-across-body": stitch_across_body,
    "panel-inside-body": panel_inside_body,
    "twisted-stitch": twisted_stitch,
    "seam-3x-length": gathered_three_to_one,
}
