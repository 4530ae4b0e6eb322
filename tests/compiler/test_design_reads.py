"""A design that watches its reads (the repair's ReadRecorder) sees every read of every
parameter, in every declaration that reads it: the evaluator remembers parameter values
within a compile only for a design that does not watch."""

from __future__ import annotations

from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design
from d2gc.pipeline import ProgramText, compile_design
from d2gc.tools.repair import ReadRecorder, failing_scopes, relevance_tiers

# the length is read first by the panel that builds, then by the one that fails
_TWO_PANELS = """panel plain(name: text) {
  let w = 20 cm + design.skirt.length * 10 cm
  outline(polygon((0 cm, 0 cm), (w, 0 cm), (w, 10 cm), (0 cm, 10 cm)))
}
panel refused(name: text) {
  let w = design.skirt.length * 10 cm + design.flare_skirt.cut.depth * 1 cm
  if w > 0 cm {
    fail("this panel refuses every length")
  }
  outline(polygon((0 cm, 0 cm), (w, 0 cm), (w, 10 cm), (0 cm, 10 cm)))
}
component Garment() {
  let a = plain("a")
  let b = refused("b")
}"""


def test_a_parameter_read_again_in_the_failing_panel_is_placed_in_that_panel():
    recorder = ReadRecorder.of(default_design())
    result = compile_design(recorder, default_body(), program=ProgramText(_TWO_PANELS, "two.d2g"))
    errors = [d for d in result.diagnostics if d.is_error]
    assert [d.code for d in errors] == ["eval-failed"]
    failing = failing_scopes(errors, recorder.reads)
    assert [s.name for s in failing] == ["refused"]
    where = {(r.path, r.scopes[-1].name) for r in recorder.reads}
    assert {("skirt.length", "plain"), ("skirt.length", "refused")} <= where
    inside = relevance_tiers(recorder.reads, failing)[0]
    assert set(inside) == {"skirt.length", "flare-skirt.cut.depth"}


def test_a_design_that_does_not_watch_gets_the_same_pattern_as_one_that_does():
    program = ProgramText(_TWO_PANELS.replace("w > 0 cm", "w < 0 cm"), "two.d2g")
    plain = compile_design(default_design(), default_body(), program=program)
    watched = compile_design(ReadRecorder.of(default_design()), default_body(), program=program)
    assert plain.pattern is not None and plain.ok
    assert watched.pattern == plain.pattern
    assert [d.code for d in watched.diagnostics] == [d.code for d in plain.diagnostics]
