"""The design space as the validity tools see it: corners, garment types, and named parameters.

Shared by ``d2gc lint`` (corners of the space), ``d2gc stats`` (garment types), the property
tests and ``bench/fuzz.py`` (which parameters an infeasibility names). The checked compile that
the fuzzer and the repair search run (:func:`compile_checked`: design rules, compiler, repair
hints) and the outcome classes of a compile (:func:`classify`) are here too.

* The *corners* of a parameter are its minimum and maximum (numbers), both values (bools)
  and every option, ``null`` included where allowed (selects).
* A *garment type* is the triple (meta.upper, meta.wb, meta.bottom).
* The parameters a diagnostic *names* are the design parameters found in its ``ctx`` (under
  any key, in any nested value: ``param``, ``params``, ``path`` ...) or written in its message
  (``skirt.length``, ``design.skirt.length``, ``flare_skirt.r`` ...).
"""

from __future__ import annotations

import dataclasses
import itertools
import re
from typing import Any, Iterable, Mapping

from d2gc.diagnostics import Diagnostic
from d2gc.inputs.design import Design
from d2gc.inputs.params import BY_PATH, Kind, Param, Value

GARMENT_TYPE_PARAMS: tuple[str, ...] = ("meta.upper", "meta.wb", "meta.bottom")


def corner_values(param: Param) -> tuple[Value, ...]:
    """The parameter's corners, in a stable order."""
    if param.kind is Kind.BOOL:
        return (False, True)
    if param.is_select:
        return tuple(param.allowed)
    if param.kind is Kind.INT:
        return (int(param.low), int(param.high))
    return (float(param.low), float(param.high))


def garment_types() -> list[tuple[Value, ...]]:
    """Every (meta.upper, meta.wb, meta.bottom) combination, in the parameter table's order."""
    return list(itertools.product(*(BY_PATH[p].allowed for p in GARMENT_TYPE_PARAMS)))


def garment_type_of(values: Mapping[str, Value]) -> tuple[Value, ...]:
    return tuple(values[p] for p in GARMENT_TYPE_PARAMS)


def garment_type_label(garment_type: Iterable[Value]) -> str:
    """``FittedShirt+StraightWB+Skirt2``; a missing part is ``-`` (``-+-+Pants``)."""
    return "+".join("-" if part is None else str(part) for part in garment_type)


class RecordingDesign(Design):
    """A design that remembers which parameters were read (``reads``), for the corner sweep."""

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "reads", set())

    @classmethod
    def of(cls, design: Design) -> "RecordingDesign":
        return cls(design.values, design.given, design.pointers, design.source_format)

    def __getitem__(self, path: str) -> Value:
        self.reads.add(path)
        return self.values[path]


def _path_forms() -> dict[str, str]:
    forms = {}
    for path in BY_PATH:
        forms[path] = path
        forms[path.replace("-", "_")] = path  # how garment programs spell flare-skirt
    return forms


_FORMS = _path_forms()
_MENTION = re.compile(r"(?<![\w.-])(?:design\.)?(" + "|".join(
    re.escape(form) for form in sorted(_FORMS, key=len, reverse=True)) + r")(?![\w-])")


def parameter_path(written: str) -> str | None:
    """A parameter's path as a program may write it (``flare_skirt.skirt_many_panels.n_panels``)."""
    return _FORMS.get(written)


def _mentions(text: str) -> list[str]:
    return [_FORMS[m.group(1)] for m in _MENTION.finditer(text)]


# ctx keys whose values are candidates for a misspelt name, not parameters involved
_NOT_INVOLVED = frozenset({"suggestions"})


def _ctx_strings(value: Any) -> Iterable[str]:
    if isinstance(value, str):
        yield value
    elif isinstance(value, Mapping):
        for key, inner in value.items():
            if key in _NOT_INVOLVED:
                continue
            yield str(key)
            yield from _ctx_strings(inner)
    elif isinstance(value, (list, tuple, set, frozenset)):
        for inner in value:
            yield from _ctx_strings(inner)


def named_parameters(diagnostic: Diagnostic) -> tuple[str, ...]:
    """The design parameters the diagnostic names, ctx first, then its message; no repeats."""
    found: list[str] = []
    for text in _ctx_strings(diagnostic.ctx):
        found += [_FORMS[text]] if text in _FORMS else _mentions(text)
    found += _mentions(diagnostic.message)
    pointer = diagnostic.location.pointer or ""
    if pointer.startswith("/design/"):
        dotted = pointer[len("/design/"):].removesuffix("/v").replace("/", ".")
        found += [dotted] if dotted in BY_PATH else []
    return tuple(dict.fromkeys(found))


# --- outcomes of compiling one design ------------------------------------------------------------

VALID = "valid"
INFEASIBLE = "infeasible-with-diagnostic"
UNEXPLAINED = "error-without-parameters"
INVALID_AS_VALID = "invalid-emitted-as-valid"
CRASH = "crash"
HANG = "hang"
OUTCOMES: tuple[str, ...] = (VALID, INFEASIBLE, UNEXPLAINED, INVALID_AS_VALID, CRASH, HANG)


