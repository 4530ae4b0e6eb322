"""Checking one value against a parameter or a measurement: type, finiteness, range, options.

Shared by the design and body readers so that both report problems the same way.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, replace
from typing import Any, Iterable

from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.inputs.params import Kind, Param, Value

#: how far beyond its bounds a number may lie and still be within them (round-off in the writing)
RANGE_TOLERANCE = 1e-9
_TOL = RANGE_TOLERANCE


def describe(value: Any) -> str:
    if isinstance(value, str):
        return repr(value) if len(value) <= 60 else repr(value[:57] + "...")
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (dict, list)):
        return "a mapping" if isinstance(value, dict) else "a list"
    return repr(value)


def spelled(value: Any) -> str:
    """A design value as a design file writes it (``null``, ``true``, ``0.45``, ``PencilSkirt``):
    how messages and prompts quote a value."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    return f"{value:g}" if isinstance(value, float) else str(value)


def _json_value(value: Any) -> Any:
    """A value as it can go into ctx (JSON-safe, short)."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, (dict, list)):
        return describe(value)
    if isinstance(value, str) and len(value) > 200:
        return value[:200]
    return value


def is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def suggest(word: str, candidates: Iterable[str], n: int = 3) -> list[str]:
    return difflib.get_close_matches(word, list(candidates), n=n, cutoff=0.6)


def check_number(
    value: Any, *, name: str, low: float | None, high: float | None, unit: str,
    integer: bool, loc: Location, range_code: str = "out-of-range",
) -> tuple[float | int | None, list[Diagnostic]]:
    """A number within [low, high]; returns the value (int for integer kinds) or None."""
    expected = "a whole number" if integer else "a number"
    bounds = Bounds(low, high, unit, integer)
    if not is_number(value):
        return None, [make("wrong-type", f"{name} expects {expected}, got {describe(value)}", loc,
                           hint=number_hint(value, bounds),
                           value=_json_value(value), expected=expected, unit=unit)]
    if isinstance(value, float) and not math.isfinite(value):  # an int is finite, however long (no float holds some)
        return None, [make("number-not-finite", f"{name} is {value}, not a finite number", loc,
                           value=_json_value(value), min=low, max=high, unit=unit)]
    if integer and value != int(value):
        return None, [make("wrong-type", f"{name} expects a whole number, got {value!r}", loc,
                           hint=bounds.offer(round(value), "a whole number"),
                           value=value, expected=expected, unit=unit)]
    number = int(value) if integer else value
    if (low is not None and number < low - _TOL) or (high is not None and number > high + _TOL):
        nearest = min(max(number, low), high) if low is not None and high is not None else None
        return None, [make(range_code, f"{name} = {number!r} is outside [{low}, {high}] {unit_text(unit)}", loc,
                           hint=f"use a value between {low} and {high} (nearest: {nearest})",
                           value=number, min=low, max=high, unit=unit, nearest=nearest)]
    return number, []


# --- how to write a value that is not a number --------------------------------------------------

#: GarmentCode's derived body values (``body._leg_length``) in the words a pattern maker uses
_DERIVED_WORDS = {
    "_leg_length": "the leg length (height - head_l - waist_line - hips_line)",
    "_waist_level": "the waist height (height - head_l - waist_line)",
    "_bust_line": "the shoulder-to-bust depth (from bust_line and vert_bust_line)",
    "_armscye_depth": "the armhole depth (armscye_depth + 2.5 cm)",
    "_shoulder_incl": "the shoulder slope",
    "_base_sleeve_balance": "the sleeve balance (shoulder_w - 2 cm)",
}
_DERIVED_REFERENCE = re.compile(r"body\.(_[a-z_]+)")


def unit_text(unit: str) -> str:
    """A parameter's unit as a person reads it: derived body values in words, not by internal name."""
    return _DERIVED_REFERENCE.sub(lambda m: _DERIVED_WORDS.get(m.group(1), m.group(1).lstrip("_").replace("_", " ")),
                                  unit)


#: lengths and angles a value may be written in, as factors to the unit d2gc reads
_LENGTH_FACTORS = {"mm": 0.1, "cm": 1.0, "m": 100.0, "in": 2.54, "inch": 2.54, "inches": 2.54, '"': 2.54}
_ANGLE_FACTORS = {"deg": 1.0, "degree": 1.0, "degrees": 1.0, "°": 1.0}
_ABSOLUTE_UNITS = {"cm": _LENGTH_FACTORS, "deg": _ANGLE_FACTORS}
_NUMBER = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
_WITH_UNIT = re.compile(rf"^\s*({_NUMBER})\s*([a-zA-Z°\"%]+)\s*$")
_DECIMAL_COMMA = re.compile(r"^\s*([-+]?\d+),(\d+)\s*$")


