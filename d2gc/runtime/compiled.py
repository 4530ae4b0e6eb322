"""Checked garment programs translated to Python: the fast path of :func:`d2gc.runtime.evaluate.evaluate`.

Each function, panel and component declaration becomes one Python function; its expressions
become Python expressions that compute the same values with the same operations in the same
order, calling the evaluator's own methods (:class:`~d2gc.runtime.evaluate.Evaluator`) for
member reads and every case off the happy path, and :func:`_call` (the evaluator's
``call_builtin`` without keywords, the same steps and checks; :func:`_call_kw` with plain
keywords) for built-in calls, written out for each built-in and number of arguments
(:func:`caller`), so the numbers come out bit for bit as the tree walker's. A function's
memoised call is a template compiled once per process (:data:`_MEMO_CALL`) around its translated
body. The translation is made in the process that uses it, kept for the
entry modules evaluated last (:data:`_UNITS`), and only for what is used again: a module's first
evaluation in a process is the tree walker's (a single ``d2gc compile`` never translates), and
a declaration is translated at its :data:`TRANSLATE_AT`-th call, the tree walker making the
calls before (with the same evaluator, so the two mix within one evaluation). The tree walker
counts every call it makes (``Evaluator.calls``, kept per module by
:func:`~d2gc.runtime.evaluate.calls_of`), nested ones included, so whatever the first evaluation
ran is translated when next called and a second evaluation of the same garment runs no tree walker.

The translation is only the happy path. Whatever would stop the tree walker (a diagnostic, a
limit, a run-time error) and whatever the translation does not cover stops the generated code
with :class:`Bail` (or the evaluator's own error). An error raised by a built-in or an evaluator
method at a known place (:func:`reported_as_the_tree_walker`: ``reject``, ``fail``, a geometry
error, a bad value) is the diagnostic the tree walker raises from the same code at the same
point, so :func:`evaluate_compiled` reports it with the warnings before it. For every other stop
(a limit, a case not covered, any other exception) it reports that it did not finish: the caller
then evaluates the design with the tree walker, from the start, which gives every diagnostic at
its place, and nothing the generated code did before it stopped is kept.

What it keeps of the tree walker's bookkeeping, so that a design it finishes is one the tree
walker finishes with the same result:

* steps: every block charges, when it is entered, the expression nodes it holds directly (both
  branches of a conditional, every arm of a match: at least what the tree walker counts), and
  built-in calls charge what they charge there; it stops as soon as the count passes the limit;
* depth: counted exactly, and memoised function calls replay the depth they reached;
* sizes: list literals, loops, and everything the evaluator's methods check.

It is used only with the default :class:`~d2gc.runtime.evaluate.Limits`. A design that watches
its reads (``attach_evaluator``, the read recorder of ``--repair attribute``) sees the tree
walker's reads: every parameter is read through the evaluator (a watching design's values are not
remembered there), in the same order, with the declarations stack (``Evaluator.declarations``)
kept as the tree walker keeps it.
"""

from __future__ import annotations

import math
from typing import Any

from d2gc.lang import ast
from d2gc.lang.modules import Module
from d2gc.lang.prelude import design_path
from d2gc.inputs.params import BY_PATH, GROUP_PATHS
from d2gc.runtime import builtins as bi
from d2gc.runtime import values as v
from d2gc.runtime import evaluate as E


class Bail(Exception):
    """The generated code cannot go on where the tree walker would report or does what it does not cover."""


_MISS = object()  # an argument not given: its parameter's default is evaluated by the callee
_NO_KWARGS: dict = {}  # the tree walker passes an empty dict to built-ins called without keywords
_LIMITS = E.Limits()
_INTEGER = _LIMITS.integer
_NUMBERS = (int, float)  # not bool: the tree walker's plain numbers


# helpers the generated code calls -------------------------------------------------------------

def _bail():
    raise Bail


def _number_result(r):
    """``r`` where the tree walker's plain-number path returns it as it is: a finite float or a
    whole number within the limit; None otherwise (the evaluator's method decides)."""
    if type(r) is float:
        return r if r - r == 0.0 else None  # r - r is 0 exactly for every finite r
    return r if -_INTEGER < r < _INTEGER else None


def _add(ev, a, b, node, frame):
    if type(a) is float and type(b) is float:
        r = a + b
        if r - r == 0.0:
            return r
    elif type(a) in _NUMBERS and type(b) in _NUMBERS:
        r = _number_result(a + b)
        if r is not None:
            return r
    return ev.binary_of(node, a, b, frame)


def _sub(ev, a, b, node, frame):
    if type(a) is float and type(b) is float:
        r = a - b
        if r - r == 0.0:
            return r
    elif type(a) in _NUMBERS and type(b) in _NUMBERS:
        r = _number_result(a - b)
        if r is not None:
            return r
    return ev.binary_of(node, a, b, frame)


def _mul(ev, a, b, node, frame):
    if type(a) is float and type(b) is float:
        r = a * b
        if r - r == 0.0:
            return r
    elif type(a) in _NUMBERS and type(b) in _NUMBERS and (type(a) is float or type(b) is float):
        r = a * b  # a float result: a whole number too large for one raises, as the tree walker's does
        if r - r == 0.0:
            return r
    return ev.binary_of(node, a, b, frame)


def _div(ev, a, b, node, frame):
    if type(a) in _NUMBERS and type(b) in _NUMBERS and (type(a) is float or type(b) is float) and b != 0:
        r = a / b
        if r - r == 0.0:
            return r
    return ev.binary_of(node, a, b, frame)


def _neg(ev, x, node, frame):
    if type(x) is float:
        return -x
    return ev.unary_of(node, x, frame)


def _index(ev, obj, i, node, frame):
    if type(obj) is list and type(i) is int and -len(obj) <= i < len(obj):
        return obj[i]
    return ev.index_of(node, obj, i, frame)


def _member(ev, obj, name, node, frame):
    kind = type(obj)
    if kind is v.Panel or kind is v.Component:
        if name in obj.interfaces:
            return obj.interfaces[name]
        if name in obj.members:
            return obj.members[name]
    elif kind is tuple:  # a point's or a vector's coordinate
        index = _TUPLE_FIELDS.get(name)
        if index is not None and index < len(obj):
            return obj[index]
    elif kind is E.Edge:  # as member_of: the edge's end as it is now
        if name == "start" or name == "end":
            return getattr(ev.edges.current.get(obj.key, obj), name)
    elif kind is E.DesignGroup:  # a group passed as a value: a member read before
        known = ev.design_members.get((obj.prefix, name), E._MISSING)
        if known is not E._MISSING:
            return known
    return ev.member_of(node, obj, frame)


