"""Fuzz targets (issue 23): the YAML/JSON reader with anchors and aliases, and the garment language's
parser and checker with deep nesting, odd strings and import paths. Every input must come back as
a document or as registered diagnostics: never an exception, a hang or a runaway allocation.

A CI run keeps them brief (``D2GC_FUZZ_EXAMPLES``, default 40 examples a target); a long run is
``D2GC_FUZZ_EXAMPLES=100000 pytest -m fuzz tests/core/test_fuzz_hostile.py`` under a time and
memory limit (docs/security.md).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from d2gc.diagnostics.codes import registry
from d2gc.inputs.documents import check_text
from d2gc.inputs.source import load_text
from d2gc.lang.modules import BUILTIN_LIBRARY
from d2gc.lang.parse import MAX_SOURCE_CHARS
from d2gc.pipeline import ProgramText, load_checked_text

pytestmark = pytest.mark.fuzz

EXAMPLES = int(os.environ.get("D2GC_FUZZ_EXAMPLES", "40"))
LONG_RUN = bool(os.environ.get("D2GC_FUZZ_RANDOM"))
# A long run holds every example to the 10 s; CI's brief one (derandomized, on shared
# runners) has no deadline, so that a slow machine cannot make it flaky.
FUZZ = settings(max_examples=EXAMPLES, deadline=10_000 if LONG_RUN else None, derandomize=not LONG_RUN,
                suppress_health_check=list(HealthCheck))
CODES = set(registry())

# --- YAML with anchors and aliases -----------------------------------------------------------

_NAMES = st.sampled_from(["a", "b", "c"])
_SCALARS = st.one_of(st.integers(-10**30, 10**30).map(str), st.sampled_from(
    ["1e999", "-.inf", ".nan", "0x1F", "~", "yes", "''", '"\\ud800"', "!!python/object:os.system x", "1:20"]),
    st.text(st.characters(blacklist_categories=("Cs",)), max_size=8).map(lambda s: '"' + s.replace("\\", "\\\\")
                                                                       .replace('"', '\\"') + '"'))


def _node(children):
    return st.one_of(
        st.tuples(children, children).map(lambda kv: "[" + ", ".join(kv) + "]"),
        st.tuples(_NAMES, children, children).map(lambda t: "{x: " + t[1] + ", y: " + t[2] + "}"),
        st.tuples(_NAMES, children).map(lambda t: f"&{t[0]} {t[1]}"),
        st.tuples(_NAMES, children).map(lambda t: f"&{t[0]} [*{t[0]}, {t[1]}]"),  # an alias in its own anchor
    )


_FLOW = st.recursive(st.one_of(_SCALARS, _NAMES.map(lambda n: "*" + n)), _node, max_leaves=24)


@st.composite
def yaml_documents(draw) -> str:
    lines = [f"k{i}: {draw(_FLOW)}" for i in range(draw(st.integers(0, 4)))]
    lines.insert(draw(st.integers(0, len(lines))), "design: " + draw(_FLOW))
    if draw(st.booleans()):
        lines.append("design: {}")  # a duplicate key
    return "\n".join(lines) + "\n"


@FUZZ
@given(yaml_documents())
def test_the_yaml_reader_answers_every_document_with_data_or_registered_diagnostics(text):
    doc, problems = load_text(text, "fuzz.yaml")
    assert {d.code for d in problems} <= CODES
    assert doc is not None or problems
    checked = check_text(text, "fuzz.yaml")
    assert {d.code for d in checked.diagnostics} <= CODES


@FUZZ
@given(st.binary(max_size=300))
def test_the_reader_answers_any_bytes(raw):
    from d2gc.inputs.source import load_bytes

    doc, problems = load_bytes(raw, "fuzz.json" if raw[:1] == b"{" else "fuzz.yaml")
    assert doc is not None or problems
    assert {d.code for d in problems} <= CODES


# --- garment programs ------------------------------------------------------------------------

_ATOMS = st.sampled_from(["x", "1", "1e999", "2 cm", "-0", "[1, 2]", '"s"', "none", "true", "body.waist",
                          "design.skirt.length", "10 ** 1000"])


def _expr(children):
    return st.one_of(
        st.tuples(children, st.sampled_from(["+", "-", "*", "/", "==", "<", "and"]), children)
        .map(lambda t: f"{t[0]} {t[1]} {t[2]}"),
        st.tuples(children, children, children).map(lambda t: f"if {t[0]} then {t[1]} else {t[2]}"),
        children.map(lambda e: f"g({e})"),
        children.map(lambda e: f"({e})"),
    )


_EXPRS = st.recursive(_ATOMS, _expr, max_leaves=16)
_IMPORTS = st.one_of(st.sampled_from(["bands.d2g", "../x.d2g", "/etc/passwd", "a\\nb.d2g", "~/x", "c:x",
                                      "a" * 300, "d/" * 600]),
                     st.text(max_size=20).map(lambda s: s.replace("\\", "").replace('"', "")))


@st.composite
def programs(draw) -> str:
    parts = [f'import "{draw(_IMPORTS)}" as m{i}\n' for i in range(draw(st.integers(0, 2)))]
    parts.append("fn g(x: ratio) -> ratio = x\n")
    for i in range(draw(st.integers(1, 3))):
        terms = draw(st.one_of(st.just(1), st.integers(2, 1200)))  # long sums reach the nesting limit
        parts.append(f"fn f{i}(x: ratio) -> ratio = {' + '.join([draw(_EXPRS)] * terms)}\n")
    if draw(st.booleans()):
        parts.insert(draw(st.integers(0, len(parts))), draw(st.text(max_size=30)))
    return "".join(parts)[:MAX_SOURCE_CHARS + 10]  # past the size limit, but not by megabytes


@FUZZ
@given(programs())
def test_the_parser_and_checker_answer_every_program_with_registered_diagnostics(tmp_path_factory, text):
    _, problems = load_checked_text(ProgramText(text, "fuzz.d2g"), (BUILTIN_LIBRARY,))
    assert {d.code for d in problems} <= CODES


def test_the_fuzz_targets_see_the_limits():
    """The strategies reach what the limits guard: an alias in its own anchor, a sum past the
    nesting limit, an import path no file can have."""
    deep = "fn f(x: ratio) -> ratio = " + " + ".join(["x"] * 1200) + "\n"
    _, problems = load_checked_text(ProgramText(deep, "deep.d2g"), (Path(BUILTIN_LIBRARY),))
    assert [d.code for d in problems] == ["program-too-deep"]
    _, problems = load_text("design: &a [*a, *a]\n", "bomb.yaml")
    assert [d.code for d in problems] == ["input-too-many-nodes"]


# --- evaluating programs that pass the checker -----------------------------------------------
# Values of type `any` pass the checker, so these programs reach the evaluator with whatever a
# stranger can build: values grown by repeated doubling, squaring or nesting, huge and infinite
# numbers fed to built-ins, loops around costly geometry. The evaluator's limits (docs/language.md,
# "Limits") must answer each with a registered diagnostic.

_SEEDS = st.sampled_from(["1", "3", "1.5", "1e300", "1e999", "-0", "2 cm", '"ab"', "[1]", "[[1, 2]]",
                          "(1 cm, 2 cm)", "none", "true", "10 ** 18", "1 / 3"])
_GROW = st.sampled_from(["x + x", "x * x", "x * 1000", "x * 1.5", "[x, x]", "x + [x]", "-x", "x % 7",
                         "text(x)", "text(x) + text(x)", "len(x)", "x[0]", "(x, x)", "if x then x else x"])
_APPLY = st.sampled_from(["floor(x)", "sqrt(x)", "to_count(x)", "fmt(x)", "abs(x)", "text(x)",
                          "pivot(x)", "len(x)", "max(x, x)", "hypot(x, x)", "x",
                          "split(cubic((0 cm, 0 cm), (10 cm, 0 cm), (3 cm, 5 cm), (7 cm, -4 cm)), x)"])
_BODY = st.sampled_from([
    "  fail(text(use(grow(SEED, N))))",
    "  for i in 0..N {\n    let y = use(grow(SEED, 3))\n  }",
    "  let p = sq(\"p\", use(grow(SEED, N)))",
])


@st.composite
def evaluated_programs(draw) -> str:
    body = draw(_BODY).replace("SEED", draw(_SEEDS)).replace("N", str(draw(st.integers(0, 200))))
    return (
        "fn same(x: any) -> any = x\n"
        f"fn step(x: any) -> any = {draw(_GROW)}\n"
        "fn grow(x: any, n: count) -> any = if n == 0 then x else grow(step(x), n - 1)\n"
        f"fn use(x: any) -> any = {draw(_APPLY)}\n"
        "panel sq(name: text, a: any) {\n"
        "  outline(polygon((0 cm, 0 cm), (10 cm, 0 cm), (10 cm, 10 cm)))\n"
        "  pivot(same(a))\n"
        "}\n"
        f"component Garment() {{\n{body}\n}}\n"
    )


@FUZZ
@given(evaluated_programs())
def test_the_evaluator_answers_every_checked_program_with_registered_diagnostics(text):
    from d2gc.inputs.body import default_body
    from d2gc.inputs.design import default_design
    from d2gc.pipeline import compile_design

    result = compile_design(default_design(), default_body(), program=ProgramText(text, "fuzz.d2g"))
    assert {d.code for d in result.diagnostics} <= CODES
    assert result.ok or any(d.is_error for d in result.diagnostics)


def test_the_evaluator_fuzz_target_reaches_the_limits():
    """The strategy reaches what the runtime limits guard: a whole number squared past 2**63 and a
    text doubled past its size."""
    from d2gc.inputs.body import default_body
    from d2gc.inputs.design import default_design
    from d2gc.pipeline import compile_design

    def codes(step: str, seed: str) -> set[str]:
        source = (f"fn step(x: any) -> any = {step}\n"
                  "fn grow(x: any, n: count) -> any = if n == 0 then x else grow(step(x), n - 1)\n"
                  f"component Garment() {{\n  fail(text(grow({seed}, 60)))\n}}\n")
        result = compile_design(default_design(), default_body(), program=ProgramText(source, "f.d2g"))
        return {d.code for d in result.diagnostics if d.is_error}

    assert codes("x * x", "3") == {"eval-number-limit"}
    assert codes("x + x", '"ab"') == {"eval-size-limit"}
