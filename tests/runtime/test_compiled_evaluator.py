"""The evaluator's generated code (d2gc.runtime.compiled) against the tree walker: the same
garments, bit for bit, wherever the generated code finishes; and where it stops, evaluate() gives
what the tree walker alone gives (every diagnostic, at its place)."""

from __future__ import annotations

import glob
import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

from d2gc.inputs.body import default_body, read_body
from d2gc.inputs.design import default_design
from d2gc.inputs.documents import check_path
from d2gc.inputs.source import load_path
from d2gc.inputs.strategies import bodies, design_objects
from d2gc.lang import modules as library
from d2gc.pattern.lower import lower
from d2gc.pipeline import ProgramText, load_checked, load_checked_text
from d2gc.runtime import compiled, geometry
from d2gc.runtime import evaluate as E
from shared_data import shared_path


@pytest.fixture(autouse=True)
def _translate_at_once(monkeypatch):
    """Every declaration translated at its first call (in use, the first few calls of each are
    the tree walker's: test_declarations_not_yet_translated_run_by_the_tree_walker)."""
    monkeypatch.setattr(compiled, "TRANSLATE_AT", 1)


def _library_module():
    loaded, problems = load_checked(library.BUILTIN_LIBRARY / library.ENTRY_FILE, library.library_roots())
    assert not problems
    return loaded.entry


def _program(text: str):
    """A program's entry module, parsed. Some programs here the checker refuses (types, arity,
    unbounded loops): evaluate() still gives them a defined result, which is what is compared."""
    loaded, _ = load_checked_text(ProgramText(text), library.library_roots())
    assert loaded.entry is not None
    return loaded.entry


def _tree(module, design, body):
    """The tree walker alone: (root, diagnostics)."""
    geometry.clear_caches()
    evaluator = E.Evaluator(design, body)
    try:
        return evaluator.run(module, "Garment"), list(evaluator.reported.values())
    except E.EvalAbort as abort:
        return None, [*evaluator.reported.values(), abort.diagnostic]


def _generated(module, design, body):
    geometry.clear_caches()
    return compiled.evaluate_compiled(module, design, body, "Garment")


def _same_garment(module, design, body) -> bool:
    """The generated code gives the tree walker's garment (lowered: panels, edges, stitches,
    provenance, compared by repr, so every bit and the sign of every zero) and warnings, or
    stops where the tree walker reports an error. True where it finished."""
    tree_root, tree_diagnostics = _tree(module, design, body)
    fast = _generated(module, design, body)
    if tree_root is None:  # it stops too: the tree walker's diagnostics, or left to the tree walker
        assert fast is None or (fast[0] is None and repr(fast[1]) == repr(tree_diagnostics)), tree_diagnostics
        return False
    assert fast is not None, "the generated code stopped on a design the tree walker builds"
    root, diagnostics = fast
    assert repr(diagnostics) == repr(tree_diagnostics)
    assert repr(lower(root, "g", design, body)) == repr(lower(tree_root, "g", design, body))
    return True


def _corpus_cases(every: int):
    cases = sorted(glob.glob(str(shared_path("corpus", "*", "*", "design.yaml"))))
    return cases[::every]


def _check_case(module, design_file: str) -> bool:
    body_doc, _ = load_path(os.path.join(os.path.dirname(design_file), "body.yaml"))
    body, _ = read_body(body_doc)
    checked = check_path(design_file, body, beside=False)
    if checked.design is None or checked.compile_body is None:
        return False
    return _same_garment(module, checked.design, checked.compile_body)


# the library's garments ---------------------------------------------------------------------

def test_generated_code_builds_the_corpus_garments_of_the_tree_walker(shared):
    module = _library_module()
    cases = _corpus_cases(every=12)
    assert len(cases) > 40
    finished = sum(_check_case(module, case) for case in cases)
    assert finished > len(cases) * 3 // 4  # most corpus designs build


def test_declarations_not_yet_translated_run_by_the_tree_walker(shared, monkeypatch):
    """The generated entry calling the tree walker for every other declaration (what the first
    calls of each declaration in a process do) builds the same garments."""
    monkeypatch.setattr(compiled, "TRANSLATE_AT", 10 ** 9)
    module = _library_module()
    cases = _corpus_cases(every=30)
    assert sum(_check_case(module, case) for case in cases) > len(cases) // 2


