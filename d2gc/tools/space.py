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
from typing import Iterable, Mapping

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
        from d2gc.tools.repair import plain_fields

        return cls(*plain_fields(design))

    def __getitem__(self, path: str) -> Value:
        self.reads.add(path)
        return self.values[path]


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


@dataclasses.dataclass(frozen=True)
class Attribution:
    """The repair step of :func:`d2gc.pipeline.compile_pattern`: errors that name no design
    parameter get the parameters involved (:func:`d2gc.tools.repair.attribute`) and, with
    ``search``, a nearby value that builds. ``limits`` bound the search (budget_s,
    max_compiles; the repair module's defaults when empty); ``reads`` is a recording design
    compiled already (its reads replace phase 1's compile)."""

    search: bool = True
    limits: Mapping = dataclasses.field(default_factory=dict)
    recorded: object | None = None

    def __call__(self, design: Design, body, result, options: dict) -> list:
        from d2gc.tools.repair import attribute, needs_attribution

        if not needs_attribution(result.diagnostics):  # as attribute() answers, without placing the reads
            return list(result.diagnostics)
        reads = self.recorded.reads if self.recorded is not None else None
        return attribute(design, body, result, search=self.search, reads=reads, **self.limits, **options)


def repair_step(mode: str | bool, limits: Mapping = REPAIR_LIMITS, recorded=None) -> Attribution | None:
    """The repair step for a mode (:func:`repair_mode`): None for ``off``."""
    from d2gc.tools.repair import FULL, OFF

    mode = repair_mode(mode)
    return None if mode == OFF else Attribution(mode == FULL, limits, recorded)


def compile_checked(design: Design, body, *, repair: str | bool = "full", **options):
    """:func:`d2gc.pipeline.compile_pattern` as the fuzzer (``bench/fuzz.py``) and the repair
    search run it: the design rules on ``body`` (an error among them, such as design-empty,
    stops there), the compiler, and the repair step with the search bounded by
    :data:`REPAIR_LIMITS`. ``options`` go to compile_design.

    ``repair`` says what happens to errors that name no parameter
    (:func:`d2gc.tools.repair.attribute`): ``full`` (or True) attributes them by experiment
    (the parameters involved and a nearby value that builds), ``attribute`` only records which
    parameters the failing declarations read (``ctx.params``, no suggestion), ``off`` (or
    False) leaves them as they are. The fuzzer's fast path is ``attribute``: the reads are
    recorded in the compile itself (same values, same output), so it costs no extra compile."""
    from d2gc.pipeline import CompileResult, compile_pattern
    from d2gc.tools.repair import ATTRIBUTE, ReadRecorder

    recorder = ReadRecorder.of(design) if repair_mode(repair) == ATTRIBUTE else None
    step = repair_step(repair, recorded=recorder)
    if step is not None:  # the step repairs the design asked for, not the recording copy
        step = _repairing(design, step)
    result = compile_pattern(recorder or design, body, repair=step, **options)
    if recorder is None or result.pattern is None:
        return result
    return CompileResult(dataclasses.replace(result.pattern, design=design), result.diagnostics)


def _repairing(design: Design, step: Attribution):
    return lambda _compiled, body, result, options: step(design, body, result, options)


def classify(result, *, revalidate: bool = True) -> tuple[str, tuple[str, ...], tuple[str, ...], str | None]:
    """(outcome, error codes, parameters named, reason) of a :class:`CompileResult`.

    * valid: a pattern, no error, and re-checking it independently (validation again, of the
      pattern as the emitters write it, and a JSON round trip that reads back equal) finds
      nothing. Without ``revalidate`` the
      validation is not run again (the result is from a compile that validated, so it would
      repeat the same check; the fuzz run re-validates a sample); the round trip always runs;
    * infeasible-with-diagnostic: errors with registered codes, at least one naming parameters;
    * error-without-parameters: errors, but none names a design parameter (or a code is not
      registered): an agent would not know what to change;
    * invalid-emitted-as-valid: reported ok, but the pattern fails the independent re-check.
    """
    from d2gc.diagnostics.codes import registry
    from d2gc.pattern import gcjson
    from d2gc.pattern.precision import emitted_pattern
    from d2gc.pattern.validate import validate_pattern
    from d2gc.tools.repair import named_by

    errors = [d for d in result.diagnostics if d.is_error]
    codes = tuple(sorted({d.code for d in errors}))
    if errors:
        named = tuple(dict.fromkeys(p for d in errors for p in named_by(d)))
        if set(codes) - set(registry()):
            return UNEXPLAINED, codes, named, "unregistered code"
        return (INFEASIBLE if named else UNEXPLAINED), codes, named, None
    pattern = result.pattern
    if pattern is None:
        return UNEXPLAINED, codes, (), "no pattern and no error"
    # the compile's verdict is on the pattern at the written precision: the re-check's too
    recheck = [d for d in validate_pattern(emitted_pattern(pattern)) if d.is_error] if revalidate else []
    if recheck:
        return INVALID_AS_VALID, tuple(sorted({d.code for d in recheck})), (), "validation fails on re-check"
    back, problems = gcjson.read_pattern(pattern_text.keep(pattern, gcjson.dumps(pattern)), name=pattern.name)
    if back != pattern or any(d.is_error for d in problems):
        return INVALID_AS_VALID, tuple(sorted({d.code for d in problems if d.is_error})), (), \
            "the JSON does not read back equal"
    return VALID, (), (), None


class _LastText:
    """The JSON text :func:`classify` wrote for its round trip, kept with its pattern (so that the
    pattern's identity is not reused while kept; patterns are frozen): the fuzz run's
    determinism check compares the bytes of that pattern without writing it again."""

    def __init__(self):
        self.pattern, self.text = None, ""

    def keep(self, pattern, text: str) -> str:
        self.pattern, self.text = pattern, text
        return text

    def __call__(self, pattern) -> str:
        """``gcjson.dumps(pattern)``: the text kept, when it is this pattern's."""
        if pattern is self.pattern:
            return self.text
        from d2gc.pattern import gcjson

        return gcjson.dumps(pattern)


#: the JSON text of a pattern (:class:`_LastText`): classify keeps it, the fuzz run reads it
pattern_text = _LastText()