@dataclass(frozen=True, slots=True)
class Bounds:
    """What a value must be: its range, its unit, whole or not; checks a suggestion against them."""

    low: float | None
    high: float | None
    unit: str
    integer: bool

    @property
    def span(self) -> str:
        return f"from {self.low:g} to {self.high:g}" if self.low is not None and self.high is not None else ""

    def admits(self, number: float) -> bool:
        if self.integer and number != int(number):
            return False
        return (self.low is None or number >= self.low - _TOL) and (self.high is None or number <= self.high + _TOL)

    def offer(self, number: float, why: str, read_as: str = "") -> str:
        """``write N (why)`` when N is a value this parameter takes; otherwise what it must be.
        ``read_as`` says how N was read from what was written (``5 mm is 0.5 cm``)."""
        shown = _plain_number(number)
        if self.admits(number):
            return f"write {shown} ({why})"
        return f"{read_as or shown}, which is outside the range: {self.describe()}"

    def describe(self, *, with_unit: bool = True) -> str:
        """``write a number from 0.1 to 1.15 (fraction of ...)``."""
        kind = "a whole number" if self.integer else "a number"
        span = f" {self.span}" if self.span else ""
        unit = f" ({unit_text(self.unit)})" if with_unit else ""
        return f"write {kind}{span}{unit}"


def _plain_number(number: float) -> str:
    rounded = round(number, 6)
    return str(int(rounded)) if rounded == int(rounded) else f"{rounded:g}"


def number_hint(value: Any, bounds: Bounds) -> str:
    """How to write a value that is not a number: the usual mistakes (quotes, a decimal comma, a
    percentage, a unit, true/false) named, with a value to write only when it is one the parameter takes."""
    if isinstance(value, str):
        for reader in _STRING_READERS:
            hint = reader(value.strip(), bounds)
            if hint is not None:
                return hint
    if isinstance(value, bool):
        return f"{bounds.describe()}, not true/false"
    return bounds.describe()


def _quoted_number(text: str, bounds: Bounds) -> str | None:
    if not _looks_numeric(text):
        return None
    return bounds.offer(float(text), "without quotes", text)


def _decimal_comma(text: str, bounds: Bounds) -> str | None:
    match = _DECIMAL_COMMA.match(text)
    if match is None:
        return None
    number = float(f"{match.group(1)}.{match.group(2)}")
    return bounds.offer(number, "a decimal point, not a comma", f"{text} read as {_plain_number(number)}")


def _with_unit(text: str, bounds: Bounds) -> str | None:
    match = _WITH_UNIT.match(text)
    if match is None:
        return None
    number, written = float(match.group(1)), match.group(2)
    if written == "%":
        return _percentage(number, bounds)
    factors = _ABSOLUTE_UNITS.get(bounds.unit)
    if factors is not None and written.lower() in factors:
        converted = number * factors[written.lower()]
        read_as = f"{match.group(1)} {written} is {_plain_number(converted)} {bounds.unit}"
        why = "without the unit" if converted == number else f"{read_as}, without the unit"
        return bounds.offer(converted, why, read_as)
    if bounds.unit in _ABSOLUTE_UNITS:
        return f"the value is in {bounds.unit}, not {written}: {bounds.describe()}"
    if written.lower() in _LENGTH_FACTORS:
        return (f"the value is not in {written} but a {unit_text(bounds.unit)}: divide the {match.group(1)} "
                f"{written} by that length and {bounds.describe(with_unit=False)}")
    return f"{bounds.describe()}, without {written!r}"


def _percentage(number: float, bounds: Bounds) -> str:
    if bounds.unit in _ABSOLUTE_UNITS or bounds.unit == "count":
        return f"a percentage is not a value in {bounds.unit}: {bounds.describe()}"
    kind = unit_text(bounds.unit).split(" of ")[0]
    read_as = f"{_plain_number(number)}% as a {kind} is {_plain_number(number / 100)}"
    return bounds.offer(number / 100, f"{_plain_number(number)}% as a {kind}", read_as)


_STRING_READERS = (_quoted_number, _decimal_comma, _with_unit)


def _looks_numeric(text: str) -> bool:
    try:
        number = float(text)
    except ValueError:
        return False
    if not math.isfinite(number):  # 'nan', 'inf': a word, not a quoted number
        return False
    return True


