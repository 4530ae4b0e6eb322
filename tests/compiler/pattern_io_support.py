"""Helpers for the pattern I/O, validation and emitter tests (imported by those test files)."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import pytest

from d2gc.pattern.gcjson import read_pattern
from d2gc.pattern.ir import Curvature, Edge, EdgeRef, Panel, Pattern, Stitch
from shared_data import shared_path

REPO = Path(__file__).resolve().parents[2]
SHARED = shared_path()
CORPUS = SHARED / "corpus"
GOLDEN = REPO / "tests" / "golden" / "compiler_emit"
SCHEMA = SHARED / "reference" / "garmentcode_specification.schema.json"


def need_shared() -> Path:
    if not CORPUS.is_dir():
        pytest.skip(f"reference material {SHARED} is absent (it is not part of a user's clone)")
    return SHARED


def corpus_files() -> list[Path]:
    """Every GarmentCode-written pattern in ../shared, sorted."""
    need_shared()
    files = sorted(CORPUS.glob("*/*/specification.json"))
    return files + sorted((SHARED / "garmentcode" / "patterns").glob("*.json"))


def sample(files: list[Path], count: int) -> list[Path]:
    """An evenly spread, deterministic subset."""
    if len(files) <= count:
        return files
    step = len(files) / count
    return [files[int(i * step)] for i in range(count)]


def status_of(spec: Path) -> str:
    return json.loads((spec.parent / "meta.json").read_text())["status"]


def load(path: Path) -> Pattern:
    pattern, diagnostics = read_pattern(path.read_text(encoding="utf-8"), str(path))
    assert pattern is not None, [d.message for d in diagnostics]
    return pattern


def square(name: str = "sq", size: float = 10.0, *, translation=(0.0, 100.0, 20.0), rotation=(0.0, 0.0, 0.0),
           curvatures: dict[int, Curvature] | None = None) -> Panel:
    """A counter-clockwise square panel facing +z (outward when placed at z > 0)."""
    curvatures = curvatures or {}
    vertices = ((0.0, 0.0), (size, 0.0), (size, size), (0.0, size))
    edges = tuple(Edge(i, (i + 1) % 4, curvatures.get(i)) for i in range(4))
    return Panel(name, vertices, edges, translation, rotation, "body")


def two_squares(**stitch_kwargs) -> Pattern:
    """Front and back squares, side edges sewn so that start meets end (a valid pattern)."""
    front = square("front", translation=(-5.0, 100.0, 20.0))
    back = Panel("back", front.vertices, tuple(Edge(e.end, e.start) for e in reversed(front.edges)),
                 (-5.0, 100.0, -20.0), (0.0, 0.0, 0.0), "body")
    # back runs clockwise in its frame: seen from behind (outside) it is counter-clockwise
    stitches = (Stitch(EdgeRef("front", 1), EdgeRef("back", 2), **stitch_kwargs),)
    return Pattern("two", (front, back), stitches)


def next_float_up(pattern: Pattern) -> Pattern:
    """Every vertex, translation and Bézier control one float higher: the pattern another
    machine's libm or BLAS might have built."""
    def up(v: float) -> float:
        return math.nextafter(v, math.inf)

    def curvature(c):
        if c is None or c.kind == "circle":
            return c
        return Curvature(c.kind, tuple((up(u), up(w)) for u, w in c.params))

    panels = tuple(replace(
        p, vertices=tuple((up(x), up(y)) for x, y in p.vertices), translation=tuple(up(v) for v in p.translation),
        edges=tuple(replace(e, curvature=curvature(e.curvature)) for e in p.edges)) for p in pattern.panels)
    return replace(pattern, panels=panels)
