"""A read that cannot fail (a parameter of the table, a measurement the body has, a point's
coordinate, an edge's end) and a list joined within the limits are made without building the
node's location; the reads that fail still report at their place, as the tree walker does."""

from __future__ import annotations

import pytest

from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design
from d2gc.lang import modules as library
from d2gc.pipeline import ProgramText, load_checked_text
from d2gc.runtime import compiled, geometry
from d2gc.runtime import evaluate as E

_READS = """component Garment() {
  let length = design.pencil_skirt.length
  let bottom = design.meta.bottom
  let hips = body.hips / 4
  let p = (3 cm, 4 cm)
  let across = p.x + p.y
  let side = line((0 cm, 0 cm), (0 cm, 10 cm))
  let top = side.end.y - side.start.y
  let joined = [1 cm] + [2 cm, 3 cm]
}"""

_FAILING = {
    "unknown measurement": "component Garment() { let a = body.no_such_measure }",
    "unknown coordinate": "component Garment() { let p = (1 cm, 2 cm)\n let a = p.z }",
    "unknown member of a point": "component Garment() { let p = (1 cm, 2 cm)\n let a = p.start }",
}


@pytest.fixture(autouse=True)
def _translate_at_once(monkeypatch):
    monkeypatch.setattr(compiled, "TRANSLATE_AT", 1)


def _module(text: str):
    loaded, _ = load_checked_text(ProgramText(text), library.library_roots())
    assert loaded.entry is not None
    return loaded.entry


def _tree(module):
    geometry.clear_caches()
    evaluator = E.Evaluator(default_design(), default_body())
    try:
        return evaluator.run(module, "Garment"), list(evaluator.reported.values())
    except E.EvalAbort as abort:
        return None, [*evaluator.reported.values(), abort.diagnostic]


def _watch_locations(monkeypatch) -> list:
    built = []
    original = E.Evaluator.loc
    monkeypatch.setattr(E.Evaluator, "loc", lambda self, node, frame: built.append(node) or original(self, node, frame))
    return built


def test_reads_that_cannot_fail_build_no_location(monkeypatch):
    module = _module(_READS)
    tree_root, _ = _tree(module)
    built = _watch_locations(monkeypatch)
    root, diagnostics = compiled.evaluate_compiled(module, default_design(), default_body(), "Garment")
    assert not diagnostics
    assert repr(root.members) == repr(tree_root.members)
    assert root.members["across"] == 7.0 and root.members["top"] == 10.0
    assert root.members["hips"] == default_body()["hips"] / 4
    assert root.members["joined"] == [1.0, 2.0, 3.0]
    assert not [node for node in built if type(node).__name__ in ("Member", "Binary")]
    tree_built = len(built)
    _tree(module)
    assert len(built) > tree_built  # the tree walker's general path builds them (so the watch sees them)


@pytest.mark.parametrize("name", sorted(_FAILING))
def test_reads_that_fail_report_where_the_tree_walker_does(name):
    module = _module(_FAILING[name])
    tree_root, tree_diagnostics = _tree(module)
    assert tree_root is None and tree_diagnostics
    geometry.clear_caches()
    fast = compiled.evaluate_compiled(module, default_design(), default_body(), "Garment")
    assert fast is not None and fast[0] is None
    assert repr(fast[1]) == repr(tree_diagnostics)
    assert fast[1][-1].location.line is not None
