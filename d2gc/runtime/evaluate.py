"""Evaluation of checked garment programs: AST + design + body -> runtime component tree.

A tree-walking interpreter, deterministic and bounded: every expression evaluated counts one
step, every call one level of depth, every list, loop, panel and pattern has a size limit
(:class:`Limits`). A violated limit, a ``fail(...)``, a run-time error (division by zero, a
member of ``none``) or a kernel :class:`~d2gc.runtime.geometry.GeometryError` stops the
evaluation with one diagnostic that points at the program span being evaluated; nothing
here can hang or raise out of :func:`evaluate`.

Semantics in short (docs/language.md has the full story): functions are pure; a panel
builder's body builds one panel (its first parameter is the panel's name); a component
builder's body builds a component, and every panel or component built while it runs becomes
one of its children. Top-level ``let`` and ``interface`` statements of a body are the
members other code reads as ``x.name``.
"""

from __future__ import annotations

import math
import operator
import sys
import weakref
from dataclasses import dataclass, replace
from typing import Any, Callable

from d2gc.runtime import builtins as bi
from d2gc.runtime import values as v
from d2gc.runtime.geometry import GeometryError
from d2gc.runtime.operators import Edge
from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.lang import ast
from d2gc.lang.modules import Module
from d2gc.lang.prelude import design_path
from d2gc.inputs.body import Body
from d2gc.inputs.design import Design
from d2gc.inputs.params import BY_PATH, GROUP_PATHS


@dataclass(frozen=True)
class Limits:
    """The resource model (docs/language.md, "Limits"): every limit is checked before the work or
    the memory it bounds is spent, and reported as a diagnostic."""

    steps: int = 500_000  # expressions evaluated, plus what built-in calls cost (registry.Builtin.cost)
    depth: int = 64  # nested function and builder calls
    list_size: int = 10_000  # items of one list
    text_size: int = 10_000  # characters of one text
    integer: int = 2 ** 63  # whole numbers lie strictly between -integer and integer
    iterations: int = 100_000  # of one loop
    edges_per_panel: int = 5_000
    panels: int = 2_000
    edges: int = 20_000  # of all panels together, counting edges split or cut out of an outline
    stitches: int = 20_000


#: building a list or a text costs a step per this many items or characters
ITEMS_PER_STEP = 16
#: what a built-in is charged per edge of a panel or component it is given (placing one visits
#: every edge and samples its curves) and per interface entry
EDGE_STEPS = 2


class EvalAbort(Exception):
    def __init__(self, diagnostic: Diagnostic):
        super().__init__(diagnostic.message)
        self.diagnostic = diagnostic


# design and body as values ----------------------------------------------------------------

@dataclass(frozen=True)
class DesignGroup:
    prefix: str


class BodyRoot:
    pass


BODY_ROOT = BodyRoot()
DESIGN_ROOT = DesignGroup("")
_SPECIAL_NAMES = {"design": DESIGN_ROOT, "body": BODY_ROOT, "pi": math.pi}
_MISSING = object()


# frames -------------------------------------------------------------------------------------

#: The (frozen) Location of each program node evaluated, by id(node): every call builds one
#: for its built-in's context, and the library's nodes are the same from compile to compile.
#: The entry keeps the node alive, so its id cannot be reused while the entry exists.
_LOCATIONS: dict[int, tuple[Any, str, Location]] = {}
_LOCATION_LIMIT = 200_000
#: What a Name node that is not a local names where that is not a constant (a declaration, an
#: import, design/body/pi, a built-in: the same in every evaluation of its module), by id(node):
#: (node, module, value). Constants depend on the design and are kept per evaluation. An entry
#: keeps its module alive: the limit bounds that to some tens of programs given as text (the
#: built-in library has a few thousand names).
_STATIC_NAMES: dict[int, tuple[Any, Module, Any]] = {}
_STATIC_NAMES_LIMIT = 20_000
#: The value of each Number literal evaluated, by id(node): (node, the integer limit it was
#: checked against, value).
_NUMBERS: dict[int, tuple[Any, int, int | float]] = {}


class Frame:
    __slots__ = ("vars", "parent", "module", "kind", "owner")

    def __init__(self, module: Module, kind: str, owner=None, parent: "Frame | None" = None):
        self.vars: dict[str, Any] = {}
        self.parent = parent
        self.module = module
        self.kind = kind  # fn, panel, component, const
        self.owner = owner

    def child(self) -> "Frame":
        return Frame(self.module, self.kind, self.owner, self)

    def lookup(self, name: str):
        frame = self
        while frame is not None:
            if name in frame.vars:
                return True, frame.vars[name]
            frame = frame.parent
        return False, None


class _Return(Exception):
    def __init__(self, value):
        self.value = value


class CallContext:
    """What a built-in sees of the evaluation: where it was called and what is being built.
    Its three slots are the whole of it: the generated code's built-in callers
    (:func:`d2gc.runtime.compiled.caller`) fill them without calling ``__init__``."""

    __slots__ = ("evaluator", "frame", "location")

    def __init__(self, evaluator: "Evaluator", frame: Frame, location: Location):
        self.evaluator, self.frame, self.location = evaluator, frame, location

    def current_panel(self) -> v.Panel:
        return self.frame.owner

    def set_outline(self, edges: list[Edge]) -> None:
        panel: v.Panel = self.frame.owner
        limit = self.evaluator.limits.edges_per_panel
        if len(edges) > limit:
            raise self.evaluator.abort("eval-size-limit", f"panel {panel.name!r} has {len(edges)} edges; "
                                       f"the limit is {limit}", self.location, max=limit)
        if len(edges) < 2:
            raise self.evaluator.abort("outline-not-closed", f"panel {panel.name!r} needs at least two edges",
                                       self.location, gap=None)
        gap = v.chain_gap(edges)
        if gap is not None:
            k, distance = gap
            raise self.evaluator.abort(
                "outline-not-closed", f"the outline of panel {panel.name!r} breaks before edge {k}: "
                f"the previous edge ends {distance:.4g} cm from where it starts", self.location,
                gap=distance, edge=k, panel=panel.name)
        if panel.edges:
            raise self.evaluator.abort("outline-not-closed", f"panel {panel.name!r} has two outlines",
                                       self.location, panel=panel.name)
        panel.replace_edges(edges)

    def add_rule(self, a: v.Interface, b: v.Interface) -> None:
        component: v.Component = self.frame.owner
        self.evaluator.count_stitch(self.location)
        try:
            component.rules.append(v.make_rule(a, b, self.location, self.location.file))
        except GeometryError as error:
            code = "interface-mismatch" if error.reason.startswith("interface") else "geometry-error"
            raise self.evaluator.abort(code, f"cannot stitch these interfaces: {error.reason}",
                                       self.location, reason=error.reason, **error.numbers)


