"""Hypothesis strategies for designs and bodies, derived from the parameter and measurement tables.

For property tests in any part of d2gc:

  * :func:`design_values` -> ``{path: value}`` for all 122 parameters, each at its minimum,
    default, maximum or anywhere in range (every option of a select, both bools);
  * :func:`designs` -> design documents as plain data (``{"design": {...}}``) in the plain,
    sparse plain or GarmentCode format; :func:`design_objects` -> :class:`Design`;
  * :func:`bodies` -> :class:`Body`: GarmentCode's three mean bodies and consistent smaller
    and larger bodies scaled from them; :func:`body_documents` -> ``{"body": {...}}``;
  * :func:`broken_designs` -> :class:`Broken`: a valid design document with exactly one
    mutation that makes it invalid, with the pointer of the mutated place and the codes
    the mutation may be reported with.

Hypothesis is imported inside the functions, so that importing d2gc never needs it.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Callable, Mapping

from d2gc.inputs.body import BY_NAME, MEAN_ALL, MEASUREMENTS, Body
from d2gc.inputs.design import Design
from d2gc.inputs.params import BY_PATH, GROUP_PATHS, PARAMS, Kind, Param, Value
from d2gc.diagnostics.pointers import pointer_join

if TYPE_CHECKING:  # pragma: no cover
    from hypothesis.strategies import DrawFn, SearchStrategy

FORMATS = ("plain", "sparse", "garmentcode")

# GarmentCode's assets/bodies/mean_female.yaml and mean_male.yaml (MIT licence); mean_all is
# d2gc's embedded default. A test checks these against GarmentCode's own body files.
MEAN_FEMALE: Mapping[str, float] = MappingProxyType({
    "arm_length": 51.594, "arm_pose_angle": 45.487, "armscye_depth": 12.6489, "back_width": 46.1652,
    "bum_points": 17.6707, "bust": 97.4076, "bust_line": 25.5656, "bust_points": 16.212,
    "crotch_hip_diff": 7.8731, "head_l": 25.5328, "height": 166.194, "hip_back_width": 55.6788,
    "hip_inclination": 12.6783, "hips": 104.091, "hips_line": 22.6309, "leg_circ": 60.6592,
    "neck_w": 17.772, "shoulder_incl": 20.905, "shoulder_w": 34.7129, "underbust": 80.7483,
    "vert_bust_line": 20.7686, "waist": 80.3442, "waist_back_width": 37.7747, "waist_line": 35.7549,
    "waist_over_bust_line": 39.9902, "wrist": 15.8636,
})
MEAN_MALE: Mapping[str, float] = MappingProxyType({
    "arm_length": 56.8064, "arm_pose_angle": 45.4775, "armscye_depth": 13.1301, "back_width": 50.7175,
    "bum_points": 17.736, "bust": 102.787, "bust_line": 25.9217, "bust_points": 17.8195,
    "crotch_hip_diff": 9.92969, "head_l": 27.2653, "height": 178.873, "hip_back_width": 53.9145,
    "hip_inclination": 6.7451, "hips": 102.85, "hips_line": 24.4948, "leg_circ": 59.9882,
    "neck_w": 20.3361, "shoulder_incl": 22.5059, "shoulder_w": 38.5276, "underbust": 93.0277,
    "vert_bust_line": 21.5796, "waist": 89.003, "waist_back_width": 40.7068, "waist_line": 38.3492,
    "waist_over_bust_line": 41.6141, "wrist": 17.4648,
})
GARMENTCODE_BODIES: Mapping[str, Mapping[str, float]] = MappingProxyType({
    "mean_all": MEAN_ALL, "mean_female": MEAN_FEMALE, "mean_male": MEAN_MALE,
})

# How a synthetic body is scaled from a mean one: lengths by one factor, girths and the
# parts of girths by another (so a part stays smaller than its whole), angles kept.
_LENGTHS = frozenset({"arm_length", "armscye_depth", "bust_line", "crotch_hip_diff", "head_l", "height",
                      "hips_line", "vert_bust_line", "waist_line", "waist_over_bust_line", "neck_w", "shoulder_w"})
_GIRTHS = frozenset({"back_width", "bust", "hip_back_width", "hips", "leg_circ", "underbust", "waist",
                     "waist_back_width", "wrist", "bum_points", "bust_points"})
LENGTH_SCALE = (0.78, 1.22)
GIRTH_SCALE = (0.72, 1.55)


# --- valid values ------------------------------------------------------------------------

def _st():
    from hypothesis import strategies
    return strategies


def param_values(param: Param) -> "SearchStrategy[Value]":
    """One parameter's valid values: its ends and default often, anything in range otherwise."""
    st = _st()
    if param.kind is Kind.BOOL:
        return st.booleans()
    if param.is_select:
        return st.sampled_from(param.allowed)
    ends = st.sampled_from((param.low, param.default, param.high))
    if param.kind is Kind.INT:
        inside = st.integers(int(math.ceil(param.low)), int(math.floor(param.high)))
    else:
        inside = st.floats(param.low, param.high, allow_nan=False, allow_infinity=False)
    return st.one_of(ends, inside)


