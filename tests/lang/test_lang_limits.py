"""The evaluator's resource model (docs/language.md, "Limits"): programs that pass the checker but
would exhaust time or memory, or overflow a number, stop with a diagnostic of their own code.

Each program here hung, took gigabytes or exited 3 (an internal error) before the limits were
checked before the work: the whole numbers of `sq`, the texts of `dbl`, the list `[1] * 300000000`,
curve fits and curve splits not charged as steps, 2,000 panels of 4,098 edges, infinities and
huge whole numbers reaching `math` (OverflowError), values of type `any` reaching Python's
operators (TypeError)."""

from __future__ import annotations

import io

import pytest

from d2gc.cli.app import run
from d2gc.diagnostics.codes import registry
from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design
from d2gc.pipeline import compile_design
from d2gc.runtime.evaluate import Limits

_SQUARE = """fn sq(x: count, n: count) -> count = if n == 0 then x else sq(x * x, n - 1)
component Garment() {
  fail(text(sq(3, 60)))
}"""

_DOUBLE = """fn dbl(s: text, n: count) -> text = if n == 0 then s else dbl(s + s, n - 1)
component Garment() {
  fail(dbl("ab", 60))
}"""

_REPEAT = """fn big(x: any) -> any = x * 300000000
component Garment() {
  fail(text(len(big([1]))))
}"""

_FITS = """component Garment() {
  for i in 0..1000 {
    for j in 0..100 {
      label_edges([curve_from_tangents((0 cm, 0 cm), (10 cm, 3 cm), (1, 1), (1, -1))], "x")
    }
  }
}"""

_SPLITS = """fn parts(x: any) -> any = x * 4096
component Garment() {
  let e = cubic((0 cm, 0 cm), (10 cm, 0 cm), (3 cm, 5 cm), (7 cm, -4 cm))
  let fr = parts([1 / 4096])
  for i in 0..100 {
    for j in 0..100 {
      label_edges(split(e, fr), "x")
    }
  }
}"""

_MANY_EDGES = """fn parts(x: any) -> any = x * 4096
panel p(name: text, fr: any) {
  let pieces = split(line((0 cm, 0 cm), (10 cm, 0 cm)), fr)
  outline(pieces, line((10 cm, 0 cm), (5 cm, 5 cm)), line((5 cm, 5 cm), (0 cm, 0 cm)))
}
component Garment() {
  let fr = parts([1 / 4096])
  for i in 0..2000 {
    let q = p("p" + text(i), fr)
  }
}"""

_PIVOT_INF = """panel sq(name: text) {
  outline(polygon((0 cm, 0 cm), (10 cm, 0 cm), (10 cm, 10 cm)))
  pivot((1e999 cm, 0 cm))
}
component Garment() {
  let p = sq("sq")
}"""


_ANY = "fn same(x: any) -> any = x\n"


_RELABEL = """fn parts(x: any) -> any = x * 4000
panel p(name: text, fr: any) {
  let pieces = split(line((0 cm, 0 cm), (10 cm, 0 cm)), fr)
  outline(pieces, line((10 cm, 0 cm), (5 cm, 5 cm)), line((5 cm, 5 cm), (0 cm, 0 cm)))
  for i in 0..1000 {
    for j in 0..100 {
      label_edges([pieces[0]], "x")
    }
  }
}
component Garment() {
  let q = p("p", parts([1 / 4000]))
}"""

_STITCH_MANY = """fn parts(x: any) -> any = x * 4000
panel p(name: text, fr: any) {
  let pieces = split(line((0 cm, 0 cm), (10 cm, 0 cm)), fr)
  outline(pieces, line((10 cm, 0 cm), (5 cm, 5 cm)), line((5 cm, 5 cm), (0 cm, 0 cm)))
  interface a = iface(pieces)
}
panel q(name: text) {
  let e = line((0 cm, 0 cm), (10 cm, 0 cm))
  outline(e, line((10 cm, 0 cm), (5 cm, 5 cm)), line((5 cm, 5 cm), (0 cm, 0 cm)))
  interface b = iface(e)
}
component Garment() {
  let x = p("p", parts([1 / 4000]))
  let y = q("q")
  stitch(x.a, y.b)
}"""


def _garment(body: str) -> str:
    return "component Garment() {\n" + body + "\n}"