# the evaluator --------------------------------------------------------------------------------

def _naming_params(diagnostic: Diagnostic) -> Diagnostic:
    """A program's diagnostic with ``ctx.params``, the design parameters it names (in its facts or
    its message), as every stage gives them: a reader finds them under one name."""
    from d2gc.inputs.mentions import named_parameters

    if "params" in diagnostic.ctx:
        return diagnostic
    params = named_parameters(diagnostic)
    return replace(diagnostic, ctx={**diagnostic.ctx, "params": list(params)}) if params else diagnostic


def weighed_arguments(ev: "Evaluator", args, current) -> tuple:
    """The positional arguments as a built-in receives them, every edge at its current value (moved
    by a pivot, ...), and their weight in steps: one each, a list of edges and plain values its
    length more, a list, panel, component or interface what it holds. A new list only where an
    argument changed. Shared by the tree walker and the generated code, so both charge alike."""
    size = len(args)
    changed = None
    for k, a in enumerate(args):
        kind = type(a)
        if kind in _UNWEIGHED:  # most arguments: a number, a point, a text
            continue
        now = a
        if kind is list:
            flat = _resolved_flat(a, current)
            if flat is None:  # it holds lists, panels, components or interfaces
                size += _weight(a, ev.max_steps - ev.steps)
                now = ev.edges.resolved(a) if current else a
            else:  # a list of edges and plain values: its weight is its length
                size += len(a)
                now = flat
        elif kind is Edge:
            if current:
                now = current.get(a.key, a)
        elif kind in _WEIGHED:
            size += _weight(a, ev.max_steps - ev.steps)
        if now is not a:
            if changed is None:
                changed = list(args)
            changed[k] = now
    return (args if changed is None else changed), size


