"""The read recorder of ``--repair attribute`` places its reads (declaration stack -> scopes) only
when they are asked for: a compile whose errors need no attribution never places them, and the
reads placed later are those an eager recorder would have made."""

from __future__ import annotations

from types import SimpleNamespace

from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design
from d2gc.lang.ast import Span
from d2gc.tools import repair
from d2gc.tools.repair import Read, ReadRecorder, _innermost, _scopes
from d2gc.tools.space import Attribution, compile_checked


def _counting(monkeypatch) -> list:
    placed = []
    original = ReadRecorder._place_pending
    monkeypatch.setattr(ReadRecorder, "_place_pending", lambda self: placed.append(self) or original(self))
    return placed


def test_a_compile_with_nothing_to_attribute_places_no_read(monkeypatch):
    placed = _counting(monkeypatch)
    shirt = default_design().with_values({"meta.upper": "FittedShirt"})
    result = compile_checked(shirt, default_body(), repair="attribute", name="g")
    assert result.pattern is not None and not any(d.is_error for d in result.diagnostics)
    empty = compile_checked(default_design(), default_body(), repair="attribute", name="g")
    assert [d.code for d in empty.diagnostics if d.is_error] == ["design-empty"]  # names the garment switches
    assert placed == []


def test_the_step_answers_as_attribute_where_nothing_needs_attribution(monkeypatch):
    placed = _counting(monkeypatch)
    shirt = default_design().with_values({"meta.upper": "FittedShirt"})
    recorder = ReadRecorder.of(shirt)
    result = compile_checked(recorder, default_body(), repair="off", name="g")
    assert recorder._pending  # the compile read parameters
    got = Attribution(search=False, recorded=recorder)(shirt, default_body(), result, {"name": "g"})
    assert got == list(result.diagnostics) == repair.attribute(shirt, default_body(), result, search=False,
                                                              reads=[])
    assert placed == []


def _eager_reads(steps) -> list[Read]:
    """What a recorder placing each read at once records: the first read of each path in each
    innermost scope, with the chain of the stack at that read."""
    seen, reads = set(), []
    for stack, path in steps:
        key = (path, _innermost(stack, {}))
        if key not in seen:
            seen.add(key)
            reads.append(Read(path, _scopes(stack, {})))
    return reads


def test_reads_placed_late_are_the_reads_placed_at_once(monkeypatch):
    module = SimpleNamespace(file="garment.d2g")
    garment = SimpleNamespace(name="Garment", span=Span(1, 1, 90, 1))
    skirt = SimpleNamespace(name="Skirt", span=Span(10, 1, 40, 1))
    recorder = ReadRecorder.of(default_design())
    stack: list = []
    recorder.attach_evaluator(SimpleNamespace(declarations=stack))
    steps = []
    for entries, path in (([garment], "skirt.length"), ([garment, skirt], "skirt.length"),
                          ([garment, skirt], "skirt.length"), ([garment], "waistband.waist"),
                          ([garment, skirt], "waistband.waist")):
        stack[:] = [(decl, module) for decl in entries]
        recorder[path]
        steps.append((tuple(stack), path))
    stack.clear()  # the stack has moved on: the reads keep the stack as it stood at each
    assert recorder._pending and not recorder._reads
    assert recorder.reads == _eager_reads(steps)
    assert len(recorder.reads) == 4 and not recorder._pending


def test_the_shared_scopes_are_bounded(monkeypatch):
    monkeypatch.setattr(repair, "SCOPES_KEPT", 3)
    monkeypatch.setattr(repair, "_SCOPES", {})
    module = SimpleNamespace(file="garment.d2g")
    for k in range(6):
        recorder = ReadRecorder.of(default_design())
        declaration = SimpleNamespace(name=f"d{k}", span=Span(k + 1, 1, k + 1, 9))
        recorder.attach_evaluator(SimpleNamespace(declarations=[(declaration, module)]))
        recorder["skirt.length"]
        assert recorder.reads[0].scopes[0].name == f"d{k}"
        assert len(repair._SCOPES) <= 4
