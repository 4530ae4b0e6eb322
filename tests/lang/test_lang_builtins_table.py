"""The checker types built-in calls with the signature table it is given (d2gc.lang.prelude), not
with names it knows: arity, argument types, result rules, loop bounds and divergence all come
from the table. The runtime's registry is that table, one row per built-in."""

import pytest

from d2gc.lang.check import TYPE_NAMES, check_modules
from d2gc.lang.modules import Module
from d2gc.lang.parse import parse_program
from d2gc.lang.prelude import BOUND_RULES, Signature, parse_param
from d2gc.runtime.builtins import REGISTRY
from d2gc.runtime.builtins.registry import builtin

RESULT_RULES = {"=1", "=join", "=blend", "=elem", "none"}
SPEC_TYPES = TYPE_NAMES | {"num", "edges", "placeable"}


def _codes(text: str, table) -> list[str]:
    program, problems = parse_program(text, "table.d2g")
    assert program is not None, problems
    return [d.code for d in check_modules({"table.d2g": Module(program, "table.d2g")}, table)]


def _signature(name: str, params: list[str], result: str, **rest) -> Signature:
    return Signature(name, tuple(parse_param(p) for p in params), result, **rest)


DOUBLE = {"double": _signature("double", ["x: length"], "=1")}


def test_a_call_is_typed_with_the_given_signature():
    assert _codes("fn f(a: length) -> length = double(a)\n", DOUBLE) == []
    assert _codes("fn f(a: length) -> length = double(a, a)\n", DOUBLE) == ["wrong-arity"]
    assert _codes("fn f(a: angle) -> angle = double(a)\n", DOUBLE) == ["unit-mismatch"]


def test_a_name_missing_from_the_table_is_unknown():
    assert _codes("fn f(a: length) -> length = double(a)\n", {}) == ["unknown-name"]


def test_loop_bounds_come_from_the_signature():
    program = "fn f(n: count) -> count {\n  for i in 0..smallest(5, n) {\n    let k = i\n  }\n  return 1\n}\n"
    bounded = {"smallest": _signature("smallest", ["a: count", "b: count"], "=join", bound="least")}
    unbounded = {"smallest": _signature("smallest", ["a: count", "b: count"], "=join")}
    assert "loop-unbounded" not in _codes(program, bounded)
    assert "loop-unbounded" in _codes(program, unbounded)


def test_a_diverging_builtin_may_end_a_function():
    program = 'fn f(n: count) -> count {\n  stop("no")\n}\n'
    stop = {"stop": _signature("stop", ["message: text"], "any", diverges=True)}
    returns = {"stop": _signature("stop", ["message: text"], "any")}
    assert _codes(program, stop) == []
    assert _codes(program, returns) == ["missing-return"]


@pytest.mark.parametrize("rule, args, gives_count", [
    ("=join", "2, 3", True), ("=join", "2, 0.5", False), ("=blend", "2, 3", False), ("=1", "2, 0.5", True)])
def test_result_rules_type_unitless_numbers(rule, args, gives_count):
    table = {"pick": _signature("pick", ["a: num", "b: num"], rule)}
    assert _codes(f"fn f() -> count = pick({args})\n", table) == ([] if gives_count else ["unit-mismatch"])


def test_a_signature_refuses_an_unknown_context_or_bound_rule():
    with pytest.raises(ValueError):
        Signature("f", (), "none", context="anywhere")
    with pytest.raises(ValueError):
        Signature("f", (), "none", bound="largest")


def _known_spec(spec: str) -> bool:
    if spec.startswith("["):
        return spec.endswith("]") and _known_spec(spec[1:-1])
    return spec in SPEC_TYPES


@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_every_builtin_declares_known_types(name):
    fn = REGISTRY[name]
    assert all(_known_spec(spec) for _, spec, _ in fn.params), fn.params
    assert fn.varargs is None or _known_spec(fn.varargs), fn.varargs
    assert fn.result in RESULT_RULES or _known_spec(fn.result), fn.result
    assert fn.bound is None or fn.bound in BOUND_RULES


def test_a_builtin_name_is_registered_once():
    kept = REGISTRY["sublist"]
    with pytest.raises(ValueError, match="sublist"):
        builtin("sublist", ["xs: [any]"], "=1")(lambda ctx, xs: xs)
    assert REGISTRY["sublist"] is kept


def test_sublist_counts_a_negative_stop_from_the_end():
    """The one sublist (two modules used to register one each; the later silently replaced the other)."""
    assert REGISTRY["sublist"].impl(None, [1, 2, 3, 4], 1, -1) == [2, 3]
    assert REGISTRY["sublist"].impl(None, [1, 2, 3, 4], 0, 9) == [1, 2, 3, 4]



def test_one_spelling_of_hyphenated_groups_serves_the_checker_and_the_diagnostics():
    from d2gc.inputs.mentions import parameter_path
    from d2gc.inputs.params import PROGRAM_SPELLINGS, program_spelling
    from d2gc.lang.prelude import design_path

    path = "flare-skirt.skirt-many-panels.n_panels"
    assert program_spelling(path) == "flare_skirt.skirt_many_panels.n_panels"
    assert PROGRAM_SPELLINGS["flare_skirt.skirt_many_panels"] == "flare-skirt.skirt-many-panels"  # a group
    assert parameter_path("flare_skirt.skirt_many_panels.n_panels") == path  # diagnostics read it back
    assert design_path("flare_skirt.skirt_many_panels", "n_panels") == path  # the checker and evaluator
    assert design_path("flare-skirt", "skirt_many_panels.n_panels") == path
