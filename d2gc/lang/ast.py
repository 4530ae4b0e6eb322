"""The syntax tree of garment programs: frozen dataclasses, each with its source span.

The parser (:mod:`d2gc.lang.parse`) builds these; the checker and the evaluator read them.
Nothing here knows about types or geometry. Every node carries a :class:`Span` (1-based
line/column, end just past the node) so that every diagnostic and every panel, edge and
stitch of the output can point back at the text that made it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from d2gc.inputs.source import Span  # noqa: F401  (re-exported: ast.Span is the spans' name in the compiler)


NO_SPAN = Span(1, 1, 1, 1)


# --- types ------------------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class TypeRef:
    """A written type: ``length``, ``panel?`` (may be none), ``[edge]`` (a list)."""

    name: str
    span: Span
    optional: bool = False
    element: "TypeRef | None" = None  # set for list types (name == "list")


# --- expressions ------------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class Number:
    value: float
    unit: str | None  # "cm", "mm", "deg" or None
    is_integer: bool
    span: Span


@dataclass(frozen=True, slots=True)
class String:
    value: str
    span: Span


@dataclass(frozen=True, slots=True)
class Bool:
    value: bool
    span: Span


@dataclass(frozen=True, slots=True)
class NoneLit:
    span: Span


@dataclass(frozen=True, slots=True)
class Name:
    name: str
    span: Span


@dataclass(frozen=True, slots=True)
class Member:
    obj: "Expr"
    name: str
    span: Span
    name_span: Span


@dataclass(frozen=True, slots=True)
class KwArg:
    name: str
    value: "Expr"
    span: Span


@dataclass(frozen=True, slots=True)
class Call:
    func: "Expr"
    args: tuple["Expr", ...]
    kwargs: tuple[KwArg, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class Index:
    obj: "Expr"
    index: "Expr"
    span: Span


@dataclass(frozen=True, slots=True)
class Unary:
    op: str  # "-" or "not"
    operand: "Expr"
    span: Span


@dataclass(frozen=True, slots=True)
class Binary:
    op: str  # + - * / % == != < <= > >= and or
    left: "Expr"
    right: "Expr"
    span: Span


@dataclass(frozen=True, slots=True)
class IfExpr:
    cond: "Expr"
    then: "Expr"
    otherwise: "Expr"
    span: Span


@dataclass(frozen=True, slots=True)
class Pattern:
    """A match pattern: a literal (str, number, bool or None) or the wildcard."""

    value: object
    wildcard: bool
    span: Span


@dataclass(frozen=True, slots=True)
class ExprArm:
    patterns: tuple[Pattern, ...]
    body: "Expr"
    span: Span


@dataclass(frozen=True, slots=True)
class MatchExpr:
    subject: "Expr"
    arms: tuple[ExprArm, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class TupleExpr:
    items: tuple["Expr", ...]
    span: Span


@dataclass(frozen=True, slots=True)
class ListExpr:
    items: tuple["Expr", ...]
    span: Span


Expr = Union[Number, String, Bool, NoneLit, Name, Member, Call, Index, Unary, Binary, IfExpr,
             MatchExpr, TupleExpr, ListExpr]


# --- statements -------------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class Block:
    stmts: tuple["Stmt", ...]
    span: Span


@dataclass(frozen=True, slots=True)
class Let:
    name: str
    type: TypeRef | None
    value: Expr
    span: Span
    name_span: Span


@dataclass(frozen=True, slots=True)
class InterfaceDecl:
    name: str
    value: Expr
    span: Span
    name_span: Span


@dataclass(frozen=True, slots=True)
class If:
    branches: tuple[tuple[Expr, Block], ...]
    otherwise: Block | None
    span: Span


@dataclass(frozen=True, slots=True)
class StmtArm:
    patterns: tuple[Pattern, ...]
    body: Block
    span: Span


@dataclass(frozen=True, slots=True)
class MatchStmt:
    subject: Expr
    arms: tuple[StmtArm, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class ForRange:
    var: str
    start: Expr
    stop: Expr  # exclusive
    body: Block
    span: Span


@dataclass(frozen=True, slots=True)
class ForEach:
    var: str
    iterable: Expr
    body: Block
    span: Span


@dataclass(frozen=True, slots=True)
class Return:
    value: Expr
    span: Span


@dataclass(frozen=True, slots=True)
class CallStmt:
    call: Call
    span: Span


Stmt = Union[Let, InterfaceDecl, If, MatchStmt, ForRange, ForEach, Return, CallStmt]


# --- declarations -----------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class Param:
    name: str
    type: TypeRef
    default: Expr | None
    span: Span


@dataclass(frozen=True, slots=True)
class Import:
    path: str
    alias: str
    span: Span


@dataclass(frozen=True, slots=True)
class Const:
    name: str
    type: TypeRef | None
    value: Expr
    span: Span
    name_span: Span


@dataclass(frozen=True, slots=True)
class FnDecl:
    name: str
    params: tuple[Param, ...]
    returns: TypeRef
    body: Block | None  # a block with `return`, or
    expr: Expr | None   # a single expression: `fn f(x: length) -> length = 2 * x`
    span: Span
    name_span: Span


@dataclass(frozen=True, slots=True)
class PanelDecl:
    """A panel builder: called with its parameters, it makes one panel named by its first one."""

    name: str
    params: tuple[Param, ...]
    body: Block
    span: Span
    name_span: Span


@dataclass(frozen=True, slots=True)
class ComponentDecl:
    """A component builder: panels and sub-components, their placement, stitches, interfaces."""

    name: str
    params: tuple[Param, ...]
    body: Block
    span: Span
    name_span: Span


Decl = Union[Import, Const, FnDecl, PanelDecl, ComponentDecl]


@dataclass(frozen=True)
class Program:
    """One parsed file."""

    file: str
    decls: tuple[Decl, ...]

    def imports(self) -> tuple[Import, ...]:
        return tuple(d for d in self.decls if isinstance(d, Import))

    def definitions(self) -> tuple[Decl, ...]:
        return tuple(d for d in self.decls if not isinstance(d, Import))