class Evaluator:
    def __init__(self, design: Design, body: Body, limits: Limits | None = None):
        self.design, self.body = design, body
        self.limits = limits or Limits()
        self.max_steps = self.limits.steps
        self.max_edges = self.limits.edges
        self.int_limit = self.limits.integer
        # design groups, and parameter values unless the design watches its reads, by (group, name)
        self.design_members: dict[tuple[str, str], Any] = {}
        self.body_values: dict[str, Any] = {}  # body measurements read, by name (the body does not change)
        self.steps = 0
        self.depth = 0
        self.panel_count = 0
        self.stitch_count = 0
        self.edges = v.EdgeTable()  # the current value of every edge in (or once in) an outline
        self.deepest = 0  # the deepest call nesting reached (for replaying memoised calls)
        self.const_steps = 0  # steps spent evaluating constants (each is evaluated once)
        self.fn_memo: dict[tuple, tuple[Any, int, int]] = {}
        self.const_cache: dict[tuple[int, str], Any] = {}
        # the constant a Name node that is not a local names, by id(node): (its module, the value)
        # (the module's nodes live as long as the evaluator, so their ids are not reused meanwhile)
        self.global_consts: dict[int, tuple[Module, Any]] = {}
        self.const_busy: set[tuple[int, str]] = set()
        # warnings a program reports and goes on (warn(...)), each once: a memoised call that
        # replays a function does not report again, and needs not, for it was reported the first time
        self.reported: dict[tuple, Diagnostic] = {}
        # the declarations being evaluated, outermost first: (declaration, its module); read by
        # a design that records where each parameter is read (repair.ReadRecorder)
        self.declarations: list[tuple[Any, Module]] = []
        # the calls of each declaration this evaluator ran, by id(decl): the module's count in the
        # process (calls_of) where evaluate gives it, which decides when the generated code
        # translates a declaration (d2gc.runtime.compiled.TRANSLATE_AT)
        self.calls: dict[int, int] = {}
        attach = getattr(design, "attach_evaluator", None)
        # a design that is told where each read happens (attach_evaluator) must see every read,
        # so its values are read from it each time instead of being remembered here
        self.remember_values = attach is None
        if attach is not None:
            attach(self)

    # errors
    def abort(self, code: str, message: str, location: Location, **ctx) -> EvalAbort:
        return EvalAbort(_naming_params(make(code, message, location, **ctx)))

    def report(self, code: str, message: str, location: Location, **ctx) -> None:
        diagnostic = _naming_params(make(code, message, location, **ctx))
        self.reported.setdefault((code, message, location), diagnostic)

    def loc(self, node, frame: Frame) -> Location:
        file = frame.module.file
        hit = _LOCATIONS.get(id(node))
        if hit is not None and hit[0] is node and hit[1] == file:
            return hit[2]
        location = node.span.location(file)
        if len(_LOCATIONS) >= _LOCATION_LIMIT:
            _LOCATIONS.clear()
        _LOCATIONS[id(node)] = (node, file, location)
        return location

    def count_stitch(self, location: Location) -> None:
        self.stitch_count += 1
        if self.stitch_count > self.limits.stitches:
            raise self.abort("eval-size-limit", f"more than {self.limits.stitches} stitches", location,
                             max=self.limits.stitches)

    # entry
    def run(self, module: Module, entry: str) -> v.Component:
        decl = module.defs[entry]
        root = Frame(module, "component")
        self.declarations.append((decl, module))
        try:
            return self.build_component(decl, module, [], {}, root, decl.span.location(module.file), register=False)
        finally:
            self.declarations.pop()

    # expressions
    def eval(self, node, frame: Frame):
        steps = self.steps = self.steps + 1
        if steps > self.max_steps:
            raise self.abort("eval-step-limit", f"evaluation took more than {self.limits.steps} steps",
                             self.loc(node, frame), max=self.limits.steps)
        if type(node) is _NAME:  # a third of all nodes: looked up here, without a dispatch
            name = node.name
            scope = frame
            while scope is not None:
                names = scope.vars
                if name in names:
                    return names[name]
                scope = scope.parent
            return self._global_of(node, frame)
        return _EXPR[type(node)](self, node, frame)

    def _number(self, node: ast.Number, frame):
        known = _NUMBERS.get(id(node))
        if known is not None and known[0] is node and known[1] == self.int_limit:
            return known[2]
        value = self._number_value(node, frame)
        if len(_NUMBERS) >= _LOCATION_LIMIT:
            _NUMBERS.clear()
        _NUMBERS[id(node)] = (node, self.int_limit, value)
        return value

    def _number_value(self, node: ast.Number, frame):
        value = node.value
        if not math.isfinite(value):
            raise self.abort("eval-number-limit", "a number too large to be represented (it reads as infinity)",
                             self.loc(node, frame), max=float(self.limits.integer))
        if node.is_integer and node.unit is None:
            whole = int(value)
            return whole if -self.limits.integer < whole < self.limits.integer else \
                self.whole(whole, self.loc(node, frame))
        return value

    def whole(self, value: int, location: Location) -> int:
        """``value``, a whole number, if it is within the integer limit."""
        if -self.limits.integer < value < self.limits.integer:
            return value
        raise self.abort("eval-number-limit", f"a whole number of {abs(value).bit_length()} bits: whole numbers "
                         f"lie between ±{self.limits.integer:,} (2**63)", location, max=self.limits.integer)

    def charge_outlines(self, panels, location: Location) -> None:
        """Charge rebuilding these panels' outlines (EDGE_STEPS per edge)."""
        self.charge(EDGE_STEPS * sum(len(p.edges) for p in panels), location)

    def charge(self, steps: int, location: Location) -> None:
        """Count work done in one go (a built-in call, a list or a text built) as evaluation steps."""
        self.steps += steps
        if self.steps > self.max_steps:
            raise self.step_limit(location)

    def step_limit(self, location: Location) -> EvalAbort:
        return self.abort("eval-step-limit", f"evaluation took more than {self.limits.steps} steps",
                          location, max=self.limits.steps)

    def _name(self, node: ast.Name, frame: Frame):
        found, value = frame.lookup(node.name)
        return value if found else self._global_of(node, frame)

    def _global_of(self, node: ast.Name, frame: Frame):
        module = frame.module
        known = _STATIC_NAMES.get(id(node))
        if known is not None and known[0] is node and known[1] is module:
            return known[2]
        known = self.global_consts.get(id(node))
        if known is not None and known[0] is module:
            return known[1]
        value = self._global(node.name, module)
        if value is _MISSING:
            raise self.abort("unknown-name", f"unknown name {node.name!r}", self.loc(node, frame),
                             name=node.name, candidates=[])
        if isinstance(module.defs.get(node.name), ast.Const):  # its value depends on the design
            self.global_consts[id(node)] = (module, value)
        else:
            if len(_STATIC_NAMES) >= _STATIC_NAMES_LIMIT:
                _STATIC_NAMES.clear()
            _STATIC_NAMES[id(node)] = (node, module, value)
        return value

    def global_name(self, name: str, module: Module, location: Location):
        value = self._global(name, module)
        if value is _MISSING:
            raise self.abort("unknown-name", f"unknown name {name!r}", location, name=name, candidates=[])
        return value

    def _global(self, name: str, module: Module):
        """A module-level name: definitions, imports, design/body/pi, built-ins (in that order)."""
        decl = module.defs.get(name, _MISSING)
        if decl is not _MISSING:
            return self.const_value(decl, module) if isinstance(decl, ast.Const) else (decl, module)
        if name in module.imports:
            return module.imports[name]
        special = _SPECIAL_NAMES.get(name, _MISSING)
        if special is not _MISSING:
            return special
        return bi.REGISTRY.get(name, _MISSING)

    def const_value(self, decl: ast.Const, module: Module):
        key = (id(module), decl.name)
        if key not in self.const_cache:
            if key in self.const_busy:
                raise self.abort("eval-recursion-limit", f"constant {decl.name!r} is defined through itself",
                                 decl.span.location(module.file), max=0)
            self.const_busy.add(key)
            steps, const_steps = self.steps, self.const_steps
            self.declarations.append((decl, module))
            try:
                self.const_cache[key] = self.eval(decl.value, Frame(module, "const"))
            finally:
                self.declarations.pop()
            self.const_steps = const_steps + (self.steps - steps)
            self.const_busy.discard(key)
        return self.const_cache[key]

    def _member(self, node: ast.Member, frame: Frame):
        return self.member_of(node, self.eval(node.obj, frame), frame)

    def member_of(self, node: ast.Member, obj, frame: Frame):
        """``obj.name`` of a Member node whose object evaluated to ``obj``."""
        kind = type(obj)
        # the common members found without building the node's location (only an error needs it)
        if kind is DesignGroup:
            known = self.design_members.get((obj.prefix, node.name), _MISSING)
            if known is not _MISSING:
                return known
        elif kind is v.Panel or kind is v.Component:
            name = node.name
            if name in obj.interfaces:
                return obj.interfaces[name]
            if name in obj.members:
                return obj.members[name]
        elif kind is tuple:  # a point's or a vector's coordinate
            index = _TUPLE_FIELDS.get(node.name)
            if index is not None and index < len(obj):
                return obj[index]
        elif kind is Edge and (node.name == "start" or node.name == "end"):
            return getattr(self.edges.resolve(obj), node.name)
        return self.member(obj, node.name, self.loc(node, frame))

    def member(self, obj, name: str, location: Location):
        if isinstance(obj, DesignGroup):
            key = (obj.prefix, name)
            known = self.design_members.get(key, _MISSING)
            if known is not _MISSING:  # the design does not change during a compile
                return known
            path = design_path(obj.prefix, name)
            if path in BY_PATH:
                return self.parameter(key, path)
            if path in GROUP_PATHS:
                known = self.design_members[key] = DesignGroup(path)
                return known
            raise self.abort("unknown-design-parameter", f"unknown design parameter design.{path}", location,
                             path=path, candidates=[])
        if obj is BODY_ROOT:
            known = self.body_values.get(name, _MISSING)
            if known is not _MISSING:
                return known
            if name in self.body:
                known = self.body_values[name] = self.body[name]  # derived ones are computed once
                return known
            raise self.abort("unknown-measurement", f"unknown body measurement body.{name}", location,
                             name=name, candidates=[])
        if isinstance(obj, Module):
            if name in obj.defs:
                return self.global_name(name, obj, location)
        elif isinstance(obj, (v.Panel, v.Component)):
            if name in obj.interfaces:
                return obj.interfaces[name]
            if name in obj.members:
                return obj.members[name]
            if name == "name":
                return obj.name
        elif isinstance(obj, tuple) and name in _TUPLE_FIELDS and _TUPLE_FIELDS[name] < len(obj):
            return obj[_TUPLE_FIELDS[name]]
        elif isinstance(obj, Edge) and name in ("start", "end"):
            return getattr(self.edges.resolve(obj), name)
        elif obj is None:
            raise self.abort("eval-error", f"`.{name}` of none: the value is missing", location, member=name)
        raise self.abort("unknown-member", f"{_describe(obj)} has no member {name!r}", location,
                         member=name, candidates=[])

    def parameter(self, key: tuple[str, str], path: str):
        """The design's value of the parameter ``path`` (of the table), read as ``key`` ((group,
        name)); remembered for the compile unless the design watches every read."""
        known = self.design[path]
        if self.remember_values:
            self.design_members[key] = known
        return known

    def _index(self, node: ast.Index, frame):
        return self.index_of(node, self.eval(node.obj, frame), self.eval(node.index, frame), frame)

    def index_of(self, node: ast.Index, obj, index, frame: Frame):
        if not isinstance(obj, (list, tuple)) or type(index) is not int:
            raise self.abort("eval-error", "only lists are indexed, by a count", self.loc(node, frame))
        if not -len(obj) <= index < len(obj):
            raise self.abort("eval-error", f"index {index} is outside the list (length {len(obj)})",
                             self.loc(node, frame), index=index, length=len(obj))
        return obj[index]

    def _unary(self, node: ast.Unary, frame):
        return self.unary_of(node, self.eval(node.operand, frame), frame)

    def unary_of(self, node: ast.Unary, x, frame: Frame):
        if node.op == "not":
            return not x
        if isinstance(x, tuple):
            return tuple(-c for c in x)
        if isinstance(x, (int, float)) and not isinstance(x, bool):
            return -x
        raise self.abort("eval-error", f"cannot negate {_describe(x)}", self.loc(node, frame))

    def _binary(self, node: ast.Binary, frame):
        op = node.op
        if op == "and":
            return bool(self.eval(node.left, frame)) and bool(self.eval(node.right, frame))
        if op == "or":
            return bool(self.eval(node.left, frame)) or bool(self.eval(node.right, frame))
        return self.binary_of(node, self.eval(node.left, frame), self.eval(node.right, frame), frame)

    def binary_of(self, node: ast.Binary, a, b, frame: Frame):
        """``a op b`` of an arithmetic or comparison node whose operands evaluated to ``a`` and ``b``."""
        op = node.op
        if type(a) in _NUMBER_TYPES and type(b) in _NUMBER_TYPES:
            # most operations are on plain numbers: the operator itself, where it cannot fail and
            # gives a finite number or a truth value; anything else takes the checks below
            plain = _PLAIN_OPS.get(op)
            if plain is not None:
                try:
                    result = plain(a, b)
                except OverflowError:  # a whole number too large for a float: reported below
                    result = None
                kind = type(result)
                if kind is bool or (kind is float and math.isfinite(result)) or \
                        (kind is int and -self.int_limit < result < self.int_limit):
                    return result
        if (type(a) in _SIZED_TYPES or type(b) in _SIZED_TYPES) and node.op in _SIZED_OPS:
            self._check_size(node, a, b, frame)
        try:
            result = _OPS[node.op](a, b)
        except ZeroDivisionError:
            raise self.abort("eval-error", "division by zero", self.loc(node, frame)) from None
        except OverflowError:
            raise self.abort("eval-number-limit", f"{_describe(a)} {node.op} {_describe(b)} is too large to "
                             "compute", self.loc(node, frame), max=self.limits.integer) from None
        except (TypeError, ValueError) as error:
            raise self.abort("eval-error", f"cannot compute {_describe(a)} {node.op} {_describe(b)}",
                             self.loc(node, frame), detail=str(error)) from None
        kind = type(result)
        if kind is float:
            if not math.isfinite(result):
                raise self.abort("eval-error", "the result is not a finite number", self.loc(node, frame))
        elif kind is int:
            if not -self.limits.integer < result < self.limits.integer:
                return self.whole(result, self.loc(node, frame))
        elif kind is tuple:
            for c in result:
                if not math.isfinite(c):
                    raise self.abort("eval-error", "the result is not a finite point", self.loc(node, frame))
        return result

    def _check_size(self, node: ast.Binary, a, b, frame: Frame) -> None:
        """Refuse a list or a text that ``a op b`` would make too long, before it is made, and
        charge the steps of making it."""
        sized = a if type(a) in _SIZED_TYPES else b if type(b) in _SIZED_TYPES else None
        if sized is None:
            return
        if node.op == "+":
            if type(a) is not type(b):
                return  # a type error, reported as such
            size = len(a) + len(b)
        else:
            count = b if sized is a else a
            if type(count) is not int:
                return
            size = len(sized) * max(count, 0)
        limit, what = (self.limits.list_size, "items") if type(sized) is list else (self.limits.text_size, "characters")
        if size > limit:
            noun = "list" if type(sized) is list else "text"
            raise self.abort("eval-size-limit", f"a {noun} of {size:,} {what} (the limit is {limit:,})",
                             self.loc(node, frame), max=limit, size=size)
        self.steps += size // ITEMS_PER_STEP  # as charge(), the node's location built only to report
        if self.steps > self.max_steps:
            raise self.step_limit(self.loc(node, frame))

    def _if_expr(self, node: ast.IfExpr, frame):
        return self.eval(node.then if self.eval(node.cond, frame) else node.otherwise, frame)

    def _match_expr(self, node: ast.MatchExpr, frame):
        subject = self.eval(node.subject, frame)
        for arm in node.arms:
            if _matches(arm.patterns, subject):
                return self.eval(arm.body, frame)
        raise self.abort("match-not-exhaustive", f"no arm matches {_describe(subject)}", self.loc(node, frame),
                         missing=[subject])

    def _tuple(self, node: ast.TupleExpr, frame):
        if len(node.items) == 2:  # a point: both coordinates evaluated, then checked, as below
            x, y = self.eval(node.items[0], frame), self.eval(node.items[1], frame)
            if type(x) is float and type(y) is float:
                return (x, y)
            items = [x, y]
        else:
            items = [self.eval(x, frame) for x in node.items]
        return self.point_of(node, items, frame)

    def point_of(self, node: ast.TupleExpr, items: list, frame: Frame) -> tuple:
        """The point (or 3D vector) of a tuple node whose items evaluated to ``items``."""
        for item, expr in zip(items, node.items):
            if not isinstance(item, (int, float)):  # text would pass float() as a number, "inf" too
                raise self.abort("type-mismatch", f"a coordinate must be a number, got {_describe(item)}",
                                 self.loc(expr, frame), expected="number", found=_describe(item))
        return tuple([float(x) for x in items])

    def _list(self, node: ast.ListExpr, frame):
        if len(node.items) > self.limits.list_size:
            raise self.abort("eval-size-limit", "list literal too long", self.loc(node, frame),
                             max=self.limits.list_size)
        return [self.eval(x, frame) for x in node.items]

    # calls
    def _call(self, node: ast.Call, frame: Frame):
        location = self.loc(node, frame)
        func = node.func
        args = []
        if type(func) is ast.Member:
            obj = self.eval(func.obj, frame)
            if isinstance(obj, Module):
                target = self.member(obj, func.name, location)
            elif func.name in bi.REGISTRY:  # method syntax: x.f(a) is f(x, a)
                target, args = bi.REGISTRY[func.name], [obj]
            else:
                target = self.member(obj, func.name, location)
        else:
            target = self.eval(func, frame)
        evaluate = self.eval
        for a in node.args:
            args.append(evaluate(a, frame))
        kwargs = {k.name: evaluate(k.value, frame) for k in node.kwargs} if node.kwargs else {}
        if type(target) is _BUILTIN or isinstance(target, bi.Builtin):
            return self.call_builtin(target, args, kwargs, frame, location)
        if isinstance(target, tuple) and len(target) == 2 and isinstance(target[1], Module):
            return self.call_decl(target[0], target[1], args, kwargs, frame, location)
        raise self.abort("eval-error", f"{_describe(target)} is not callable", location)

    def call_builtin(self, fn: bi.Builtin, args: list, kwargs, frame: Frame, location: Location):
        """Charge the call's steps (its arguments' size and its own cost) before it runs, hand it
        every edge as it is now (moved by a pivot, ...), and check what it made against the limits."""
        current = self.edges.current
        args, size = weighed_arguments(self, args, current)
        if kwargs:
            size += _weight(list(kwargs.values()), self.max_steps - self.steps)
            if current:
                kwargs = {k: self.edges.resolved(x) for k, x in kwargs.items()}
        if fn.context == "panel" and type(frame.owner) is v.Panel:
            size += EDGE_STEPS * len(frame.owner.edges)  # pivots and centring move the whole outline
        if fn.cost:
            size += fn.extra_steps(args, kwargs)
        steps = self.steps = self.steps + size
        if steps > self.max_steps:
            raise self.abort("eval-step-limit", f"evaluation took more than {self.limits.steps} steps",
                             location, max=self.limits.steps)
        try:
            result = fn.impl(CallContext(self, frame, location), *args, **kwargs)
        except _BUILTIN_FAILURES as error:
            raise self.builtin_failure(fn, error, location) from None
        kind = type(result)
        if kind is int:
            if not -self.int_limit < result < self.int_limit:
                return self.whole(result, location)
        elif kind is str and len(result) > self.limits.text_size:
            raise self.abort("eval-size-limit", f"{fn.name}: a text of {len(result):,} characters (the limit is "
                             f"{self.limits.text_size:,})", location, max=self.limits.text_size)
        if len(current) > self.max_edges:
            raise self.abort("eval-size-limit", f"more than {self.limits.edges:,} edges in all panels together",
                             location, max=self.limits.edges)
        return result

    def builtin_failure(self, fn: bi.Builtin, error: Exception, location: Location) -> EvalAbort:
        """The diagnostic of a built-in that raised ``error`` (one of _BUILTIN_FAILURES)."""
        if isinstance(error, bi.BuiltinLimit):
            return self.abort("eval-size-limit", f"{fn.name}: {error}", location, max=error.limit)
        if isinstance(error, OverflowError):
            return self.abort("eval-number-limit", f"{fn.name}: a number too large ({error})", location,
                              max=self.limits.integer)
        if isinstance(error, GeometryError):
            return self.abort("geometry-error", f"{fn.name}: {error}", location, reason=error.reason,
                              **_json_numbers(error.numbers))
        if isinstance(error, bi.ProgramFailure):
            return self.abort("eval-failed", str(error), location, failure=str(error))
        if isinstance(error, bi.BuiltinError):
            return self.abort("eval-error", f"{fn.name}: {error}", location)
        return self.abort("eval-error", f"{fn.name}: cannot use these values ({error})", location)

    def call_decl(self, decl, module: Module, args, kwargs, frame: Frame, location: Location):
        calls = self.calls
        key = id(decl)
        calls[key] = calls.get(key, 0) + 1
        self.depth += 1
        if self.depth > self.deepest:
            self.deepest = self.depth
        self.declarations.append((decl, module))
        try:
            if self.depth > self.limits.depth:
                raise self.abort("eval-recursion-limit", f"calls nest more than {self.limits.depth} deep "
                                 f"(in {decl.name})", location, max=self.limits.depth, function=decl.name)
            if isinstance(decl, ast.FnDecl):
                return self.call_fn(decl, module, args, kwargs, location)
            if isinstance(decl, ast.PanelDecl):
                return self.build_panel(decl, module, args, kwargs, frame, location)
            return self.build_component(decl, module, args, kwargs, frame, location)
        finally:
            self.depth -= 1
            self.declarations.pop()

    def bind(self, decl, module: Module, args, kwargs, new: Frame, location: Location) -> None:
        params = decl.params
        if len(args) > len(params):
            raise self.abort("wrong-arity", f"{decl.name} takes {len(params)} arguments, got {len(args)}",
                             location, max=len(params))
        for param, value in zip(params, args):
            new.vars[param.name] = value
        for param in params[len(args):]:
            if param.name in kwargs:
                new.vars[param.name] = kwargs[param.name]
            elif param.default is not None:
                new.vars[param.name] = self.eval(param.default, Frame(module, "const"))
            else:
                raise self.abort("wrong-arity", f"{decl.name} needs its parameter {param.name!r}", location,
                                 missing=param.name)

    def call_fn(self, decl: ast.FnDecl, module: Module, args, kwargs, location):
        """A function call, memoised: functions are pure, so a call with the same plain
        arguments (numbers, text, points) gives the same plain result. A replayed call counts
        the steps and depth the evaluation would have taken (constants it evaluated the first
        time are cached since, and are not counted again, exactly as a re-evaluation would
        not), and runs for real where that would break a limit, so every limit diagnostic
        stays where it was."""
        key = _memo_key(id(decl), args, kwargs)
        if key is not None:
            hit = self.fn_memo.get(key)
            if hit is not None:
                value, steps, reach = hit
                if self.steps + steps <= self.limits.steps and self.depth + reach <= self.limits.depth:
                    self.steps += steps
                    if self.depth + reach > self.deepest:
                        self.deepest = self.depth + reach
                    return value
        steps, const_steps, outer_deepest = self.steps, self.const_steps, self.deepest
        self.deepest = self.depth
        try:
            value = self._run_fn(decl, module, args, kwargs, location)
            if key is not None and _plain(value):
                self.fn_memo[key] = (value, (self.steps - steps) - (self.const_steps - const_steps),
                                     self.deepest - self.depth)
            return value
        finally:
            self.deepest = max(outer_deepest, self.deepest)

    def _run_fn(self, decl: ast.FnDecl, module: Module, args, kwargs, location):
        frame = Frame(module, "fn")
        self.bind(decl, module, args, kwargs, frame, location)
        if decl.expr is not None:
            return self.eval(decl.expr, frame)
        try:
            self.exec_block(decl.body, frame)
        except _Return as ret:
            return ret.value
        raise self.abort("missing-return", f"function {decl.name} ended without `return`",
                         decl.span.location(module.file))

    def build_panel(self, decl: ast.PanelDecl, module: Module, args, kwargs, caller: Frame, location):
        panel = v.Panel(name="", table=self.edges, span=location, file=module.file)
        frame = Frame(module, "panel", panel)
        self.bind(decl, module, args, kwargs, frame, location)
        panel.name = str(frame.vars.get(decl.params[0].name, "")) if decl.params else ""
        self.exec_block(decl.body, frame, members=panel.members)
        if not panel.edges:
            raise self.abort("panel-without-outline", f"panel {panel.name!r} ({decl.name}) made no outline",
                             decl.span.location(module.file), panel=panel.name)
        self.register(panel, caller, location)
        return panel

    def build_component(self, decl: ast.ComponentDecl, module: Module, args, kwargs, caller: Frame,
                        location, register: bool = True):
        component = v.Component(name=decl.name, span=location)
        frame = Frame(module, "component", component)
        self.bind(decl, module, args, kwargs, frame, location)
        component.members.update(frame.vars)  # parameters are members too (lower.rise)
        self.exec_block(decl.body, frame, members=component.members)
        if register:
            self.register(component, caller, location)
        return component

    def register(self, part, caller: Frame, location: Location) -> None:
        if caller.kind != "component" or caller.owner is None:
            raise self.abort("not-allowed-here", "panels and components can only be built inside a component",
                             location)
        if isinstance(part, v.Panel):
            self.panel_count += 1
            if self.panel_count > self.limits.panels:
                raise self.abort("eval-size-limit", f"more than {self.limits.panels} panels", location,
                                 max=self.limits.panels)
        caller.owner.children.append(part)

    # statements
    def exec_block(self, block: ast.Block, frame: Frame, members: dict | None = None) -> None:
        run, names = _STMT, frame.vars
        for stmt in block.stmts:
            if type(stmt) is _LET:  # most statements: bound here, without a dispatch
                names[stmt.name] = value = self.eval(stmt.value, frame)
                if members is not None:
                    members[stmt.name] = value
            else:
                run[type(stmt)](self, stmt, frame)

    def _let(self, stmt: ast.Let, frame: Frame):
        frame.vars[stmt.name] = self.eval(stmt.value, frame)

    def _interface(self, stmt: ast.InterfaceDecl, frame: Frame):
        value = self.eval(stmt.value, frame)
        if not isinstance(value, v.Interface):
            raise self.abort("type-mismatch", f"interface {stmt.name} must be an interface, got {_describe(value)}",
                             self.loc(stmt, frame), expected="interface", found=_describe(value))
        frame.owner.interfaces[stmt.name] = value
        frame.vars[stmt.name] = value

    def _if(self, stmt: ast.If, frame: Frame):
        for cond, block in stmt.branches:
            if self.eval(cond, frame):
                return self.exec_block(block, frame.child())
        if stmt.otherwise is not None:
            self.exec_block(stmt.otherwise, frame.child())

    def _match(self, stmt: ast.MatchStmt, frame: Frame):
        subject = self.eval(stmt.subject, frame)
        for arm in stmt.arms:
            if _matches(arm.patterns, subject):
                return self.exec_block(arm.body, frame.child())
        raise self.abort("match-not-exhaustive", f"no arm matches {_describe(subject)}", self.loc(stmt, frame),
                         missing=[subject])

    def _for_range(self, stmt: ast.ForRange, frame: Frame):
        start, stop = self.eval(stmt.start, frame), self.eval(stmt.stop, frame)
        if not isinstance(start, int) or not isinstance(stop, int):
            raise self.abort("type-mismatch", "loop bounds must be counts", self.loc(stmt, frame))
        if stop - start > self.limits.iterations:
            raise self.abort("eval-size-limit", f"a loop of {stop - start} iterations", self.loc(stmt, frame),
                             max=self.limits.iterations)
        for i in range(start, stop):
            inner = frame.child()
            inner.vars[stmt.var] = i
            self.exec_block(stmt.body, inner)

    def _for_each(self, stmt: ast.ForEach, frame: Frame):
        items = self.eval(stmt.iterable, frame)
        if not isinstance(items, list):
            raise self.abort("type-mismatch", "`for x in xs` needs a list", self.loc(stmt, frame))
        for item in items:
            inner = frame.child()
            inner.vars[stmt.var] = item
            self.exec_block(stmt.body, inner)

    def _return(self, stmt: ast.Return, frame: Frame):
        raise _Return(self.eval(stmt.value, frame))