def _design(ev, key, path):
    """A design parameter read as ``design.group.name`` (``key``: (group, name)), a parameter
    of the table (``path``): the evaluator's value of it. Its location is not needed: reading
    a parameter of the table reports nothing."""
    known = ev.design_members.get(key, E._MISSING)
    if known is not E._MISSING:
        return known
    return ev.parameter(key, path)


def _body(ev, name, node, frame):
    """``body.name``: a measurement the body has is read without building the node's location
    (only an unknown one, an error, needs it), and remembered for the compile."""
    known = ev.body_values.get(name, E._MISSING)
    if known is not E._MISSING:
        return known
    if name in ev.body:
        known = ev.body_values[name] = ev.body[name]
        return known
    return ev.member(E.BODY_ROOT, name, ev.loc(node, frame))


def _point(ev, x, y, node, frame):
    if type(x) is float and type(y) is float:
        return (x, y)
    return ev.point_of(node, [x, y], frame)


def _const(ev, key, decl, module):
    cache = ev.const_cache
    if key in cache:
        return cache[key]
    return ev.const_value(decl, module)


def _not_module(x):
    if isinstance(x, Module):  # x.f(...) of a module calls its f, not the built-in f
        raise Bail
    return x


def _range(start, stop):
    if not isinstance(start, int) or not isinstance(stop, int) or stop - start > _LIMITS.iterations:
        raise Bail
    return range(start, stop)


def _items(x):
    if not isinstance(x, list):
        raise Bail
    return x


def _interface(x):
    if not isinstance(x, v.Interface):
        raise Bail
    return x


_TUPLE_FIELDS = E._TUPLE_FIELDS
_UNWEIGHED = E._UNWEIGHED
_weighed_arguments = E.weighed_arguments
_MAX_STEPS = _LIMITS.steps
_EDGE_STEPS = E.EDGE_STEPS
_TEXT_SIZE = _LIMITS.text_size
_MAX_EDGES = _LIMITS.edges
_Panel = v.Panel
_CallContext = E.CallContext
_BUILTIN_FAILURES = E._BUILTIN_FAILURES


def _call(ev, fn, F, loc, *args):
    """:meth:`Evaluator.call_builtin` of a call without keywords (``fn(*args)``): the arguments
    weighed and resolved by the same :func:`weighed_arguments`, the same steps, the same checks of
    the result, and the same error where the built-in refuses its values; a limit it passes stops
    the generated code (the tree walker then reports it)."""
    current = ev.edges.current
    args, size = _weighed_arguments(ev, args, current)
    if fn.context == "panel" and type(F.owner) is _Panel:
        size += _EDGE_STEPS * len(F.owner.edges)  # as call_builtin charges
    if fn.cost:
        size += fn.extra_steps(args, _NO_KWARGS)
    steps = ev.steps = ev.steps + size
    if steps > _MAX_STEPS:
        raise Bail
    try:
        result = fn.impl(_CallContext(ev, F, loc), *args)
    except _BUILTIN_FAILURES as error:
        raise ev.builtin_failure(fn, error, loc) from None
    kind = type(result)
    if kind is int:
        if not -_INTEGER < result < _INTEGER:
            raise Bail
    elif kind is str and len(result) > _TEXT_SIZE:
        raise Bail
    if len(current) > _MAX_EDGES:
        raise Bail
    return result


# built-in callers: _call written out for one built-in and one number of arguments -----------

#: the longest call with a caller of its own (a longer one, rarer, takes _call): the callers are
#: Python source compiled once per process, and a longer one costs more to compile than it saves
CALLER_ARITY = 4

#: how a caller weighs one argument, as weighed_arguments does for the kinds most calls are given
#: (a number, a point, a text; an edge; a list of edges and plain values; an interface; a panel).
#: The other kinds (a list holding lists or parts, a component, ...) take _call, from the start:
#: nothing is charged before. An interface's or a panel's weight is _weight's count: all of it
#: within its budget (the steps left), none past it.
_WEIGH_ARGUMENT = """\
        t = type(a{k})
        if t in _UNWEIGHED:
            r{k} = a{k}
        elif t is _Edge:
            r{k} = current.get(a{k}.key, a{k}) if current else a{k}
        elif t is list and (r{k} := _resolved_flat(a{k}, current)) is not None:
            size += len(a{k})
        elif t is _Interface:
            r{k} = a{k}
            if ev.steps <= _MAX_STEPS:
                size += _EDGE_STEPS * len(a{k}.entries)
        elif t is _Panel:
            r{k} = a{k}
            if ev.steps <= _MAX_STEPS:
                size += _EDGE_STEPS * len(a{k}.edges)
        else:
            return _call(ev, fn, F, loc{given})
"""

#: the caller of a built-in: what _call reads of fn each time given once (steps_: the arguments'
#: count plus a fixed cost; panel_: its context is the panel's; cost_: its cost is computed)
_CALLER = """\
def make{arity}(fn, impl, steps_, panel_, cost_):
    def call(ev, F, loc{params}):
        current = ev.edges.current
        size = steps_
{weigh}        if panel_:
            owner = F.owner
            if type(owner) is _Panel:
                size += _EDGE_STEPS * len(owner.edges)
        if cost_:
            size += fn.extra_steps(({resolved_tuple}), _NO_KWARGS)
        steps = ev.steps = ev.steps + size
        if steps > _MAX_STEPS:
            raise Bail
        context = _new(_CallContext)  # as CallContext(ev, F, loc), without a call of __init__
        context.evaluator = ev
        context.frame = F
        context.location = loc
        try:
            result = impl(context{resolved})
        except _BUILTIN_FAILURES as error:
            raise ev.builtin_failure(fn, error, loc) from None
        kind = type(result)
        if kind is int:
            if not -_INTEGER < result < _INTEGER:
                raise Bail
        elif kind is str and len(result) > _TEXT_SIZE:
            raise Bail
        if len(current) > _MAX_EDGES:
            raise Bail
        return result
    return call
"""
_CALLERS: dict[tuple[int, int], tuple[bi.Builtin, Any]] = {}  # (id(fn), arity) -> (fn, its caller)


