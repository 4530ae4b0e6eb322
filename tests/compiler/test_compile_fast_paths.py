"""The compiler's fast paths give exactly what the plain code gives (issue 4: speed without
changing one output byte): the inlined cubic quadrature, the mirror-invariant parameter cache,
the indented JSON writer, the memoised function calls and the cached library load."""

import json
import math
import random
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from d2gc.runtime import evaluate, geometry as g
from d2gc.pattern import gcjson
from d2gc.pattern.ir import Curvature
from d2gc.pipeline import compile_design
from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design

PROGRAMS = Path(__file__).resolve().parents[1] / "cases" / "programs"


def _random_cubic(rng):
    start = (rng.uniform(-60, 60), rng.uniform(-60, 60))
    end = (rng.uniform(-60, 60), rng.uniform(-60, 60))
    curvature = Curvature.cubic((rng.uniform(-0.5, 1.5), rng.uniform(-1, 1)),
                                (rng.uniform(-0.5, 1.5), rng.uniform(-1, 1)))
    return start, end, curvature


def test_inlined_cubic_length_matches_the_generic_quadrature_bit_for_bit():
    rng = random.Random(7)
    for _ in range(300):
        ctrl = g.bezier_controls(*_random_cubic(rng))
        t1 = rng.choice([1.0, rng.random()])
        # the kernel integrates piecewise between near-cusps (geometry._cubic_cusps): so does the reference
        knots = [0.0, *(t for t in g._cubic_cusps(g._cubic_differences(ctrl)) if 0 < t < t1), t1]
        reference = sum(g._integrate(lambda t: g.norm(g.bezier_derivative(ctrl, t)), a, b, g.LENGTH_TOL)
                        for a, b in zip(knots, knots[1:]))
        g.clear_caches()
        assert g.bezier_length(ctrl, 0.0, t1) == reference
        assert math.copysign(1.0, g.bezier_length(ctrl, 0.0, t1)) == math.copysign(1.0, reference)


def test_mirrored_curves_share_arc_length_parameters_exactly():
    rng = random.Random(11)
    for _ in range(40):
        start, end, curvature = _random_cubic(rng)
        mirrored = ((-start[0], start[1]), (-end[0], end[1]),
                    Curvature(curvature.kind, tuple((u, -w) for u, w in curvature.params)))
        g.clear_caches()
        fresh = g.sample_edge(*mirrored, 10, by_length=True)
        g.clear_caches()
        g.sample_edge(start, end, curvature, 10, by_length=True)  # fills the parameter cache
        shared = g.sample_edge(*mirrored, 10, by_length=True)
        assert repr(shared) == repr(fresh)


_leaf = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), st.text())
_json_data = st.recursive(_leaf, lambda inner: st.one_of(
    st.lists(inner), st.tuples(inner, inner), st.dictionaries(st.one_of(st.text(), st.integers(), st.floats()), inner)),
    max_leaves=30)


@settings(max_examples=300, deadline=None)
@given(_json_data)
def test_indented_writer_is_json_dumps_indent_2(value):
    assert gcjson.dumps_indented(value) == json.dumps(value, indent=2)


def _summary(result):
    return [(d.code, d.message, d.location) for d in result.diagnostics]


@pytest.mark.parametrize("name", ["step_limit", "runaway_recursion"])
def test_memoised_calls_keep_limit_diagnostics_where_they_were(monkeypatch, name):
    program = PROGRAMS / f"{name}.d2g"
    memoised = compile_design(default_design(), default_body(), program=program)
    monkeypatch.setattr(evaluate, "_memo_key", lambda *args: None)
    plain = compile_design(default_design(), default_body(), program=program)
    assert _summary(memoised) == _summary(plain)
    assert memoised.diagnostics, "the program is meant to hit a limit"


def test_memoised_calls_give_the_same_pattern(monkeypatch):
    memoised = compile_design(default_design(), default_body())
    monkeypatch.setattr(evaluate, "_memo_key", lambda *args: None)
    plain = compile_design(default_design(), default_body())
    assert memoised.pattern is not None
    assert gcjson.dumps(memoised.pattern) == gcjson.dumps(plain.pattern)
    assert _summary(memoised) == _summary(plain)


def test_memo_keys_tell_apart_what_equality_does_not():
    keys = {evaluate._memo_key(1, [x], {}) for x in (1, 1.0, True, 0.0, -0.0)}
    assert len(keys) == 5
    assert evaluate._memo_key(1, [[1.0]], {}) is None  # a list is not plain data


def test_cached_library_load_sees_an_edited_file(tmp_path):
    program = tmp_path / "main.d2g"
    helper = tmp_path / "helper.d2g"
    program.write_text('import "helper.d2g" as helper\ncomponent Garment() {\n  fail(text(helper.size))\n}\n')
    helper.write_text("const size = 1\n")
    first = compile_design(default_design(), default_body(), program=program)
    helper.write_text("const size = 22\n")  # another size: the cache must not hide the edit
    second = compile_design(default_design(), default_body(), program=program)
    assert [d.message for d in first.diagnostics if d.code == "eval-failed"] == ["1"]
    assert [d.message for d in second.diagnostics if d.code == "eval-failed"] == ["22"]
