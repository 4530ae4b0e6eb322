"""Garment program text -> AST (:mod:`d2gc.lang.ast`), or a syntax diagnostic.

The grammar lives in ``grammar.lark`` next to this module (package data) and is compiled
once per process (LALR(1), so parsing a library file takes about a millisecond). A syntax
error becomes one ``syntax-error`` diagnostic with the line, the column, a caret under the
offending text, what the parser expected there in words, and, for the mistakes people and
LLMs make most (``=`` for ``==``, ``def``, ``;``, ``name=value`` arguments, unknown units,
unclosed braces), a hint that says what to write instead.
"""

from __future__ import annotations

import re
import sys
from contextlib import contextmanager
from functools import lru_cache
from importlib import resources

from lark import Lark, Token, Transformer, Tree, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken, VisitError

from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.lang import ast

#: the longest program text parsed: twelve times the largest library file (bodice.d2g, 21 kB);
#: parsing takes about a second per 100 kB, so a megabyte would take ten
MAX_SOURCE_CHARS = 262_144
#: how deep a program's syntax tree may nest: a term of a sum, an ``if`` inside an ``if``, a
#: block inside a block count one level each, a call inside a call's arguments two. Library
#: files nest under 40; the limit is far above any real program and keeps the parser's tree
#: walk and the checker within :data:`RECURSION_FRAMES`.
MAX_NESTING = 1000
#: the interpreter's recursion limit while a tree is transformed or checked (a level takes a
#: few frames; the default limit of 1000 frames would stop at a 300-term sum)
RECURSION_FRAMES = 12 * MAX_NESTING


@contextmanager
def deep_recursion():
    """Raise the interpreter's recursion limit to :data:`RECURSION_FRAMES` for a tree walk
    over a program already known to nest at most :data:`MAX_NESTING` levels."""
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old, RECURSION_FRAMES))
    try:
        yield
    finally:
        sys.setrecursionlimit(old)