#: the evaluator's method for each kind of expression and statement, as plain functions: bound
#: methods kept on the evaluator would make it a reference cycle, freed only by the cyclic
#: collector, together with everything it reached (edges, memo, constants)
_EXPR: dict[type, Callable[..., Any]] = {
    ast.Number: Evaluator._number, ast.String: lambda ev, n, f: n.value, ast.Bool: lambda ev, n, f: n.value,
    ast.NoneLit: lambda ev, n, f: None, ast.Name: Evaluator._name, ast.Member: Evaluator._member,
    ast.Call: Evaluator._call, ast.Index: Evaluator._index, ast.Unary: Evaluator._unary,
    ast.Binary: Evaluator._binary, ast.IfExpr: Evaluator._if_expr, ast.MatchExpr: Evaluator._match_expr,
    ast.TupleExpr: Evaluator._tuple, ast.ListExpr: Evaluator._list,
}
_STMT: dict[type, Callable[..., Any]] = {
    ast.Let: Evaluator._let, ast.InterfaceDecl: Evaluator._interface, ast.If: Evaluator._if,
    ast.MatchStmt: Evaluator._match, ast.ForRange: Evaluator._for_range, ast.ForEach: Evaluator._for_each,
    ast.Return: Evaluator._return, ast.CallStmt: lambda ev, s, f: ev.eval(s.call, f),
}
_TUPLE_FIELDS = {"x": 0, "y": 1, "z": 2, "u": 0, "w": 1}
_NAME, _LET, _BUILTIN = ast.Name, ast.Let, bi.Builtin

