"""The generated code's built-in callers (compiled.caller) against compiled._call, the evaluator's
call path they stand for: for any arguments (numbers, points, text, edges moved or not, lists of
them, lists of lists, interfaces, panels, components), any context and any kind of cost, the same
arguments handed over, the same steps charged, the same result, and the same stop."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from d2gc.diagnostics import Location
from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design
from d2gc.runtime import builtins as bi
from d2gc.runtime import compiled
from d2gc.runtime import evaluate as E
from d2gc.runtime import values as v
from d2gc.runtime.operators import Edge

_LOC = Location(file="callers.d2g", line=1)


def _edges(count: int, shift: float = 0.0) -> list[Edge]:
    return [Edge((k + shift, 0.0), (k + 1.0 + shift, 0.5)) for k in range(count)]


def _panel(name: str, count: int) -> v.Panel:
    panel = v.Panel(name=name)
    panel.edges = tuple(_edges(count))
    return panel


_PANEL = _panel("p", 3)
_COMPONENT = v.Component(name="c", children=[_PANEL, _panel("q", 4)])
_INTERFACE = v.Interface.make(_PANEL, list(_PANEL.edges))
_MOVED = _edges(3)  # edges the table has moved (an entry in current for each)
_KEPT = _edges(2, shift=10.0)  # edges it has not

_ARGUMENT = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False), st.integers(-5, 5), st.booleans(), st.none(),
    st.text(max_size=3), st.tuples(st.floats(-9, 9), st.floats(-9, 9)),
    st.sampled_from(_MOVED + _KEPT + [_INTERFACE, _PANEL, _COMPONENT, bi.REGISTRY["abs"]]),
    st.lists(st.sampled_from(_MOVED + _KEPT + [1.5, "t", (1.0, 2.0)]), max_size=4),
    st.lists(st.lists(st.sampled_from(_MOVED + [2.0]), max_size=3), max_size=3),
    st.lists(st.sampled_from([_PANEL, _INTERFACE, 3.0]), max_size=2),
)

#: costs as a registry row gives them: none, a number, one computed from the arguments (one that
#: refuses them counts nothing), a value that is neither
_COSTS = st.sampled_from([0, 1, 400, True, lambda *a: 7 * len(a), lambda x, *a: x + 1, 0.0, 2.5])

#: what the built-in gives back: a value, a whole number past the limit, a text past the limit,
#: or an error of the kinds a built-in raises for a program's values
_RESULTS = st.sampled_from(["value", "big", "long", "error", "failure"])


def _builtin(context: str, cost, outcome: str, seen: list) -> bi.Builtin:
    def impl(ctx, *args):
        seen.append((ctx.evaluator, ctx.frame, ctx.location, args))
        if outcome == "big":
            return 2 ** 70
        if outcome == "long":
            return "x" * (E.Limits().text_size + 1)
        if outcome == "error":
            raise bi.BuiltinError("refused")
        if outcome == "failure":
            raise ZeroDivisionError("zero")
        return len(args)
    return bi.Builtin("probe", (), "number", context, impl=impl, cost=cost)


def _run(call, ev, frame):
    try:
        return "returned", call(), ev.steps
    except compiled.Bail:
        return "bail", None, ev.steps
    except E.EvalAbort as abort:
        return "abort", repr(abort.diagnostic), ev.steps


def _evaluator(steps: int) -> E.Evaluator:
    ev = E.Evaluator(default_design(), default_body())
    for edge in _MOVED:
        ev.edges.current[edge.key] = Edge((edge.start[0], 1.0), (edge.end[0], 2.0), key=edge.key)
    ev.steps = steps
    return ev


@settings(max_examples=400, deadline=None)
@given(args=st.lists(_ARGUMENT, max_size=compiled.CALLER_ARITY), context=st.sampled_from(["pure", "panel"]),
       owner=st.sampled_from([None, "panel", "component"]), cost=_COSTS, outcome=_RESULTS,
       steps=st.one_of(st.just(0), st.integers(E.Limits().steps - 450, E.Limits().steps + 20)))
def test_a_caller_is_the_evaluators_call(args, context, owner, cost, outcome, steps):
    owner_value = {None: None, "panel": _panel("owner", 5), "component": v.Component(name="o")}[owner]
    frame = E.Frame(None, "panel" if owner == "panel" else "fn", owner_value)
    seen_general, seen_own = [], []
    general = _builtin(context, cost, outcome, seen_general)
    own = _builtin(context, cost, outcome, seen_own)
    ev_general, ev_own = _evaluator(steps), _evaluator(steps)
    expected = _run(lambda: compiled._call(ev_general, general, frame, _LOC, *args), ev_general, frame)
    made = compiled.caller(own, len(args))
    got = _run(lambda: made(ev_own, frame, _LOC, *args), ev_own, frame)
    assert got == expected
    assert len(seen_own) == len(seen_general)
    for (ev_a, frame_a, loc_a, args_a), (ev_b, frame_b, loc_b, args_b) in zip(seen_own, seen_general):
        assert (ev_a, frame_a, loc_a) == (ev_own, frame, _LOC) and (ev_b, frame_b, loc_b) == (ev_general, frame, _LOC)
        assert repr(args_a) == repr(args_b)  # every edge handed over at its current value in both


def test_a_caller_is_made_once_per_built_in_and_arity():
    fn = bi.REGISTRY["abs"]
    assert compiled.caller(fn, 1) is compiled.caller(fn, 1)
    assert compiled.caller(fn, 1) is not compiled.caller(fn, 2)
    assert compiled.caller(fn, compiled.CALLER_ARITY + 1) is None  # a longer call takes _call


# memo keys: the generated code's, written out, against the evaluator's _memo_key -------------

_KEY_PART = st.one_of(
    st.floats(allow_nan=False), st.sampled_from([0.0, -0.0, 1.0, 1, 0, True, False, None, "", "a"]),
    st.integers(), st.booleans(), st.text(max_size=2),
    st.tuples(st.floats(allow_nan=False), st.sampled_from([0.0, -0.0, 2, True, None])),
    st.sampled_from([[], [1.0], _MOVED[0], _PANEL, ((1.0, -0.0), "x"), ((1.0, []),)]),
)


def _written_key(arity: int):
    names = [f"x{k}" for k in range(arity)]
    lines = compiled._memo_key_lines(names, "decl_id")
    source = f"def key(decl_id, key0, {', '.join(names)}):\n" + "".join(f"    {line}\n" for line in lines) + \
        "    return key_\n"
    namespace = dict(compiled._MEMO_KEY_NAMES)
    exec(source, namespace)
    return namespace["key"]


@settings(max_examples=600, deadline=None)
@given(args=st.lists(_KEY_PART, max_size=4))
def test_the_written_memo_key_is_the_evaluators(args):
    """A key tells apart what == does not (1, 1.0 and true; 0.0 and -0.0) exactly as _memo_key
    does, and there is none where an argument is not plain data."""
    key = _written_key(len(args))(12345, (12345, ()), *args)
    expected = E._memo_key(12345, args, None)
    assert repr(key) == repr(expected)
    assert key == expected


# memoised calls: the template's (few parameters) and _fn_body's (more, or defaults) ----------

_FUNCTIONS = """
fn none_of() -> number = 2.5 * 2
fn one(flag: bool) -> bool = not flag
fn two(a: number, b: number) -> number = a * b + 1
fn pt(p: point, k: count) -> number = p.x * k
fn many(a: number, b: number, c: number, d: number, e: number, f: number) -> number = a + b + c + d + e + f
fn with_default(a: number, b: number = 3.5) -> number = a - b
fn outer(x: number) -> number = two(x, x) + none_of()
fn outermost(x: number) -> number = outer(x) + outer(x + 1)
component Garment() {
  let a = none_of() + none_of()
  let b = [one(true), one(false), one(true)]
  let c = two(1.5, 2.0) + two(1.5, 2.0) + two(0.0, 2.0) + two(-0.0, 2.0) + two(1, 2)
  let d = pt((1.0, 2.0), 3) + pt((1.0, 2.0), 3)
  let e = many(1.0, 2.0, 3.0, 4.0, 5.0, 6.0) + many(1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
  let f = with_default(1.0) + with_default(1.0, 2.0) + with_default(1.0)
  let g = outermost(2.0) + outermost(2.0) + outer(3.0)
}
"""


def test_memoised_calls_charge_the_tree_walkers_steps_and_depth(monkeypatch):
    """Functions of no parameter, of a bool, of floats (0.0 and -0.0 apart), of a point, of more
    parameters than a template takes and with a default: the same values, steps and deepest
    nesting as the tree walker, memo hits replayed included (straight-line code: a conditional
    the generated code charges whole)."""
    from d2gc.lang import modules as library
    from d2gc.pipeline import ProgramText, load_checked_text

    monkeypatch.setattr(compiled, "TRANSLATE_AT", 1)
    loaded, problems = load_checked_text(ProgramText(_FUNCTIONS), library.library_roots())
    assert loaded.entry is not None, problems
    made = []

    class Watched(E.Evaluator):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            made.append(self)

    design, body = default_design(), default_body()
    tree = Watched(design, body)
    tree_root = tree.run(loaded.entry, "Garment")
    monkeypatch.setattr(E, "Evaluator", Watched)
    root, diagnostics = compiled.evaluate_compiled(loaded.entry, design, body, "Garment")
    assert not diagnostics
    fast = made[-1]
    assert fast is not tree
    assert repr(root.members) == repr(tree_root.members)
    assert (fast.steps, fast.deepest) == (tree.steps, tree.deepest)
    assert compiled.MEMO_ARITY < 6  # "many" takes _fn_body's code, the others a template's


_MEMBERS = """
panel P(name: text) {
  let a = line((0 cm, 0 cm), (10 cm, 0 cm))
  let b = line((10 cm, 0 cm), (0 cm, 10 cm))
  let c = line((0 cm, 10 cm), (0 cm, 0 cm))
  outline([a, b, c])
  let before = a.end.x + b.start.y
  pivot_top_center()
  let after = [a.start, a.end, b.end, c.start]
}
component Garment() {
  let group = design.pencil_skirt
  let read = [group.length, group.length, design.pencil_skirt.flare, group.flare]
  let p = P("p")
  let ends = [p.a.start, p.c.end]
}
"""


def test_member_reads_of_edges_and_groups_are_the_tree_walkers(monkeypatch):
    """An edge's ends read after a pivot moved it (its current value), and the members of a design
    group passed as a value: the generated code's reads give the tree walker's values."""
    from d2gc.lang import modules as library
    from d2gc.pipeline import ProgramText, load_checked_text

    monkeypatch.setattr(compiled, "TRANSLATE_AT", 1)
    loaded, problems = load_checked_text(ProgramText(_MEMBERS), library.library_roots())
    assert loaded.entry is not None, problems
    design, body = default_design(), default_body()
    tree_root = E.Evaluator(design, body).run(loaded.entry, "Garment")
    done = compiled.evaluate_compiled(loaded.entry, design, body, "Garment")
    assert done is not None and not done[1]
    root = done[0]
    assert repr(root.members["read"]) == repr(tree_root.members["read"])
    assert repr(root.members["ends"]) == repr(tree_root.members["ends"])
    for name in ("before", "after"):
        assert repr(root.members["p"].members[name]) == repr(tree_root.members["p"].members[name])
    assert root.members["p"].members["after"][0] != (0.0, 0.0)  # the pivot moved the outline


# built-in calls with keywords: compiled._call_kw against the evaluator's call_builtin ---------

def _stop(call, ev):
    """What a call gave, a stop the tree walker then reports (a limit: Bail, or call_builtin's limit
    diagnostic) being one outcome, and the steps charged."""
    try:
        return "returned", call(), ev.steps
    except compiled.Bail:
        return "stopped", None, ev.steps
    except E.EvalAbort as abort:
        if abort.diagnostic.code in compiled.LIMIT_CODES:
            return "stopped", None, ev.steps
        return "abort", repr(abort.diagnostic), ev.steps


@settings(max_examples=400, deadline=None)
@given(args=st.lists(_ARGUMENT, max_size=3), keywords=st.dictionaries(st.sampled_from(["gap", "ruffle", "hint"]),
       _ARGUMENT, max_size=3), context=st.sampled_from(["pure", "panel"]),
       owner=st.sampled_from([None, "panel"]), cost=_COSTS, outcome=_RESULTS,
       steps=st.one_of(st.just(0), st.integers(E.Limits().steps - 450, E.Limits().steps + 20)))
def test_a_call_with_keywords_is_the_evaluators(args, keywords, context, owner, cost, outcome, steps):
    frame = E.Frame(None, "panel" if owner else "fn", _panel("owner", 5) if owner else None)
    seen_general, seen_own = [], []

    def impl_of(seen):
        inner = _builtin(context, cost, outcome, seen).impl

        def impl(ctx, *given, **named):
            seen.append(repr(sorted(named.items(), key=lambda kv: kv[0])))
            return inner(ctx, *given)
        return impl

    general = bi.Builtin("probe", (), "number", context, impl=impl_of(seen_general), cost=cost)
    own = bi.Builtin("probe", (), "number", context, impl=impl_of(seen_own), cost=cost)
    ev_general, ev_own = _evaluator(steps), _evaluator(steps)
    expected = _stop(lambda: ev_general.call_builtin(general, list(args), dict(keywords), frame, _LOC), ev_general)
    got = _stop(lambda: compiled._call_kw(ev_own, own, frame, _LOC, *args, kwargs=dict(keywords)), ev_own)
    assert got == expected
    assert [s for s in seen_own if isinstance(s, str)] == [s for s in seen_general if isinstance(s, str)]
    assert repr([s[3] for s in seen_own if isinstance(s, tuple)]) == \
        repr([s[3] for s in seen_general if isinstance(s, tuple)])
