"""What an evaluation leaves behind is freed by reference counting, not by the cyclic collector:
the evaluator holds no reference cycle, and a component tree that has been lowered (or an
evaluation that stopped) has its cycles broken by values.release / release_table."""

from __future__ import annotations

import gc
import weakref

import pytest
from shared_data import shared_path

from d2gc.inputs.body import default_body, read_body
from d2gc.inputs.design import default_design
from d2gc.inputs.documents import check_path
from d2gc.inputs.source import load_path
from d2gc.lang import modules as library
from d2gc.pattern.lower import lower
from d2gc.pipeline import ProgramText, compile_design, load_checked, load_checked_text
from d2gc.runtime import compiled
from d2gc.runtime import evaluate as E
from d2gc.runtime import values as v


@pytest.fixture
def no_cyclic_gc():
    """Only reference counting frees objects while a test runs."""
    was = gc.isenabled()
    gc.disable()
    gc.collect()
    yield
    if was:
        gc.enable()


def _library_module():
    loaded, problems = load_checked(library.BUILTIN_LIBRARY / library.ENTRY_FILE, library.library_roots())
    assert not problems
    return loaded.entry


def _skirt():
    """A corpus pencil skirt (four panels, interfaces and stitches): (design, body)."""
    folder = shared_path("corpus", "sweep", "sweep_pencil_skirt.front_slit__0.45")
    body, _ = read_body(load_path(str(folder / "body.yaml"))[0])
    checked = check_path(str(folder / "design.yaml"), body, beside=False)
    assert checked.design is not None
    return checked.design, checked.compile_body


def test_an_evaluator_is_freed_as_soon_as_it_is_dropped(no_cyclic_gc):
    evaluator = E.Evaluator(default_design(), default_body())
    evaluator.run(_library_module(), "Garment")
    gone = weakref.ref(evaluator)
    del evaluator
    assert gone() is None


@pytest.mark.parametrize("translated", [False, True])
def test_a_released_garment_tree_is_freed_by_reference_counting(shared, no_cyclic_gc, monkeypatch, translated):
    """The default garment, built by the tree walker or by the generated code: panels whose
    interfaces name them, the edge table that names each outline's panel, their edges."""
    monkeypatch.setattr(compiled, "TRANSLATE_AT", 1)
    module, (design, body) = _library_module(), _skirt()
    if translated:
        root, problems = compiled.evaluate_compiled(module, design, body, "Garment")
    else:
        root, problems = E.Evaluator(design, body).run(module, "Garment"), []
    assert root is not None and not [d for d in problems if d.is_error]
    pattern, _ = lower(root, "g", design, body)
    panels = root.panels()
    assert panels and any(p.interfaces for p in panels)
    refs = [weakref.ref(p) for p in panels] + [weakref.ref(root), weakref.ref(panels[0].edges[0])]
    v.release(root)
    del root, panels
    assert [r() for r in refs] == [None] * len(refs)
    assert pattern.panels  # what was lowered does not depend on the tree


def test_a_released_tree_lowers_as_before(shared):
    """release runs after lowering, and lowering again first gives the same pattern."""
    module, (design, body) = _library_module(), _skirt()
    root = E.Evaluator(design, body).run(module, "Garment")
    first = repr(lower(root, "g", design, body))
    again = E.Evaluator(design, body).run(module, "Garment")
    assert repr(lower(again, "g", design, body)) == first


_STOPS = """
panel P(name: text) {
    let a = (0 cm, 0 cm)
    let b = (10 cm, 0 cm)
    let c = (0 cm, 10 cm)
    outline([line(a, b), line(b, c), line(c, a)])
    interface side = iface([line(a, b)])
}
component Garment() {
    let p = P("p")
    let x = fail("stop here")
}
"""


def test_the_panels_of_an_evaluation_that_stopped_are_freed(no_cyclic_gc, monkeypatch):
    loaded, _ = load_checked_text(ProgramText(_STOPS), library.library_roots())
    module = loaded.entry
    made: list = []
    real = v.Panel.replace_edges

    def watched(panel, edges):
        made.append(weakref.ref(panel))
        real(panel, edges)

    monkeypatch.setattr(v.Panel, "replace_edges", watched)
    root, diagnostics = E.evaluate(module, default_design(), default_body())
    assert root is None and [d.code for d in diagnostics] == ["eval-failed"]
    assert made and all(r() is None for r in made)


def test_a_compile_leaves_no_cyclic_garbage(shared, no_cyclic_gc):
    """The pipeline releases the tree once lowered: nothing of a compile waits for the collector."""
    design, body = _skirt()
    compile_design(design, body)
    compile_design(design, body)  # the second evaluation is the generated code's
    gc.collect()
    gc.set_debug(gc.DEBUG_SAVEALL)
    try:
        result = compile_design(design, body)
        assert result.ok
        del result
        gc.collect()
        kinds = {type(x).__name__ for x in gc.garbage}
    finally:
        gc.set_debug(0)
        gc.garbage.clear()
    assert not kinds & {"Panel", "Edge", "Interface", "Entry", "Evaluator", "EdgeTable", "Component"}