#: the operators that can make a list or a text longer than their operands, and those values
_SIZED_OPS = frozenset({"+", "*"})
_SIZED_TYPES = frozenset({list, str})

_PLAIN_TYPES = (int, float, str, bool, type(None))


def _plain(value) -> bool:
    """Immutable data a memoised call may hand out again: numbers, text, none, tuples of them."""
    if type(value) in _PLAIN_TYPES:
        return True
    return type(value) is tuple and all(_plain(x) for x in value)


def _memo_key_part(value):
    """A dict key for one argument that tells apart what ``==`` does not: 1, 1.0 and true,
    0.0 and -0.0 (results can differ); None where the value is not plain data."""
    kind = type(value)
    if kind is float:
        return value if value != 0.0 else (float, math.copysign(1.0, value))
    if kind is int or kind is str or kind is bool or value is None:
        return (kind, value)
    if kind is tuple:
        parts = tuple(_memo_key_part(x) for x in value)
        return None if None in parts else (tuple, parts)
    return None


def _memo_key(decl_id: int, args, kwargs):
    parts = []
    for a in args:
        if type(a) is float and a != 0.0:  # most arguments: a float is its own key part
            parts.append(a)
            continue
        part = _memo_key_part(a)
        if part is None:
            return None
        parts.append(part)
    if kwargs:
        named = [(name, _memo_key_part(value)) for name, value in sorted(kwargs.items())]
        if any(p[1] is None for p in named):
            return None
        parts += named
    return (decl_id, tuple(parts))


