"""The broken-program corpus: every program in tests/cases/programs gives its expected diagnostics.

Each `<name>.d2g` has a golden `<name>.json` listing the diagnostics (code, severity, line,
column) that compiling it on the default design and body must give, in source order. Run with
D2GC_UPDATE_GOLDEN=1 to rewrite the goldens after a deliberate change (and review the diff).
"""

import json
import os
from pathlib import Path

import pytest

from d2gc.diagnostics.codes import registry
from d2gc.pipeline import check_programs, compile_design
from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design

CASES = Path(__file__).resolve().parents[1] / "cases" / "programs"
PROGRAMS = sorted(CASES.glob("*.d2g"))


def _summary(diagnostics):
    return [{"code": d.code, "severity": d.severity.value, "line": d.location.line, "column": d.location.column}
            for d in diagnostics]


@pytest.mark.parametrize("program", PROGRAMS, ids=lambda p: p.stem)
def test_broken_program_gives_expected_diagnostics(program):
    result = compile_design(default_design(), default_body(), program=program)
    got = _summary(result.diagnostics)
    golden = program.with_suffix(".json")
    if os.environ.get("D2GC_UPDATE_GOLDEN"):
        golden.write_text(json.dumps(got, indent=2) + "\n")
    expected = json.loads(golden.read_text())
    assert got == expected
    assert not result.ok, "a broken program must not compile cleanly"
    for d in result.diagnostics:
        assert d.code in registry(), d.code
        assert d.location.file and d.location.line, f"{d.code} has no source location"


def test_corpus_covers_the_required_failures():
    codes = {entry["code"] for p in PROGRAMS for entry in json.loads(p.with_suffix(".json").read_text())}
    required = {"syntax-error", "unknown-name", "unknown-design-parameter", "unit-mismatch",
                "match-not-exhaustive", "loop-unbounded", "eval-recursion-limit", "eval-step-limit",
                "pattern-self-intersection", "stitch-edge-twice", "stitch-edge-missing",
                "import-outside-library", "geometry-error", "wrong-arity", "not-allowed-here",
                "unused-definition"}
    assert required <= codes, required - codes


def test_check_programs_lints_a_folder_without_running_it():
    diagnostics = check_programs([CASES / "unit_length_plus_angle.d2g", CASES / "syntax_semicolon.d2g"])
    assert [d.code for d in diagnostics] == ["syntax-error", "unit-mismatch", "unit-mismatch"]


def test_the_builtin_entry_program_checks_clean():
    """garment.d2g and every library file it imports: no error and no warning."""
    entry = Path(__file__).resolve().parents[2] / "d2gc" / "library" / "garment.d2g"
    assert check_programs([entry]) == []


def test_unknown_names_come_with_suggestions():
    result = compile_design(default_design(), default_body(), program=CASES / "unknown_name.d2g")
    by_code = {d.code: d for d in result.diagnostics}
    # close names are candidates (ctx.candidates); ctx.suggestions is for {param, value, from} repairs
    assert by_code["unknown-name"].ctx["candidates"] == ("width",)
    assert "design.skirt.length" in by_code["unknown-design-parameter"].ctx["candidates"]
    assert by_code["unknown-measurement"].ctx["candidates"][0] == "body.hips"
    assert all(d.suggestions == () for d in by_code.values())
