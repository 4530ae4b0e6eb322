"""Lowering reads the component tree and changes nothing in it: each panel's origin moves to its
first vertex in the IR exactly as the runtime's ``set_pivot(first, replicate=True)`` would move it
(bit for bit), while the tree keeps its own placement, so lowering it again gives the same pattern."""

from __future__ import annotations

from pathlib import Path

import pytest

from d2gc.inputs.documents import check_path
from d2gc.pattern.lower import lower
from d2gc.pipeline import load_checked, program_location
from d2gc.runtime.evaluate import evaluate

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _tree(example: str):
    checked = check_path(str(EXAMPLES / example), None, beside=False)
    loaded, problems = load_checked(*program_location(None, ()))
    assert loaded.entry is not None and not [d for d in problems if d.is_error]
    root, problems = evaluate(loaded.entry, checked.design, checked.compile_body, entry="Garment")
    assert root is not None and not [d for d in problems if d.is_error]
    return root


def _placement(root) -> list:
    """Every panel's translation and edges' ends, as the bits of their floats (repr)."""
    return [(repr(p.translation), [(repr(e.start), repr(e.end), e.key) for e in p.edges]) for p in root.panels()]


@pytest.mark.parametrize("example", ["pencil-skirt.yaml", "t-shirt.yaml", "fitted-dress.yaml", "pants.yaml"])
def test_lowering_changes_nothing_in_the_tree_and_pivots_as_the_runtime_does(example):
    root = _tree(example)
    before = _placement(root)
    pattern, problems = lower(root, "g")
    assert pattern is not None and not [d for d in problems if d.is_error]
    assert _placement(root) == before
    assert repr(lower(root, "g")[0]) == repr(pattern)
    moved = 0
    for runtime, panel in zip(root.panels(), pattern.panels):  # the runtime's own move of the origin
        first = runtime.edges[0].start
        runtime.set_pivot(first, replicate=True)
        moved += runtime.edges[0].start != first
        assert repr(tuple(map(float, runtime.translation))) == repr(panel.translation)
        ends = {(repr(panel.vertices[e.start]), repr(panel.vertices[e.end])) for e in panel.edges}
        assert ends == {(repr(e.start), repr(e.end)) for e in runtime.edges}
    if example == "pencil-skirt.yaml":  # a panel whose first vertex lies beyond a whole centimetre
        assert moved