def _caller_makers() -> list:
    """For each arity up to CALLER_ARITY, the function that makes callers of that many
    arguments: their source written and compiled in one go, when this module is imported (a
    process that evaluates a module a second time), so no translation waits for it."""
    parts = []
    for arity in range(CALLER_ARITY + 1):
        given = "".join(f", a{k}" for k in range(arity))
        parts.append(_CALLER.format(
            arity=arity, params=given, resolved="".join(f", r{k}" for k in range(arity)),
            resolved_tuple="".join(f"r{k}, " for k in range(arity)),
            weigh="".join(_WEIGH_ARGUMENT.format(k=k, given=given) for k in range(arity))))
    namespace = dict(_CALLER_NAMES)
    exec(compile("".join(parts), "<d2gc built-in callers>", "exec"), namespace)
    return [namespace[f"make{arity}"] for arity in range(CALLER_ARITY + 1)]


_CALLER_NAMES = {
    "_UNWEIGHED": _UNWEIGHED, "_Edge": E.Edge, "_resolved_flat": E._resolved_flat, "_Interface": v.Interface,
    "_Panel": v.Panel, "_EDGE_STEPS": _EDGE_STEPS, "_call": _call, "_MAX_STEPS": _MAX_STEPS, "Bail": Bail,
    "_CallContext": _CallContext, "_new": object.__new__, "_BUILTIN_FAILURES": _BUILTIN_FAILURES, "_INTEGER": _INTEGER,
    "_TEXT_SIZE": _TEXT_SIZE, "_MAX_EDGES": _MAX_EDGES, "_NO_KWARGS": _NO_KWARGS,
}
_CALLER_MAKERS = _caller_makers()


def caller(fn: bi.Builtin, arity: int):
    """``caller(ev, F, loc, *args)``: ``_call(ev, fn, F, loc, *args)`` for calls of ``arity``
    arguments, with the same steps, checks and errors, what ``_call`` looks up on ``fn`` each
    time (its context, its cost, its implementation) decided once; None past CALLER_ARITY."""
    if arity > CALLER_ARITY:
        return None
    kept = _CALLERS.get((id(fn), arity))
    if kept is not None and kept[0] is fn:
        return kept[1]
    cost = fn.cost
    fixed = isinstance(cost, int)  # extra_steps gives an int cost itself, and calls anything else
    made = _CALLER_MAKERS[arity](fn, fn.impl, arity + (cost if fixed else 0), fn.context == "panel",
                                bool(cost) and not fixed)
    _CALLERS[(id(fn), arity)] = (fn, made)
    return made


def _call_kw(ev, fn, F, loc, *args, kwargs: dict):
    """:meth:`Evaluator.call_builtin` of a call with keywords (``fn(*args, **kwargs)``) whose
    keywords are all numbers, points, text or truth values (most are: a ruffle, a gap, a hint):
    each weighs one step and is handed over as it is, so call_builtin's weighing of them is their
    count; any other keyword takes call_builtin itself. The rest is _call's. (The keywords come
    last, so that the call's arguments are evaluated in their order, as call_builtin's are.)"""
    for value in kwargs.values():
        if type(value) not in _UNWEIGHED:
            return ev.call_builtin(fn, list(args), kwargs, F, loc)
    current = ev.edges.current
    args, size = _weighed_arguments(ev, args, current)
    if ev.steps <= _MAX_STEPS:  # _weight's count within its budget (the steps left), as call_builtin's
        size += len(kwargs)
    if fn.context == "panel" and type(F.owner) is _Panel:
        size += _EDGE_STEPS * len(F.owner.edges)
    if fn.cost:
        size += fn.extra_steps(args, kwargs)
    steps = ev.steps = ev.steps + size
    if steps > _MAX_STEPS:
        raise Bail
    try:
        result = fn.impl(_CallContext(ev, F, loc), *args, **kwargs)
    except _BUILTIN_FAILURES as error:
        raise ev.builtin_failure(fn, error, loc) from None
    kind = type(result)
    if kind is int:
        if not -_INTEGER < result < _INTEGER:
            raise Bail
    elif kind is str and len(result) > _TEXT_SIZE:
        raise Bail
    if len(current) > _MAX_EDGES:
        raise Bail
    return result



def _permuted(fn, ev, head: tuple, values: tuple, order: tuple):
    """Call ``fn`` with the arguments evaluated in source order (``values``) put in parameter order."""
    return fn(ev, *head, *[_MISS if k < 0 else values[k] for k in order])


#: what the memo keys written out use
_MEMO_KEY_NAMES = {"_memo_key_part": E._memo_key_part, "_TRUE": (bool, True), "_FALSE": (bool, False)}


_HELPERS = {
    "_bail": _bail, "_add": _add, "_sub": _sub, "_mul": _mul, "_div": _div, "_neg": _neg, "_index": _index,
    "_member": _member, "_design": _design, "_body": _body, "_point": _point, "_const": _const,
    "_not_module": _not_module, "_range": _range, "_items": _items, "_interface": _interface,
    "_permuted": _permuted, "_call": _call, "_call_kw": _call_kw, "_MISS": _MISS, "_NO_KWARGS": _NO_KWARGS,
    **_MEMO_KEY_NAMES,
    "_plain": E._plain, "_Panel": v.Panel, "_Component": v.Component, "_Frame": E.Frame,
    "MAX_STEPS": _LIMITS.steps, "MAX_DEPTH": _LIMITS.depth,
}


# memoised function calls: _fn_body's code for functions of few parameters ---------------------

#: the most parameters of a function whose memoised call is a template's (one with more, or with
#: defaults, has its own written by _fn_body): the templates are compiled once per process, and
#: the library's functions of more parameters are too few to pay for theirs
MEMO_ARITY = 5

#: a memoised function call, as :func:`_fn_body` writes it (held: the declarations stack's entry,
#: F: the function's frame, body: the function that evaluates the body)
_MEMO_CALL = """\
def memo{arity}(body, decl_id, held, F):
    key0 = (decl_id, ())
    def call(ev{params}):
        d_ = ev.depth + 1
        if d_ > MAX_DEPTH:
            raise Bail
        ev.depth = d_
        if d_ > ev.deepest:
            ev.deepest = d_
        ev.declarations.append(held)
{key}        if key_ is not None:
            hit_ = ev.fn_memo.get(key_)
            if hit_ is not None:
                value_, steps_, reach_ = hit_
                s_ = ev.steps = ev.steps + steps_
                if s_ > MAX_STEPS or d_ + reach_ > MAX_DEPTH:
                    raise Bail
                if d_ + reach_ > ev.deepest:
                    ev.deepest = d_ + reach_
                ev.depth = d_ - 1
                ev.declarations.pop()
                return value_
        s0_, outer_ = ev.steps, ev.deepest
        ev.deepest = d_
        value_ = body(ev, F{params})
        if key_ is not None and _plain(value_):
            ev.fn_memo[key_] = (value_, ev.steps - s0_, ev.deepest - d_)
        if outer_ > ev.deepest:
            ev.deepest = outer_
        ev.depth = d_ - 1
        ev.declarations.pop()
        return value_
    return call
"""