def test_a_declaration_is_translated_at_its_translate_at_th_call(monkeypatch):
    monkeypatch.setattr(compiled, "TRANSLATE_AT", 8)
    module = _program("fn twice(x: length) -> length = 2 * x\n"
                      "component Garment() { let a = [twice(1 cm), twice(2 cm), twice(3 cm)] }")
    design, body = default_design(), default_body()
    unit = compiled.unit_of(module)
    for k in range(3):
        root, _ = _generated(module, design, body)
        assert root.members["a"] == [2.0, 4.0, 6.0]
        name = unit.names[id(module.defs["twice"])]
        assert hasattr(unit.namespace[name], "source") == (k == 2)  # 3 calls a round: the 8th in the third


def test_every_declaration_the_first_evaluation_ran_is_translated_in_the_second_however_deep(monkeypatch):
    """The tree walker counts the calls it makes, nested ones included, so the second evaluation
    of a module runs generated code only: no declaration waits for its caller's translation."""
    monkeypatch.setattr(compiled, "TRANSLATE_AT", 2)  # as in use
    module = _program("fn c(x: length) -> length = x + 1 cm\n"
                      "fn b(x: length) -> length = 2 * c(x)\n"
                      "fn a(x: length) -> length = b(x) + c(x)\n"
                      "component Inner() { let w = a(3 cm) }\n"
                      "component Garment() { let p = Inner()\n  let q = a(1 cm) }")
    design, body = default_design(), default_body()
    walked = []
    original = E.Evaluator.call_decl
    E.Evaluator.call_decl = lambda self, decl, *rest: walked.append(decl.name) or original(self, decl, *rest)
    try:
        first, _ = E.evaluate(module, design, body)
        assert sorted(set(walked)) == ["Inner", "a", "b", "c"]
        walked.clear()
        second, _ = E.evaluate(module, design, body)
    finally:
        E.Evaluator.call_decl = original
    assert walked == []
    unit = compiled.unit_of(module)
    for name in ("Inner", "a", "b", "c"):
        assert hasattr(unit.namespace[unit.names[id(module.defs[name])]], "source"), name
    assert first.members["q"] == second.members["q"] == 6.0
    assert first.children[0].members == second.children[0].members == {"w": 12.0}


@pytest.mark.slow
def test_generated_code_builds_every_corpus_garment_of_the_tree_walker(shared):
    module = _library_module()
    for case in _corpus_cases(every=1):
        _check_case(module, case)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(design=design_objects(), body=bodies())
def test_generated_code_agrees_with_the_tree_walker_on_sampled_designs(design, body):
    _same_garment(_library_module(), design, body)


def test_the_first_evaluation_of_a_module_is_the_tree_walkers_and_later_ones_generated(monkeypatch):
    module = _program("component Garment() { let x = 1.5 * 2 }")
    ran = []
    original = compiled.evaluate_compiled
    monkeypatch.setattr(compiled, "evaluate_compiled", lambda *a: ran.append(1) or original(*a))
    design, body = default_design(), default_body()
    first, _ = E.evaluate(module, design, body)
    second, _ = E.evaluate(module, design, body)
    assert ran == [1]
    assert first.members == second.members == {"x": 3.0}


def test_limits_keep_the_tree_walker_and_a_recording_design_does_not():
    module = _library_module()
    E.evaluate(module, default_design(), default_body())  # seen once: the generated code is usable
    assert E.translation_usable(module, default_design(), None)
    assert not E.translation_usable(module, default_design(), E.Limits(steps=1000))

    class Recording(type(default_design())):
        def attach_evaluator(self, evaluator):
            pass

    recording = Recording(default_design().values)
    assert E.translation_usable(module, recording, None)


# the language's semantics, one construct at a time ------------------------------------------