def check_param(param: Param, value: Any, loc: Location) -> tuple[Value, list[Diagnostic]]:
    """Check a design value; returns the value to keep (the default when the value is bad)."""
    checker = _CHECKERS[param.kind]
    checked, problems = checker(param, value, loc)
    return (param.default if problems else checked), problems


def _check_bool(param: Param, value: Any, loc: Location):
    if isinstance(value, bool):
        return value, []
    hint = None
    if isinstance(value, str) and value.strip().lower() in ("true", "false", "yes", "no"):
        hint = f"write {value.strip().lower() in ('true', 'yes') and 'true' or 'false'} without quotes"
    elif is_number(value) and value in (0, 1):
        hint = f"write {'true' if value else 'false'}"
    return None, [make("wrong-type", f"{param.path} expects true or false, got {describe(value)}", loc,
                       hint=hint, value=_json_value(value), expected="true or false")]


def _check_numeric(param: Param, value: Any, loc: Location):
    number, problems = check_number(value, name=param.path, low=param.low, high=param.high, unit=param.unit,
                                    integer=param.kind is Kind.INT, loc=loc)
    return number, [_nearest_suggested(param, d) for d in problems]


def _nearest_suggested(param: Param, d: Diagnostic) -> Diagnostic:
    """An out-of-range design value's diagnostic with the nearest value in range as its suggestion."""
    if d.ctx.get("nearest") is None:
        return d
    suggestion = {"param": param.path, "value": d.ctx["nearest"], "from": d.ctx["value"]}
    return replace(d, ctx={**d.ctx, "params": [param.path], "suggestions": [suggestion]})


def _same_option(option: Value, value: Any) -> bool:
    if is_number(option) and is_number(value):
        try:
            return math.isclose(option, value, rel_tol=0, abs_tol=_TOL)
        except OverflowError:  # an int too long for a float: no option is near it
            return False
    return type(option) is type(value) and option == value


def _check_select(param: Param, value: Any, loc: Location):
    for option in param.allowed:
        if _same_option(option, value):
            return option, []
    allowed = [o for o in param.allowed]
    fix = _select_fix(param, value)
    repair = {"params": [param.path],
              "suggestions": [{"param": param.path, "value": fix[0], "from": _json_value(value)}] if fix else []}
    return None, [make("option-not-allowed",
                       f"{param.path} = {describe(value)} is not one of {_list(allowed)}", loc,
                       hint=_select_hint(param, value), value=_json_value(value), allowed=allowed, **repair)]


def _select_fix(param: Param, value: Any) -> tuple[Value] | None:
    """The option a refused select value most likely means, as a 1-tuple (the option may be
    None), or None when nothing is close: the same choices :func:`_select_hint` words."""
    if isinstance(value, str) and value.strip().lower() in ("none", "null", "~", "") and None in param.allowed:
        return (None,)
    if value is False and None in param.allowed:
        return (None,)
    names = [o for o in param.allowed if isinstance(o, str)]
    if isinstance(value, str):
        folded = {n.lower(): n for n in names}
        close = folded.get(value.lower()) or next(iter(suggest(value, names, n=1)), None)
        return (close,) if close is not None else None
    if is_number(value) and all(is_number(o) for o in param.options):
        return (min(param.options, key=lambda o: abs(o - value)),)
    return None


def _select_hint(param: Param, value: Any) -> str:
    if value is False and param.kind is Kind.SELECT_NULL:
        return "write null (not false) for none"
    if isinstance(value, str) and value.strip().lower() in ("none", "null", "~", ""):
        if param.kind is Kind.SELECT_NULL:
            return "write null (without quotes) for none"
        return f"{param.path} cannot be none; use one of {_list(param.allowed)}"
    names = [str(o) for o in param.allowed if o is not None]
    if isinstance(value, str):
        folded = {n.lower(): n for n in names}
        if value.lower() in folded:
            return f"options are case-sensitive: use {folded[value.lower()]}"
        close = suggest(value, names, n=1)
        if close:
            return f"did you mean {close[0]}?"
    if is_number(value) and all(is_number(o) for o in param.options):
        nearest = min(param.options, key=lambda o: abs(o - value))
        return f"the nearest option is {nearest}"
    return f"use one of {_list(param.allowed)}"


def _list(options: Iterable[Value]) -> str:
    return ", ".join(describe(o) if not isinstance(o, str) else o for o in options)


_CHECKERS = {
    Kind.BOOL: _check_bool,
    Kind.INT: _check_numeric,
    Kind.FLOAT: _check_numeric,
    Kind.SELECT: _check_select,
    Kind.SELECT_NULL: _check_select,
}
