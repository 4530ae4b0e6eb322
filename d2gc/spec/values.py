"""Checking one value against a parameter or a measurement: type, finiteness, range, options.

Shared by the design and body readers so that both report problems the same way.
"""

from __future__ import annotations

import difflib
import math
import re
from typing import Any, Iterable

from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.spec.params import Kind, Param, Value

_TOL = 1e-9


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
    if not is_number(value):
        return None, [make("wrong-type", f"{name} expects {expected}, got {describe(value)}", loc,
                           hint=_number_hint(value, expected, low, high, unit),
                           value=_json_value(value), expected=expected, unit=unit)]
    if not math.isfinite(value):
        return None, [make("number-not-finite", f"{name} is {value}, not a finite number", loc,
                           value=_json_value(value), min=low, max=high, unit=unit)]
    if integer and value != int(value):
        return None, [make("wrong-type", f"{name} expects a whole number, got {value!r}", loc,
                           hint=f"use {round(value)}", value=value, expected=expected, unit=unit)]
    number = int(value) if integer else value
    if (low is not None and number < low - _TOL) or (high is not None and number > high + _TOL):
        nearest = min(max(number, low), high) if low is not None and high is not None else None
        return None, [make(range_code, f"{name} = {number!r} is outside [{low}, {high}] {unit}", loc,
                           hint=f"use a value between {low} and {high} (nearest: {nearest})",
                           value=number, min=low, max=high, unit=unit, nearest=nearest)]
    return number, []


_LEADING_NUMBER = re.compile(r"^\s*([-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?)\s*[^\d\s.].*$")


def _number_hint(value: Any, expected: str, low: float | None, high: float | None, unit: str) -> str:
    """How to write the value: the usual mistakes (quotes, a unit, true/false) named."""
    span = f" from {low} to {high}" if low is not None and high is not None else ""
    if isinstance(value, str) and _looks_numeric(value):
        return f"write {value.strip()} without quotes"
    if isinstance(value, str) and _LEADING_NUMBER.match(value):
        number = _LEADING_NUMBER.match(value).group(1)
        return f"write {number} without the unit or quotes (the unit is {unit})"
    if isinstance(value, bool):
        return f"write {expected}{span}, not true/false"
    return f"write {expected}{span} ({unit})"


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
    return check_number(value, name=param.path, low=param.low, high=param.high, unit=param.unit,
                        integer=param.kind is Kind.INT, loc=loc)


def _same_option(option: Value, value: Any) -> bool:
    if is_number(option) and is_number(value):
        return math.isclose(option, value, rel_tol=0, abs_tol=_TOL)
    return type(option) is type(value) and option == value


def _check_select(param: Param, value: Any, loc: Location):
    for option in param.allowed:
        if _same_option(option, value):
            return option, []
    allowed = [o for o in param.allowed]
    return None, [make("option-not-allowed",
                       f"{param.path} = {describe(value)} is not one of {_list(allowed)}", loc,
                       hint=_select_hint(param, value), value=_json_value(value), allowed=allowed)]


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