_SEMANTICS = {
    "arithmetic": """component Garment() {
  let a = 7 / 2
  let b = 8 / 2
  let c = 7 % 3
  let d = 0.1 + 0.2
  let e = 3 * 1 cm
  let f = -(2 - 5)
  let g = (1, 2) + (0.5 cm, 3 cm)
  let h = 2 * (1 cm, 4 cm)
  let i = (3 cm, 1 cm) / 2
  let j = "ab" + "cd"
  let k = [1, 2] + [3] * 2
  let l = 1 == 1.0
  let m = "a" < "b"
}""",
    "scopes": """fn pick(x: count) -> count {
  let y = x + 1
  if x > 2 {
    let y = 100
    let z = y + 1
  } else {
    let y = 200
  }
  return y
}
component Garment() {
  let a = pick(5)
  let b = pick(1)
  let c = 1
  for i in 0..3 {
    let c = i
  }
  let d = c
}""",
    "short circuits": """component Garment() {
  let a = false and fail("not evaluated")
  let b = true or fail("not evaluated")
  let c = if 1 > 2 then fail("not evaluated") else 3
  let d = 1 and "x"
}""",
    "grouping": """fn kind(x: any) -> text = match x {
  1 | 2 => "small"
  _ => "other"
}
component Garment() {
  let t = true
  let f = false
  let a = not (t and f)
  let b = (not t) and f
  let c = (t or f) and f
  let d = t or (f and f)
  let e = (1 == 1) == (2 == 3)
  let g = (1 < 2) == t
  let h = (if t then 1 else 2) + (if f then 10 else 20)
  let i = if (if f then t else f) then "a" else if t then "b" else "c"
  let j = (if t then f else t) == f
  let k = not (if t then f else t)
  let l = (match 2 { 1 | 2 => 5
    _ => 6 }) * 2
  let m = (kind(1) == "small") and (kind(3) == "other")
  let n = if match 3 { 3 => t
    _ => f } then (match 1 { 1 => "x"
    _ => "y" }) else "z"
  let o = not (t or t) or not f
}""",
    "matches": """fn kind(x: any) -> text = match x {
  1 => "one"
  true => "true"
  "a" => "text a"
  none => "none"
  _ => "other"
}
component Garment() {
  let a = [kind(1), kind(1.0), kind(true), kind("a"), kind(none), kind(2), kind(false)]
  match a[0] {
    "one" => { let b = 1 }
    _ => { fail("no") }
  }
}""",
    "arguments": """fn f(a: length, b: length = 2 cm, c: length = 3 cm) -> [length] = [a, b, c]
component Garment() {
  let x = f(1 cm)
  let y = f(1 cm, c: 5 cm)
  let z = f(1 cm, c: 5 cm, b: 4 cm)
  let w = f(1 cm, 9 cm, nothing: 1 cm)
}""",
    "memoised calls": """fn fib(n: count) -> count = if n < 2 then n else fib(n - 1) + fib(n - 2)
component Garment() {
  let a = fib(12)
  let b = fib(12) + fib(11)
}""",
    "design and body": """component Garment() {
  let a = design.pencil_skirt.flare
  let b = body.hips / 4
  let c = design.meta.bottom
  let d = pi
}""",
    "warnings": """fn limited(x: ratio) -> ratio {
  if x > 0.5 {
    warn("garment-hem-curve-clamped", "x = " + fmt(x, 2) + " takes effect as 0.5", "use 0.5 or less",
         [fact("param", "x"), fact("value", x), fact("effective", 0.5), none])
    return 0.5
  }
  return x
}
component Garment() {
  let a = limited(0.75)
  let b = limited(0.75) + limited(0.9)
}""",
}


@pytest.mark.parametrize("name", sorted(_SEMANTICS))
def test_generated_code_keeps_the_semantics_of_each_construct(name):
    module = _program(_SEMANTICS[name])
    design, body = default_design(), default_body()
    tree_root, tree_diagnostics = _tree(module, design, body)
    assert tree_root is not None, tree_diagnostics
    fast = _generated(module, design, body)
    assert fast is not None
    root, diagnostics = fast
    assert repr(root.members) == repr(tree_root.members)
    assert repr(diagnostics) == repr(tree_diagnostics)
    unit = compiled.unit_of(module)  # by generated code, not the tree walker it falls back to
    assert hasattr(unit.namespace[unit.names[id(module.defs["Garment"])]], "source")


def test_integer_and_float_results_stay_apart():
    module = _program(_SEMANTICS["arithmetic"])
    root, _ = _generated(module, default_design(), default_body())
    members = root.members
    assert type(members["a"]) is float and members["a"] == 3.5
    assert type(members["b"]) is int and members["b"] == 4
    assert members["d"] == 0.1 + 0.2
    assert members["l"] is True


# where the generated code stops: the tree walker's diagnostics ------------------------------

