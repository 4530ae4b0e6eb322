"""What a diagnostic says to a person: hints that suggest only values that work, no internal
names or unformatted placeholders, the source line of a syntax error, one severity per code,
and errors of the garment program tied back to the design values behind them (issue 22)."""

from __future__ import annotations

import io
import json
import pickle
import re
from dataclasses import replace
from pathlib import Path

import pytest

from d2gc.cli import run
from d2gc.diagnostics.codes import registry
from d2gc.diagnostics import Diagnostic, Location, Severity, make
from d2gc.diagnostics.render import format_text
from d2gc.inputs.documents import check_path, point_at_design
from d2gc.inputs.params import BY_PATH, PARAMS
from d2gc.inputs.value_checks import check_param, unit_text

REPO = Path(__file__).resolve().parents[2]
CASES = REPO / "tests" / "cases" / "inputs"
REGRESSIONS = REPO / "tests" / "validity" / "regressions"

# what must never reach a person: ctx field references, GarmentCode's internal derived body
# names, unformatted {placeholders}, Python object reprs
_LEAKS = re.compile(r"ctx\.|body\._|\{[a-z_]*\}|mappingproxy|<[\w.]+ object at|"
                    r"(?:[=(\[:,]\s*|\b(?:got|is|was|of)\s+)(?:None|True|False)\b")
_CODE_SPANS = re.compile(r"`[^`]*`|'[^']*'|\"[^\"]*\"")  # code and quoted text may hold any characters


def _leaks(text: str | None) -> list[str]:
    return _LEAKS.findall(_CODE_SPANS.sub("", text or ""))


def _validate_json(*paths: str | Path) -> tuple[int, list[dict]]:
    out, err = io.StringIO(), io.StringIO()
    code = run(["validate", "--format", "json", *map(str, paths)], out, err)
    report = json.loads(out.getvalue())
    return code, [d for f in report["files"] for d in f["diagnostics"]]


def _hint(path: str, value) -> str:
    _, problems = check_param(BY_PATH[path], value, Location())
    assert len(problems) == 1, problems
    return problems[0].hint


# --- hints suggest only values the parameter takes (item 1) ------------------------------------

def test_a_decimal_comma_is_read_as_a_decimal_point():
    assert _hint("shirt.length", "1,3") == "write 1.3 (a decimal point, not a comma)"


def test_a_percentage_of_a_relative_parameter_becomes_its_fraction():
    assert _hint("shirt.length", "130%") == "write 1.3 (130% as a fraction)"
    assert _hint("shirt.width", "105%").startswith("write 1.05 ")


def test_a_length_for_a_fraction_says_how_it_converts_and_suggests_no_number():
    hint = _hint("sleeve.length", "60 cm")
    assert "write 60" not in hint
    assert "divide the 60 cm" in hint and "from 0.1 to 1.15" in hint


def test_a_length_in_another_unit_is_converted_for_a_cm_parameter():
    assert _hint("collar.component.depth", "50 mm") == "write 5 (50 mm is 5 cm, without the unit)"
    too_small = _hint("collar.component.depth", "5 mm")
    assert not too_small.startswith("write 0.5") and "from 2 to 8" in too_small


def test_a_converted_body_measurement_is_suggested_in_cm(tmp_path):
    path = tmp_path / "b.yaml"
    path.write_text("body:\n  height: 1.7 m\n")
    _, diagnostics = _validate_json(path)
    hints = [d["hint"] for d in diagnostics if d["code"] == "wrong-type"]
    assert hints == ["write 170 (1.7 m is 170 cm, without the unit)"]


_MISTAKES = ("1,3", "130%", "60 cm", "5 mm", "0.5 m", "30 deg", "'7'", "7", "12 in", "1,05", "250%", "abc", "2,5",
             "0,2", "45%", "95 deg", "3 inches")


@pytest.mark.parametrize("param", [p for p in PARAMS if p.low is not None], ids=lambda p: p.path)
def test_every_suggested_value_is_accepted(param):
    """A hint that says `write N` names a value that passes the parameter's own check."""
    for mistake in _MISTAKES:
        _, problems = check_param(param, mistake, Location())
        for d in problems:
            for suggested in re.findall(r"^write (-?[\d.]+) ", d.hint or ""):
                _, again = check_param(param, float(suggested) if "." in suggested else int(suggested), Location())
                assert again == [], f"{param.path} = {mistake!r}: the hint {d.hint!r} suggests a refused value"


# --- no internal names or placeholders in what a person reads (item 2) ------------------------

@pytest.mark.parametrize("code", sorted(registry()), ids=str)
def test_registered_titles_and_hints_are_plain_text(code):
    entry = registry()[code]
    assert _leaks(entry.title) == [], entry.title
    assert _leaks(entry.default_hint) == [], entry.default_hint


def test_every_unit_is_written_in_words():
    for param in PARAMS:
        assert "body._" not in unit_text(param.unit), param.path


def _corpus_inputs() -> list[Path]:
    return sorted(p for p in CASES.iterdir() if p.is_file() and not p.name.endswith(".expected.json"))