def _add(a, b):
    if isinstance(a, tuple):
        return tuple(x + y for x, y in zip(a, b, strict=True))
    return a + b


def _sub(a, b):
    if isinstance(a, tuple):
        return tuple(x - y for x, y in zip(a, b, strict=True))
    return a - b


def _mul(a, b):
    if isinstance(a, tuple):
        return tuple(x * b for x in a)
    if isinstance(b, tuple):
        return tuple(a * y for y in b)
    return a * b


def _div(a, b):
    if isinstance(a, tuple):
        return tuple(x / b for x in a)
    if isinstance(a, int) and isinstance(b, int) and a % b == 0:
        return a // b
    return a / b


def _mod(a, b):
    if isinstance(a, str):  # Python's printf formatting is not the language's
        raise TypeError("text has no remainder")
    return a % b


_NUMBER_TYPES = frozenset({int, float})
#: the operators that, on two numbers (int or float, not bool), are Python's own
_PLAIN_OPS: dict[str, Callable[[Any, Any], Any]] = {
    "+": operator.add, "-": operator.sub, "*": operator.mul, "==": operator.eq, "!=": operator.ne,
    "<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge,
    "/": lambda a, b: a / b if (type(a) is float or type(b) is float) and b != 0 else None,  # _div's float case
}

