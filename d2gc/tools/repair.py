"""Repair hints for compile errors that name no design parameter.

A geometry or validation error (``geometry-error``, ``pattern-self-intersection``,
``pattern-stitch-length-mismatch`` ...) says which panel or edge went wrong, not which design
parameter made it so; an agent repairing its design needs the latter. :func:`attribute` finds
it by experiment:

1. one compile with a design that records every parameter the program reads, and in which
   declarations (components, panels, functions) each read happened. Parameters read while
   building the declaration that reported the error come first, then those read by its
   callers, then the rest; garment-type switches (``meta.*``) come last and are never moved to
   "none" (removing the garment repairs nothing);
2. a search, within a compile count and a time budget, for single-parameter changes towards
   the parameter's default that make the design build with no error: group testing (set a
   whole tier to defaults, halve the groups that repair) finds the parameters whose default
   repairs the design, then a bisection on a grid between the given value and the default
   finds the nearest value that builds (for numbers; a select or bool gets its default);
   when no single change repairs, a pair search: pairs of the few most relevant parameters
   (those of the smallest group that repaired as a whole first) moved to their defaults
   together, then each value bisected towards its given one with the other held, within its
   own compile count (a suggestion then carries ``with``: the second parameter's value);
3. the errors, enriched: ``ctx.params`` (the parameters involved), ``ctx.suggestions``
   (``{param, value, from}``, nearest first by relevance), ``ctx.repair_search`` (compiles
   spent and why the search stopped) and a hint that says what to set.

Deterministic: the order of experiments depends on the design alone and every suggested value
was compiled and built. The compile count is the bound that normally binds; the time budget is
a safety net (a search cut by time says so in ``ctx.repair_search.stopped``), counted in CPU
time so that a busy machine does not cut searches short. Never raises.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any, Callable, Iterable, Mapping, NamedTuple

from d2gc.diagnostics import Diagnostic, Location
from d2gc.inputs.body import Body
from d2gc.inputs.design import Design
from d2gc.inputs.params import BY_PATH, Kind, Param, Value
from d2gc.inputs.value_checks import spelled

GARMENT_TYPE_PARAMS = ("meta.upper", "meta.wb", "meta.bottom")
GRID_STEPS = 100  # a numeric suggestion is a multiple of about 1/100 of the parameter's range
HINT_PARAMS = 8  # parameters a hint spells out (ctx.params has them all)
FALLBACK_PARAMS = 12  # how many read parameters an unrepaired error lists when no declaration matched
PAIR_PARAMS = 5  # a pair search combines the most relevant few parameters: 10 pairs
PAIR_COMPILES = 30  # compiles a pair search may spend beyond the single search's (10 pairs + two bisections)


# --- recording which parameters are read, and where ------------------------------------------

class Scope(NamedTuple):
    """A declaration of a garment program (component, panel, function, constant) by its span.
    A named tuple: the relevance ordering compares and hashes scopes many times per error."""

    file: str
    line: int
    end_line: int
    name: str

    def contains(self, location: Location) -> bool:
        return location.file == self.file and location.line is not None and \
            self.line <= location.line <= self.end_line


class Read(NamedTuple):
    """A parameter read, and the declarations being evaluated at the time (outermost first)."""

    path: str
    scopes: tuple[Scope, ...]


def _scope_of(decl, module) -> Scope | None:
    span, file = getattr(decl, "span", None), getattr(module, "file", None)
    if span is None or not isinstance(file, str):
        return None
    return Scope(file, span.line, span.end_line, str(getattr(decl, "name", "")))


def _known_scope(decl, module, known: dict) -> Scope | None:
    key = (id(decl), id(module))
    entry = known.get(key)
    if entry is None:
        entry = known[key] = (_scope_of(decl, module), decl, module)
    return entry[0]


def _innermost(declarations, known: dict) -> Scope | None:
    """The last scope of :func:`_scopes` (a read's place), without building the chain."""
    for decl, module in reversed(declarations):
        scope = _known_scope(decl, module, known)
        if scope is not None:
            return scope
    return None


def _scopes(declarations, known: dict) -> tuple[Scope, ...]:
    """The evaluator's declaration stack (``Evaluator.declarations``) as scopes, outermost first.
    ``known`` keeps each (declaration, module)'s scope by identity, with the pair itself (so
    that the identities stay taken while the cache lives)."""
    chain: list[Scope] = []
    for decl, module in declarations:
        scope = _known_scope(decl, module, known)
        if scope is not None and (not chain or chain[-1] != scope):
            chain.append(scope)
    return tuple(chain)


#: each (declaration, module)'s scope by identity, with the pair itself (so that the identities
#: stay taken while kept), shared by the recorders of a process: the library's declarations are
#: the same objects compile after compile; emptied past SCOPES_KEPT (a process that reloads
#: edited library files makes new ones)
_SCOPES: dict[tuple[int, int], tuple] = {}
SCOPES_KEPT = 4096


class _StackScopes:
    """The innermost scope and the chain of scopes (:func:`_innermost`, :func:`_scopes`) of
    declaration stacks, each worked out once per stack of the same entries: the reads of one
    declaration see the same stack. Keyed by the entries' identities, which hold while the
    stacks asked about are alive (the recorder's pending reads hold them)."""

    __slots__ = ("known", "by_stack")

    def __init__(self, known: dict):
        self.known = known
        self.by_stack: dict[tuple[int, ...], tuple[Scope | None, tuple[Scope, ...]]] = {}

    def of(self, stack) -> tuple[Scope | None, tuple[Scope, ...]]:
        key = tuple(map(id, stack))
        found = self.by_stack.get(key)
        if found is None:
            chain = _scopes(stack, self.known)
            found = self.by_stack[key] = (chain[-1] if chain else None, chain)
        return found


def plain_fields(design: Design) -> tuple:
    """A design's values, given, pointers and source format, its mappings as plain dicts:
    copying a dict behind a mapping proxy (``proxy.copy()``) is many times faster than
    ``dict(proxy)``, which a new design's ``__post_init__`` would do."""
    values, pointers = design.values, design.pointers
    return (values.copy() if type(values) is MappingProxyType else values, design.given,
            pointers.copy() if type(pointers) is MappingProxyType else pointers, design.source_format)


class ReadRecorder(Design):
    """A design that records each first read of a parameter in each declaration (``reads``).

    A read keeps the declaration stack as it stood (a tuple of its entries); the stack becomes
    scopes, and repeated reads in one declaration are dropped, when ``reads`` is first looked at
    after it. Most compiles of a fuzz run or a repair search never look (no error to attribute),
    and the look-up of scopes costs more than the rest of a read."""

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "_reads", [])
        object.__setattr__(self, "_pending", [])  # (path, the stack at the read), in order
        object.__setattr__(self, "_seen", set())
        object.__setattr__(self, "_declarations", ())

    def attach_evaluator(self, evaluator) -> None:
        """Called by the evaluator this design is handed to: its declaration stack says where
        each read happens."""
        object.__setattr__(self, "_declarations", evaluator.declarations)

    @property
    def reads(self) -> list[Read]:
        """The first read of each parameter in each declaration, in order, with its chain of
        scopes (outermost first)."""
        if self._pending:
            self._place_pending()
        return self._reads

    def _place_pending(self) -> None:
        if len(_SCOPES) > SCOPES_KEPT:
            _SCOPES.clear()
        seen, reads = self._seen, self._reads
        scopes_of = _StackScopes(_SCOPES).of
        for path, stack in self._pending:
            innermost, chain = scopes_of(stack)
            key = (path, innermost)
            if key not in seen:
                seen.add(key)
                reads.append(Read(path, chain))
        self._pending.clear()

    def reads_mark(self) -> int:
        """How many reads are recorded (for :meth:`rewind_reads`)."""
        return len(self.reads)

    def rewind_reads(self, mark: int) -> None:
        """Forget the reads after ``mark``: an evaluation that stopped is made again from the
        start (the generated code's, by the tree walker), and its reads count once, in order."""
        reads = self.reads
        del reads[mark:]
        self._seen.clear()
        self._seen.update((r.path, r.scopes[-1] if r.scopes else None) for r in reads)

    @classmethod
    def of(cls, design: Design) -> "ReadRecorder":
        return cls(*plain_fields(design))

    def __getitem__(self, path: str) -> Value:
        value = self.values[path]
        self._pending.append((path, tuple(self._declarations)))
        return value


