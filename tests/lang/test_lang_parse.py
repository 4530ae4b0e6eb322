"""The parser: AST with spans, and syntax errors as friendly diagnostics."""

from d2gc.lang import ast
from d2gc.lang.parse import parse_program


def test_parses_declarations_with_spans():
    program, problems = parse_program(
        'import "rise.d2g" as body_at\nconst GAP = 5 cm\n'
        "fn half(x: length) -> length = x / 2\n"
        "component Garment() {\n  let w = half(body.waist) + 12.5mm\n}\n", "t.d2g")
    assert problems == []
    kinds = [type(d).__name__ for d in program.decls]
    assert kinds == ["Import", "Const", "FnDecl", "ComponentDecl"]
    const = program.decls[1]
    assert const.value == ast.Number(5.0, "cm", True, ast.Span(2, 13, 2, 17))
    let = program.decls[3].body.stmts[0]
    assert let.span.line == 5 and let.value.right.value == 1.25 and let.value.right.unit == "cm"


def test_units_are_part_of_the_number():
    program, _ = parse_program("const A = 30 deg\nconst B = 2\nconst C = 0.5\n", "t.d2g")
    a, b, c = (d.value for d in program.decls)
    assert (a.unit, b.is_integer, c.is_integer) == ("deg", True, False)


def test_syntax_error_has_caret_expected_and_hint():
    _, problems = parse_program("component Garment() {\n  if design.skirt.flare = 0 { }\n}\n", "t.d2g")
    (d,) = problems
    assert d.code == "syntax-error" and (d.location.line, d.location.column) == (2, 25)
    assert "==" in d.hint
    assert d.ctx["context"].splitlines()[1].index("^") == 24


def test_unclosed_brace_names_its_line():
    _, problems = parse_program("component Garment() {\n  let x = 1\n", "t.d2g")
    assert "line 1" in problems[0].hint


def test_else_if_and_elif_are_the_same():
    a, _ = parse_program("component G() { if true { } else if false { } else { } }", "t")
    b, _ = parse_program("component G() { if true { } elif false { } else { } }", "t")
    assert len(a.decls[0].body.stmts[0].branches) == len(b.decls[0].body.stmts[0].branches) == 2