PROGRAMS = {
    "square": (_SQUARE, "eval-number-limit"),
    "double": (_DOUBLE, "eval-size-limit"),
    "repeat": (_REPEAT, "eval-size-limit"),
    "curve-fits": (_FITS, "eval-step-limit"),
    "curve-splits": (_SPLITS, "eval-step-limit"),
    "edges-of-all-panels": (_MANY_EDGES, "eval-size-limit"),
    "pivot-infinity": (_PIVOT_INF, "eval-number-limit"),
    "to-count-infinity": (_garment("  fail(text(to_count(1e999)))"), "eval-number-limit"),
    "floor-infinity": (_garment("  fail(text(floor(1e999 cm)))"), "eval-number-limit"),
    "to-count-huge": (_garment("  let n = to_count(1e300)\n  fail(text(n * 1.5))"), "eval-number-limit"),
    "fmt-huge": (_garment("  fail(fmt(to_count(1e300)))"), "eval-number-limit"),
    "huge-literal": (_garment("  fail(text(100000000000000000000 + 1))"), "eval-number-limit"),
    "text-format": ('fn rem(s: any) -> any = s % 1\n' + _garment('  fail(rem("%0999999999d"))'), "eval-error"),
    "text-of-a-long-list": ('fn many(x: any) -> any = x * 1000\n' + _garment('  fail(text(many(["' + "x" * 100
                                                                             + '"])))'), "eval-size-limit"),
    # each label rebuilds the outline (4,002 edges): 100,000 of them took 39 s uncharged
    "labels-in-a-loop": (_RELABEL, "eval-step-limit"),
    # 3,999 splits, each recomputing 4,000 fractions: 4.8 s for one stitch, uncharged
    "stitch-of-many-entries": (_STITCH_MANY, "eval-step-limit"),
    # values of `any` type that reached Python's operators unchecked (TypeError: exit 3)
    "negated-text": (_ANY + _garment('  fail(text(-same("a")))'), "eval-error"),
    "list-as-coordinate": (_ANY + _garment('  fail(text((same([1]), 0 cm)))'), "type-mismatch"),
    "text-as-coordinate": (_ANY + _garment('  fail(text((same("inf"), 0 cm)))'), "type-mismatch"),
    "truth-as-index": (_ANY + _garment('  fail(text([1, 2][same(true)]))'), "eval-error"),
    "text-of-an-edge": (_garment('  fail(text(line((0 cm, 0 cm), (1 cm, 0 cm))))'), "eval-error"),
}


@pytest.mark.parametrize("name", PROGRAMS)
def test_a_program_past_a_limit_stops_with_its_code(name, tmp_path):
    source, code = PROGRAMS[name]
    program = tmp_path / f"{name}.d2g"
    program.write_text(source, encoding="utf-8")
    result = compile_design(default_design(), default_body(), program=program)
    errors = [d for d in result.diagnostics if d.is_error]
    assert not result.ok
    assert [d.code for d in errors] == [code], [d.message for d in errors]
    assert errors[0].location.file and errors[0].location.line


def test_the_command_line_exits_1_with_the_code(tmp_path):
    program = tmp_path / "square.d2g"
    program.write_text(_SQUARE, encoding="utf-8")
    out, err = io.StringIO(), io.StringIO()
    design = tmp_path / "design.yaml"
    design.write_text("design:\n  meta:\n    bottom: Pants\n", encoding="utf-8")
    code = run(["compile", str(design), "--program", str(program), "-o", str(tmp_path / "out"), "--format", "json"],
               out, err)
    assert code == 1
    assert "eval-number-limit" in out.getvalue() + err.getvalue()


def test_every_limit_has_a_registered_code():
    codes = registry()
    for code in ("eval-step-limit", "eval-size-limit", "eval-number-limit", "eval-recursion-limit"):
        assert code in codes and codes[code].default_hint


def test_the_limits_are_far_above_what_the_library_uses():
    # measured over the reference corpus (685 designs): at most 45,135 steps (built-in costs
    # included), 30 panels, 180 edges of all panels, 37 edges in one panel, a text of 281
    # characters, a list of 13 items, |n| <= 252, calls nested 16 deep
    limits = Limits()
    assert limits.steps >= 10 * 45_135 and limits.depth >= 4 * 16
    assert limits.edges >= 100 * 180 and limits.panels >= 60 * 30 and limits.edges_per_panel >= 100 * 37
    assert limits.text_size >= 30 * 281 and limits.list_size >= 700 * 13 and limits.integer > 2 ** 62


def test_a_list_too_long_is_refused_before_it_is_made(tmp_path):
    # the check after the fact saw the 300,000,000 items only once they took 2.4 GB
    program = tmp_path / "repeat.d2g"
    program.write_text(_REPEAT, encoding="utf-8")
    result = compile_design(default_design(), default_body(), program=program)
    (error,) = [d for d in result.diagnostics if d.is_error]
    assert (error.code, error.ctx["size"], error.ctx["max"]) == ("eval-size-limit", 300_000_000, 10_000)
