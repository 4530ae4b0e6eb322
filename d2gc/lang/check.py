"""Static checks of garment programs, before anything runs.

One pass over every loaded module collects every problem: names (with did-you-mean),
design parameters and body measurements, types with units (length in cm, angle in
degrees, ratio, count, bool, text, enum, point, vec3, pair, edge, panel, interface,
component, rotation, lists), arities and keywords, where an operation may be used
(functions are pure; panel and component operations belong in their bodies), exhaustive
matches over selects, loops with a provable upper bound, functions that end without a
return, and unused definitions (warnings). Calls of built-ins are typed with the signatures the
caller passes (:class:`d2gc.lang.prelude.Signature`, the runtime's registry): arity, argument
types, the result's type rule, loop bounds and whether a call returns all come from there.

The checker is deliberately lenient where a type cannot be known (``any``): it never
reports a problem it is not sure of; the evaluator still checks values at run time.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Iterable, Mapping

from d2gc.diagnostics import Diagnostic, make
from d2gc.lang import ast
from d2gc.lang.modules import Module
from d2gc.lang.prelude import Signature, design_path
from d2gc.inputs.body import BY_NAME as MEASUREMENTS, DERIVED_BY_NAME
from d2gc.inputs.params import BY_PATH, GROUP_PATHS, PROGRAM_SPELLINGS, Kind, program_spelling

#: the most iterations a loop may be proven to run
MAX_LOOP_ITERATIONS = 10_000


@dataclass(frozen=True)
class Ty:
    kind: str
    elem: "Ty | None" = None
    options: tuple | None = None      # enum: the select's options
    decl: object | None = None        # panel/component: its builder; module: the Module
    optional: bool = False

    def __str__(self) -> str:
        if self.kind == "list":
            return f"[{self.elem}]"
        if self.kind == "enum":
            return "enum(" + ", ".join("none" if o is None else str(o) for o in self.options or ()) + ")"
        if self.kind in ("panel", "component") and self.decl is not None:
            return f"{self.kind} {self.decl.name}"
        return self.kind + ("?" if self.optional and self.kind != "none" else "")


ANY = Ty("any")
NONE = Ty("none")
NUMERIC = {"length", "angle", "ratio", "count"}
SCALARS = {"ratio", "count"}
TYPE_NAMES = {"length", "angle", "ratio", "count", "bool", "text", "point", "vec3", "pair", "edge", "panel",
              "interface", "component", "rotation", "any"}
_T = {name: Ty(name) for name in TYPE_NAMES}


def parse_type_spec(spec: str) -> Ty:
    if spec.startswith("["):
        return Ty("list", parse_type_spec(spec[1:-1]))
    return _T.get(spec, Ty(spec))


# --- symbols and scopes -----------------------------------------------------------------------

@dataclass(eq=False)
class Symbol:
    name: str
    ty: Ty
    span: ast.Span
    kind: str  # let, param, const, fn, panel, component, import, loop
    bound: int | None = None  # an upper bound for counts (loop checks)
    used: bool = False
    member: bool = False  # top-level let of a panel/component body (read from outside)


class Scope:
    def __init__(self, parent: "Scope | None" = None):
        self.names: dict[str, Symbol] = {}
        self.parent = parent

    def find(self, name: str) -> Symbol | None:
        scope = self
        while scope is not None:
            if name in scope.names:
                return scope.names[name]
            scope = scope.parent
        return None

    def all_names(self) -> list[str]:
        out, scope = [], self
        while scope is not None:
            out += list(scope.names)
            scope = scope.parent
        return out


@dataclass
class Context:
    module: Module
    kind: str  # fn, panel, component, const
    returns: Ty | None = None


def _suggest(word: str, candidates: Iterable[str]) -> list[str]:
    return difflib.get_close_matches(word, sorted(set(candidates)), n=3, cutoff=0.6)


def _did_you_mean(suggestions: list[str]) -> str | None:
    return f"did you mean {' or '.join(suggestions)}?" if suggestions else None


def param_type(path: str) -> Ty:
    p = BY_PATH[path]
    if p.kind is Kind.BOOL:
        return _T["bool"]
    if p.is_select:
        return Ty("enum", options=p.allowed)
    if p.unit == "cm":
        return _T["length"]
    if p.unit == "deg":
        return _T["angle"]
    if p.kind is Kind.INT:
        return _T["count"]
    return _T["ratio"]


def measurement_type(name: str) -> Ty:
    unit = MEASUREMENTS[name].unit if name in MEASUREMENTS else DERIVED_BY_NAME[name].unit
    return _T["angle"] if unit == "deg" else _T["length"]


# --- the checker ----------------------------------------------------------------------------------

class Checker:
    def __init__(self, modules: dict[str, Module], builtins: Mapping[str, Signature]):
        self.modules = modules
        self.builtins = builtins
        self.diagnostics: list[Diagnostic] = []
        self.globals: dict[int, Scope] = {}
        self.member_cache: dict[int, dict[str, Ty]] = {}
        self.member_busy: set[int] = set()
        self.used_decls: set[int] = set()
        self._locals: list[tuple[Symbol, Module]] = []
        for module in modules.values():
            self.globals[id(module)] = self._module_scope(module)

    def report(self, code: str, message: str, span: ast.Span, module: Module, **ctx) -> None:
        hint = ctx.pop("hint", None)
        self.diagnostics.append(make(code, message, span.location(module.file), hint=hint, **ctx))

    # module level
    def _module_scope(self, module: Module) -> Scope:
        scope = Scope()
        for imp in module.program.imports():
            target = module.imports.get(imp.alias)
            scope.names[imp.alias] = Symbol(imp.alias, Ty("module", decl=target) if target else ANY, imp.span,
                                            "import")
        for decl in module.program.definitions():
            if decl.name in scope.names:
                self.report("duplicate-definition", f"{decl.name!r} is defined twice in {module.file}",
                            decl.name_span, module, name=decl.name)
                continue
            scope.names[decl.name] = Symbol(decl.name, self.decl_type(decl), decl.name_span, _decl_kind(decl))
        return scope

    def decl_type(self, decl) -> Ty:
        if isinstance(decl, ast.Const):
            return self.type_ref(decl.type, None) if decl.type else ANY
        return Ty("callable", decl=decl)

    def type_ref(self, ref: ast.TypeRef | None, module: Module | None) -> Ty:
        if ref is None:
            return ANY
        if ref.name == "list":
            return Ty("list", self.type_ref(ref.element, module))
        if ref.name not in TYPE_NAMES:
            if module is not None:
                suggestions = _suggest(ref.name, TYPE_NAMES)
                self.report("unknown-type", f"unknown type {ref.name!r}", ref.span, module,
                            candidates=suggestions, hint=_did_you_mean(suggestions))
            return ANY
        ty = _T[ref.name]
        return Ty(ty.kind, optional=True) if ref.optional else ty

    def run(self) -> list[Diagnostic]:
        for module in self.modules.values():
            scope = self.globals[id(module)]
            for decl in module.program.definitions():
                self.check_decl(decl, module, scope)
        self.unused()
        return self.diagnostics

    def check_decl(self, decl, module: Module, scope: Scope) -> None:
        if isinstance(decl, ast.Const):
            ty = self.expr(decl.value, Scope(scope), Context(module, "const"))
            sym = scope.names.get(decl.name)
            if sym is not None and sym.ty is ANY:
                sym.ty = ty
                sym.bound = self.bound(decl.value, Scope(scope))
            return
        inner = Scope(scope)
        ctx_kind = {ast.FnDecl: "fn", ast.PanelDecl: "panel", ast.ComponentDecl: "component"}[type(decl)]
        ctx = Context(module, ctx_kind)
        self.params(decl.params, inner, ctx)
        if isinstance(decl, ast.PanelDecl):
            first = decl.params[0] if decl.params else None
            if first is None or first.name != "name" or first.type.name != "text":
                self.report("panel-needs-name", f"panel builder {decl.name} must start with `name: text`",
                            decl.name_span, module, builder=decl.name)
        if isinstance(decl, ast.FnDecl):
            ctx.returns = self.type_ref(decl.returns, module)
            if decl.expr is not None:
                found = self.expr(decl.expr, inner, ctx)
                self.expect(ctx.returns, found, decl.expr, module, f"the result of {decl.name}")
            else:
                self.block(decl.body, inner, ctx, top=False)
                if not _always_returns(decl.body, self.builtins):
                    self.report("missing-return", f"function {decl.name} can end without `return`",
                                decl.body.span, module, function=decl.name)
            return
        self.block(decl.body, inner, ctx, top=True)

    def params(self, params, scope: Scope, ctx: Context) -> None:
        for param in params:
            ty = self.type_ref(param.type, ctx.module)
            if param.default is not None:
                found = self.expr(param.default, scope.parent or scope, Context(ctx.module, "const"))
                self.expect(ty, found, param.default, ctx.module, f"the default of {param.name}")
            if param.name in scope.names:
                self.report("duplicate-definition", f"parameter {param.name!r} is listed twice", param.span,
                            ctx.module, name=param.name)
            bound = None
            if param.default is not None and ty.kind == "count":
                bound = None  # a caller may pass anything; only the default is known
            scope.names[param.name] = Symbol(param.name, ty, param.span, "param", bound=bound, used=True)

    # statements
    def block(self, block: ast.Block, scope: Scope, ctx: Context, top: bool = False) -> None:
        for stmt in block.stmts:
            self.stmt(stmt, scope, ctx, top)

    def stmt(self, stmt, scope: Scope, ctx: Context, top: bool) -> None:
        module = ctx.module
        if isinstance(stmt, ast.Let):
            ty = self.expr(stmt.value, scope, ctx)
            if stmt.type is not None:
                declared = self.type_ref(stmt.type, module)
                self.expect(declared, ty, stmt.value, module, f"`{stmt.name}`")
                ty = declared
            self.define(scope, Symbol(stmt.name, ty, stmt.name_span, "let", bound=self.bound(stmt.value, scope),
                                      member=top and ctx.kind in ("panel", "component")), module)
        elif isinstance(stmt, ast.InterfaceDecl):
            if ctx.kind not in ("panel", "component"):
                self.report("not-allowed-here", "interfaces are declared in panel and component bodies",
                            stmt.span, module)
            ty = self.expr(stmt.value, scope, ctx)
            self.expect(_T["interface"], ty, stmt.value, module, f"interface {stmt.name}")
            self.define(scope, Symbol(stmt.name, _T["interface"], stmt.name_span, "let", used=True, member=True),
                        module)
        elif isinstance(stmt, ast.If):
            for cond, body in stmt.branches:
                self.expect(_T["bool"], self.expr(cond, scope, ctx), cond, module, "the condition")
                self.block(body, Scope(scope), ctx)
            if stmt.otherwise is not None:
                self.block(stmt.otherwise, Scope(scope), ctx)
        elif isinstance(stmt, ast.MatchStmt):
            subject = self.expr(stmt.subject, scope, ctx)
            self.match_arms(subject, stmt.arms, stmt.span, module)
            for arm in stmt.arms:
                self.block(arm.body, Scope(scope), ctx)
        elif isinstance(stmt, ast.ForRange):
            for e in (stmt.start, stmt.stop):
                self.expect(_T["count"], self.expr(e, scope, ctx), e, module, "a loop bound")
            bound = self.bound(stmt.stop, scope)
            if bound is None or bound > MAX_LOOP_ITERATIONS:
                self.report("loop-unbounded", "the loop's upper bound is not provably limited" if bound is None
                            else f"the loop may run {bound} times", stmt.stop.span if hasattr(stmt.stop, "span")
                            else stmt.span, module, max_iterations=MAX_LOOP_ITERATIONS, bound=bound)
            inner = Scope(scope)
            inner.names[stmt.var] = Symbol(stmt.var, _T["count"], stmt.span, "loop",
                                           bound=None if bound is None else bound - 1, used=True)
            self.block(stmt.body, inner, ctx)
        elif isinstance(stmt, ast.ForEach):
            items = self.expr(stmt.iterable, scope, ctx)
            if items.kind not in ("list", "any"):
                self.report("type-mismatch", f"`for {stmt.var} in ...` needs a list, got {items}",
                            stmt.iterable.span, module, expected="list", found=str(items))
            inner = Scope(scope)
            inner.names[stmt.var] = Symbol(stmt.var, items.elem or ANY, stmt.span, "loop", used=True)
            self.block(stmt.body, inner, ctx)
        elif isinstance(stmt, ast.Return):
            ty = self.expr(stmt.value, scope, ctx)
            if ctx.kind != "fn":
                self.report("not-allowed-here", "`return` is only used in functions", stmt.span, module)
            elif ctx.returns is not None:
                self.expect(ctx.returns, ty, stmt.value, module, "the returned value")
        elif isinstance(stmt, ast.CallStmt):
            self.expr(stmt.call, scope, ctx)

    def define(self, scope: Scope, symbol: Symbol, module: Module) -> None:
        if symbol.name in scope.names:
            self.report("duplicate-definition", f"{symbol.name!r} is already defined in this block", symbol.span,
                        module, name=symbol.name)
        scope.names[symbol.name] = symbol
        self._locals.append((symbol, module))

    # expressions
    def expr(self, node, scope: Scope, ctx: Context) -> Ty:
        method = getattr(self, "_" + type(node).__name__)
        return method(node, scope, ctx)

    def _Number(self, node: ast.Number, scope, ctx) -> Ty:
        if node.unit == "cm":
            return _T["length"]
        if node.unit == "deg":
            return _T["angle"]
        return _T["count"] if node.is_integer else _T["ratio"]

    def _String(self, node, scope, ctx) -> Ty:
        return _T["text"]

    def _Bool(self, node, scope, ctx) -> Ty:
        return _T["bool"]

    def _NoneLit(self, node, scope, ctx) -> Ty:
        return NONE

    def _Name(self, node: ast.Name, scope: Scope, ctx: Context) -> Ty:
        symbol = scope.find(node.name)
        if symbol is not None:
            symbol.used = True
            if symbol.kind in ("fn", "const", "panel", "component"):
                self.used_decls.add(id(symbol))
            return symbol.ty
        if node.name in ("design", "body"):
            return Ty(node.name, decl="")
        if node.name == "pi":
            return _T["ratio"]
        if node.name in self.builtins:
            return Ty("builtin", decl=self.builtins[node.name])
        suggestions = _suggest(node.name, scope.all_names() + list(self.builtins) + ["design", "body"])
        self.report("unknown-name", f"unknown name {node.name!r}", node.span, ctx.module, name=node.name,
                    candidates=suggestions, hint=_did_you_mean(suggestions))
        return ANY

    def _Member(self, node: ast.Member, scope: Scope, ctx: Context) -> Ty:
        base = self.expr(node.obj, scope, ctx)
        return self.member(base, node, ctx)

    def member(self, base: Ty, node: ast.Member, ctx: Context) -> Ty:
        name, module = node.name, ctx.module
        if base.kind == "design":
            path = design_path(base.decl, name)
            if path in BY_PATH:
                return param_type(path)
            if path in GROUP_PATHS:
                return Ty("design", decl=path)
            suggestions = ["design." + s for s in _suggest(program_spelling(path), list(PROGRAM_SPELLINGS))]
            self.report("unknown-design-parameter", f"design.{path} is not a design parameter", node.span, module,
                        path=path, candidates=suggestions, hint=_did_you_mean(suggestions))
            return ANY
        if base.kind == "body":
            if name in MEASUREMENTS or name in DERIVED_BY_NAME:
                return measurement_type(name)
            suggestions = ["body." + s for s in _suggest(name, list(MEASUREMENTS) + list(DERIVED_BY_NAME))]
            self.report("unknown-measurement", f"body.{name} is not a body measurement", node.span, module,
                        name=name, candidates=suggestions, hint=_did_you_mean(suggestions))
            return ANY
        if base.kind == "module":
            target: Module | None = base.decl
            scope = self.globals.get(id(target)) if target is not None else None
            if scope is None:
                return ANY
            symbol = scope.names.get(name)
            if symbol is None or symbol.kind == "import":
                suggestions = _suggest(name, [n for n, s in scope.names.items() if s.kind != "import"])
                self.report("unknown-name", f"{target.file} defines no {name!r}", node.name_span, module,
                            name=name, candidates=suggestions, hint=_did_you_mean(suggestions))
                return ANY
            symbol.used = True
            self.used_decls.add(id(symbol))
            return symbol.ty
        fields = _FIELDS.get(base.kind)
        if fields is not None:
            if name in fields:
                return fields[name]
            return self._no_member(base, name, list(fields), node, module)
        if base.kind in ("panel", "component") and base.decl is not None:
            members = self.members_of(base.decl)
            if name in members:
                return members[name]
            if name == "name":
                return _T["text"]
            return self._no_member(base, name, list(members), node, module)
        return ANY

    def _no_member(self, base: Ty, name: str, known: list[str], node: ast.Member, module: Module) -> Ty:
        suggestions = _suggest(name, known)
        self.report("unknown-member", f"{base} has no member {name!r}", node.name_span, module, member=name,
                    candidates=suggestions, hint=_did_you_mean(suggestions) or
                    (f"its members are {', '.join(sorted(known))}" if known else None))
        return ANY

    def members_of(self, decl) -> dict[str, Ty]:
        """Parameters, top-level lets and interfaces of a panel or component builder."""
        key = id(decl)
        if key in self.member_cache:
            return self.member_cache[key]
        if key in self.member_busy:
            return {}
        self.member_busy.add(key)
        module = next(m for m in self.modules.values() if decl in m.program.decls)
        saved, self.diagnostics = self.diagnostics, []
        saved_locals, self._locals = self._locals, []
        scope = Scope(self.globals[id(module)])
        ctx = Context(module, "panel" if isinstance(decl, ast.PanelDecl) else "component")
        self.params(decl.params, scope, ctx)
        self.block(decl.body, scope, ctx, top=True)
        self.diagnostics, self._locals = saved, saved_locals  # reported when the body itself is checked
        members = {name: sym.ty for name, sym in scope.names.items()}
        self.member_cache[key] = members
        self.member_busy.discard(key)
        return members

    def _Index(self, node: ast.Index, scope, ctx) -> Ty:
        base = self.expr(node.obj, scope, ctx)
        self.expect(_T["count"], self.expr(node.index, scope, ctx), node.index, ctx.module, "an index")
        if base.kind == "list":
            return base.elem or ANY
        if base.kind != "any":
            self.report("type-mismatch", f"only lists can be indexed, not {base}", node.span, ctx.module,
                        expected="list", found=str(base))
        return ANY

    def _Unary(self, node: ast.Unary, scope, ctx) -> Ty:
        ty = self.expr(node.operand, scope, ctx)
        if node.op == "not":
            self.expect(_T["bool"], ty, node.operand, ctx.module, "`not`'s operand")
            return _T["bool"]
        if ty.kind not in NUMERIC | {"point", "vec3", "pair", "any"}:
            self.report("type-mismatch", f"cannot negate {ty}", node.span, ctx.module, expected="number",
                        found=str(ty))
            return ANY
        return ty

    def _Binary(self, node: ast.Binary, scope, ctx) -> Ty:
        left, right = self.expr(node.left, scope, ctx), self.expr(node.right, scope, ctx)
        if node.op in ("and", "or"):
            self.expect(_T["bool"], left, node.left, ctx.module, f"`{node.op}`'s operand")
            self.expect(_T["bool"], right, node.right, ctx.module, f"`{node.op}`'s operand")
            return _T["bool"]
        if "any" in (left.kind, right.kind):
            return _T["bool"] if node.op in _COMPARISONS else ANY
        if node.op in ("==", "!="):
            self.equality(left, right, node, ctx.module)
            return _T["bool"]
        result = _arith(node.op, left, right)
        if result is not None:
            return result
        code = "unit-mismatch" if left.kind in NUMERIC and right.kind in NUMERIC else "type-mismatch"
        explain = _UNIT_HINTS.get((node.op, left.kind, right.kind))
        self.report(code, f"cannot {_VERB.get(node.op, 'combine')} {left} and {right} ({node.op})", node.span,
                    ctx.module, left=str(left), right=str(right), op=node.op, hint=explain)
        return ANY

    def equality(self, left: Ty, right: Ty, node: ast.Binary, module: Module) -> None:
        for enum, other, expr in ((left, right, node.right), (right, left, node.left)):
            if enum.kind == "enum" and isinstance(expr, (ast.String, ast.Number)):
                value = expr.value
                options = enum.options or ()
                if value not in options and not (isinstance(value, float) and value in options):
                    suggestions = _suggest(str(value), [str(o) for o in options if o is not None])
                    self.report("type-mismatch", f"{value!r} is not one of the options {_options(options)}",
                                expr.span, module, expected=[o for o in options], found=value,
                                candidates=suggestions, hint=_did_you_mean(suggestions))
                return
        if left.kind in NUMERIC and right.kind in NUMERIC and _arith("+", left, right) is None:
            self.report("unit-mismatch", f"cannot compare {left} with {right}", node.span, module,
                        left=str(left), right=str(right), op=node.op)

    def _IfExpr(self, node: ast.IfExpr, scope, ctx) -> Ty:
        self.expect(_T["bool"], self.expr(node.cond, scope, ctx), node.cond, ctx.module, "the condition")
        a, b = self.expr(node.then, scope, ctx), self.expr(node.otherwise, scope, ctx)
        return self.unify(a, b, node, ctx.module)

    def unify(self, a: Ty, b: Ty, node, module: Module) -> Ty:
        if a.kind == "none":
            return Ty(b.kind, b.elem, b.options, b.decl, optional=True) if b.kind != "none" else a
        if b.kind == "none":
            return Ty(a.kind, a.elem, a.options, a.decl, optional=True)
        if a.kind == "any" or b.kind == "any":
            return b if a.kind == "any" else a
        if a.kind == b.kind and a.kind in NUMERIC:
            return a
        if {a.kind, b.kind} <= SCALARS:
            return _T["ratio"]
        if a.kind != b.kind:
            code = "unit-mismatch" if a.kind in NUMERIC and b.kind in NUMERIC else "type-mismatch"
            self.report(code, f"the two branches give different types: {a} and {b}", node.span, module,
                        left=str(a), right=str(b))
            return ANY
        if a.decl is not b.decl:
            return Ty(a.kind, a.elem, a.options, None, a.optional or b.optional)
        return a

    def _MatchExpr(self, node: ast.MatchExpr, scope, ctx) -> Ty:
        subject = self.expr(node.subject, scope, ctx)
        self.match_arms(subject, node.arms, node.span, ctx.module)
        result: Ty | None = None
        for arm in node.arms:
            ty = self.expr(arm.body, scope, ctx)
            result = ty if result is None else self.unify(result, ty, arm.body, ctx.module)
        return result or ANY

    def match_arms(self, subject: Ty, arms, span: ast.Span, module: Module) -> None:
        if subject.kind == "enum":
            universe = list(subject.options or ())
        elif subject.kind == "bool":
            universe = [True, False]
        else:
            universe = None
        covered: list = []
        wildcard = False
        for arm in arms:
            for pattern in arm.patterns:
                if wildcard:
                    self.report("match-unreachable-arm", "an earlier `_` arm already matches everything",
                                pattern.span, module)
                    continue
                if pattern.wildcard:
                    wildcard = True
                    continue
                if universe is not None and not _in(pattern.value, universe):
                    suggestions = _suggest(str(pattern.value), [str(o) for o in universe if o is not None])
                    self.report("match-unreachable-arm", f"{_show(pattern.value)} is not one of the options "
                                f"{_options(universe)}", pattern.span, module, allowed=list(universe),
                                candidates=suggestions, hint=_did_you_mean(suggestions))
                elif _in(pattern.value, covered):
                    self.report("match-unreachable-arm", f"{_show(pattern.value)} is matched by an earlier arm",
                                pattern.span, module)
                covered.append(pattern.value)
        if wildcard or subject.kind == "any":
            return
        if universe is None:
            self.report("match-not-exhaustive", f"a match over {subject} needs a final `_ => ...` arm", span,
                        module, missing=["_"])
            return
        missing = [o for o in universe if not _in(o, covered)]
        if missing:
            self.report("match-not-exhaustive", f"the match does not cover {_options(missing)}", span, module,
                        missing=missing, hint="add arms for " + ", ".join(_show(m) for m in missing) +
                        ", or a final `_ => ...` arm")

    def _TupleExpr(self, node: ast.TupleExpr, scope, ctx) -> Ty:
        kinds = [self.expr(x, scope, ctx).kind for x in node.items]
        known = [k for k in kinds if k != "any"]
        if all(k == "length" for k in known) and len(kinds) in (2, 3):
            return _T["point"] if len(kinds) == 2 else _T["vec3"]
        if all(k in SCALARS for k in known) and len(kinds) == 2:
            return _T["pair"] if known else ANY
        self.report("unit-mismatch", f"a point's coordinates are all lengths (or, for relative control points, "
                    f"all ratios); got ({', '.join(kinds)})", node.span, ctx.module, found=kinds)
        return ANY

    def _ListExpr(self, node: ast.ListExpr, scope, ctx) -> Ty:
        elem: Ty | None = None
        for item in node.items:
            ty = self.expr(item, scope, ctx)
            elem = ty if elem is None else self.unify(elem, ty, item, ctx.module)
        return Ty("list", elem or ANY)

    # calls
    def _Call(self, node: ast.Call, scope: Scope, ctx: Context) -> Ty:
        prefix: list[Ty] = []
        if isinstance(node.func, ast.Member):
            base = self.expr(node.func.obj, scope, ctx)
            if base.kind != "module" and node.func.name in self.builtins and \
                    not self._has_member(base, node.func.name):
                target = Ty("builtin", decl=self.builtins[node.func.name])
                prefix = [base]
            else:
                target = self.member(base, node.func, ctx)
        else:
            target = self.expr(node.func, scope, ctx)
        args = prefix + [self.expr(a, scope, ctx) for a in node.args]
        kwargs = {k.name: (self.expr(k.value, scope, ctx), k) for k in node.kwargs}
        if target.kind == "builtin":
            return self.call_builtin(target.decl, args, kwargs, node, ctx, len(prefix))
        if target.kind == "callable":
            return self.call_decl(target.decl, args, kwargs, node, ctx)
        if target.kind != "any":
            self.report("type-mismatch", f"{target} is not something to call", node.span, ctx.module,
                        expected="function", found=str(target))
        return ANY

    def _has_member(self, base: Ty, name: str) -> bool:
        if base.kind in ("panel", "component") and base.decl is not None:
            return name in self.members_of(base.decl)
        return False

    def call_builtin(self, fn: Signature, args: list[Ty], kwargs, node: ast.Call, ctx: Context, shift: int) -> Ty:
        module = ctx.module
        allowed = {"pure": {"fn", "panel", "component", "const"}, "panel": {"panel"},
                   "component": {"component"}, "builder": {"panel", "component"}}[fn.context]
        if ctx.kind not in allowed:
            where = {"panel": "a panel body", "component": "a component body",
                     "builder": "a panel or component body"}[fn.context]
            self.report("not-allowed-here", f"{fn.name}() can only be used in {where}", node.span, module,
                        function=fn.name, context=ctx.kind)
        names = [p[0] for p in fn.params]
        high = None if fn.varargs else len(fn.params)
        if len(args) < fn.min_args - sum(1 for n in kwargs if n in names[:fn.min_args]) or \
                (high is not None and len(args) > high):
            self.report("wrong-arity", f"{fn.name}() takes {_arity(fn.min_args - shift, high and high - shift)} "
                        f"arguments, got {len(args) - shift}", node.span, module, min=fn.min_args - shift,
                        max=None if high is None else high - shift, arguments=names[shift:])
        for name, (ty, kw) in kwargs.items():
            if name not in names:
                suggestions = _suggest(name, names)
                self.report("wrong-arity", f"{fn.name}() has no parameter {name!r}", kw.span, module,
                            arguments=names, candidates=suggestions, hint=_did_you_mean(suggestions))
        specs = [p[1] for p in fn.params]
        typed = list(zip(specs, args)) + [(fn.varargs, a) for a in args[len(specs):] if fn.varargs]
        typed += [(specs[names.index(n)], ty) for n, (ty, _) in kwargs.items() if n in names]
        for spec, ty in typed:
            if not _accepts_spec(spec, ty):
                where = node.args[0] if node.args else node
                self.report("unit-mismatch" if ty.kind in NUMERIC and spec in NUMERIC | {"num"} else "type-mismatch",
                            f"{fn.name}() expects {spec}, got {ty}", getattr(where, "span", node.span), module,
                            expected=spec, found=str(ty))
        return _builtin_result(fn, args)

    def call_decl(self, decl, args: list[Ty], kwargs, node: ast.Call, ctx: Context) -> Ty:
        module = ctx.module
        if isinstance(decl, (ast.PanelDecl, ast.ComponentDecl)) and ctx.kind != "component":
            self.report("not-allowed-here", f"{decl.name} builds a {'panel' if isinstance(decl, ast.PanelDecl) else 'component'}; "
                        "that happens only in a component body", node.span, module, builder=decl.name)
        params = decl.params
        required = [p for p in params if p.default is None]
        if len(args) > len(params) or any(p.name not in kwargs for p in required[len(args):]):
            self.report("wrong-arity", f"{decl.name} takes {_arity(len(required), len(params))} arguments, "
                        f"got {len(args)}", node.span, module, min=len(required), max=len(params),
                        arguments=[p.name for p in params])
        names = [p.name for p in params]
        for name, (ty, kw) in kwargs.items():
            if name not in names:
                suggestions = _suggest(name, names)
                self.report("wrong-arity", f"{decl.name} has no parameter {name!r}", kw.span, module,
                            arguments=names, candidates=suggestions, hint=_did_you_mean(suggestions))
            else:
                self.expect(self.type_ref(params[names.index(name)].type, None), ty, kw.value, module,
                            f"parameter {name} of {decl.name}")
        for param, ty, expr in zip(params, args, node.args):
            self.expect(self.type_ref(param.type, None), ty, expr, module, f"parameter {param.name} of {decl.name}")
        if isinstance(decl, ast.FnDecl):
            return self.type_ref(decl.returns, None)
        return Ty("panel" if isinstance(decl, ast.PanelDecl) else "component", decl=decl)

    # helpers
    def expect(self, expected: Ty, found: Ty, node, module: Module, what: str) -> None:
        if _assignable(expected, found):
            return
        code = "unit-mismatch" if expected.kind in NUMERIC and found.kind in NUMERIC else "type-mismatch"
        self.report(code, f"{what} should be {expected}, got {found}", getattr(node, "span", ast.NO_SPAN), module,
                    expected=str(expected), found=str(found))

    def bound(self, node, scope: Scope) -> int | None:
        """An upper bound of a count expression, if one can be proven."""
        if isinstance(node, ast.Number):
            return int(node.value) if node.is_integer and node.unit is None else None
        if isinstance(node, ast.Name):
            symbol = scope.find(node.name)
            return symbol.bound if symbol is not None else None
        if isinstance(node, ast.Member):
            path = _design_member_path(node)
            if path is not None and path in BY_PATH:
                p = BY_PATH[path]
                if p.kind is Kind.INT and p.high is not None:
                    return int(p.high)
                if p.is_select and all(isinstance(o, int) and not isinstance(o, bool) for o in p.options):
                    return max(p.options)
            return None
        if isinstance(node, ast.Binary) and node.op in ("+", "*"):
            a, b = self.bound(node.left, scope), self.bound(node.right, scope)
            if a is None or b is None:
                return None
            return a + b if node.op == "+" else a * b
        if isinstance(node, ast.Binary) and node.op == "-":
            return self.bound(node.left, scope)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            fn = self.builtins.get(node.func.name)
            if fn is not None and fn.bound is not None:
                return _BOUNDS[fn.bound](self, node, scope)
        return None

    def unused(self) -> None:
        for symbol, module in self._locals:
            if not symbol.used and not symbol.member:
                self.report("unused-definition", f"`{symbol.name}` is never used", symbol.span, module,
                            name=symbol.name)
        for module in self.modules.values():
            for symbol in self.globals[id(module)].names.values():
                private = symbol.kind in ("fn", "const") and symbol.name.startswith("_")
                if (symbol.kind == "import" or private) and not symbol.used:
                    self.report("unused-definition", f"{symbol.kind} `{symbol.name}` is never used", symbol.span,
                                module, name=symbol.name)


# --- type rules -----------------------------------------------------------------------------------

_COMPARISONS = {"==", "!=", "<", "<=", ">", ">="}
_VERB = {"+": "add", "-": "subtract", "*": "multiply", "/": "divide", "%": "take the remainder of",
         "<": "compare", "<=": "compare", ">": "compare", ">=": "compare"}
_UNIT_HINTS = {
    ("*", "length", "length"): "an area is not a quantity here; divide one length by another for a ratio",
    ("+", "length", "ratio"): "multiply the ratio by a length (e.g. design.skirt.length * body._leg_length)",
    ("+", "ratio", "length"): "multiply the ratio by a length (e.g. design.skirt.length * body._leg_length)",
    ("+", "length", "angle"): "a length and an angle cannot be added; use sin/cos of the angle times a length",
    ("+", "angle", "length"): "a length and an angle cannot be added; use sin/cos of the angle times a length",
}
_VECTORS = {"point", "vec3", "pair"}


def _arith(op: str, a: Ty, b: Ty) -> Ty | None:
    x, y = a.kind, b.kind
    if op in ("+", "-", "%") or op in ("<", "<=", ">", ">="):
        compare = op in ("<", "<=", ">", ">=")
        if x == y and (x in NUMERIC or (not compare and (x in _VECTORS or x == "list"))):
            return _T["bool"] if compare else a
        if {x, y} <= SCALARS:
            return _T["bool"] if compare else _T["ratio"]
        if op == "+" and {x, y} <= {"text", "enum"}:
            return _T["text"]
        if op == "+" and x == y == "list":
            return a
        return None
    if op == "*":
        if x in SCALARS and y in SCALARS:
            return _T["count"] if x == y == "count" else _T["ratio"]
        if x in SCALARS and (y in ("length", "angle") or y in _VECTORS):
            return b
        if y in SCALARS and (x in ("length", "angle") or x in _VECTORS):
            return a
        return None
    if op == "/":
        if x == y and x in ("length", "angle"):
            return _T["ratio"]
        if x in SCALARS and y in SCALARS:
            return _T["ratio"]
        if y in SCALARS and (x in ("length", "angle") or x in _VECTORS):
            return a
        return None
    return None


def _assignable(expected: Ty, found: Ty) -> bool:
    if expected.kind == "any" or found.kind == "any":
        return True
    if found.kind == "none":
        return expected.optional or expected.kind == "none"
    if expected.kind == found.kind:
        if expected.kind == "list":
            return _assignable(expected.elem or ANY, found.elem or ANY)
        return True
    if expected.kind == "ratio" and found.kind == "count":
        return True
    if expected.kind == "text" and found.kind == "enum":
        return True
    if expected.kind in ("panel", "component") and found.kind == expected.kind:
        return True
    return False


def _accepts_spec(spec: str, ty: Ty) -> bool:
    if ty.kind == "any" or spec == "any":
        return True
    if spec == "num":
        return ty.kind in NUMERIC or ty.kind in _VECTORS
    if spec == "edges":
        return ty.kind == "edge" or (ty.kind == "list" and (ty.elem is None or ty.elem.kind in ("edge", "list", "any")))
    if spec == "placeable":
        return ty.kind in ("panel", "component")
    return _assignable(parse_type_spec(spec), ty) or (ty.kind == "none" and spec not in NUMERIC)


def _first_type(args: list[Ty]) -> Ty:
    return args[0] if args else ANY


def _unitless(args: list[Ty]) -> set[str] | None:
    """The kinds of the known arguments, if they are all numbers without a unit."""
    kinds = {a.kind for a in args if a.kind != "any"}
    return kinds if kinds and kinds <= SCALARS else None


def _joined_type(args: list[Ty]) -> Ty:
    kinds = _unitless(args)
    if kinds is None:
        return _first_type(args)
    return _T["count"] if kinds == {"count"} else _T["ratio"]


def _blended_type(args: list[Ty]) -> Ty:
    return _first_type(args) if _unitless(args) is None else _T["ratio"]


def _element_type(args: list[Ty]) -> Ty:
    return args[0].elem or ANY if args and args[0].kind == "list" else ANY


#: a built-in's result rules (d2gc.lang.prelude): the result's type from the arguments' types
_RESULT_RULES = {"=1": _first_type, "=join": _joined_type, "=blend": _blended_type, "=elem": _element_type,
                 "none": lambda args: NONE}


def _builtin_result(fn: Signature, args: list[Ty]) -> Ty:
    rule = _RESULT_RULES.get(fn.result)
    return rule(args) if rule is not None else parse_type_spec(fn.result)


def _least_bound(checker: Checker, node: ast.Call, scope: Scope) -> int | None:
    bounds = [b for b in (checker.bound(a, scope) for a in node.args) if b is not None]
    return min(bounds) if bounds else None


def _items_bound(checker: Checker, node: ast.Call, scope: Scope) -> int | None:
    return len(node.args[0].items) if node.args and isinstance(node.args[0], ast.ListExpr) else None


#: a built-in's bound rules (d2gc.lang.prelude.BOUND_RULES): an upper bound of a call's result
_BOUNDS = {"least": _least_bound, "items": _items_bound}


_FIELDS = {
    "point": {"x": _T["length"], "y": _T["length"]},
    "vec3": {"x": _T["length"], "y": _T["length"], "z": _T["length"]},
    "pair": {"u": _T["ratio"], "w": _T["ratio"]},
    "edge": {"start": _T["point"], "end": _T["point"]},
}


def _design_member_path(node) -> str | None:
    parts = []
    while isinstance(node, ast.Member):
        parts.append(node.name)
        node = node.obj
    if not isinstance(node, ast.Name) or node.name != "design":
        return None
    return design_path("", ".".join(reversed(parts)))


def _always_returns(block: ast.Block, builtins: Mapping[str, Signature]) -> bool:
    if not block.stmts:
        return False
    last = block.stmts[-1]
    if isinstance(last, ast.Return):
        return True
    if isinstance(last, ast.If):
        return last.otherwise is not None and all(_always_returns(b, builtins) for _, b in last.branches) and \
            _always_returns(last.otherwise, builtins)
    if isinstance(last, ast.MatchStmt):
        return all(_always_returns(arm.body, builtins) for arm in last.arms)
    if isinstance(last, ast.CallStmt) and isinstance(last.call.func, ast.Name):
        fn = builtins.get(last.call.func.name)
        return fn is not None and fn.diverges
    return False


def _decl_kind(decl) -> str:
    return {ast.Const: "const", ast.FnDecl: "fn", ast.PanelDecl: "panel", ast.ComponentDecl: "component"}[type(decl)]


def _in(value, values) -> bool:
    return any(type(value) is type(v) or (isinstance(value, (int, float)) and isinstance(v, (int, float))
               and not isinstance(value, bool) and not isinstance(v, bool))
               for v in values if v == value) or (value is None and None in values)


def _show(value) -> str:
    return "none" if value is None else repr(value)


def _options(values) -> str:
    return ", ".join(_show(v) for v in values)


def _arity(low: int, high: int | None) -> str:
    if high is None:
        return f"at least {low}"
    return str(low) if low == high else f"{low} to {high}"


def check_modules(modules: dict[str, Module], builtins: Mapping[str, Signature]) -> list[Diagnostic]:
    """Check every module of a loaded program against the built-ins' signatures (the runtime's
    table, :data:`d2gc.runtime.builtins.REGISTRY`); every problem, in source order. The parser
    bounds how deep a program nests (:data:`d2gc.lang.parse.MAX_NESTING`), so the checker's
    recursive walk runs under :func:`d2gc.lang.parse.deep_recursion`."""
    from d2gc.lang.parse import deep_recursion  # imported here: a library read from the cache needs no parser

    from d2gc.lang.parse import deep_recursion  # the parser's module (and lark) only when checking

    with deep_recursion():
        return Checker(modules, builtins).run()