def test_diagnostics_of_the_input_corpus_leak_nothing(tmp_path):
    extra = tmp_path / "mistakes.yaml"
    extra.write_text("design:\n  meta: {upper: Shirt, bottom: Skirt2}\n  shirt: {length: '1,3', width: 130%}\n"
                     "  sleeve: {length: 60 cm}\n  skirt: {length: 3}\n  flare-skirt: {suns: 1}\n")
    leaks = {}
    for path in _corpus_inputs() + [extra]:
        _, diagnostics = _validate_json(path)
        for d in diagnostics:
            found = _leaks(d["message"]) + _leaks(d["hint"])
            if found:
                leaks[(path.name, d["code"])] = (found, d["message"], d["hint"])
    assert leaks == {}


def test_rule_hints_name_what_is_needed(tmp_path):
    path = tmp_path / "d.yaml"
    path.write_text("design:\n  meta: {bottom: Pants}\n  shirt: {length: 1.5}\n")
    _, diagnostics = _validate_json(path)
    inactive = [d for d in diagnostics if d["code"] == "param-inactive"]
    assert inactive and inactive[0]["hint"] == "remove it, or give the design meta.upper: Shirt"


def test_a_flag_of_an_absent_upper_garment_is_inactive_not_overridden(tmp_path):
    path = tmp_path / "d.yaml"
    path.write_text("design:\n  meta: {upper: null, bottom: Pants}\n  shirt: {strapless: true}\n")
    _, diagnostics = _validate_json(path)
    assert [(d["code"], d["message"]) for d in diagnostics] == [
        ("param-inactive", "shirt.strapless has no effect in this design (it needs an upper garment)")]


# --- a syntax error is shown in its line (item 3) ---------------------------------------------

@pytest.mark.parametrize("name, text, line", [
    ("bad.yaml", "design:\n  meta:\n    upper: Shirt\n   shirt: {length: 1\n", "   shirt: {length: 1"),
    ("bad.json", '{"design": {"meta": {"upper": "Shirt",}}}', '{"design": {"meta": {"upper": "Shirt",}}}'),
])
def test_a_syntax_error_shows_the_line_and_a_caret(tmp_path, name, text, line):
    path = tmp_path / name
    path.write_text(text)
    out, err = io.StringIO(), io.StringIO()
    assert run(["validate", str(path)], out, err) == 1
    lines = out.getvalue().splitlines()
    assert "-syntax]" in lines[0]
    number = lines[0].split(":")[1]
    assert lines[2] == f"{number} | {line}"
    column = int(lines[0].split(":")[2])
    caret = lines[3].split("| ", 1)[1]
    assert caret.index("^") == column - 1


