"""A compiled pattern is rounded and validated once, however many files are written from it
(the compile's validation, the writer's and each emitter's rounding used to repeat the work);
another pattern, even an equal one, is validated afresh."""

from __future__ import annotations

from dataclasses import replace

from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design
from d2gc.pattern import precision, validate
from d2gc.pattern.emit import write_outputs
from d2gc.pattern.precision import emitted_pattern
from d2gc.pipeline import compile_design


def _counted(monkeypatch, module, name) -> list:
    calls = []
    original = getattr(module, name)

    def counting(*args, **kwargs):
        calls.append(args[0] if args else None)
        return original(*args, **kwargs)

    monkeypatch.setattr(module, name, counting)
    return calls


def test_a_compile_and_its_files_round_and_validate_the_pattern_once(monkeypatch, tmp_path):
    pants = default_design().with_values({"meta.bottom": "Pants"})
    validated = _counted(monkeypatch, validate, "_validate")
    rounded = _counted(monkeypatch, precision, "_plain_panels")  # one call rounds every panel
    result = compile_design(pants, default_body())
    assert result.ok and len(validated) == 1
    rounded_once = len(rounded)
    assert rounded_once == 1
    outcome = write_outputs(result.pattern, tmp_path, ["json", "svg", "dxf"])
    assert outcome.ok and len(outcome.written) == 3
    assert len(validated) == 1 and len(rounded) == rounded_once
    assert outcome.diagnostics == [d for d in result.diagnostics if d.code.startswith("pattern-")]


def test_another_pattern_object_is_validated_again_and_gets_its_own_findings(monkeypatch):
    result = compile_design(default_design().with_values({"meta.bottom": "Pants"}), default_body())
    validated = _counted(monkeypatch, validate, "_validate")
    first = validate.validate_pattern(result.pattern)
    equal_copy = replace(result.pattern)
    assert validate.validate_pattern(equal_copy) == first
    broken = replace(result.pattern, panels=())
    assert [d.code for d in validate.validate_pattern(broken)][:1] == ["pattern-empty"]
    assert validate.validate_pattern(result.pattern) == first
    assert len(validated) == 4
    assert emitted_pattern(broken) is emitted_pattern(broken)
    assert emitted_pattern(equal_copy) == emitted_pattern(result.pattern)


def test_a_caller_changing_the_returned_list_does_not_change_the_next_answer():
    result = compile_design(default_design().with_values({"meta.bottom": "Pants"}), default_body())
    broken = replace(result.pattern, panels=())
    found = validate.validate_pattern(broken)
    found.append("not a diagnostic")
    assert "not a diagnostic" not in validate.validate_pattern(broken)
