"""Shared by the print tests: the examples compiled once, and small hand-made patterns."""

from __future__ import annotations

import functools
from pathlib import Path

from d2gc.pattern.ir import Edge, EdgeRef, Panel, Pattern, Stitch
from d2gc.pattern.precision import emitted_pattern

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = sorted(p for p in (REPO / "examples").glob("*.yaml") if p.stem != "mean-body")
GOLDEN = REPO / "tests" / "golden" / "print"


@functools.lru_cache(maxsize=None)
def example(name: str) -> Pattern:
    import d2gc

    result = d2gc.compile(REPO / "examples" / f"{name}.yaml")
    assert result.pattern is not None, name
    return emitted_pattern(result.pattern.ir)


def rectangle(name: str, width: float, height: float, x: float = 0.0) -> Panel:
    vertices = ((x, 0.0), (x + width, 0.0), (x + width, height), (x, height))
    return Panel(name, vertices, tuple(Edge(k, (k + 1) % 4) for k in range(4)))


def two_rectangles(right_wrong: bool = False) -> Pattern:
    """A front and a back of 30 x 50 cm sewn along both sides (edges 1 and 3)."""
    front, back = rectangle("front", 30, 50), rectangle("back", 30, 50, x=40)
    return Pattern("tube", (front, back), (Stitch(EdgeRef("front", 1), EdgeRef("back", 3), right_wrong),
                                           Stitch(EdgeRef("front", 3), EdgeRef("back", 1), right_wrong)))