def test_the_compile_of_a_broken_file_shows_the_line_too(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("design:\n  meta: {upper: Shirt\n")
    out, err = io.StringIO(), io.StringIO()
    assert run(["compile", str(path), "-o", str(tmp_path / "out")], out, err) == 1
    text = out.getvalue()
    assert "2 |   meta: {upper: Shirt" in text and "opened at line 2, column 9" in text
    assert "|         ^" in text


# --- duplicate-key: the severity and the message agree (item 4) --------------------------------

def test_a_duplicate_key_is_refused_and_says_where_the_first_one_is(tmp_path):
    path = tmp_path / "d.yaml"
    path.write_text("design:\n  meta:\n    upper: Shirt\n    upper: FittedShirt\n")
    code, diagnostics = _validate_json(path)
    assert code == 1
    (d,) = [d for d in diagnostics if d["code"] == "duplicate-key"]
    assert d["severity"] == "error" == registry()["duplicate-key"].severity.value
    assert "kept" not in d["message"] and "first on line 3" in d["message"]
    assert d["ctx"]["first_line"] == 3 and d["location"]["line"] == 4


# --- one severity per code (item 5) ------------------------------------------------------------

def test_a_diagnostic_cannot_carry_another_severity_than_its_code():
    with pytest.raises(ValueError, match="registered as warning"):
        Diagnostic("rule-waistband-lowers-rise", Severity.INFO, "x")
    assert make("design-empty", "x").severity is Severity.ERROR


@pytest.mark.parametrize("command", ["validate", "compile"])
def test_an_empty_design_is_the_same_error_for_every_command(tmp_path, command):
    path = tmp_path / "empty.yaml"
    path.write_text("design:\n  shirt: {length: 1.5}\n")
    out, err = io.StringIO(), io.StringIO()
    flag = ["--format", "json"] if command == "validate" else ["--diagnostics", "json", "-o", str(tmp_path / "o")]
    assert run([command, *flag, str(path)], out, err) == 1
    report = json.loads(out.getvalue())
    severities = {d["code"]: d["severity"] for f in report["files"] for d in f["diagnostics"]}
    assert severities["design-empty"] == "error"


def test_a_band_on_a_bottom_at_the_waist_is_not_reported(tmp_path):
    # the band then simply sits from the waist down; only a lower rise the band overrides is told
    at_waist, lowered = tmp_path / "a.yaml", tmp_path / "b.yaml"
    at_waist.write_text("design:\n  meta: {bottom: PencilSkirt, wb: StraightWB}\n")
    lowered.write_text("design:\n  meta: {bottom: PencilSkirt, wb: StraightWB}\n  pencil-skirt: {rise: 0.9}\n")
    assert [d["code"] for d in _validate_json(at_waist)[1]] == []
    (d,) = _validate_json(lowered)[1]
    assert (d["code"], d["severity"]) == ("rule-waistband-lowers-rise", "warning")


def test_every_emitted_severity_is_the_registered_one():
    table = registry()
    for path in _corpus_inputs() + sorted(REGRESSIONS.glob("*.yaml")):
        for d in _validate_json(path)[1]:
            assert d["severity"] == table[d["code"]].severity.value, (path.name, d["code"])


# --- errors of the garment program point at the design values too (item 6) ---------------------

def _checked(tmp_path, text: str):
    path = tmp_path / "d.yaml"
    path.write_text(text)
    return check_path(str(path))


def test_a_program_error_names_its_design_parameters_and_where_they_are(tmp_path):
    checked = _checked(tmp_path, "design:\n  meta: {upper: Shirt}\n  collar:\n    bc_depth: 2.0\n")
    error = make("geometry-error", "the neckline crosses the shoulder",
                 Location("library/bodice.d2g", 107, 17, 107, 30), params=["collar.bc_depth", "collar.width"])
    whole = make("output-invalid-pattern", "pattern 'd' has errors; nothing was written")
    tied, about_pattern = point_at_design([error, whole], checked)
    assert tied.location.file == "library/bodice.d2g"
    assert list(tied.ctx["params"]) == ["collar.bc_depth", "collar.width"]
    given, default = tied.related
    assert (given.file, given.line, given.column, given.pointer) == (checked.path, 4, 15, "/design/collar/bc_depth")
    assert (default.file, default.line, default.pointer) == (checked.path, None, "/design/collar/width")
    assert about_pattern.location.file == checked.path
    text = format_text(tied)
    assert f"= design: collar.bc_depth ({checked.path}:4:15), collar.width ({checked.path}, default)" in text


def test_a_program_error_that_names_parameters_only_in_its_message_gets_them(tmp_path):
    checked = _checked(tmp_path, "design:\n  meta: {bottom: Skirt2}\n  skirt: {length: 0.9}\n")
    error = make("eval-error", "skirt.length is too long for the body", Location("library/skirts.d2g", 3, 1))
    (tied,) = point_at_design([error], checked)
    assert list(tied.ctx["params"]) == ["skirt.length"]
    assert tied.related[0].line == 3 and tied.related[0].pointer == "/design/skirt/length"
    assert tied.to_json()["related"][0]["pointer"] == "/design/skirt/length"


def test_a_program_rejection_lists_its_parameters_under_params():
    from d2gc.pipeline import compile_design
    from d2gc.inputs.body import default_body
    from d2gc.inputs.design import default_design

    design = default_design().with_values({"meta.upper": "Shirt", "meta.bottom": "Skirt2",
                                           "shirt.length": 3.5, "skirt.length": 0.95})
    (error,) = [d for d in compile_design(design, default_body()).diagnostics if d.is_error]
    assert error.code == "garment-too-long" and error.location.file.endswith("garment.d2g")
    assert list(error.ctx["params"]) == ["shirt.length", "skirt.length"]


def test_diagnostics_about_the_design_file_itself_are_left_alone(tmp_path):
    checked = _checked(tmp_path, "design:\n  meta: {upper: Shirt}\n")
    own = make("out-of-range", "x", Location(checked.path, 2, 3), params=["meta.upper"])
    assert point_at_design([own], checked) == [own]


def test_compile_ties_program_errors_to_the_design(tmp_path):
    design = REGRESSIONS / "turtle-collar-deep-back-pair.yaml"
    out, err = io.StringIO(), io.StringIO()
    assert run(["compile", "--diagnostics", "json", "-o", str(tmp_path / "o"), str(design)], out, err) == 1
    diagnostics = [d for f in json.loads(out.getvalue())["files"] for d in f["diagnostics"]]
    assert all(d["location"]["file"] for d in diagnostics), "no diagnostic is about an unnamed <input>"
    program_errors = [d for d in diagnostics if d["severity"] == "error" and d["location"]["file"].endswith(".d2g")]
    assert program_errors
    for d in program_errors:
        places = {r["pointer"]: r for r in d["related"]}
        assert "/design/collar/bc_depth" in places and places["/design/collar/bc_depth"]["line"] == 11
        assert places["/design/collar/bc_depth"]["file"] == str(design)
        assert "collar.bc_depth" in d["ctx"]["params"]


def test_related_places_survive_pickling():
    # diagnostics come back from worker processes (lint, the fuzz run)
    d = replace(make("geometry-error", "x", Location("p.d2g", 1, 1)),
                related=(Location("d.yaml", 2, 3, pointer="/design/a"),))
    assert pickle.loads(pickle.dumps(d)) == d