def _memo_key_lines(names: list[str], decl_id: str) -> list[str]:
    """``key_ = _memo_key(decl_id, [names], None)`` written out: a function of no parameters has
    one key (``key0``); otherwise each part is found here for the arguments most calls are
    given (a float other than zero is its own part, true and false are _TRUE and _FALSE, as
    _memo_key_part makes them) and by _memo_key_part for the others (None: no key)."""
    if not names:
        return ["key_ = key0"]
    lines = [f"p{k}_ = {n} if type({n}) is float and {n} != 0.0 else _TRUE if {n} is True else "
             f"_FALSE if {n} is False else _memo_key_part({n})" for k, n in enumerate(names)]
    parts = [f"p{k}_" for k in range(len(names))]
    missing = " or ".join(f"{p} is None" for p in parts)
    lines.append(f"key_ = None if {missing} else ({decl_id}, ({''.join(p + ', ' for p in parts)}))")
    return lines


def _memo_makers() -> list:
    """For each arity up to MEMO_ARITY, the function that makes memoised calls of functions of
    that many parameters, compiled in one go when this module is imported."""
    parts = []
    for arity in range(MEMO_ARITY + 1):
        names = [f"a{k}" for k in range(arity)]
        key = "".join(" " * 8 + line + "\n" for line in _memo_key_lines(names, "decl_id"))
        parts.append(_MEMO_CALL.format(arity=arity, params="".join(", " + n for n in names), key=key))
    namespace = {"MAX_DEPTH": _LIMITS.depth, "MAX_STEPS": _MAX_STEPS, "Bail": Bail, "_plain": E._plain,
                 **_MEMO_KEY_NAMES}
    exec(compile("".join(parts), "<d2gc memoised calls>", "exec"), namespace)
    return [namespace[f"memo{arity}"] for arity in range(MEMO_ARITY + 1)]


_MEMO_MAKERS = _memo_makers()


# steps ----------------------------------------------------------------------------------------

def _nodes(node) -> int:
    """The expression nodes of ``node`` the tree walker may evaluate (each one step): all of them,
    both branches of a conditional and every arm of a match included."""
    kind = type(node)
    if kind in (ast.Number, ast.String, ast.Bool, ast.NoneLit, ast.Name):
        return 1
    if kind is ast.Member:
        return 1 + _nodes(node.obj)
    if kind is ast.Call:
        head = _nodes(node.func.obj) if type(node.func) is ast.Member else _nodes(node.func)
        return 1 + head + sum(_nodes(a) for a in node.args) + sum(_nodes(k.value) for k in node.kwargs)
    if kind is ast.Index:
        return 1 + _nodes(node.obj) + _nodes(node.index)
    if kind is ast.Unary:
        return 1 + _nodes(node.operand)
    if kind is ast.Binary:
        return 1 + _nodes(node.left) + _nodes(node.right)
    if kind is ast.IfExpr:
        return 1 + _nodes(node.cond) + _nodes(node.then) + _nodes(node.otherwise)
    if kind is ast.MatchExpr:
        return 1 + _nodes(node.subject) + sum(_nodes(arm.body) for arm in node.arms)
    if kind in (ast.TupleExpr, ast.ListExpr):
        return 1 + sum(_nodes(x) for x in node.items)
    raise TypeError(f"not an expression: {kind.__name__}")


def _block_nodes(block: ast.Block) -> int:
    """The steps of a block's own expressions (nested blocks charge theirs when entered)."""
    total = 0
    for stmt in block.stmts:
        kind = type(stmt)
        if kind in (ast.Let, ast.InterfaceDecl, ast.Return):
            total += _nodes(stmt.value)
        elif kind is ast.CallStmt:
            total += _nodes(stmt.call)
        elif kind is ast.If:
            total += sum(_nodes(cond) for cond, _ in stmt.branches)
        elif kind is ast.MatchStmt:
            total += _nodes(stmt.subject)
        elif kind is ast.ForRange:
            total += _nodes(stmt.start) + _nodes(stmt.stop)
        elif kind is ast.ForEach:
            total += _nodes(stmt.iterable)
    return total


# the translation ------------------------------------------------------------------------------

class _Scope:
    """The program's local names visible in a block, each as the Python variable that holds it."""

    def __init__(self, parent: "_Scope | None" = None):
        self.own: dict[str, str] = {}
        self.parent = parent

    def find(self, name: str) -> str | None:
        scope = self
        while scope is not None:
            if name in scope.own:
                return scope.own[name]
            scope = scope.parent
        return None


class _Static:
    """What a name means when no local has it: the evaluator's ``_global`` at translation time."""

    def __init__(self, kind: str, value: Any):
        self.kind, self.value = kind, value  # kind: decl, const, module, design, body, special, builtin


class _Unit:
    """The generated functions of the modules one entry reaches, in one namespace."""

    def __init__(self, calls: dict[int, int]):
        self.namespace: dict[str, Any] = dict(_HELPERS)
        # the calls made of each declaration, by id: the tree walker counts them (each evaluator's
        # call_decl), in the first evaluation of the module and in every call the generated code
        # leaves to it, however deep, so a declaration that ran once is translated when next called
        self.calls = calls
        self.names: dict[int, str] = {}  # id(decl) -> its function's name
        self.count = 0
        self.constants: dict[int, str] = {}  # id(object) -> its name in the namespace
        self.kept: list = []  # what the constants name, alive while the unit is

    def constant(self, value) -> str:
        name = self.constants.get(id(value))
        if name is None:
            self.count += 1
            name = self.constants[id(value)] = f"k{self.count}"
            self.namespace[name] = value
            self.kept.append(value)
        return name

    def function(self, decl, module: Module, now: bool = False) -> str:
        """The name of ``decl``'s function. It is translated at its TRANSLATE_AT-th call in the
        process (``now``: at its first), counting the tree walker's calls of it (:attr:`calls`);
        until then, and for good where Python does not compile its source (nesting too deep for
        the parser, say), the tree walker runs it."""
        name = self.names.get(id(decl))
        if name is None:
            self.count += 1
            name = self.names[id(decl)] = f"{type(decl).__name__[0].lower()}{self.count}_{_ident(decl.name)}"
            self.kept.append(decl)
            calls, key = self.calls, id(decl)

            def until_translated(ev, *args, name=name, decl=decl, module=module):
                if not now and calls.get(key, 0) + 1 < TRANSLATE_AT:
                    return _by_tree(ev, decl, module, args)  # which counts this call
                try:
                    real = _translate(self, decl, module, name)
                except Exception:  # noqa: BLE001 - Python refuses the source: the tree walker's, always
                    def real(ev, *args, decl=decl, module=module):
                        return _by_tree(ev, decl, module, args)
                self.namespace[name] = real
                return real(ev, *args)

            self.namespace[name] = until_translated
        return name