def design_values() -> "SearchStrategy[dict[str, Value]]":
    """``{dotted path: value}`` for all 122 parameters, every one valid on its own."""
    st = _st()
    return st.fixed_dictionaries({p.path: param_values(p) for p in PARAMS})


def _builds_something(values: Mapping[str, Value]) -> bool:
    """Not all three garment switches null: such a design is the ``design-empty`` error."""
    return any(values[path] for path in ("meta.upper", "meta.wb", "meta.bottom"))


def valid_design_values() -> "SearchStrategy[dict[str, Value]]":
    """:func:`design_values` of valid designs: each value valid and something to build."""
    return design_values().filter(_builds_something)


def design_objects() -> "SearchStrategy[Design]":
    """Valid :class:`Design` objects (every parameter marked as given)."""
    return valid_design_values().map(lambda values: Design(values, frozenset(values)))


def to_document(values: Mapping[str, Value], fmt: str) -> dict:
    """A design document in ``fmt`` (one of FORMATS) from ``{path: value}``."""
    design = Design(values, frozenset(values))
    if fmt == "garmentcode":
        return design.to_gc()
    return design.to_plain(sparse=fmt == "sparse")


def designs(fmt: str | None = None) -> "SearchStrategy[dict]":
    """Valid design documents as plain data, in ``fmt`` or, when None, any of FORMATS."""
    st = _st()
    if fmt is not None and fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r}; use one of {FORMATS}")
    formats = st.just(fmt) if fmt else st.sampled_from(FORMATS)
    return st.tuples(valid_design_values(), formats).map(lambda pair: to_document(*pair))


def _scaled(base: Mapping[str, float], lengths: float, girths: float, jitter: Mapping[str, float]) -> dict[str, float]:
    out = {}
    for name, value in base.items():
        factor = lengths if name in _LENGTHS else girths if name in _GIRTHS else 1.0
        spec = BY_NAME[name]
        scaled = value * factor * (1 + jitter.get(name, 0.0))
        out[name] = round(min(max(scaled, spec.low), spec.high), 4)
    return out


def _consistent(values: Mapping[str, float]) -> bool:
    from d2gc.inputs.body import _CONSISTENCY
    return all(holds(values) for _, holds, _ in _CONSISTENCY)


def body_measurements() -> "SearchStrategy[dict[str, float]]":
    """Measurements of a plausible, consistent body: a GarmentCode mean body or one scaled from it."""
    st = _st()
    means = st.sampled_from(sorted(GARMENTCODE_BODIES)).map(lambda name: dict(GARMENTCODE_BODIES[name]))
    jitter = st.fixed_dictionaries({m.name: st.floats(-0.03, 0.03) for m in MEASUREMENTS if m.name in _LENGTHS | _GIRTHS})
    scaled = st.builds(
        _scaled,
        st.sampled_from([GARMENTCODE_BODIES[n] for n in sorted(GARMENTCODE_BODIES)]),
        st.one_of(st.sampled_from(LENGTH_SCALE), st.floats(*LENGTH_SCALE)),
        st.one_of(st.sampled_from(GIRTH_SCALE), st.floats(*GIRTH_SCALE)),
        jitter,
    ).filter(_consistent)
    return st.one_of(means, scaled)


def bodies() -> "SearchStrategy[Body]":
    """Valid :class:`Body` objects (see :func:`body_measurements`)."""
    return body_measurements().map(lambda values: Body(values, name="hypothesis"))


def body_documents() -> "SearchStrategy[dict]":
    """Valid body documents ``{"body": {...}}`` in GarmentCode's body format."""
    return body_measurements().map(lambda values: Body(values).to_gc())


# --- broken designs ----------------------------------------------------------------------

@dataclass(frozen=True)
class Broken:
    """A design document with one mutation: where it is, what it was, how it may be reported."""

    document: dict
    pointer: str
    mutation: str
    codes: tuple[str, ...]
    path: str = ""


