"""Properties over the whole 122-parameter design space and across bodies (issue 5).

For any valid design (every parameter at its minimum, default, maximum or anywhere in range,
every select option) on any body (GarmentCode's three mean bodies, smaller and larger bodies
scaled from them within the plausible ranges):

* compiling never raises and ends within a time bound (a hang detector, not a benchmark);
* it is deterministic: the same JSON bytes and the same diagnostics twice;
* the result is a pattern that passes validation (checked again independently, and read back
  equal from its JSON), or it has an error with a registered code;
* stronger: that error names parameters (the repair search attributes the errors that name none);
* design -> normalize (to_plain / to_gc -> YAML -> read) -> the same pattern bytes;
* IR -> JSON -> IR is the identity.

The default profiles are small (20 and 8 examples, no shrinking); ``-m slow`` runs 3000
examples with shrinking. With D2GC_SAVE_REGRESSIONS=1 a failing example is written to
regressions/failing-<test>.yaml (overwritten on each failure, so after shrinking the file
holds the shrunk example); rename it, say what it shows, and keep it: every YAML file there
is replayed by the regression tests below. A file with
a ``# gap: REASON`` line is a known failure of the naming property (a strict xfail).
"""

from __future__ import annotations

import contextlib
import os
import signal
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, Phase, given, settings

from d2gc.diagnostics.codes import registry
from d2gc.pattern import gcjson
from d2gc.tools.space import INFEASIBLE, UNEXPLAINED, VALID, classify, compile_checked
from d2gc.inputs.design import Design, read_design
from d2gc.inputs.source import load_text
from d2gc.inputs.strategies import bodies, design_values

REGRESSIONS = Path(__file__).resolve().parent / "regressions"
# D2GC_VALIDITY_PROGRAM runs the properties on another library's entry program
PROGRAM = os.environ.get("D2GC_VALIDITY_PROGRAM") or None
# D2GC_SAVE_REGRESSIONS=1 writes a failing example to regressions/ (a plain run never writes)
SAVE_REGRESSIONS = os.environ.get("D2GC_SAVE_REGRESSIONS") == "1"
# CPU seconds, far above any real compile (milliseconds): only a hang reaches it. CPU time, not
# wall time, so that a machine loaded by other work cannot trip it.
TIME_BOUND_S = 20

# The default profile is small and does not shrink (shrinking a 122-parameter design through
# the whole compiler takes minutes); the slow profile shrinks, and its failures are the ones
# to keep as regressions.
_QUICK_PHASES = (Phase.explicit, Phase.reuse, Phase.generate)
_HEALTH = [HealthCheck.too_slow, HealthCheck.data_too_large]
# The default profiles are derandomized: CI runs the same examples every time, so a failure there
# reproduces; the slow profile explores.
settings.register_profile("validity-default", max_examples=20, deadline=None, database=None,
                          phases=_QUICK_PHASES, suppress_health_check=_HEALTH, derandomize=True)
settings.register_profile("validity-default-small", max_examples=8, deadline=None, database=None,
                          phases=_QUICK_PHASES, suppress_health_check=_HEALTH, derandomize=True)
settings.register_profile("validity-slow", max_examples=3000, deadline=None, suppress_health_check=_HEALTH)
DEFAULT = settings.get_profile("validity-default")
SMALL = settings.get_profile("validity-default-small")
SLOW = settings.get_profile("validity-slow")

# Errors of the geometry and of validation (geometry-error, pattern-self-intersection ...) carry
# panels and edges; the repair search (d2gc/tools/repair.py) adds the design parameters
# involved and, where one exists, the nearest value that builds.


class CompileTimeout(Exception):
    pass