def _too_deep(tree: Tree, file: str) -> Diagnostic | None:
    """``program-too-deep`` at the first node nested deeper than :data:`MAX_NESTING`, or None
    (an iterative walk: the tree itself may be too deep for a recursive one)."""
    stack = [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_NESTING:
            meta = node.meta if isinstance(node, Tree) and not node.meta.empty else None
            where = Location(file, meta.line, meta.column, meta.line, meta.column + 1) if meta else \
                Location(file=file, line=getattr(node, "line", None), column=getattr(node, "column", None))
            return make("program-too-deep", f"the program nests deeper than {MAX_NESTING} levels here",
                        where, max=MAX_NESTING)
        if isinstance(node, Tree):
            stack.extend((child, depth + 1) for child in node.children)
    return None


@lru_cache(maxsize=1)
def parser() -> Lark:
    text = resources.files("d2gc.lang").joinpath("grammar.lark").read_text(encoding="utf-8")
    return Lark(text, parser="lalr", propagate_positions=True, maybe_placeholders=True)


def parse_program(text: str, file: str = "<program>") -> tuple[ast.Program | None, list[Diagnostic]]:
    """Parse one program; on a syntax error return ``(None, [diagnostic])``."""
    if len(text) > MAX_SOURCE_CHARS:
        return None, [make("program-too-large", f"the program has {len(text)} characters; the limit is "
                           f"{MAX_SOURCE_CHARS}", Location(file=file, line=1, column=1),
                           size=len(text), max=MAX_SOURCE_CHARS)]
    try:
        tree = parser().parse(text)
    except UnexpectedInput as error:
        return None, [_syntax_diagnostic(error, text, file)]
    too_deep = _too_deep(tree, file)
    if too_deep is not None:
        return None, [too_deep]
    try:
        with deep_recursion():
            decls = _ToAst(file).transform(tree)
    except VisitError as error:
        if isinstance(error.orig_exc, _TreeError):
            return None, [make("syntax-error", error.orig_exc.message,
                               error.orig_exc.span.location(file), hint=error.orig_exc.hint)]
        raise
    return ast.Program(file=file, decls=tuple(decls)), []


# --- syntax errors -----------------------------------------------------------------------

_WORDS = {
    "NAME": "a name", "NUMBER": "a number", "STRING": "a string", "LPAR": "(", "RPAR": ")",
    "LSQB": "[", "RSQB": "]", "LBRACE": "{", "RBRACE": "}", "COMMA": ",", "COLON": ":",
    "EQUAL": "=", "DOT": ".", "COMPARE": "a comparison", "PLUS": "+", "MUL": "* or /",
    "MINUS": "-", "VBAR": "|", "OPTIONAL": "?", "__ANON_0": "->", "__ANON_1": "=>", "$END": "end of file",
}

_KEYWORD_HINTS = {
    "def": "functions are declared with `fn name(x: length) -> length = ...`",
    "function": "functions are declared with `fn name(x: length) -> length = ...`",
    "var": "bindings are written `let name = value`",
    "const": "constants are declared at the top level: `const NAME = value`",
    "elseif": "write `else if` or `elif`",
    "while": "only bounded loops exist: `for i in 0..n { ... }`",
    "class": "garments are `component Name(...) { ... }`, pieces are `panel name(...) { ... }`",
}


def _expected_words(error: UnexpectedInput) -> list[str]:
    expected = getattr(error, "expected", None) or getattr(error, "allowed", None) or ()
    words = []
    for name in sorted(expected):
        word = _WORDS.get(name)
        if word is None:
            try:
                pattern = parser().get_terminal(name).pattern
                word = f"`{pattern.value}`" if pattern.type == "str" else name.lower()
            except KeyError:
                word = name.lower()
        words.append(word if word.startswith(("a ", "an ", "end", "`")) else f"`{word}`")
    return sorted(set(words))


def _caret(text: str, line: int, column: int) -> str:
    lines = text.splitlines() or [""]
    source = lines[line - 1] if 0 < line <= len(lines) else ""
    return f"{source}\n{' ' * max(column - 1, 0)}^"


def _syntax_diagnostic(error: UnexpectedInput, text: str, file: str) -> Diagnostic:
    line, column = max(error.line, 1), max(error.column, 1)
    expected = _expected_words(error)
    found, hint = _found_and_hint(error, text, expected)
    message = f"unexpected {found}"
    if expected:
        message += "; expected " + _or_list(expected)
    end_column = column + max(len(str(getattr(error, "token", "") or " ")), 1)
    return make("syntax-error", message,
                Location(file=file, line=line, column=column, end_line=line, end_column=end_column),
                hint=hint, expected=expected, found=found, context=_caret(text, line, column))


def _or_list(words: list[str]) -> str:
    if len(words) > 8:
        words = words[:8] + ["..."]
    return ", ".join(words[:-1]) + " or " + words[-1] if len(words) > 1 else words[0]


def _found_and_hint(error: UnexpectedInput, text: str, expected: list[str]) -> tuple[str, str | None]:
    if isinstance(error, UnexpectedCharacters):
        char = text[error.pos_in_stream] if error.pos_in_stream < len(text) else ""
        hints = {";": "statements need no `;`: start the next statement on a new line",
                 "'": "strings use double quotes: \"skirt_front\"",
                 "&": "write `and`", "!": "write `not x` or `a != b`"}
        return f"character {char!r}", hints.get(char)
    if isinstance(error, UnexpectedEOF) or (isinstance(error, UnexpectedToken) and error.token.type == "$END"):
        return "end of file", _unclosed_hint(text)
    token: Token = error.token
    value = str(token)
    if value in _KEYWORD_HINTS:
        return f"`{value}`", _KEYWORD_HINTS[value]
    if value == "=" and "a comparison" in expected:
        return "`=`", "to compare, write `==`; `=` only binds (`let x = ...`)"
    if value == "=" and any(w in expected for w in ("`)`", "`,`")):
        return "`=`", "keyword arguments are written `name: value`"
    if token.type == "NAME" and _after_number(error, text):
        return f"`{value}`", "units are written after numbers as cm, mm or deg (5 cm, 30 deg)"
    if value == "else" or value == "then":
        return f"`{value}`", "an `if` statement is `if cond { ... } else { ... }`; an `if` value is " \
                             "`if cond then a else b`"
    return f"`{value}`" if value else token.type, None


def _after_number(error: UnexpectedToken, text: str) -> bool:
    before = text[:error.token.start_pos].rstrip()
    return bool(before) and before[-1].isdigit()


def _unclosed_hint(text: str) -> str | None:
    depth = 0
    opened: list[int] = []
    line = 1
    for char in text:
        if char == "\n":
            line += 1
        elif char == "{":
            opened.append(line)
        elif char == "}" and opened:
            opened.pop()
    del depth
    if opened:
        return f"the `{{` opened on line {opened[-1]} is not closed"
    return None


# --- tree -> AST ---------------------------------------------------------------------------

class _TreeError(Exception):
    def __init__(self, message: str, span: ast.Span, hint: str | None = None):
        super().__init__(message)
        self.message, self.span, self.hint = message, span, hint


def _span(meta) -> ast.Span:
    if getattr(meta, "empty", True):
        return ast.NO_SPAN
    return ast.Span(meta.line, meta.column, meta.end_line, meta.end_column)


def _tok_span(token: Token) -> ast.Span:
    return ast.Span(token.line, token.column, token.end_line, token.end_column)


_UNIT_SCALE = {"mm": 0.1}


def _number(token: Token) -> ast.Number:
    raw = str(token)
    unit = None
    for suffix in ("cm", "mm", "deg"):
        if raw.endswith(suffix):
            unit, raw = suffix, raw[: -len(suffix)].rstrip()
            break
    is_integer = raw.isdigit()
    value = float(raw) * _UNIT_SCALE.get(unit, 1.0)
    return ast.Number(value, "cm" if unit == "mm" else unit, is_integer and unit != "mm", _tok_span(token))


_ESCAPES = {"\\": "\\", '"': '"', "n": "\n", "t": "\t"}
_ESCAPE = re.compile(r"\\(.)", re.DOTALL)


def _unescape(token: Token) -> str:
    """Strings know four escapes (backslash, quote, n, t); any other backslash stays as written."""
    body = str(token)[1:-1]
    return _ESCAPE.sub(lambda m: _ESCAPES.get(m.group(1), m.group(0)), body) if "\\" in body else body


@v_args(meta=True)
class _ToAst(Transformer):
    def __init__(self, file: str):
        super().__init__()
        self.file = file

    # declarations
    def start(self, meta, items):
        return list(items)

    def import_decl(self, meta, c):
        return ast.Import(_unescape(c[0]), str(c[1]), _span(meta))

    def const_decl(self, meta, c):
        return ast.Const(str(c[0]), c[1], c[2], _span(meta), _tok_span(c[0]))

    def fn_decl(self, meta, c):
        name, params, returns, body = c[0], c[1] or (), c[2], c[3]
        block = body if isinstance(body, ast.Block) else None
        return ast.FnDecl(str(name), tuple(params), returns, block, None if block else body,
                          _span(meta), _tok_span(name))

    def panel_decl(self, meta, c):
        return ast.PanelDecl(str(c[0]), tuple(c[1] or ()), c[2], _span(meta), _tok_span(c[0]))

    def component_decl(self, meta, c):
        return ast.ComponentDecl(str(c[0]), tuple(c[1] or ()), c[2], _span(meta), _tok_span(c[0]))

    def params(self, meta, c):
        return [p for p in c if p is not None]

    def param(self, meta, c):
        return ast.Param(str(c[0]), c[1], c[2], _span(meta))

    def type(self, meta, c):
        return ast.TypeRef(str(c[0]), _span(meta), optional=c[1] is not None)

    def list_type(self, meta, c):
        return ast.TypeRef("list", _span(meta), element=c[0])

    # statements
    def block(self, meta, c):
        return ast.Block(tuple(c), _span(meta))

    def let_stmt(self, meta, c):
        return ast.Let(str(c[0]), c[1], c[2], _span(meta), _tok_span(c[0]))

    def interface_stmt(self, meta, c):
        return ast.InterfaceDecl(str(c[0]), c[1], _span(meta), _tok_span(c[0]))

    def if_stmt(self, meta, c):
        cond, block, rest = c
        branches, otherwise = [(cond, block)], None
        if isinstance(rest, ast.If):
            branches += rest.branches
            otherwise = rest.otherwise
        elif isinstance(rest, ast.Block):
            otherwise = rest
        return ast.If(tuple(branches), otherwise, _span(meta))

    def else_part(self, meta, c):
        return c[0]

    def else_if(self, meta, c):
        return c[0]

    def elif_part(self, meta, c):
        return self.if_stmt(meta, c)

    def match_stmt(self, meta, c):
        return ast.MatchStmt(c[0], tuple(c[1:]), _span(meta))

    def stmt_arm(self, meta, c):
        return ast.StmtArm(tuple(c[0]), c[1], _span(meta))

    def for_range(self, meta, c):
        return ast.ForRange(str(c[0]), c[1], c[2], c[3], _span(meta))

    def for_each(self, meta, c):
        return ast.ForEach(str(c[0]), c[1], c[2], _span(meta))

    def return_stmt(self, meta, c):
        return ast.Return(c[0], _span(meta))

    def call_stmt(self, meta, c):
        node = c[0]
        if not isinstance(node, ast.Call):
            raise _TreeError("a statement must do something: this expression is computed and dropped",
                             _span(meta), "bind it with `let name = ...`, or call an operation such as "
                                          "stitch(a, b)")
        return ast.CallStmt(node, _span(meta))

    # patterns
    def patterns(self, meta, c):
        return list(c)

    def pat_str(self, meta, c):
        return ast.Pattern(_unescape(c[0]), False, _span(meta))

    def pat_num(self, meta, c):
        return ast.Pattern(c[0], False, _span(meta))

    def signed_number(self, meta, c):
        number = _number(c[0])
        return int(number.value) if number.is_integer else number.value

    def neg_number(self, meta, c):
        number = _number(c[-1])
        return -int(number.value) if number.is_integer else -number.value

    def pat_none(self, meta, c):
        return ast.Pattern(None, False, _span(meta))

    def pat_true(self, meta, c):
        return ast.Pattern(True, False, _span(meta))

    def pat_false(self, meta, c):
        return ast.Pattern(False, False, _span(meta))

    def pat_any(self, meta, c):
        return ast.Pattern(None, True, _span(meta))

    # expressions
    def if_expr(self, meta, c):
        return ast.IfExpr(c[0], c[1], c[2], _span(meta))

    def or_op(self, meta, c):
        return ast.Binary("or", c[0], c[1], _span(meta))

    def and_op(self, meta, c):
        return ast.Binary("and", c[0], c[1], _span(meta))

    def not_op(self, meta, c):
        return ast.Unary("not", c[0], _span(meta))

    def compare_op(self, meta, c):
        return ast.Binary(str(c[1]), c[0], c[2], _span(meta))

    def binary(self, meta, c):
        return ast.Binary(str(c[1]), c[0], c[2], _span(meta))

    def neg(self, meta, c):
        return ast.Unary("-", c[-1], _span(meta))

    def member(self, meta, c):
        return ast.Member(c[0], str(c[1]), _span(meta), _tok_span(c[1]))

    def call(self, meta, c):
        args, kwargs = [], []
        for arg in c[1] or ():
            if isinstance(arg, ast.KwArg):
                kwargs.append(arg)
            elif kwargs:
                raise _TreeError("a positional argument follows a keyword argument", _expr_span(arg),
                                 "put positional arguments first")
            else:
                args.append(arg)
        return ast.Call(c[0], tuple(args), tuple(kwargs), _span(meta))

    def args(self, meta, c):
        return [a for a in c if a is not None]

    def kwarg(self, meta, c):
        return ast.KwArg(str(c[0]), c[1], _span(meta))

    def index(self, meta, c):
        return ast.Index(c[0], c[1], _span(meta))

    def number(self, meta, c):
        return _number(c[0])

    def string(self, meta, c):
        return ast.String(_unescape(c[0]), _span(meta))

    def true(self, meta, c):
        return ast.Bool(True, _span(meta))

    def false(self, meta, c):
        return ast.Bool(False, _span(meta))

    def none(self, meta, c):
        return ast.NoneLit(_span(meta))

    def name(self, meta, c):
        return ast.Name(str(c[0]), _tok_span(c[0]))

    def tuple(self, meta, c):
        return ast.TupleExpr(tuple(x for x in c if x is not None), _span(meta))

    def list(self, meta, c):
        return ast.ListExpr(tuple(x for x in c if x is not None), _span(meta))

    def match_expr(self, meta, c):
        return ast.MatchExpr(c[0], tuple(c[1:]), _span(meta))

    def expr_arm(self, meta, c):
        return ast.ExprArm(tuple(c[0]), c[1], _span(meta))


def _expr_span(node) -> ast.Span:
    return getattr(node, "span", ast.NO_SPAN)