# the repair search's bounds here: the compile count binds (deterministic, so the fuzz run's and the
# property tests' determinism checks hold); the time budget is only a safety net under load
REPAIR_LIMITS = {"budget_s": 6.0, "max_compiles": 40}


def repair_mode(repair: str | bool) -> str:
    """``full``, ``attribute`` or ``off``; ``True`` / ``False`` are ``full`` / ``off``."""
    from d2gc.tools.repair import FULL, MODES, OFF

    mode = {True: FULL, False: OFF}.get(repair, repair) if isinstance(repair, bool) else repair
    if mode not in MODES:
        raise ValueError(f"repair mode {repair!r}: choose from {', '.join(MODES)}")
    return mode


def compile_checked(design: Design, body, *, repair: str | bool = "full", **options):
    """Compile a design that reads clean, as the fuzzer (``bench/fuzz.py``) and the repair search
    do: the design rules on ``body`` first (an error among them, such as design-empty, stops
    there), then :func:`d2gc.pipeline.compile_design`; the rules' warnings are kept with
    the compiler's diagnostics. ``options`` go to compile_design.

    ``repair`` says what happens to errors that name no parameter
    (:func:`d2gc.tools.repair.attribute`): ``full`` (or True) attributes them by experiment
    (the parameters involved and a nearby value that builds), ``attribute`` only records which
    parameters the failing declarations read (one extra compile, ``ctx.params``, no
    suggestion), ``off`` (or False) leaves them as they are."""
    from d2gc.pipeline import CompileResult, compile_design
    from d2gc.tools.repair import ATTRIBUTE, FULL, ReadRecorder
    from d2gc.diagnostics import has_errors, sorted_diagnostics
    from d2gc.inputs.rules import apply_rules

    mode = repair_mode(repair)
    rules = apply_rules(Design(design.values, design.given), body)
    if has_errors(rules):
        return CompileResult(None, sorted_diagnostics(rules))
    # attribution without a search needs only the reads: they are recorded in this compile
    # (same values, same output), so attribute mode costs no extra compile
    recorder = ReadRecorder.of(design) if mode == ATTRIBUTE else None
    result = compile_design(recorder or design, body, **options)
    pattern = result.pattern if recorder is None or result.pattern is None else \
        dataclasses.replace(result.pattern, design=design)
    result = CompileResult(pattern, sorted_diagnostics(list(result.diagnostics) + rules))
    if mode in (FULL, ATTRIBUTE) and has_errors(result.diagnostics):
        from d2gc.tools.repair import attribute

        reads = recorder.reads if recorder is not None else None
        result = CompileResult(pattern, attribute(design, body, result, search=mode == FULL, reads=reads,
                                                  **REPAIR_LIMITS, **options))
    return result


def classify(result, *, revalidate: bool = True) -> tuple[str, tuple[str, ...], tuple[str, ...], str | None]:
    """(outcome, error codes, parameters named, reason) of a :class:`CompileResult`.

    * valid: a pattern, no error, and re-checking it independently (validation again, and a
      JSON round trip that reads back equal) finds nothing. Without ``revalidate`` the
      validation is not run again (the result is from a compile that validated, so it would
      repeat the same check; the fuzz run re-validates a sample); the round trip always runs;
    * infeasible-with-diagnostic: errors with registered codes, at least one naming parameters;
    * error-without-parameters: errors, but none names a design parameter (or a code is not
      registered): an agent would not know what to change;
    * invalid-emitted-as-valid: reported ok, but the pattern fails the independent re-check.
    """
    from d2gc.diagnostics.codes import registry
    from d2gc.pattern import gcjson
    from d2gc.pattern.validate import validate_pattern

    errors = [d for d in result.diagnostics if d.is_error]
    codes = tuple(sorted({d.code for d in errors}))
    if errors:
        named = tuple(dict.fromkeys(p for d in errors for p in named_parameters(d)))
        if set(codes) - set(registry()):
            return UNEXPLAINED, codes, named, "unregistered code"
        return (INFEASIBLE if named else UNEXPLAINED), codes, named, None
    pattern = result.pattern
    if pattern is None:
        return UNEXPLAINED, codes, (), "no pattern and no error"
    recheck = [d for d in validate_pattern(pattern) if d.is_error] if revalidate else []
    if recheck:
        return INVALID_AS_VALID, tuple(sorted({d.code for d in recheck})), (), "validation fails on re-check"
    back, problems = gcjson.read_pattern(gcjson.dumps(pattern), name=pattern.name)
    if back != pattern or any(d.is_error for d in problems):
        return INVALID_AS_VALID, tuple(sorted({d.code for d in problems if d.is_error})), (), \
            "the JSON does not read back equal"
    return VALID, (), (), None