@contextlib.contextmanager
def time_bound(seconds: float):
    """Raise CompileTimeout in the block after ``seconds`` of CPU time (SIGPROF: the main
    thread, POSIX)."""
    if not hasattr(signal, "setitimer"):
        yield
        return

    def alarm(signum, frame):
        raise CompileTimeout(f"compiling took more than {seconds} s")

    previous = signal.signal(signal.SIGPROF, alarm)
    signal.setitimer(signal.ITIMER_PROF, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.signal(signal.SIGPROF, previous)


def _design(values) -> Design:
    return Design(values, frozenset(values))


def _bytes(result) -> str:
    return gcjson.dumps(result.pattern) if result.pattern is not None else ""


def _diagnostics(result) -> list:
    return [d.to_json() for d in result.diagnostics]


def _save_regression(test: str, design: Design, body, problem: str) -> None:
    if not SAVE_REGRESSIONS:
        return
    REGRESSIONS.mkdir(exist_ok=True)
    document = design.to_plain(sparse=True)
    document["body"] = dict(body.to_gc()["body"])
    found = f"found by Hypothesis in the {test} property (shrunk when run with -m slow):"
    header = "".join(f"# {line}\n" for line in [found, *problem.splitlines()[:6]])
    text = header + yaml.safe_dump(document, sort_keys=False, allow_unicode=True)
    (REGRESSIONS / f"failing-{test}.yaml").write_text(text, encoding="utf-8")


def check_design(design: Design, body) -> tuple[str, object, str]:
    """The properties every design must have; returns (outcome, result, what the errors say).

    Never raises, ends within the bound, deterministic, registered codes only, and either a
    pattern that passes the independent re-check or at least one error."""
    with time_bound(TIME_BOUND_S):
        first = compile_checked(design, body, program=PROGRAM)
        second = compile_checked(design, body, program=PROGRAM)
    assert _bytes(first) == _bytes(second), "two compiles gave different JSON"
    assert _diagnostics(first) == _diagnostics(second), "two compiles gave different diagnostics"
    assert all(d.code in registry() for d in first.diagnostics)
    outcome, codes, named, reason = classify(first)
    errors = "; ".join(f"[{d.code}] {d.message} ctx={dict(d.ctx)}" for d in first.diagnostics if d.is_error)
    assert outcome in (VALID, INFEASIBLE, UNEXPLAINED), f"{outcome} {codes} {reason or ''}: {errors[:600]}"
    return outcome, first, errors


def check_named(design: Design, body) -> None:
    """The stronger property: a design that fails has an error naming design parameters."""
    outcome, _, errors = check_design(design, body)
    assert outcome in (VALID, INFEASIBLE), f"{outcome}: {errors[:600]}"


@pytest.fixture(scope="module")
def checked_library() -> None:
    """Fail at once when the library does not pass its static checks: every design would
    fail alike, and shrinking one would say nothing about the design space."""
    from d2gc.lang import modules as library
    from d2gc.pipeline import check_programs

    entry = PROGRAM or library.BUILTIN_LIBRARY / library.ENTRY_FILE
    errors = [f"{d.location.short()}: [{d.code}] {d.message}" for d in check_programs([entry]) if d.is_error]
    if errors:
        pytest.fail(f"the garment library ({entry}) does not check: " + "; ".join(errors[:3]))


def _property(test: str, check, values, body) -> None:
    design = _design(values)
    try:
        check(design, body)
    except BaseException as exc:
        _save_regression(test, design, body, f"{type(exc).__name__}: {exc}")
        raise


@DEFAULT
@given(design_values(), bodies())
def test_compiling_any_design_never_raises_hangs_or_passes_an_invalid_pattern(checked_library, values, body):
    _property("space", check_design, values, body)


@SMALL
@given(design_values(), bodies())
def test_a_design_that_fails_has_an_error_naming_its_parameters(checked_library, values, body):
    _property("naming", check_named, values, body)


@pytest.mark.slow
@SLOW
@given(design_values(), bodies())
def test_compiling_any_design_never_raises_hangs_or_passes_an_invalid_pattern_slow(checked_library, values, body):
    _property("space-slow", check_design, values, body)


@pytest.mark.slow
@SLOW
@given(design_values(), bodies())
def test_a_design_that_fails_has_an_error_naming_its_parameters_slow(checked_library, values, body):
    _property("naming-slow", check_named, values, body)


def _normalized(design: Design, fmt: str) -> Design:
    data = design.to_gc() if fmt == "garmentcode" else design.to_plain(sparse=fmt == "sparse")
    doc, problems = load_text(yaml.safe_dump(data, sort_keys=False), "<normalized>.yaml")
    assert doc is not None and not any(d.is_error for d in problems), problems
    back, problems = read_design(doc)
    assert back is not None and not any(d.is_error for d in problems), problems
    return back


def _error_codes(result) -> list[str]:
    return [d.code for d in result.diagnostics if d.is_error]


def _round_trips(values, body) -> None:
    design = _design(values)
    with time_bound(TIME_BOUND_S):
        original = compile_checked(design, body, program=PROGRAM)
        for fmt in ("plain", "sparse", "garmentcode"):
            again = compile_checked(_normalized(design, fmt), body, program=PROGRAM)
            assert _bytes(again) == _bytes(original), f"normalizing to {fmt} changed the pattern"
            # infos such as param-inactive depend on which parameters were written, not on the design
            assert _error_codes(again) == _error_codes(original), f"normalizing to {fmt} changed the errors"
    if original.pattern is not None:
        back, problems = gcjson.read_pattern(gcjson.dumps(original.pattern), name=original.pattern.name)
        assert not any(d.is_error for d in problems), problems
        assert back == original.pattern
        assert gcjson.dumps(back) == gcjson.dumps(original.pattern)


@SMALL
@given(design_values(), bodies())
def test_normalizing_a_design_keeps_its_pattern_and_json_round_trips(checked_library, values, body):
    _round_trips(values, body)


@pytest.mark.slow
@SLOW
@given(design_values(), bodies())
def test_normalizing_a_design_keeps_its_pattern_and_json_round_trips_slow(checked_library, values, body):
    _round_trips(values, body)


def test_time_bound_interrupts_a_hang():
    with pytest.raises(CompileTimeout):
        with time_bound(0.05):
            while True:  # a hang that burns CPU, as a looping compile would
                pass


def _regression_files() -> list[Path]:
    return sorted(REGRESSIONS.glob("*.yaml"))


GAP_LINE = "# gap:"


def _gap(path: Path) -> str | None:
    """A regression file's ``# gap: REASON`` line: a known failure of the naming property."""
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith(GAP_LINE):
            return line[len(GAP_LINE):].strip()
    return None


def _replayed(path: Path):
    from d2gc.inputs.body import default_body
    from d2gc.inputs.documents import check_path

    checked = check_path(str(path))
    # its values read cleanly; design-empty (an error of the design rules, which compile_checked
    # applies again) is what empty-design.yaml is there to show
    refused = [d for d in checked.diagnostics if d.is_error and d.code != "design-empty"]
    assert checked.design is not None and not refused, checked.diagnostics
    return checked.design, checked.body or default_body()


@pytest.mark.parametrize("path", _regression_files(), ids=lambda p: p.name)
def test_regressions_replay(checked_library, path):
    check_design(*_replayed(path))


def _naming_cases():
    for path in _regression_files():
        gap = _gap(path)
        marks = [pytest.mark.xfail(strict=True, reason=gap)] if gap else []
        yield pytest.param(path, marks=marks, id=path.name)


@pytest.mark.parametrize("path", list(_naming_cases()))
def test_regressions_name_their_parameters(checked_library, path):
    # strict for a file with a `# gap:` line: when the gap is closed this fails, and the line goes
    check_named(*_replayed(path))