_OPS: dict[str, Callable[[Any, Any], Any]] = {
    "+": _add, "-": _sub, "*": _mul, "/": _div, "%": _mod,
    "==": lambda a, b: a == b, "!=": lambda a, b: a != b, "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
}


def _matches(patterns, subject) -> bool:
    for p in patterns:
        if p.wildcard:
            return True
        if p.value is None and subject is None:
            return True
        if p.value is not None and subject is not None and type(p.value) is not bool and \
                type(subject) is not bool and p.value == subject:
            return True
        if isinstance(p.value, bool) and isinstance(subject, bool) and p.value == subject:
            return True
    return False


def _weight(value, budget: int) -> int:
    """What handing ``value`` to a built-in costs in steps: one per list item (at any depth),
    EDGE_STEPS per edge of a panel or component and per interface entry; counted up to ``budget``
    only, so that the count itself is bounded by the steps left."""
    total, stack = 0, [value]
    while stack and total <= budget:
        item = stack.pop()
        kind = type(item)
        if kind is list:
            total += len(item)
            for x in item:
                if type(x) in _WEIGHED:
                    stack.append(x)
        elif kind is v.Panel:
            total += EDGE_STEPS * len(item.edges)
        elif kind is v.Component:
            total += EDGE_STEPS * sum(len(p.edges) for p in item.panels())
        elif kind is v.Interface:
            total += EDGE_STEPS * len(item.entries)
    return total