def _value_pointer(path: str, fmt: str) -> str:
    pointer = "/design"
    for token in path.split("."):
        pointer = pointer_join(pointer, token)
    return pointer + ("/v" if fmt == "garmentcode" else "")


def _set(document: dict, path: str, fmt: str, value: Any) -> None:
    node = document["design"]
    *groups, leaf = path.split(".")
    for g in groups:
        node = node.setdefault(g, {})
    if fmt == "garmentcode":
        node[leaf]["v"] = value
    else:
        node[leaf] = value


# Each mutation: (name, which parameters it applies to, the bad value from the param and a
# drawn number, the codes it may be reported with).
Mutation = tuple[str, Callable[[Param], bool], Callable[[Param, float], Any], Callable[[Param], tuple[str, ...]]]


def _numeric(p: Param) -> bool:
    return p.kind in (Kind.INT, Kind.FLOAT)


def _type_code(p: Param) -> tuple[str, ...]:
    return ("option-not-allowed",) if p.is_select else ("wrong-type",)


def _quoted(p: Param, _: float) -> Any:
    if p.kind is Kind.BOOL:
        return "true" if p.default else "false"
    return str(p.default if not p.is_select else p.options[0])


_VALUE_MUTATIONS: tuple[Mutation, ...] = (
    ("quoted", lambda p: not (p.is_select and all(isinstance(o, str) for o in p.options)), _quoted, _type_code),
    ("list", lambda p: True, lambda p, x: [p.default], _type_code),
    ("word", lambda p: not p.is_select, lambda p, x: "abc", _type_code),
    ("bool", lambda p: p.kind is not Kind.BOOL, lambda p, x: bool(x > 0.5), _type_code),
    ("number", lambda p: p.kind is Kind.BOOL or (p.is_select and isinstance(p.options[0], str)),
     lambda p, x: 2 + x, _type_code),
    ("above", _numeric, lambda p, x: _bump(p, p.high + 1e-6 + x * (p.high - p.low + 1)), lambda p: ("out-of-range",)),
    ("below", _numeric, lambda p, x: _bump(p, p.low - 1e-6 - x * (p.high - p.low + 1)), lambda p: ("out-of-range",)),
    ("nan", _numeric, lambda p, x: math.nan, lambda p: ("number-not-finite",)),
    ("inf", _numeric, lambda p, x: math.inf if x > 0.5 else -math.inf, lambda p: ("number-not-finite",)),
    ("fraction", lambda p: p.kind is Kind.INT, lambda p, x: p.low + 0.5, lambda p: ("wrong-type",)),
    ("bad-option", lambda p: p.is_select and isinstance(p.options[0], str),
     lambda p, x: p.options[int(x * len(p.options)) % len(p.options)].swapcase(), lambda p: ("option-not-allowed",)),
    ("number-option", lambda p: p.is_select and not isinstance(p.options[0], str),
     lambda p, x: max(p.options) + 1 + x, lambda p: ("option-not-allowed",)),
)


def _bump(p: Param, value: float) -> int | float:
    if p.kind is Kind.INT:
        return int(math.floor(value)) if value < p.low else int(math.ceil(value))
    return value


def _mutate_value(st, draw, document: dict, fmt: str, only: str | None = None) -> Broken:
    # The mutation first, then a parameter it applies to: every kind of mistake gets drawn.
    name, applies, bad, codes = draw(st.sampled_from([m for m in _VALUE_MUTATIONS if only in (None, m[0])]))
    param = draw(st.sampled_from([p for p in PARAMS if applies(p)]))
    x = draw(st.floats(0, 1))
    _set(document, param.path, fmt, bad(param, x))
    return Broken(document, _value_pointer(param.path, fmt), name, codes(param), param.path)


def _typo(st, draw, word: str) -> str:
    i = draw(st.integers(0, len(word) - 1))
    return draw(st.sampled_from((word[:i] + word[i + 1:], word[:i] + "x" + word[i:], word + "_")))


def _mutate_unknown_key(st, draw, document: dict, fmt: str) -> Broken:
    param = draw(st.sampled_from(PARAMS))
    *groups, leaf = param.path.split(".")
    node = document["design"]
    for g in groups:
        node = node.setdefault(g, {})
    new = _typo(st, draw, leaf)
    prefix = "".join(g + "." for g in groups)
    if prefix + new in BY_PATH or prefix + new in GROUP_PATHS or new in node:
        new = leaf + "_misspelt"  # the typo happened to be another real name
    node[new] = node.pop(leaf) if leaf in node else 1
    pointer = "/design" + "".join("/" + g for g in groups) + "/" + new
    return Broken(document, pointer, "unknown-key", ("unknown-key",), ".".join(groups + [new]))


