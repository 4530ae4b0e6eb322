"""Properties over the whole 122-parameter design space and across bodies (issue 5).

For any valid design (every parameter at its minimum, default, maximum or anywhere in range,
every select option) on any body (GarmentCode's three mean bodies, smaller and larger bodies
scaled from them within the plausible ranges):

* compiling never raises and ends within a time bound (a hang detector, not a benchmark);
* it is deterministic: the same JSON bytes and the same diagnostics twice;
* the result is a pattern that passes validation (checked again independently, and read back
  equal from its JSON), or it has an error with a registered code that names parameters;
* design -> normalize (to_plain / to_gc -> YAML -> read) -> the same pattern bytes;
* IR -> JSON -> IR is the identity.

The default profile is small (a few seconds); ``-m slow`` runs the slow profile. A failing
example that Hypothesis shrinks is written to regressions/shrunk-<test>.yaml (overwritten on
each failure, so the last one written is the shrunk one); rename it and keep it: every YAML
file there is replayed by test_regressions_replay.
"""

from __future__ import annotations

import contextlib
import os
import signal
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings

from d2gc.codes import registry
from d2gc.compiler import gcjson
from d2gc.space import INFEASIBLE, VALID, classify, compile_checked
from d2gc.spec.design import Design, read_design
from d2gc.spec.source import load_text
from d2gc.spec.strategies import bodies, design_values

REGRESSIONS = Path(__file__).resolve().parent / "regressions"
# D2GC_VALIDITY_PROGRAM runs the properties on another library's entry program
PROGRAM = os.environ.get("D2GC_VALIDITY_PROGRAM") or None
TIME_BOUND_S = 20  # far above any real compile (milliseconds): only a hang reaches it

settings.register_profile("validity-default", max_examples=30, deadline=None, database=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
settings.register_profile("validity-slow", max_examples=3000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
DEFAULT = settings.get_profile("validity-default")
SLOW = settings.get_profile("validity-slow")


class CompileTimeout(Exception):
    pass


@contextlib.contextmanager
def time_bound(seconds: float):
    """Raise CompileTimeout in the block after ``seconds`` (SIGALRM: the main thread, POSIX)."""
    if not hasattr(signal, "setitimer"):
        yield
        return

    def alarm(signum, frame):
        raise CompileTimeout(f"compiling took more than {seconds} s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _design(values) -> Design:
    return Design(values, frozenset(values))


def _bytes(result) -> str:
    return gcjson.dumps(result.pattern) if result.pattern is not None else ""


def _diagnostics(result) -> list:
    return [d.to_json() for d in result.diagnostics]


def _save_regression(test: str, design: Design, body, problem: str) -> None:
    REGRESSIONS.mkdir(exist_ok=True)
    document = design.to_plain(sparse=True)
    document["body"] = dict(body.to_gc()["body"])
    header = "".join(f"# {line}\n" for line in [f"shrunk by Hypothesis in {test}:", *problem.splitlines()[:6]])
    text = header + yaml.safe_dump(document, sort_keys=False, allow_unicode=True)
    (REGRESSIONS / f"shrunk-{test}.yaml").write_text(text, encoding="utf-8")


def check_design(design: Design, body) -> tuple[str, object]:
    """The space properties for one design and body; returns (outcome, result)."""
    with time_bound(TIME_BOUND_S):
        first = compile_checked(design, body, program=PROGRAM)
        second = compile_checked(design, body, program=PROGRAM)
    assert _bytes(first) == _bytes(second), "two compiles gave different JSON"
    assert _diagnostics(first) == _diagnostics(second), "two compiles gave different diagnostics"
    assert all(d.code in registry() for d in first.diagnostics)
    outcome, codes, named, reason = classify(first)
    errors = [f"[{d.code}] {d.message} ctx={dict(d.ctx)}" for d in first.diagnostics if d.is_error][:3]
    assert outcome in (VALID, INFEASIBLE), f"{outcome} {codes} {reason or ''}: {errors}"
    return outcome, first


@pytest.fixture(scope="module")
def checked_library() -> None:
    """Fail at once when the library does not pass its static checks: every design would
    fail alike, and shrinking one would say nothing about the design space."""
    from d2gc.compiler import library
    from d2gc.compiler.pipeline import check_programs

    entry = PROGRAM or library.BUILTIN_LIBRARY / library.ENTRY_FILE
    errors = [f"{d.location.short()}: [{d.code}] {d.message}" for d in check_programs([entry]) if d.is_error]
    if errors:
        pytest.fail(f"the garment library ({entry}) does not check: " + "; ".join(errors[:3]))


def _property(test: str, values, body) -> None:
    design = _design(values)
    try:
        check_design(design, body)
    except BaseException as exc:
        _save_regression(test, design, body, f"{type(exc).__name__}: {exc}")
        raise


@DEFAULT
@given(design_values(), bodies())
def test_any_design_compiles_to_a_valid_pattern_or_a_named_infeasibility(checked_library, values, body):
    _property("space", values, body)


@pytest.mark.slow
@SLOW
@given(design_values(), bodies())
def test_any_design_compiles_to_a_valid_pattern_or_a_named_infeasibility_slow(checked_library, values, body):
    _property("space-slow", values, body)


def _normalized(design: Design, fmt: str) -> Design:
    data = design.to_gc() if fmt == "garmentcode" else design.to_plain(sparse=fmt == "sparse")
    doc, problems = load_text(yaml.safe_dump(data, sort_keys=False), "<normalized>.yaml")
    assert doc is not None and not any(d.is_error for d in problems), problems
    back, problems = read_design(doc)
    assert back is not None and not any(d.is_error for d in problems), problems
    return back


def _round_trips(values, body) -> None:
    design = _design(values)
    with time_bound(TIME_BOUND_S):
        original = compile_checked(design, body, program=PROGRAM)
        for fmt in ("plain", "sparse", "garmentcode"):
            again = compile_checked(_normalized(design, fmt), body, program=PROGRAM)
            assert _bytes(again) == _bytes(original), f"normalizing to {fmt} changed the pattern"
            assert [d.code for d in again.diagnostics] == [d.code for d in original.diagnostics]
    if original.pattern is not None:
        back, problems = gcjson.read_pattern(gcjson.dumps(original.pattern), name=original.pattern.name)
        assert not any(d.is_error for d in problems), problems
        assert back == original.pattern
        assert gcjson.dumps(back) == gcjson.dumps(original.pattern)


@DEFAULT
@given(design_values(), bodies())
def test_normalizing_a_design_keeps_its_pattern_and_json_round_trips(checked_library, values, body):
    _round_trips(values, body)


@pytest.mark.slow
@SLOW
@given(design_values(), bodies())
def test_normalizing_a_design_keeps_its_pattern_and_json_round_trips_slow(checked_library, values, body):
    _round_trips(values, body)


def test_time_bound_interrupts_a_hang():
    import time

    with pytest.raises(CompileTimeout):
        with time_bound(0.05):
            time.sleep(1)


def _regression_files() -> list[Path]:
    return sorted(REGRESSIONS.glob("*.yaml"))


@pytest.mark.parametrize("path", _regression_files(), ids=lambda p: p.name)
def test_regressions_replay(path):
    from d2gc.spec.body import default_body
    from d2gc.spec.documents import check_path

    checked = check_path(str(path))
    assert checked.design is not None and checked.ok, checked.diagnostics
    check_design(checked.design, checked.body or default_body())
