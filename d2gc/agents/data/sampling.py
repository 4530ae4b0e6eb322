"""Valid designs sampled over the whole design space, reproducible from a seed.

Design ``i`` of seed ``s`` is drawn from ``(s, i)`` alone: its garment type uniformly over the
80 non-empty (meta.upper, meta.wb, meta.bottom) triples, every other parameter the way
GarmentCode's sampler draws it (its default with the table's ``default_prob``) or anywhere in
its range, often at the ends; its body from a pool of the three GarmentCode mean bodies and
bodies scaled from them. The design is compiled on its body (the design rules, the program,
the validation; no repair) and kept only when that gives a pattern with no error. The
parameters the compile read are the design's *active* parameters: what the projector is scored
on.
"""

from __future__ import annotations

import itertools
import random
from dataclasses import dataclass
from typing import Iterable, Iterator

from d2gc.inputs.params import BY_PATH, PARAMS, Kind, Param, Value

TYPE_PARAMS = ("meta.upper", "meta.wb", "meta.bottom")
BODY_POOL = 24  # scaled bodies besides the three mean ones


@dataclass(frozen=True)
class Sample:
    index: int
    body: int  # index into body_pool(seed)
    values: dict[str, Value]
    active: frozenset[str]


def garment_types() -> list[tuple[Value, ...]]:
    combos = itertools.product(*(BY_PATH[p].allowed for p in TYPE_PARAMS))
    return [combo for combo in combos if any(combo)]


def _type_weight(garment: tuple[Value, ...]) -> float:
    # a top fails to build about twice as often as a bottom (sleeve and collar geometry): drawn
    # twice as often, so tops and dresses are not outnumbered among the valid designs
    return 2.0 if garment[0] is not None else 1.0


_TYPES = garment_types()
_TYPE_WEIGHTS = [_type_weight(t) for t in _TYPES]


def _number(param: Param, rng: random.Random) -> Value:
    roll = rng.random()
    if roll < 0.1:
        value = param.low
    elif roll < 0.2:
        value = param.high
    else:
        value = rng.uniform(param.low, param.high)
    return int(round(value)) if param.kind is Kind.INT else round(float(value), 4)


def _value(param: Param, rng: random.Random) -> Value:
    if param.default_prob is not None and rng.random() < param.default_prob * 0.75:
        return param.default
    if param.kind is Kind.BOOL:
        return rng.random() < 0.5
    if param.is_select:
        return rng.choice(param.allowed)
    return _number(param, rng)


def design_values(seed: int, index: int) -> dict[str, Value]:
    rng = random.Random(f"projector-design:{seed}:{index}")
    values = {p.path: _value(p, rng) for p in PARAMS}
    values.update(zip(TYPE_PARAMS, rng.choices(_TYPES, _TYPE_WEIGHTS)[0]))
    return values


def _scaled_body(base: dict, rng: random.Random):
    """A body scaled from a mean one, or None when it does not read back without error."""
    from d2gc.inputs.strategies import scaled_body

    return scaled_body(base, rng, (0.8, 1.25))


def body_pool(seed: int):
    """The three GarmentCode mean bodies and :data:`BODY_POOL` scaled ones, the same for a seed."""
    from d2gc.inputs.body import Body
    from d2gc.inputs.strategies import GARMENTCODE_BODIES

    pool = [Body(dict(values), name=name) for name, values in sorted(GARMENTCODE_BODIES.items())]
    rng = random.Random(f"projector-bodies:{seed}")
    while len(pool) < 3 + BODY_POOL:
        base = dict(GARMENTCODE_BODIES[rng.choice(sorted(GARMENTCODE_BODIES))])
        body = _scaled_body(base, rng)
        if body is not None:
            pool.append(body)
    return pool


def compiles(values: dict[str, Value], body) -> frozenset[str] | None:
    """The parameters the compile read, or None when the design does not build without error."""
    from d2gc.inputs.design import Design
    from d2gc.pipeline import compile_pattern
    from d2gc.tools.space import RecordingDesign

    design = RecordingDesign.of(Design(values, frozenset(values)))
    try:
        result = compile_pattern(design, body, repair=None)
    except Exception:  # a crash is a compiler bug for the fuzzer to find; here the design is skipped
        return None
    if result.pattern is None or any(d.is_error for d in result.diagnostics):
        return None
    return frozenset(design.reads)


def sample(seed: int, index: int, bodies: list) -> Sample | None:
    values = design_values(seed, index)
    body = random.Random(f"projector-body:{seed}:{index}").randrange(len(bodies))
    active = compiles(values, bodies[body])
    return None if active is None else Sample(index, body, values, active)


def samples(seed: int, indices: Iterable[int], bodies: list | None = None) -> Iterator[Sample]:
    bodies = bodies if bodies is not None else body_pool(seed)
    for index in indices:
        found = sample(seed, index, bodies)
        if found is not None:
            yield found
