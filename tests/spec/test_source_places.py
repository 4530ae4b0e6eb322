"""Where the loader places what it reports: a number it cannot hold at its own scalar (the
conversion that refuses it says which node it was reading, so digits elsewhere in the file, in
a comment or a string, never take its place), and a location asked by something that is not a
JSON pointer at the document, without looping."""

from __future__ import annotations

import sys

import pytest

from d2gc.inputs.source import load_text

LIMIT = sys.get_int_max_str_digits()
LONG = "9" * (LIMIT + 700)


def _only_problem(text: str, path: str = "design.yaml"):
    doc, problems = load_text(text, path)
    assert doc is None
    (problem,) = problems
    assert problem.code == "yaml-syntax"
    return problem


@pytest.mark.parametrize("text, path, before", [
    ("design:\n  pants:\n    length: " + LONG + "\n", "d.yaml", "    length: "),
    ("design:\n  meta: {bottom: Pants}\n  pants: {length: -" + LONG + "}\n", "d.yaml", "  pants: {length: -"),
    ("design:\n  pants:\n    length: !!int '" + LONG + "'\n", "d.yaml", "    length: !!int '"),
    ('{"design": {"pants": {"length": ' + LONG + "}}}", "d.json", '{"design": {"pants": {"length": '),
])
def test_an_over_long_number_is_placed_at_its_digits(text, path, before):
    problem = _only_problem(text, path)
    assert f"a number of {len(LONG)} digits" in problem.message and problem.hint
    line_text = next(line for line in text.splitlines() if LONG in line)
    line = text.splitlines().index(line_text) + 1
    column = len(before) + 1
    assert (problem.location.line, problem.location.column) == (line, column)
    assert problem.location.end_column == column + len(LONG)


def test_long_digits_in_a_comment_do_not_take_the_place_of_the_number_refused():
    text = "# " + LONG + "\ndesign:\n  pants:\n    length: 1:30\n"  # YAML 1.1 sexagesimal, not read
    problem = _only_problem(text)
    assert problem.message == "cannot read a number: 1:30"
    location = problem.location
    assert (location.line, location.column, location.end_column) == (4, 13, 17)
    assert location.pointer == "/design/pants/length"


def test_long_digits_in_a_string_before_the_refused_number_are_not_blamed():
    text = "design:\n  meta:\n    bottom: '" + LONG + "'\n  pants:\n    length: !!int '" + LONG + "'\n"
    problem = _only_problem(text)
    assert problem.location.line == 5


def test_a_long_quoted_string_is_read_as_text():
    doc, problems = load_text("design:\n  note: '" + LONG + "'\n", "d.yaml")
    assert problems == [] and doc.data["design"]["note"] == LONG


def test_the_location_of_a_text_that_is_not_a_pointer_is_the_documents():
    import threading

    doc, _ = load_text("design:\n  pants:\n    length: 1\n", "d.yaml")
    found = []
    asking = threading.Thread(target=lambda: found.append(doc.location("design/pants", key=True)), daemon=True)
    asking.start()
    asking.join(timeout=10)  # it looped forever, trimming a text without a `/`
    assert found and (found[0].line, found[0].column, found[0].pointer) == (1, 1, "design/pants")
