"""Type-based quantisation of the 122 design parameters: one token per parameter.

* bool: 0 (false) / 1 (true);
* int: the value minus the minimum (every int range has at most 61 values);
* float: 100 x the value normalised to its range, rounded (0..100: 101 levels, a 1% step);
* select: the option's index in the parameter's allowed options (``null`` last where allowed).

Every parameter shares one vocabulary of :data:`VOCAB` ids; :func:`valid_mask` says which ids
each parameter may take, so the projector's logits are masked to the valid values.
"""

from __future__ import annotations

from typing import Mapping, Sequence

from d2gc.inputs.params import PARAMS, Kind, Param, Value, defaults

FLOAT_LEVELS = 100
VOCAB = FLOAT_LEVELS + 1


def size(param: Param) -> int:
    """How many ids the parameter takes."""
    if param.kind is Kind.BOOL:
        return 2
    if param.kind is Kind.INT:
        return int(param.high) - int(param.low) + 1
    if param.kind is Kind.FLOAT:
        return FLOAT_LEVELS + 1
    return len(param.allowed)


def encode(param: Param, value: Value) -> int:
    """The id of a valid value (numbers outside the range are clamped to it)."""
    if param.kind is Kind.BOOL:
        return int(bool(value))
    if param.kind is Kind.INT:
        return min(max(int(round(value)) - int(param.low), 0), size(param) - 1)
    if param.kind is Kind.FLOAT:
        share = (float(value) - param.low) / (param.high - param.low)
        return min(max(int(round(share * FLOAT_LEVELS)), 0), FLOAT_LEVELS)
    return param.allowed.index(value)


def decode(param: Param, token: int) -> Value:
    """The value an id stands for (floats rounded to 4 decimals, inside the range)."""
    if param.kind is Kind.BOOL:
        return bool(token)
    if param.kind is Kind.INT:
        return int(param.low) + int(token)
    if param.kind is Kind.FLOAT:
        value = param.low + (param.high - param.low) * token / FLOAT_LEVELS
        return round(min(max(value, param.low), param.high), 4)
    return param.allowed[int(token)]


def encode_design(values: Mapping[str, Value], params: Sequence[Param] = PARAMS) -> list[int]:
    return [encode(p, values[p.path]) for p in params]


def decode_design(tokens: Sequence[int], params: Sequence[Param] = PARAMS) -> dict[str, Value]:
    return {p.path: decode(p, int(t)) for p, t in zip(params, tokens)}


def valid_mask(params: Sequence[Param] = PARAMS) -> list[list[bool]]:
    """``mask[i][id]``: whether parameter i may take id."""
    return [[token < size(p) for token in range(VOCAB)] for p in params]


def is_continuous(param: Param) -> bool:
    return param.kind is Kind.FLOAT


def tidy(values: Mapping[str, Value]) -> dict[str, Value]:
    """The values with every parameter the garment does not read back at its default (what a
    decoded design holds for parameters its garment has no use for is noise)."""
    from d2gc.agents.vocabulary import active_parameters

    active = set(active_parameters(values))
    base = defaults()
    return {p.path: values[p.path] if p.path in active else base[p.path] for p in PARAMS}
