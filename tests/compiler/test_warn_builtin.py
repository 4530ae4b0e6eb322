"""warn(code, message, hint, facts): a program reports a registered warning and goes on.

The garment library uses it where it clamps a value to keep a panel buildable (for instance
garment-hem-curve-clamped); reject(...) is its counterpart that stops the evaluation.
"""

from __future__ import annotations

from pathlib import Path

from d2gc.pipeline import compile_design
from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design

CODE = "garment-hem-curve-clamped"  # any registered warning code will do

PROGRAM = '''fn limited(x: ratio) -> ratio {
  if x > 0.5 {
    warn("%(code)s", "x = " + fmt(x, 2) + " takes effect as 0.5", "use 0.5 or less",
         [fact("param", "x"), fact("value", x), fact("effective", 0.5), none])
    return 0.5
  }
  return x
}

panel square(name: text, side: length) {
  let a = (0 cm, 0 cm)
  outline(polyline(a, (side, 0 cm), (side, side), (0 cm, side)), line((0 cm, side), a))
}

component Garment() {
  let first = limited(0.75)
  let again = limited(0.75)
  let sheet = square("sheet", first * 40 cm + again * 0 cm)
  %(tail)s
}
'''


def _compile(tmp_path: Path, code: str = CODE, tail: str = ""):
    entry = tmp_path / "garment.d2g"
    entry.write_text(PROGRAM % {"code": code, "tail": tail}, encoding="utf-8")
    return compile_design(default_design(), default_body(), library_dirs=(tmp_path,), program=entry)


def test_warning_is_reported_once_and_the_pattern_is_built(tmp_path):
    result = _compile(tmp_path)
    assert result.ok and result.pattern is not None
    assert result.pattern.panel("sheet").vertices[1] == (20.0, 0.0)  # built with the clamped 0.5
    warnings = [d for d in result.diagnostics if d.code == CODE]
    assert len(warnings) == 1  # the second, memoised call does not report again
    w = warnings[0]
    assert w.severity.value == "warning" and w.message == "x = 0.75 takes effect as 0.5"
    assert w.hint == "use 0.5 or less"
    assert dict(w.ctx) == {"param": "x", "value": 0.75, "effective": 0.5}  # the none fact is left out
    assert w.location.file.endswith("garment.d2g") and w.location.line == 3


def test_warnings_survive_a_later_failure(tmp_path):
    result = _compile(tmp_path, tail='fail("stop here")')
    assert result.pattern is None
    assert {d.code for d in result.diagnostics} >= {CODE, "eval-failed"}


def test_an_error_code_is_refused(tmp_path):
    result = _compile(tmp_path, code="garment-too-long")
    errors = [d for d in result.diagnostics if d.is_error]
    assert [d.code for d in errors] == ["eval-error"]
    assert "must be a warning or an info" in errors[0].message and "use reject" in errors[0].message


def test_an_unregistered_code_is_refused(tmp_path):
    result = _compile(tmp_path, code="no-such-code")
    errors = [d for d in result.diagnostics if d.is_error]
    assert [d.code for d in errors] == ["eval-error"] and "registered diagnostic code" in errors[0].message