# --- ordering the parameters by relevance -----------------------------------------------------

def failing_scopes(errors: Iterable[Diagnostic], reads: Iterable[Read]) -> list[Scope]:
    """For each error, the innermost recorded declaration whose span holds its location; when
    none does (a panel that reads no parameter itself, only its arguments), the recorded
    declarations of the same file: the component that module builds."""
    known = sorted({s for r in reads for s in r.scopes})
    found: list[Scope] = []
    for error in errors:
        holding = [s for s in known if s.contains(error.location)]
        if holding:
            found.append(min(holding, key=lambda s: (s.end_line - s.line, s)))
        else:
            found += [s for s in known if s.file == error.location.file]
    return list(dict.fromkeys(found))


def relevance_tiers(reads: list[Read], failing: list[Scope]) -> list[list[str]]:
    """The read parameters in tiers: read inside a failing declaration; read directly by one
    of its callers (the arguments it was given); every other read; garment-type switches."""
    failing_set = set(failing)
    inside = [r for r in reads if not failing_set.isdisjoint(r.scopes)]
    # each caller's distance from the failing declaration: the nearest caller's reads first
    nearness: dict[Scope, int] = {}
    for r in inside:
        outermost_failing = next(k for k, scope in enumerate(r.scopes) if scope in failing_set)
        for depth, scope in enumerate(r.scopes[:outermost_failing]):
            nearness[scope] = max(nearness.get(scope, 0), depth)
    by_caller = sorted((r for r in reads if r.scopes and r.scopes[-1] in nearness),
                       key=lambda r: -nearness[r.scopes[-1]])
    tiers = [[r.path for r in inside], [r.path for r in by_caller], [r.path for r in reads]]
    placed: set[str] = set(GARMENT_TYPE_PARAMS)
    ordered = []
    for tier in tiers:
        fresh = [p for p in dict.fromkeys(tier) if p not in placed]
        placed.update(fresh)
        ordered.append(fresh)
    read = {r.path for r in reads}
    ordered.append([p for p in GARMENT_TYPE_PARAMS if p in read])
    return ordered