_FAILING = {
    "fail": 'component Garment() { fail("stop here") }',
    "division by zero": "fn f(x: count) -> count = 10 / x\ncomponent Garment() { let a = f(0) }",
    "missing return": "fn f(x: count) -> count {\n  if x > 1 { return 1 }\n}\ncomponent Garment() { let a = f(0) }",
    "no arm matches": 'fn f(x: text) -> count = match x { "a" => 1 }\ncomponent Garment() { let a = f("b") }',
    "depth": "fn f(x: count) -> count = if x == 0 then 0 else f(x - 1) + 1\ncomponent Garment() { let a = f(500) }",
    "steps": "fn f(x: count) -> count = x + 1\ncomponent Garment() {\n  for i in 0..100000 {\n"
             "    for j in 0..100000 { let a = f(j) }\n  }\n}",
    "number limit": "fn sq(x: count, n: count) -> count = if n == 0 then x else sq(x * x, n - 1)\n"
                    "component Garment() { let a = sq(3, 60) }",
    "index": "component Garment() { let a = [1, 2][5] }",
    # a memoised call replays the depth and the steps it took: past a limit, the tree walker runs it
    "replayed depth": "fn f(n: count) -> count = if n == 0 then 0 else f(n - 1) + 1\n"
                      "fn g(k: count) -> count = if k == 0 then f(55) else g(k - 1)\n"
                      "component Garment() {\n  let a = f(55)\n  let b = g(20)\n}",
    "replayed steps": "fn f(n: count) -> count = if n == 0 then 0 else f(n - 1) + 1\n"
                      "component Garment() {\n  for i in 0..10000 { let a = f(60) }\n}",
    "member of none": "fn f() -> any = none\ncomponent Garment() { let a = f().x }",
    "warning then failure": 'component Garment() {\n  warn("garment-hem-curve-clamped", "first", "a hint", [])\n'
                            '  fail("then this")\n}',
    # built-in calls without keywords, made by the generated code itself (compiled._call)
    "built-in refuses its value": "component Garment() {\n  let a = sqrt(0.25)\n  let b = sqrt(0 - 1)\n}",
    "built-in refuses an edge": "component Garment() {\n  let e = line((0, 0), (1, 0))\n  let a = split_at(e, 5)\n}",
    "built-in steps": "component Garment() {\n  for i in 0..100000 { let a = max(1, 2) }\n}",
    "built-in number limit": "component Garment() {\n  let a = to_count(2.5)\n  let b = to_count(1e300)\n}",
}


#: the failures the generated code reports itself, as the tree walker does (an error a built-in or
#: an evaluator method raises at a known place); the others (limits, what it does not cover) it
#: leaves to the tree walker
_REPORTED_BY_GENERATED = {"fail", "division by zero", "index", "member of none", "warning then failure",
                          "built-in refuses its value", "built-in refuses an edge"}


@pytest.mark.parametrize("name", sorted(_FAILING))
def test_where_the_generated_code_stops_evaluate_reports_as_the_tree_walker(name):
    module = _program(_FAILING[name])
    design, body = default_design(), default_body()
    fast = _generated(module, design, body)
    tree_root, tree_diagnostics = _tree(module, design, body)
    if name in _REPORTED_BY_GENERATED:
        assert fast is not None and fast[0] is None
        assert repr(fast[1]) == repr(tree_diagnostics)
    else:
        assert fast is None
    assert tree_root is None and tree_diagnostics
    first = E.evaluate(module, design, body)  # the tree walker's (the module's first evaluation)
    second = E.evaluate(module, design, body)  # the generated code's, which stops: the tree walker's
    assert first[0] is None and second[0] is None
    assert repr(first[1]) == repr(second[1]) == repr(tree_diagnostics)


def test_a_declaration_python_cannot_compile_is_left_to_the_tree_walker():
    deep = "1" + " + (1" * 300 + ")" * 300  # nested beyond what Python's parser takes
    module = _program(f"component Garment() {{ let a = {deep} }}")
    design, body = default_design(), default_body()
    tree_root, _ = _tree(module, design, body)
    assert tree_root is not None and tree_root.members["a"] == 301
    assert _generated(module, design, body) is None
    assert _generated(module, design, body) is None  # and it is not translated again
    E.evaluate(module, design, body)
    root, _ = E.evaluate(module, design, body)
    assert root.members["a"] == 301