#: a declaration is translated at its TRANSLATE_AT-th call in the process, so that what a batch
#: calls once only (a rare option's helper) is not translated; translating one at its first, or
#: at its eighth, made a batch of 40 corpus designs slower
TRANSLATE_AT = 2


def _by_tree(ev, decl, module: Module, args: tuple):
    """A call of a declaration in the generated code's calling convention ((caller frame,
    location) first for builders, then every parameter or _MISS), made by the tree walker, with
    the same evaluator: the same steps, depth, memo and edges. Its errors need no location: the
    whole design is evaluated again by the tree walker."""
    caller, location = (None, None) if isinstance(decl, ast.FnDecl) else args[:2]
    values = args if isinstance(decl, ast.FnDecl) else args[2:]
    named = {p.name: x for p, x in zip(decl.params, values) if x is not _MISS}
    return ev.call_decl(decl, module, [], named, caller, location)


def _ident(name: str) -> str:
    return name if name.isidentifier() and name.isascii() else "x"


class _Writer:
    """The Python source of one declaration."""

    def __init__(self, unit: _Unit, module: Module, kind: str):
        self.unit, self.module, self.kind = unit, module, kind  # kind: fn, panel, component
        self.lines: list[str] = []
        self.temps = 0

    def temp(self, hint: str = "t") -> str:
        self.temps += 1
        return f"{hint}{self.temps}_"

    def emit(self, depth: int, line: str) -> None:
        self.lines.append("    " * depth + line)

    def k(self, value) -> str:
        return self.unit.constant(value)

    def loc(self, node) -> str:
        return self.k(node.span.location(self.module.file))

    # names
    def static(self, name: str, module: Module) -> _Static | None:
        decl = module.defs.get(name, E._MISSING)
        if decl is not E._MISSING:
            return _Static("const" if isinstance(decl, ast.Const) else "decl", (decl, module))
        if name in module.imports:
            return _Static("module", module.imports[name])
        special = E._SPECIAL_NAMES.get(name, E._MISSING)
        if special is E.DESIGN_ROOT:
            return _Static("design", "")
        if special is E.BODY_ROOT:
            return _Static("body", None)
        if special is not E._MISSING:
            return _Static("special", special)
        builtin = bi.REGISTRY.get(name)
        return _Static("builtin", builtin) if builtin is not None else None

    def static_of(self, node, scope: _Scope) -> _Static | None:
        """What ``node`` means without evaluating it, where that is fixed: a global name, a
        design group or a module's member."""
        if type(node) is ast.Name:
            return None if scope.find(node.name) is not None else self.static(node.name, self.module)
        if type(node) is ast.Member:
            outer = self.static_of(node.obj, scope)
            if outer is None:
                return None
            if outer.kind == "design":
                path = design_path(outer.value, node.name)
                if path in GROUP_PATHS and path not in BY_PATH:
                    return _Static("design", path)
            if outer.kind == "module" and node.name in outer.value.defs:
                return self.static(node.name, outer.value)
        return None

    def global_value(self, found: _Static) -> str:
        if found.kind == "const":
            decl, module = found.value
            return f"_const(ev, {self.k((id(module), decl.name))}, {self.k(decl)}, {self.k(module)})"
        if found.kind == "design":
            return self.k(E.DesignGroup(found.value) if found.value else E.DESIGN_ROOT)
        if found.kind == "body":
            return self.k(E.BODY_ROOT)
        if found.kind == "special" and type(found.value) is float:
            return repr(found.value)
        return self.k(found.value)

    # expressions
    def expr(self, node, scope: _Scope) -> str:
        return getattr(self, "x_" + type(node).__name__)(node, scope)

    def x_Number(self, node, scope):
        value = node.value
        if not math.isfinite(value):
            return "_bail()"
        if node.is_integer and node.unit is None:
            whole = int(value)
            return repr(whole) if -_LIMITS.integer < whole < _LIMITS.integer else "_bail()"
        return repr(value)

    def x_String(self, node, scope):
        return repr(node.value)

    def x_Bool(self, node, scope):
        return repr(node.value)

    def x_NoneLit(self, node, scope):
        return "None"

    def x_Name(self, node, scope):
        local = scope.find(node.name)
        if local is not None:
            return local
        found = self.static(node.name, self.module)
        return "_bail()" if found is None else self.global_value(found)

    def x_Member(self, node, scope):
        outer = self.static_of(node.obj, scope)
        if outer is not None:
            if outer.kind == "design":
                path = design_path(outer.value, node.name)
                if path in BY_PATH:
                    return f"_design(ev, {self.k((outer.value, node.name))}, {path!r})"
                if path in GROUP_PATHS:
                    return self.k(E.DesignGroup(path))
            elif outer.kind == "body":
                return f"_body(ev, {node.name!r}, {self.k(node)}, F)"
            elif outer.kind == "module" and node.name in outer.value.defs:
                return self.global_value(self.static(node.name, outer.value))
        return f"_member(ev, {self.expr(node.obj, scope)}, {node.name!r}, {self.k(node)}, F)"

    def x_Index(self, node, scope):
        return f"_index(ev, {self.expr(node.obj, scope)}, {self.expr(node.index, scope)}, {self.k(node)}, F)"

    def x_Unary(self, node, scope):
        if node.op == "not":
            return f"(not {self.expr(node.operand, scope)})"
        return f"_neg(ev, {self.expr(node.operand, scope)}, {self.k(node)}, F)"

    _ARITHMETIC = {"+": "_add", "-": "_sub", "*": "_mul", "/": "_div"}
    _COMPARISONS = {"==", "!=", "<", "<=", ">", ">="}

    def truth(self, node, scope) -> str:
        """``bool(node)``: the value itself where it is one already."""
        text = self.expr(node, scope)
        if type(node) is ast.Bool or (type(node) is ast.Unary and node.op == "not") or \
                (type(node) is ast.Binary and node.op in ("and", "or")):
            return text
        return f"bool({text})"

    def x_Binary(self, node, scope):
        op = node.op
        if op in ("and", "or"):
            return f"({self.truth(node.left, scope)} {op} {self.truth(node.right, scope)})"
        left, right = self.expr(node.left, scope), self.expr(node.right, scope)
        if op in self._COMPARISONS:
            # the tree walker's result for any operands: Python's comparison (an error stops both)
            return f"({left} {op} {right})"
        helper = self._ARITHMETIC.get(op)
        if helper is None:
            return f"ev.binary_of({self.k(node)}, {left}, {right}, F)"
        return f"{helper}(ev, {left}, {right}, {self.k(node)}, F)"

    def x_IfExpr(self, node, scope):
        then, cond, otherwise = (self.expr(x, scope) for x in (node.then, node.cond, node.otherwise))
        return f"({then} if {cond} else {otherwise})"

    def x_MatchExpr(self, node, scope):
        subject = self.temp("m")
        text = "_bail()"
        for k, arm in reversed(list(enumerate(node.arms))):
            test = self.patterns(arm.patterns, subject)
            if k == 0:  # the subject, evaluated once, before the first arm's test
                test = f"(({subject} := {self.expr(node.subject, scope)}) is {subject} and {test})"
            text = f"({self.expr(arm.body, scope)} if {test} else {text})"
        return text if node.arms else f"({self.expr(node.subject, scope)}, _bail())"

    def patterns(self, patterns, subject: str) -> str:
        """:func:`d2gc.runtime.evaluate._matches` of these patterns, written out."""
        tests = []
        for p in patterns:
            if p.wildcard:
                return "True"
            if p.value is None:
                tests.append(f"{subject} is None")
            elif isinstance(p.value, bool):
                tests.append(f"{subject} is {p.value!r}")
            elif isinstance(p.value, str):
                tests.append(f"{p.value!r} == {subject}")
            else:
                tests.append(f"(type({subject}) is not bool and {p.value!r} == {subject})")
        return "(" + " or ".join(tests) + ")" if tests else "False"

    def x_TupleExpr(self, node, scope):
        literal = [self.literal_number(x) for x in node.items]
        if node.items and all(x is not None for x in literal):
            return repr(tuple(float(x) for x in literal))
        items = [self.expr(x, scope) for x in node.items]
        if len(items) == 2:
            return f"_point(ev, {items[0]}, {items[1]}, {self.k(node)}, F)"
        return f"ev.point_of({self.k(node)}, [{', '.join(items)}], F)"

    def literal_number(self, node):
        if type(node) is ast.Number and math.isfinite(node.value):
            if node.is_integer and node.unit is None:
                whole = int(node.value)
                return whole if -_LIMITS.integer < whole < _LIMITS.integer else None
            return node.value
        return None

    def x_ListExpr(self, node, scope):
        if len(node.items) > _LIMITS.list_size:
            return "_bail()"
        return "[" + ", ".join(self.expr(x, scope) for x in node.items) + "]"

    # calls
    def x_Call(self, node, scope):
        func = node.func
        if type(func) is ast.Member:
            outer = self.static_of(func.obj, scope)
            if outer is not None and outer.kind == "module":
                if func.name not in outer.value.defs:
                    return "_bail()"
                return self.call_static(node, self.static(func.name, outer.value), [], scope)
            if func.name in bi.REGISTRY:  # method syntax: x.f(a) is f(x, a)
                head = f"_not_module({self.expr(func.obj, scope)})"
                return self.call_builtin(node, bi.REGISTRY[func.name], [head], scope)
            return "_bail()"
        if type(func) is ast.Name and scope.find(func.name) is None:
            found = self.static(func.name, self.module)
            if found is not None:
                return self.call_static(node, found, [], scope)
        return "_bail()"

    def call_static(self, node, found: _Static, head: list, scope) -> str:
        if found.kind == "builtin":
            return self.call_builtin(node, found.value, head, scope)
        if found.kind != "decl":
            return "_bail()"
        decl, module = found.value
        if isinstance(decl, ast.FnDecl):
            prefix = []
        elif self.kind == "component":  # panels and components are built inside a component only
            prefix = ["F", self.loc(node)]
        else:
            return "_bail()"
        return self.call_decl(node, decl, module, prefix, scope)

    def call_builtin(self, node, fn: bi.Builtin, head: list, scope) -> str:
        args = head + [self.expr(a, scope) for a in node.args]
        if not node.kwargs:
            own = caller(fn, len(args))
            if own is not None:
                return f"{self.k(own)}(ev, F, {self.loc(node)}{''.join(', ' + a for a in args)})"
            return f"_call(ev, {self.k(fn)}, F, {self.loc(node)}{''.join(', ' + a for a in args)})"
        kwargs = "{" + ", ".join(f"{k.name!r}: {self.expr(k.value, scope)}" for k in node.kwargs) + "}"
        return f"_call_kw(ev, {self.k(fn)}, F, {self.loc(node)}{''.join(', ' + a for a in args)}, kwargs={kwargs})"

    def call_decl(self, node, decl, module: Module, prefix: list, scope) -> str:
        """A call of a declaration with its arguments bound as the evaluator's ``bind`` does:
        positional ones first, then each later parameter from a keyword of its name, else its
        default (evaluated by the callee); a keyword naming no such parameter is evaluated and
        left unused."""
        params = decl.params
        if len(node.args) > len(params):
            return "_bail()"
        given = [self.expr(a, scope) for a in node.args] + [self.expr(k.value, scope) for k in node.kwargs]
        by_name = {k.name: len(node.args) + j for j, k in enumerate(node.kwargs)}
        order = list(range(len(node.args)))
        for param in params[len(node.args):]:
            if param.name in by_name:
                order.append(by_name[param.name])
            elif param.default is not None:
                order.append(-1)
            else:
                return "_bail()"
        fn = self.unit.function(decl, module)
        used = [k for k in order if k >= 0]
        if used == list(range(len(given))):  # in source order, none left out: a plain call
            args = [given[k] if k >= 0 else "_MISS" for k in order]
            return f"{fn}(ev, {', '.join(prefix + args)})"
        return f"_permuted({fn}, ev, ({''.join(p + ', ' for p in prefix)}), ({''.join(g + ', ' for g in given)}), " \
               f"{tuple(order)!r})"

    # statements
    def block(self, block: ast.Block, scope: _Scope, depth: int, members: str | None = None) -> None:
        steps = _block_nodes(block)
        if steps:
            self.emit(depth, f"s_ = ev.steps = ev.steps + {steps}")
            self.emit(depth, "if s_ > MAX_STEPS: _bail()")
        start = len(self.lines)
        for stmt in block.stmts:
            getattr(self, "s_" + type(stmt).__name__)(stmt, scope, depth, members)
        if len(self.lines) == start and not steps:
            self.emit(depth, "pass")

    def bind(self, name: str, scope: _Scope) -> str:
        """The Python variable of a local the block binds (a name bound again in the same block is
        the same variable; one an inner block binds hides the outer one there only)."""
        if name not in scope.own:
            scope.own[name] = self.temp("v") + _ident(name)
        return scope.own[name]

    def s_Let(self, stmt, scope, depth, members):
        value = self.expr(stmt.value, scope)
        var = self.bind(stmt.name, scope)
        if members is not None:
            self.emit(depth, f"{var} = {members}[{stmt.name!r}] = {value}")
        else:
            self.emit(depth, f"{var} = {value}")

    def s_InterfaceDecl(self, stmt, scope, depth, members):
        if self.kind == "fn":
            self.emit(depth, "_bail()")
            return
        value = self.expr(stmt.value, scope)
        var = self.bind(stmt.name, scope)
        self.emit(depth, f"{var} = F.owner.interfaces[{stmt.name!r}] = _interface({value})")

    def s_If(self, stmt, scope, depth, members):
        for k, (cond, block) in enumerate(stmt.branches):
            self.emit(depth, f"{'if' if k == 0 else 'elif'} {self.expr(cond, scope)}:")
            self.block(block, _Scope(scope), depth + 1)
        if stmt.otherwise is not None:
            self.emit(depth, "else:")
            self.block(stmt.otherwise, _Scope(scope), depth + 1)

    def s_MatchStmt(self, stmt, scope, depth, members):
        subject = self.temp("m")
        self.emit(depth, f"{subject} = {self.expr(stmt.subject, scope)}")
        for k, arm in enumerate(stmt.arms):
            self.emit(depth, f"{'if' if k == 0 else 'elif'} {self.patterns(arm.patterns, subject)}:")
            self.block(arm.body, _Scope(scope), depth + 1)
        if stmt.arms:
            self.emit(depth, "else:")
        self.emit(depth + bool(stmt.arms), "_bail()")

    def s_ForRange(self, stmt, scope, depth, members):
        bounds = f"_range({self.expr(stmt.start, scope)}, {self.expr(stmt.stop, scope)})"
        inner = _Scope(scope)
        self.emit(depth, f"for {self.bind(stmt.var, inner)} in {bounds}:")
        self.block(stmt.body, inner, depth + 1)

    def s_ForEach(self, stmt, scope, depth, members):
        items = f"_items({self.expr(stmt.iterable, scope)})"
        inner = _Scope(scope)
        self.emit(depth, f"for {self.bind(stmt.var, inner)} in {items}:")
        self.block(stmt.body, inner, depth + 1)

    def s_Return(self, stmt, scope, depth, members):
        self.emit(depth, f"return {self.expr(stmt.value, scope)}" if self.kind == "fn" else "_bail()")

    def s_CallStmt(self, stmt, scope, depth, members):
        self.emit(depth, self.expr(stmt.call, scope))