def by_group(paths: list[str]) -> list[list[str]]:
    """The paths split by parameter group (collar, sleeve, skirt ...), in order of first
    appearance: defaults of one group together are a plausible design, a whole tier's may not be."""
    groups: dict[str, list[str]] = {}
    for path in paths:
        groups.setdefault(BY_PATH[path].group, []).append(path)
    return list(groups.values())


def movable(param: Param, value: Value) -> bool:
    """Whether moving the parameter to its default is a change worth suggesting."""
    if value == param.default and type(value) is type(param.default):
        return False
    # switching a garment off (meta.upper: null) builds, but repairs nothing the author wanted
    return not (param.path in GARMENT_TYPE_PARAMS and param.default is None)


# --- the search -------------------------------------------------------------------------------

@dataclass
class Budget:
    """Compiles left and time left (CPU time of this process: what the compiles cost,
    whatever else the machine runs); stops before a compile that would likely overrun."""

    max_compiles: int
    budget_s: float
    started: float = field(default_factory=time.process_time)
    compiles: int = 0
    slowest: float = 0.0
    stopped: str | None = None

    def allows(self) -> bool:
        if self.compiles >= self.max_compiles:
            self.stopped = self.stopped or "compile-limit"
        elif time.process_time() - self.started + self.slowest > self.budget_s:
            self.stopped = self.stopped or "time-limit"
        return self.stopped is None

    def spend(self, seconds: float) -> None:
        self.compiles += 1
        self.slowest = max(self.slowest, seconds)