def _mutate_group(st, draw, document: dict, fmt: str) -> Broken:
    group = draw(st.sampled_from(sorted(GROUP_PATHS)))
    bad = draw(st.sampled_from((None, 5, "sleeve", [1, 2])))
    *parents, last = group.split(".")
    node = document["design"]
    for g in parents:
        node = node.setdefault(g, {})
    node[last] = bad
    return Broken(document, "/design/" + group.replace(".", "/"), "group-not-mapping",
                  ("expected-mapping",), group)


def _mutate_gc_leaf(st, draw, document: dict, fmt: str) -> Broken:
    param = draw(st.sampled_from(PARAMS))
    *groups, leaf = param.path.split(".")
    node = document["design"]
    for g in groups:
        node = node[g]
    node[leaf].pop("v")
    if draw(st.booleans()):
        node[leaf]["value"] = param.default
    return Broken(document, "/design/" + param.path.replace(".", "/"), "gc-leaf-without-v",
                  ("gc-leaf-malformed",), param.path)


_STRUCTURE_MUTATIONS = {
    "unknown-key": _mutate_unknown_key,
    "group-not-mapping": _mutate_group,
    "gc-leaf-without-v": _mutate_gc_leaf,
}
MUTATIONS: tuple[str, ...] = tuple(m[0] for m in _VALUE_MUTATIONS) + tuple(_STRUCTURE_MUTATIONS)
"""The names of the mutations (``Broken.mutation``), for ``broken_designs(mutation=...)``."""


def broken_designs(fmt: str | None = None, mutation: str | None = None) -> "SearchStrategy[Broken]":
    """Valid designs with one mutation: a wrong type, a number out of range, NaN or infinity,
    a fraction for an int, a bad option, a misspelt key, a group that is not a mapping, or
    (GarmentCode format) a leaf without ``v``. ``mutation`` picks one of MUTATIONS."""
    st = _st()
    if mutation is not None and mutation not in MUTATIONS:
        raise ValueError(f"unknown mutation {mutation!r}; use one of {MUTATIONS}")
    if mutation == "gc-leaf-without-v" and fmt not in (None, "garmentcode"):
        raise ValueError("gc-leaf-without-v needs the garmentcode format")

    @st.composite
    def build(draw: "DrawFn") -> Broken:
        formats = ("garmentcode",) if mutation == "gc-leaf-without-v" else ("plain", "garmentcode")
        chosen = fmt or draw(st.sampled_from(formats))
        document = to_document(draw(design_values()), chosen)
        if mutation in _STRUCTURE_MUTATIONS:
            return _STRUCTURE_MUTATIONS[mutation](st, draw, document, chosen)
        if mutation is not None:
            return _mutate_value(st, draw, document, chosen, only=mutation)
        mutations = [_mutate_value] * 4 + [_mutate_unknown_key, _mutate_group]
        if chosen == "garmentcode":
            mutations.append(_mutate_gc_leaf)
        return draw(st.sampled_from(mutations))(st, draw, document, chosen)

    return build()


__all__ = [
    "FORMATS", "GARMENTCODE_BODIES", "MUTATIONS", "Broken", "bodies", "body_documents", "body_measurements",
    "broken_designs", "design_objects", "design_values", "designs", "param_values", "to_document",
]


def scaled_body(base: Mapping[str, float], rng: "random.Random", factor_range: tuple[float, float]) -> Body | None:
    """A body scaled from ``base`` (a mean body's measurements): every length by one factor drawn from
    ``factor_range`` with 3 % jitter each, angles kept, clamped to the plausible ranges; ``None`` when it
    does not read back without error (the sampled designs must see only bodies a user could give)."""
    import json

    from d2gc.inputs.body import read_body
    from d2gc.inputs.source import load_text

    factor = rng.uniform(*factor_range)
    values = {}
    for name, value in base.items():
        spec = BY_NAME[name]
        scale = 1.0 if spec.unit == "deg" else factor * (1 + rng.uniform(-0.03, 0.03))
        values[name] = round(min(max(value * scale, spec.low), spec.high), 4)
    document, _ = load_text(json.dumps({"body": values}), "<scaled body>.json")
    body, problems = read_body(document)
    return body if body is not None and not any(d.is_error for d in problems) else None