def test_a_single_compile_neither_translates_nor_imports_the_translator():
    """A process that compiles one design (the default one builds an empty pattern: evaluated,
    lowered, reported): its one evaluation is the tree walker's."""
    import subprocess
    import sys

    script = ("import sys\n"
              "from d2gc.inputs.body import default_body\n"
              "from d2gc.inputs.design import default_design\n"
              "from d2gc.pipeline import compile_design\n"
              "result = compile_design(default_design(), default_body())\n"
              "assert result.compiled\n"
              "print('d2gc.runtime.compiled' in sys.modules)\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "False"


_REPO = Path(__file__).resolve().parents[2]
_PROGRAM_FILES = sorted([*(_REPO / "tests" / "cases" / "programs").glob("*.d2g"),
                         *(_REPO / "tests" / "library").glob("*.d2g"),
                         _REPO / "tests" / "validity" / "fixtures" / "tube_library" / "garment.d2g"])


@pytest.mark.parametrize("path", _PROGRAM_FILES, ids=lambda p: p.name)
def test_the_test_programs_evaluate_alike(path):
    """Every program the other tests compile (most made to fail one way: a limit, a run-time
    error, a geometry error, a stitch): the generated code builds what the tree walker builds,
    or stops where it reports, whatever the checker said of the program."""
    loaded, _ = load_checked(path, library.library_roots(entry=path))
    if loaded.entry is None or "Garment" not in loaded.entry.defs:
        pytest.skip("the program does not parse: nothing to evaluate")
    _same_garment(loaded.entry, default_design(), default_body())


def test_the_units_kept_are_bounded_and_each_is_its_modules():
    modules = [_program(f"component Garment() {{ let x = {k} }}") for k in range(compiled.UNITS_KEPT + 3)]
    units = [compiled.unit_of(m) for m in modules]
    assert len(compiled._UNITS) <= compiled.UNITS_KEPT
    assert compiled.unit_of(modules[-1]) is units[-1]
    assert compiled.unit_of(modules[0]) is not units[0]  # dropped, made again
    root, _ = _generated(modules[0], default_design(), default_body())
    assert root.members == {"x": 0}


# built-in calls: the steps they are charged ------------------------------------------------

_BUILT_IN_CALLS = """
panel Tri(name: text, w: length) {
  let a = (0 cm, 0 cm)
  let b = (max(w, 4 cm), 0 cm)
  let c = (0 cm, sqrt(0.25) * w)
  let e = line(a, b)
  outline([e, line(b, c), line(c, a)])
  let n = length(e) + abs(-2 cm) + len([e, e]) + to_count(2.5)
  pivot_top_center()
  let m = length(e)
  let t = text(n) + fmt(m, 3)
  interface side = iface([e])
}
component Garment() {
  let p = Tri("p", 10 cm)
  let q = Tri("q", 12 cm)
  translate(q, (1 cm, 2 cm, 3 cm))
  let k = split_at(p.e, 2 cm)
  let nested = len([[1, 2], [3, 4, 5], []])
  stitch(p.side, q.side)
}
"""


def test_built_in_calls_are_charged_the_tree_walkers_steps(monkeypatch):
    """Straight-line code (no branch the generated code charges whole): the generated code's
    step count is the tree walker's, built-in calls with numbers, points, text, edges, lists
    of them, lists of lists, panels and interfaces included (compiled._call weighs them as the
    evaluator's call_builtin), and an edge moved by a pivot is handed over at its current value."""
    made = []

    class Watched(E.Evaluator):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            made.append(self)

    module = _program(_BUILT_IN_CALLS)
    design, body = default_design(), default_body()
    tree = Watched(design, body)
    tree_root = tree.run(module, "Garment")
    monkeypatch.setattr(E, "Evaluator", Watched)
    root, diagnostics = _generated(module, design, body)
    assert not diagnostics
    assert made[-1] is not tree and made[-1].steps == tree.steps
    for name in ("p", "q"):
        assert repr(root.members[name].members) == repr(tree_root.members[name].members)
    assert repr(root.members["k"]) == repr(tree_root.members["k"])
    assert root.members["nested"] == 3 and len(root.rules) == len(tree_root.rules) == 1
    assert repr(lower(root, "g", design, body)) == repr(lower(tree_root, "g", design, body))