class Search:
    """Compiles variants of one design (each at most once) and remembers which built."""

    def __init__(self, design: Design, builds: Callable[[Design], bool], budget: Budget):
        self.design, self.builds, self.budget = design, builds, budget
        self.known: dict[frozenset, bool] = {}

    def repairs(self, changes: Mapping[str, Value]) -> bool | None:
        """True / False once compiled; None when the budget ran out first."""
        key = frozenset(changes.items())
        if key not in self.known:
            if not self.budget.allows():
                return None
            started = time.process_time()
            try:
                self.known[key] = self.builds(self.design.with_values(dict(changes)))
            except Exception:  # a variant that crashes the compiler simply does not repair
                self.known[key] = False
            self.budget.spend(time.process_time() - started)
        return self.known[key]

    def to_defaults(self, paths: Iterable[str]) -> bool | None:
        return self.repairs({p: BY_PATH[p].default for p in paths})

    def repairing(self, group: list[str], known_to_repair: bool = False) -> list[str]:
        """The parameters of ``group`` whose default alone repairs, by halving groups that repair."""
        if not group:
            return []
        if len(group) == 1:
            return group if self.to_defaults(group) else []
        if not known_to_repair and not self.to_defaults(group):
            return []
        left, right = group[:len(group) // 2], group[len(group) // 2:]
        found_left = self.repairing(left)
        # when the left half does not repair, the whole group's repair is most likely in the right
        return found_left + self.repairing(right, known_to_repair=not found_left)

    def nearest(self, param: Param, given: Value, base: Mapping[str, Value] | None = None) -> Value:
        """The built value closest to ``given`` on the grid towards the default (the default,
        with the changes in ``base``, is known to build); bisection, assuming one boundary in
        between. Every probe carries ``base``."""
        base = dict(base or {})
        if param.is_select or param.kind is Kind.BOOL:
            return param.default
        step, digits = grid_step(param)
        distance = abs(float(given) - float(param.default))
        towards = math.copysign(1.0, float(given) - float(param.default))
        top = math.ceil(distance / step - 1e-9)

        def point(j: int) -> Value:
            if j >= top:
                return given
            if j == 0:
                return param.default  # the value known to build, exactly
            value = round(float(param.default) + towards * j * step, digits)
            return int(round(value)) if param.kind is Kind.INT else value

        good, bad = 0, top
        while bad - good > 1:
            middle = (good + bad) // 2
            verdict = self.repairs({**base, param.path: point(middle)})
            if verdict is None:
                break
            good, bad = (middle, bad) if verdict else (good, middle)
        return point(good)


    def smallest_repairing_set(self) -> tuple[str, ...]:
        """The smallest set of parameters, more than one, that the group testing found to
        repair when moved to their defaults together (empty when none)."""
        sets = [tuple(sorted(p for p, _ in key)) for key, built in self.known.items() if built and len(key) > 1]
        return min(sets, key=lambda names: (len(names), names)) if sets else ()

    def repairing_pair(self, pool: list[str]) -> tuple[str, str] | None:
        """The first pair of ``pool`` (in relevance order) whose defaults together repair."""
        for first, second in itertools.combinations(pool, 2):
            verdict = self.to_defaults((first, second))
            if verdict is None:
                return None
            if verdict:
                return first, second
        return None

    def nearest_pair(self, first: Param, second: Param) -> tuple[Value, Value]:
        """Values for a repairing pair, each as near its given value as the other allows: the
        first with the second at its default, then the second with the first at its value."""
        value = self.nearest(first, self.design[first.path], {second.path: second.default})
        return value, self.nearest(second, self.design[second.path], {first.path: value})


def pair_pool(candidates: list[str], repairing_set: Iterable[str], size: int) -> list[str]:
    """The parameters a pair search combines: those of the smallest set known to repair first
    (a pair hides in it when none of its members repairs alone), then the most relevant."""
    inside = set(repairing_set)
    ordered = [p for p in candidates if p in inside] + [p for p in candidates if p not in inside]
    return ordered[:size]


def grid_step(param: Param) -> tuple[float, int]:
    """A round step of about 1/GRID_STEPS of the range, and the decimals it needs."""
    if param.kind is Kind.INT:
        return 1.0, 0
    span = float(param.high) - float(param.low) if param.low is not None and param.high is not None else 1.0
    exponent = math.floor(math.log10(span / GRID_STEPS)) if span > 0 else -2
    return 10.0 ** exponent, max(0, -exponent)


# --- enriching the diagnostics ----------------------------------------------------------------

def _change(suggestion: Mapping[str, Any]) -> str:
    return f"{suggestion['param']} to {spelled(suggestion['value'])} (was {spelled(suggestion['from'])})"


def repair_hint(suggestions: list[dict]) -> str:
    first, *others = suggestions
    if first.get("with"):
        together = " and ".join(_change(s) for s in first["with"])
        return (f"set {_change(first)} together with {together} — the nearest pair of values that builds "
                f"(no single parameter's change did)")
    text = f"set {first['param']} to {spelled(first['value'])} (was {spelled(first['from'])}) — " \
           f"the nearest value that builds"
    if others:
        text += "; or " + "; or ".join(f"{s['param']} to {spelled(s['value'])} (was {spelled(s['from'])})"
                                       for s in others[:3])
    return text


def _params_read(params: list[str], where: list[Scope]) -> str:
    """``the parameters read while building Skirt are a, b and 3 more`` (ctx.params has them all)."""
    largest = sorted(where, key=lambda s: (s.line - s.end_line, s))[:2]  # the components, not helpers
    place = f" while building {', '.join(s.name for s in largest)}" if largest else ""
    shown = ", ".join(params[:HINT_PARAMS]) + (f" and {len(params) - HINT_PARAMS} more"
                                               if len(params) > HINT_PARAMS else "")
    return f"the parameters read{place} are {shown}"


def no_repair_hint(params: list[str], where: list[Scope], tried: int, stopped: str | None) -> str:
    within = {"compile-limit": " within the compile limit", "time-limit": " within the time budget"}
    listed = f"; {_params_read(params, where)}" if params else ""
    return (f"no single-parameter change towards the defaults made the design build "
            f"({tried} parameter{'s' * (tried != 1)} tried{within.get(stopped or '', '')}){listed}")


def attributed_hint(params: list[str], where: list[Scope]) -> str:
    """The hint of an error attributed without a search (phase 1 only)."""
    if not params:
        return "no design parameter was read while building the failing part"
    return f"{_params_read(params, where)}, most relevant first; `d2gc compile` searches for a value that builds"


#: the facts the repair adds to an error's ctx, in this order
ENRICHED_KEYS = ("params", "suggestions", "repair_search")


def _enriched(error: Diagnostic, params: list[str], suggestions: list[dict], hint: str, search: dict) -> Diagnostic:
    ctx: dict[str, Any] = dict(error.ctx)
    # a tuple is what freezing the ctx makes of a list, and is kept as it is (not walked again)
    ctx.update(zip(ENRICHED_KEYS, (tuple(params), suggestions, search)))
    return replace(error, ctx=ctx, hint=f"{hint}. {error.hint}" if error.hint else hint)


class NamedParameters:
    """:func:`d2gc.inputs.mentions.named_parameters` of the last few diagnostics asked, kept by
    identity: the repair step asks which parameters a compile's errors name, and the fuzz run's
    :func:`d2gc.tools.space.classify` asks again of the same diagnostic objects. Each entry holds
    its diagnostic, so no identity is reused while it is kept (diagnostics are frozen)."""

    def __init__(self, size: int = 64):
        self.size = size
        self.known: dict[int, tuple[Diagnostic, tuple[str, ...]]] = {}

    def __call__(self, diagnostic: Diagnostic) -> tuple[str, ...]:
        entry = self.known.get(id(diagnostic))
        if entry is not None and entry[0] is diagnostic:
            return entry[1]
        from d2gc.inputs.mentions import named_parameters

        named = named_parameters(diagnostic)
        self._keep(diagnostic, named)
        return named

    def _keep(self, diagnostic: Diagnostic, named: tuple[str, ...]) -> None:
        if len(self.known) >= self.size:
            self.known.clear()
        self.known[id(diagnostic)] = (diagnostic, named)

    def alike(self, diagnostics: list[Diagnostic]) -> None:
        """Note that these diagnostics name the same parameters, and find them once, in the
        first: for diagnostics that differ only in facts, message and place that name none."""
        if not diagnostics or len(diagnostics) > self.size:
            return
        named = self(diagnostics[0])
        for diagnostic in diagnostics[1:]:
            self._keep(diagnostic, named)


#: the parameters a diagnostic names (:class:`NamedParameters`), shared by the repair step and classify
named_by = NamedParameters()


def _names_a_parameter(diagnostic: Diagnostic) -> bool:
    return bool(named_by(diagnostic))


def needs_attribution(diagnostics: Iterable[Diagnostic]) -> bool:
    """Errors, none of which names a design parameter."""
    errors = [d for d in diagnostics if d.is_error]
    return bool(errors) and not any(_names_a_parameter(d) for d in errors)


# how much of the repair a caller asks for: the search (default), the parameters involved only
# (phase 1: one recording compile, no search; the long fuzz run's mode), or nothing
FULL, ATTRIBUTE, OFF = "full", "attribute", "off"
MODES: tuple[str, ...] = (FULL, ATTRIBUTE, OFF)


def attribute(design: Design, body: Body, result, *, budget_s: float = 2.0, max_compiles: int = 80,
              compile: Callable[[Design], Any] | None = None, search: bool = True,
              reads: list[Read] | None = None, pair_params: int = PAIR_PARAMS,
              pair_compiles: int = PAIR_COMPILES, **compile_options) -> list[Diagnostic]:
    """``result.diagnostics`` with each error that names no parameter enriched (see the module).

    ``compile`` (design -> CompileResult) defaults to :func:`d2gc.tools.space.compile_checked` with
    ``compile_options`` (library_dirs, program, name); a variant repairs when it gives a
    pattern and no error. Without ``search`` only phase 1 runs (one recording compile): the
    errors get ``ctx.params`` and a hint naming them, no suggestion. ``reads`` are the reads
    of a compile of this design already made with a :class:`ReadRecorder`: phase 1 then
    compiles nothing. Returns the diagnostics
    unchanged when some error already names a parameter, when there is no error, or when
    anything goes wrong."""
    diagnostics = list(result.diagnostics)
    if not needs_attribution(diagnostics):
        return diagnostics
    try:
        return _attribute(design, body, diagnostics, budget_s, max_compiles, compile, compile_options, search,
                          reads, pair_params, pair_compiles)
    except Exception:  # a best-effort enrichment: the original errors stand on their own
        return diagnostics


def _compiler(body: Body, compile, options) -> Callable[[Design], Any]:
    if compile is not None:
        return compile
    from d2gc.tools.space import compile_checked

    return lambda d: compile_checked(d, body, repair=False, **options)


def _recorded_reads(design: Design, body: Body, compile, options, budget: Budget) -> list[Read]:
    """Phase 1: compile once with a recording design. Reads happen while evaluating and
    lowering, so the default compiler skips the pattern's validation here."""
    recorder = ReadRecorder.of(design)
    started = time.process_time()
    if compile is not None:
        compile(recorder)
    else:
        from d2gc.tools.space import compile_checked

        compile_checked(recorder, body, repair=False, **{**options, "validate": False})
    budget.spend(time.process_time() - started)
    return recorder.reads


def _attribute(design, body, diagnostics, budget_s, max_compiles, compile, options, search,
               reads, pair_params, pair_compiles) -> list[Diagnostic]:
    budget = Budget(max_compiles, budget_s)
    if reads is None:
        reads = _recorded_reads(design, body, compile, options, budget)
    compile = _compiler(body, compile, options)
    errors = [d for d in diagnostics if d.is_error]
    failing = failing_scopes(errors, reads)
    tiers = relevance_tiers(reads, failing)
    if not search:
        params = _read_params(tiers)
        report = {"compiles": budget.compiles, "stopped": "not-searched", "candidates": 0}
        return _enrich_unnamed(diagnostics, params, [], attributed_hint(params, failing), report)

    def builds(variant: Design) -> bool:
        outcome = compile(variant)
        return outcome.pattern is not None and not any(d.is_error for d in outcome.diagnostics)

    searcher = Search(design, builds, budget)
    candidates = [[p for p in tier if movable(BY_PATH[p], design[p])] for tier in tiers]
    involved = [p for tier in candidates for group in by_group(tier) for p in searcher.repairing(group)]
    suggestions = [{"param": p, "value": searcher.nearest(BY_PATH[p], design[p]), "from": design[p]}
                   for p in involved]
    report = {"compiles": budget.compiles, "stopped": budget.stopped or "done",
              "candidates": sum(len(t) for t in candidates)}
    if not suggestions and budget.stopped is None and pair_compiles > 0:
        involved, suggestions = _pair_search(searcher, [p for t in candidates for p in t], pair_params,
                                             pair_compiles)
        report.update(compiles=budget.compiles, stopped=budget.stopped or "done",
                      pairs=_pair_report(suggestions, budget))
    if suggestions:
        params, hint = involved, repair_hint(suggestions)
    else:
        params = _read_params(tiers)
        hint = no_repair_hint(params, failing, report["candidates"], budget.stopped)
    return _enrich_unnamed(diagnostics, params, suggestions, hint, report)


def _pair_search(searcher: Search, candidates: list[str], pool_size: int,
                 max_compiles: int) -> tuple[list[str], list[dict]]:
    """No single change repaired: a pair of the most relevant parameters that does, within
    ``max_compiles`` more compiles. (involved, [one suggestion carrying ``with``])."""
    budget = searcher.budget
    budget.max_compiles = budget.compiles + max_compiles
    pool = pair_pool(candidates, searcher.smallest_repairing_set(), pool_size)
    pair = searcher.repairing_pair(pool)
    if pair is None:
        return [], []
    first, second = (BY_PATH[p] for p in pair)
    values = searcher.nearest_pair(first, second)
    design = searcher.design
    return list(pair), [{"param": first.path, "value": values[0], "from": design[first.path],
                         "with": [{"param": second.path, "value": values[1], "from": design[second.path]}]}]


def _pair_report(suggestions: list[dict], budget: Budget) -> str:
    if suggestions:
        return "found"
    return "budget-spent" if budget.stopped else "none-repairs"


def _read_params(tiers: list[list[str]]) -> list[str]:
    """The parameters an error with no repair lists: the nearest non-empty tier."""
    return tiers[0] or tiers[1] or tiers[2][:FALLBACK_PARAMS] or tiers[3]


def _enrich_unnamed(diagnostics, params, suggestions, hint, report) -> list[Diagnostic]:
    """Every error enriched: called only where :func:`needs_attribution` holds, so none of
    them names a parameter (asking each again would repeat the scan of its message and ctx).

    The enriched errors then name the same parameters, those of the facts added (the same for
    all, placed after each error's own facts, which name none): they are found once
    (:meth:`NamedParameters.alike`) for whoever asks next (the fuzz run's classify)."""
    params = tuple(params)  # one tuple, shared by the frozen ctx of every error
    out = [_enriched(d, params, suggestions, hint, report) if d.is_error else d for d in diagnostics]
    # where an error has some of those facts already, its own facts' order differs
    if not any(key in d.ctx for d in diagnostics if d.is_error for key in ENRICHED_KEYS):
        named_by.alike([d for d in out if d.is_error])
    return out