_WEIGHED = frozenset({list, v.Panel, v.Component, v.Interface})
#: what a built-in is given that costs nothing beyond its place among the arguments, and holds no edge
_UNWEIGHED = frozenset({float, int, bool, str, tuple, type(None)})


def _resolved_flat(items: list, current: dict):
    """``EdgeTable.resolved(items)`` of a list none of whose items is weighed (a list, a panel,
    a component, an interface: what :func:`_weight` looks into), found in the one pass that
    checks it; None for any other list."""
    out = None
    for k, item in enumerate(items):
        kind = type(item)
        if kind is Edge:
            now = current.get(item.key, item)
            if now is not item:
                if out is None:
                    out = list(items)
                out[k] = now
        elif kind in _WEIGHED:
            return None
    return items if out is None else out

#: what a built-in may raise for a program's values (anything else is a bug in d2gc)
_BUILTIN_FAILURES = (GeometryError, bi.ProgramFailure, bi.BuiltinError, OverflowError, TypeError, ValueError,
                     ZeroDivisionError, IndexError)


def _describe(x) -> str:
    kind = getattr(x, "kind", None)
    if kind in ("panel", "component"):
        return f"{kind} {x.name!r}"
    if isinstance(x, v.Interface):
        return "an interface"
    if isinstance(x, Edge):
        return "an edge"
    if x is None:
        return "none"
    if isinstance(x, tuple):
        return "a point" if len(x) == 2 else "a 3D vector"
    if isinstance(x, list):
        return "a list"
    if isinstance(x, Module):
        return f"module {x.file}"
    return repr(x)


def _json_numbers(numbers: dict) -> dict:
    return {k: (float(x) if isinstance(x, (int, float)) and not isinstance(x, bool) else str(x))
            for k, x in numbers.items()}


#: the modules evaluated in this process (the generated code is used from a module's second
#: evaluation), each with the calls the tree walker made of each declaration it reaches, by id
#: (the module holds the declarations, so their ids are not reused while it lives)
_EVALUATED: "weakref.WeakKeyDictionary[Module, dict[int, int]]" = weakref.WeakKeyDictionary()
_DEFAULT_LIMITS = Limits()


def calls_of(module: Module) -> dict[int, int]:
    """The calls the tree walker made in this process of each declaration ``module`` reaches, by
    id(decl): the generated code translates a declaration the tree walker ran before when it is
    next called, however deep the tree walker ran it."""
    calls = _EVALUATED.get(module)
    if calls is None:
        calls = _EVALUATED[module] = {}
    return calls


def translation_usable(module: Module, design: Design, limits: Limits | None) -> bool:
    """Whether the module's generated code (:mod:`d2gc.runtime.compiled`) may evaluate this design:
    default limits and a module evaluated before in this process. Its first evaluation is
    the tree walker's: translating what it calls costs a few evaluations, which a single compile
    (``d2gc compile design.yaml``) would not win back. A design that watches where each read
    happens (``attach_evaluator``) sees the same reads there: the generated code reads every
    parameter through the evaluator and keeps its declarations stack."""
    if limits is not None and limits != _DEFAULT_LIMITS:
        return False
    if module in _EVALUATED:
        return True
    calls_of(module)  # evaluated from now on
    return False


def _reads_mark(design: Design):
    """Where a design that records its reads (``reads_mark``/``rewind_reads``) stands, or None."""
    mark = getattr(design, "reads_mark", None)
    return mark() if mark is not None else None


def _rewind_reads(design: Design, mark) -> None:
    """Forget the reads of an evaluation that stopped: the design is evaluated again from the
    start, and only that evaluation's reads are the design's."""
    if mark is not None:
        design.rewind_reads(mark)


def evaluate(module: Module, design: Design, body: Body, *, entry: str = "Garment",
             limits: Limits | None = None) -> tuple[v.Component | None, list[Diagnostic]]:
    """Run the entry component of a loaded module; never raises for bad programs.

    The module's generated code (:mod:`d2gc.runtime.compiled`) evaluates the design where it can;
    where it stops with an error the tree walker stops with at the same place, that is the result;
    where it stops for any other reason (a limit, what it does not cover), the tree walker
    evaluates it from the start (the same result, and every diagnostic at its place)."""
    old_limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old_limit, 20_000))
    try:
        if translation_usable(module, design, limits):
            from d2gc.runtime import compiled  # imported by a process that evaluates a module again

            mark = _reads_mark(design)
            done = compiled.evaluate_compiled(module, design, body, entry)
            if done is not None:
                return done
            _rewind_reads(design, mark)
        evaluator = Evaluator(design, body, limits)  # the generated code has its own
        if limits is None or limits == _DEFAULT_LIMITS:  # calls counted for the generated code's use
            evaluator.calls = calls_of(module)
        return evaluator.run(module, entry), list(evaluator.reported.values())
    except EvalAbort as abort:
        v.release_table(evaluator.edges)  # what it built is read no more
        return None, [*evaluator.reported.values(), abort.diagnostic]
    except RecursionError:
        v.release_table(evaluator.edges)
        decl = module.defs.get(entry)
        where = decl.span.location(module.file) if decl is not None else Location(file=module.file)
        return None, [*evaluator.reported.values(),
                      make("eval-recursion-limit", "the program nests too deeply to evaluate", where,
                           max=evaluator.limits.depth)]
    finally:
        sys.setrecursionlimit(old_limit)
