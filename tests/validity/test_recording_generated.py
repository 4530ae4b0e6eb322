"""`--repair attribute` on the evaluator's generated code (d2gc.runtime.compiled): a recording
design (repair.ReadRecorder) evaluated there records the reads the tree walker records, in the
same order and declarations, and the compile gives the same diagnostics, byte for byte, the
attributed ones included; an error the generated code stops with is the tree walker's."""

from __future__ import annotations

import json
import random

import pytest

from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design
from d2gc.lang import modules as library
from d2gc.pipeline import ProgramText, compile_pattern, load_checked_text
from d2gc.runtime import compiled
from d2gc.runtime import evaluate as E
from d2gc.tools.repair import Read, ReadRecorder
from d2gc.tools.space import compile_checked

DESIGNS = 160  # fuzz designs of seed 0: about 60% of them fail, a third of those in the evaluation


@pytest.fixture(scope="module")
def fuzz():
    import fuzz  # bench/, on sys.path through tests/conftest.py

    fuzz.warm_parent(0, [], None)
    return fuzz


def _tree_walker_only(monkeypatch):
    monkeypatch.setattr(E, "translation_usable", lambda *args: False)


def _sampled(fuzz, index: int):
    bodies = fuzz.body_pool(0)
    return fuzz.fuzz_design(0, index), bodies[random.Random(f"body:0:{index}").randrange(len(bodies))]


def _recorded(design, body):
    recorder = ReadRecorder.of(design)
    result = compile_pattern(recorder, body, repair=None, validate=False)
    return recorder.reads, json.dumps([d.to_json() for d in result.diagnostics], sort_keys=True)


def _attributed(design, body) -> str:
    result = compile_checked(design, body, repair="attribute", name="fuzz")
    return json.dumps([d.to_json() for d in result.diagnostics], sort_keys=True)


@pytest.mark.parametrize("translate_at", [1, compiled.TRANSLATE_AT])
def test_recorded_reads_and_diagnostics_are_the_tree_walkers(fuzz, monkeypatch, translate_at):
    monkeypatch.setattr(compiled, "TRANSLATE_AT", translate_at)
    cases = [_sampled(fuzz, i) for i in range(DESIGNS)]
    reused = []
    original = compiled.evaluate_compiled

    def watched(*args):
        done = original(*args)
        reused.append(done is not None and done[0] is None)
        return done

    monkeypatch.setattr(compiled, "evaluate_compiled", watched)
    fast = [(_recorded(d, b), _attributed(d, b)) for d, b in cases]
    assert any(reused), "no sampled design stopped in the generated code with an error"
    monkeypatch.undo()
    monkeypatch.setattr(compiled, "TRANSLATE_AT", translate_at)
    _tree_walker_only(monkeypatch)
    slow = [(_recorded(d, b), _attributed(d, b)) for d, b in cases]
    for index, (one, other) in enumerate(zip(fast, slow)):
        assert one == other, f"design {index} of seed 0"
    assert sum('"error"' in attributed for _, attributed in slow) > DESIGNS // 3


def test_fuzz_records_are_the_tree_walkers(fuzz, monkeypatch):
    """The long run's records (outcome, codes, parameters, repair facts) of the same designs."""
    ctx = fuzz._Context(0, [], None, 0, "attribute")

    def records():
        return [{k: x for k, x in fuzz.run_one(ctx, i).items() if k not in ("seconds", "cpu_seconds")}
                for i in range(DESIGNS, DESIGNS + 80)]

    fast = records()
    _tree_walker_only(monkeypatch)
    assert fast == records()


_READ_THEN_STOP = """
fn half(x: length) -> length = x / 2
fn pick(x: text) -> length = match x { "never" => 1 cm }
component Garment() {
  let w = half(design.waistband.waist)
  let again = half(design.waistband.waist)
  let width = design.waistband.width
  let stop = pick("other")
}
"""


def test_an_evaluation_the_generated_code_leaves_records_its_reads_once(monkeypatch):
    """The generated code stops where it does not cover a case (no arm matches): the tree walker
    evaluates the design again, and the reads are that evaluation's, not twice over."""
    monkeypatch.setattr(compiled, "TRANSLATE_AT", 1)
    loaded, _ = load_checked_text(ProgramText(_READ_THEN_STOP), library.library_roots())
    module, body = loaded.entry, default_body()
    E.evaluate(module, default_design(), body)  # the module's first evaluation: the tree walker's
    recorder = ReadRecorder.of(default_design())
    assert compiled.evaluate_compiled(module, ReadRecorder.of(default_design()), body, "Garment") is None
    root, diagnostics = E.evaluate(module, recorder, body)
    assert root is None and diagnostics
    tree = ReadRecorder.of(default_design())
    evaluator = E.Evaluator(tree, body)
    with pytest.raises(E.EvalAbort):
        evaluator.run(module, "Garment")
    assert recorder.reads == tree.reads
    assert [r.path for r in recorder.reads] == ["waistband.waist", "waistband.width"]


class _EveryRead(ReadRecorder):
    """A recorder that records every read, not only the first of each place (so a read made twice
    over shows)."""

    def __getitem__(self, path):
        self.reads.append(Read(path, ()))
        return self.values[path]


def test_the_reads_of_an_evaluation_left_to_the_tree_walker_are_forgotten(monkeypatch):
    monkeypatch.setattr(compiled, "TRANSLATE_AT", 1)
    loaded, _ = load_checked_text(ProgramText(_READ_THEN_STOP), library.library_roots())
    module, body = loaded.entry, default_body()
    E.evaluate(module, default_design(), body)
    every = _EveryRead.of(default_design())
    every["waistband.width"]  # a read before the evaluation stays
    E.evaluate(module, every, body)
    assert [r.path for r in every.reads] == ["waistband.width", "waistband.waist", "waistband.waist",
                                              "waistband.width"]


def test_rewinding_a_recorder_forgets_the_reads_after_the_mark():
    recorder = ReadRecorder.of(default_design())
    recorder["waistband.waist"]
    mark = recorder.reads_mark()
    recorder["waistband.width"]
    recorder.rewind_reads(mark)
    assert [r.path for r in recorder.reads] == ["waistband.waist"]
    recorder["waistband.width"]
    recorder["waistband.waist"]  # read before the mark: still known
    assert [r.path for r in recorder.reads] == ["waistband.waist", "waistband.width"]
