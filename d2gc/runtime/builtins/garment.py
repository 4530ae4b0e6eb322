"""Built-ins for whole-garment checks (bottoms.md §1.3, §11.3).

A garment program may find that a design it can build is one GarmentCode rejects (the total
length check). ``reject`` stops the evaluation with a registered diagnostic code of the
program's choice, a message, a hint and structured context (``fact`` entries); ``warn`` reports
a registered warning the same way and lets the evaluation go on (a value the program clamps
to keep the pattern buildable); ``fmt`` writes
numbers into messages; ``shorter_value`` proposes a smaller value of a design parameter from
the rate at which a length grows with it. Rows of the one built-in registry
(:mod:`d2gc.runtime.builtins.registry`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from d2gc.diagnostics.codes import registry
from d2gc.runtime.builtins.registry import BuiltinError, builtin
from d2gc.diagnostics import Severity
from d2gc.inputs.mentions import parameter_path
from d2gc.inputs.params import BY_PATH, Kind

#: decimals kept for numbers in a diagnostic's context (0.1 µm: far below any tolerance)
_CTX_DIGITS = 4
#: decimals of a proposed parameter value (it is rounded towards the safe side)
_PROPOSAL_DIGITS = 2
_MAX_FMT_DIGITS = 6


@dataclass(frozen=True)
class Fact:
    """One named entry of a rejection's context."""

    name: str
    value: Any


def _plain(value: Any) -> Any:
    """A language value as JSON-ready context: facts become objects, numbers are rounded."""
    if isinstance(value, Fact):
        return {value.name: _plain(value.value)}
    if isinstance(value, list):
        present = [x for x in value if x is not None]
        if present and all(isinstance(x, Fact) for x in present):  # facts: an object, none left out
            return {x.name: _plain(x.value) for x in present}
        return [_plain(x) for x in value]
    if isinstance(value, bool) or value is None or isinstance(value, (str, int)):
        return value
    if isinstance(value, float):
        return round(value, _CTX_DIGITS) if math.isfinite(value) else None
    if isinstance(value, tuple):
        return [_plain(x) for x in value]
    raise BuiltinError(f"a fact's value must be a number, text, bool, none or a list of those, not {value!r}")


@builtin("fact", ["name: text", "value: any"], "any",
         doc="one named entry of a reject() context (value: number, text, bool, none, a list, or facts)")
def _fact(ctx, name, value):
    if not name:
        raise BuiltinError("a fact needs a name")
    return Fact(name, value)


@builtin("reject", ["code: text", "message: text", "hint: text = \"\"", "facts: [any] = []"], "any",
         doc="stop: the design is rejected with a registered error code, a message, a hint and "
             "context facts (none entries are left out)")
def _reject(ctx, code, message, hint="", facts=()):
    _check_code("reject", code, stops=True)
    raise ctx.evaluator.abort(code, message, ctx.location, hint=hint or None, **_context(facts))


@builtin("warn", ["code: text", "message: text", "hint: text = \"\"", "facts: [any] = []"], "any",
         doc="go on, but report a registered warning (or info) code with a message, a hint and context "
             "facts: for a value the program changes to build the design (a clamp)")
def _warn(ctx, code, message, hint="", facts=()):
    _check_code("warn", code, stops=False)
    ctx.evaluator.report(code, message, ctx.location, hint=hint or None, **_context(facts))
    return None


def _check_code(builtin_name: str, code: str, *, stops: bool) -> None:
    """A program's code must be registered, and an error exactly when the builtin stops the evaluation."""
    entry = registry().get(code)
    if entry is None:
        raise BuiltinError(f"{builtin_name}() needs a registered diagnostic code; {code!r} is not one")
    if stops and entry.severity is not Severity.ERROR:
        raise BuiltinError(f"reject() stops the evaluation, so its code must be an error; {code!r} is a "
                           f"{entry.severity.value}")
    if not stops and entry.severity is Severity.ERROR:
        raise BuiltinError(f"warn() lets the evaluation go on, so its code must be a warning or an info; "
                           f"{code!r} is an error (use reject)")


def _context(facts) -> dict:
    """reject()/warn() facts as a diagnostic's context (none entries are left out)."""
    context = {}
    for item in facts:
        if item is None:  # a fact a program leaves out (e.g. of a part the garment does not have)
            continue
        if not isinstance(item, Fact):
            raise BuiltinError("the facts must be made with fact(name, value)")
        context[item.name] = _plain(item.value)
    return context


@builtin("fmt", ["x: num", "digits: count = 1"], "text", doc="a number written with `digits` decimals")
def _fmt(ctx, x, digits=1):
    if not 0 <= digits <= _MAX_FMT_DIGITS:
        raise BuiltinError(f"fmt() writes 0 to {_MAX_FMT_DIGITS} decimals, not {digits}")
    return f"{x:.{int(digits)}f}"


def _param(path: str):
    param = BY_PATH.get(parameter_path(path))
    if param is None or param.kind not in (Kind.FLOAT, Kind.INT):
        raise BuiltinError(f"{path!r} is not a numeric design parameter")
    return param


@builtin("shorter_value", ["param: text", "rate: length", "excess: length"], "any",
         doc="the value of numeric design parameter `param` (dotted name) that takes `excess` off a "
             "length growing by `rate` per unit of it, rounded down to two decimals; none if the "
             "rate is not positive or the value falls below the parameter's range")
def _shorter_value(ctx, param, rate, excess):
    p = _param(param)
    if rate <= 0:
        return None
    current = float(ctx.evaluator.design[p.path])
    scale = 10 ** _PROPOSAL_DIGITS
    proposal = math.floor((current - excess / rate) * scale) / scale
    if p.low is not None and proposal < p.low:
        return None
    return proposal


@builtin("param_value", ["param: text"], "ratio",
         doc="the design's value of a numeric parameter given by its dotted name (for messages)")
def _param_value(ctx, param):
    return float(ctx.evaluator.design[_param(param).path])