def _translate(unit: _Unit, decl, module: Module, name: str):
    """Write, compile and return the function of one declaration."""
    kind = {ast.FnDecl: "fn", ast.PanelDecl: "panel", ast.ComponentDecl: "component"}[type(decl)]
    if kind == "fn" and len(decl.params) <= MEMO_ARITY and all(p.default is None for p in decl.params):
        return _translate_fn(unit, decl, module, name)
    w = _Writer(unit, module, kind)
    params = _Scope()
    names = [w.bind(p.name, params) for p in decl.params]
    head = ["ev"] + (["caller", "loc"] if kind != "fn" else []) + names
    w.emit(0, f"def {name}({', '.join(head)}):")
    w.emit(1, "d_ = ev.depth + 1")
    w.emit(1, "if d_ > MAX_DEPTH: _bail()")
    w.emit(1, "ev.depth = d_")
    w.emit(1, "if d_ > ev.deepest: ev.deepest = d_")
    # the declarations stack as the tree walker keeps it: a recording design reads it at each read
    w.emit(1, f"ev.declarations.append({w.k((decl, module))})")
    if kind == "panel":
        w.emit(1, f"owner_ = _Panel(name='', table=ev.edges, span=loc, file={module.file!r})")
        w.emit(1, f"F = _Frame({w.k(module)}, 'panel', owner_)")
    elif kind == "component":
        w.emit(1, f"owner_ = _Component(name={decl.name!r}, span=loc)")
        w.emit(1, f"F = _Frame({w.k(module)}, 'component', owner_)")
    else:
        w.emit(1, f"F = {w.k(E.Frame(module, 'fn'))}")
    _defaults(w, decl, names)
    if kind == "fn":
        _fn_body(w, decl, names, name)
    else:
        _builder_body(w, decl, names, kind)
    source = "\n".join(w.lines) + "\n"
    code = compile(source, f"<d2gc {module.file}: {decl.name}>", "exec")
    exec(code, unit.namespace)
    fn = unit.namespace[name]
    fn.source = source
    return fn


def _translate_fn(unit: _Unit, decl: ast.FnDecl, module: Module, name: str):
    """A function of at most MEMO_ARITY parameters, none with a default: its body written and
    compiled, and the memoised call around it made by the template of its arity
    (:data:`_MEMO_CALL`): the same code as :func:`_fn_body` writes, compiled once per process."""
    w = _Writer(unit, module, "fn")
    params = _Scope()
    names = [w.bind(p.name, params) for p in decl.params]
    inner = f"{name}_body"
    _fn_inner(w, decl, names, inner)
    source = "\n".join(w.lines) + "\n"
    exec(compile(source, f"<d2gc {module.file}: {decl.name}>", "exec"), unit.namespace)
    fn = _MEMO_MAKERS[len(names)](unit.namespace[inner], id(decl), (decl, module), E.Frame(module, "fn"))
    fn.source = source
    return fn


def _defaults(w: _Writer, decl, names: list[str]) -> None:
    """Defaults of parameters not given, evaluated as the evaluator's ``bind`` does (in a frame of
    their own, after the depth is counted); a parameter without one that is not given stops."""
    const = w.k(E.Frame(w.module, "const"))
    for param, var in zip(decl.params, names):
        if param.default is None:  # every call gives it (a call that does not is not translated)
            continue
        w.emit(1, f"if {var} is _MISS:")
        w.emit(2, f"s_ = ev.steps = ev.steps + {_nodes(param.default)}")
        w.emit(2, "if s_ > MAX_STEPS: _bail()")
        # F, in the default, is the frame its built-ins are called with
        w.emit(2, f"{var} = (lambda F: {w.expr(param.default, _Scope())})({const})")


def _leave(w: _Writer, level: int, result: str) -> None:
    """A declaration's way out: its depth and its place on the declarations stack given back."""
    w.emit(level, "ev.depth = d_ - 1")
    w.emit(level, "ev.declarations.pop()")
    w.emit(level, f"return {result}")


def _fn_body(w: _Writer, decl: ast.FnDecl, names: list[str], name: str) -> None:
    """A function: memoised as :meth:`Evaluator.call_fn` (same keys, replayed steps and depth),
    its body in a second function that returns the value."""
    inner = f"{name}_body"
    for line in _memo_key_lines(names, str(id(decl))):
        w.emit(1, line)
    w.emit(1, "if key_ is not None:")
    w.emit(2, "hit_ = ev.fn_memo.get(key_)")
    w.emit(2, "if hit_ is not None:")
    w.emit(3, "value_, steps_, reach_ = hit_")
    w.emit(3, "s_ = ev.steps = ev.steps + steps_")
    w.emit(3, "if s_ > MAX_STEPS or d_ + reach_ > MAX_DEPTH: _bail()")
    w.emit(3, "if d_ + reach_ > ev.deepest: ev.deepest = d_ + reach_")
    _leave(w, 3, "value_")
    w.emit(1, "s0_, outer_ = ev.steps, ev.deepest")
    w.emit(1, "ev.deepest = d_")
    w.emit(1, f"value_ = {inner}(ev, F, {', '.join(names)})")
    w.emit(1, "if key_ is not None and _plain(value_):")
    w.emit(2, "ev.fn_memo[key_] = (value_, ev.steps - s0_, ev.deepest - d_)")
    w.emit(1, "if outer_ > ev.deepest: ev.deepest = outer_")
    _leave(w, 1, "value_")
    _fn_inner(w, decl, names, inner)


def _fn_inner(w: _Writer, decl: ast.FnDecl, names: list[str], inner: str) -> None:
    """A function's body: the function ``inner(ev, F, *parameters)`` that returns its value."""
    w.emit(0, f"def {inner}(ev, F, {', '.join(names)}):")
    scope = _Scope()
    scope.own = {p.name: var for p, var in zip(decl.params, names)}
    if decl.expr is not None:
        w.emit(1, f"s_ = ev.steps = ev.steps + {_nodes(decl.expr)}")
        w.emit(1, "if s_ > MAX_STEPS: _bail()")
        w.emit(1, f"return {w.expr(decl.expr, scope)}")
    else:
        w.block(decl.body, scope, 1)
        w.emit(1, "_bail()")  # missing-return


def _builder_body(w: _Writer, decl, names: list[str], kind: str) -> None:
    """A panel or a component: its body, its members, and its place in the caller (as
    :meth:`Evaluator.build_panel` and :meth:`Evaluator.build_component`)."""
    if kind == "panel":
        w.emit(1, f"owner_.name = str({names[0]})" if names else "owner_.name = ''")
        w.emit(1, "members_ = owner_.members")
    else:
        w.emit(1, "members_ = owner_.members")
        for param, var in zip(decl.params, names):
            w.emit(1, f"members_[{param.name!r}] = {var}")
    scope = _Scope()
    scope.own = {p.name: var for p, var in zip(decl.params, names)}
    w.block(decl.body, scope, 1, members="members_")
    if kind == "panel":
        w.emit(1, "if not owner_.edges: _bail()")
    w.emit(1, "if caller is not None: ev.register(owner_, caller, loc)")
    _leave(w, 1, "owner_")


# entry ----------------------------------------------------------------------------------------

#: the generated code of the entry modules evaluated last, by id: (module, its unit). A unit holds
#: its modules (its constants name them), so it is dropped, oldest first, past UNITS_KEPT (a
#: process that reloads edited library files makes a module per edit)
_UNITS: dict[int, tuple[Module, _Unit]] = {}
UNITS_KEPT = 16


def unit_of(module: Module) -> _Unit:
    """The generated code of an entry module (made empty the first time)."""
    kept = _UNITS.get(id(module))
    if kept is not None and kept[0] is module:
        return kept[1]
    while len(_UNITS) >= UNITS_KEPT:
        del _UNITS[next(iter(_UNITS))]
    unit = _Unit(E.calls_of(module))
    _UNITS[id(module)] = (module, unit)
    return unit


#: the diagnostics of limits: the generated code counts steps (and sizes) at least as the tree
#: walker does, not exactly, so where one stops it the tree walker's own count decides
LIMIT_CODES = frozenset({"eval-step-limit", "eval-size-limit", "eval-recursion-limit", "eval-number-limit"})


def reported_as_the_tree_walker(diagnostic) -> bool:
    """Whether an error the generated code stopped with is the one the tree walker stops with at
    the same place: an error a built-in or an evaluator method raised (reject, fail, a geometry
    error, a bad value) at a known location, the same values having led there in the same order.
    Limits are not (see :data:`LIMIT_CODES`), nor an error with no line."""
    return diagnostic.code not in LIMIT_CODES and diagnostic.location.line is not None


def evaluate_compiled(module: Module, design, body, entry: str):
    """``(root component, warnings)`` of the entry component evaluated by the generated code;
    ``(None, warnings and the error)`` where it stopped with an error the tree walker stops with
    (:func:`reported_as_the_tree_walker`); None where it stopped otherwise (the tree walker then
    evaluates the design)."""
    decl = module.defs.get(entry)
    if not isinstance(decl, ast.ComponentDecl) or any(p.default is None for p in decl.params):
        return None  # the tree walker reports these
    unit = unit_of(module)
    evaluator = E.Evaluator(design, body)
    evaluator.calls = unit.calls
    build = unit.namespace[unit.function(decl, module, now=True)]
    evaluator.depth = -1  # the entry is not a call: its body runs at depth 0
    try:
        root = build(evaluator, None, decl.span.location(module.file), *[_MISS] * len(decl.params))
    except E.EvalAbort as abort:
        v.release_table(evaluator.edges)  # what it built is read no more
        if not reported_as_the_tree_walker(abort.diagnostic):
            return None
        return None, [*evaluator.reported.values(), abort.diagnostic]
    except Exception:  # noqa: BLE001 - any other stop is the tree walker's to report
        v.release_table(evaluator.edges)
        return None
    return root, list(evaluator.reported.values())
