"""Body measurements: the 26 GarmentCode measurements, the 7 derived values, the default body.

GarmentCode drafts every garment from these numbers (centimetres and degrees). The table
gives each measurement a plausible human range: values outside it are reported, because a
pattern drafted on them is not meaningful (a negative waist, a 5 m height). The ranges
are wide on purpose: they admit small and large bodies, teenagers to very tall adults.

A body document needs only ``height``: the measurements it leaves out are estimated from
the ones it gives (``d2gc.inputs.body_estimate``) and reported as such (``body-estimated``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Mapping

from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.diagnostics.pointers import pointer_join
from d2gc.inputs.source import Document
from d2gc.inputs.value_checks import RANGE_TOLERANCE, check_number, describe, suggest


@dataclass(frozen=True, slots=True)
class Measurement:
    name: str
    unit: str
    low: float
    high: float
    description: str
    required: bool = True


def _m(name, unit, low, high, description, required=True) -> Measurement:
    return Measurement(name, unit, low, high, description, required)


MEASUREMENTS: tuple[Measurement, ...] = (
    _m("arm_length", "cm", 30, 95, "Shoulder point to wrist, along the arm."),
    _m("arm_pose_angle", "deg", 0, 90, "Angle of the body model's arms from horizontal (0 = T-pose, about 45 = A-pose); sleeves are rotated to it."),
    _m("armscye_depth", "cm", 6, 35, "Shoulder to the bottom of the armpit, measured on the back."),
    _m("back_width", "cm", 20, 100, "Back part of the bust circumference, between the side lines."),
    _m("bum_points", "cm", 5, 30, "Distance between the two fullest points of the buttocks."),
    _m("bust", "cm", 50, 200, "Bust circumference through the bust points, level with the floor."),
    _m("bust_line", "cm", 13, 50, "From the shoulder at the neck side down to the bust point, along the body."),
    _m("bust_points", "cm", 5, 40, "Distance between the two bust points."),
    _m("crotch_hip_diff", "cm", 2, 30, "Vertical distance from the hip line down to the crotch."),
    _m("head_l", "cm", 12, 40, "From the nape of the neck to the top of the head."),
    _m("height", "cm", 100, 230, "Total body height."),
    _m("hip_back_width", "cm", 20, 110, "Back part of the hip circumference, between the side lines."),
    _m("hip_inclination", "deg", -15, 40, "Slope of the side from the waist to the hips (0 = vertical)."),
    _m("hips", "cm", 50, 200, "Hip circumference through the fullest point of the buttocks, level with the floor."),
    _m("hips_line", "cm", 8, 45, "Vertical distance from the waist down to the hip line."),
    _m("leg_circ", "cm", 32, 120, "Thigh circumference at its fullest, one leg."),
    _m("neck_w", "cm", 6, 34, "Width of the base of the neck, seen from the back."),
    _m("shoulder_incl", "deg", 1, 46, "Slope of the shoulder from the neck to the shoulder point, against the horizontal."),
    _m("shoulder_w", "cm", 22, 49, "Shoulder point to shoulder point, across the back."),
    _m("underbust", "cm", 45, 190, "Circumference just below the bust."),
    _m("vert_bust_line", "cm", 15, 37, "Vertical distance from the nape down to the bust line (GarmentCode uses bust_line when it is absent).",
       required=False),
    _m("waist", "cm", 40, 200, "Waist circumference, between the ribs and the hip bones."),
    _m("waist_back_width", "cm", 15, 100, "Back part of the waist circumference, between the side lines."),
    _m("waist_line", "cm", 27, 65, "From the nape down to the waist, along the back."),
    _m("waist_over_bust_line", "cm", 20, 75, "From the neck side over the bust down to the waist, along the front."),
    _m("wrist", "cm", 8, 35, "Wrist circumference."),
)

BY_NAME: Mapping[str, Measurement] = MappingProxyType({m.name: m for m in MEASUREMENTS})


@dataclass(frozen=True, slots=True)
class Derived:
    name: str
    unit: str
    formula: str
    compute: Callable[[Mapping[str, float]], float]


def _bust_line(v: Mapping[str, float]) -> float:
    if "vert_bust_line" not in v:
        return v["bust_line"]
    return 2 / 3 * v["vert_bust_line"] + 1 / 3 * v["bust_line"]


DERIVED: tuple[Derived, ...] = (
    Derived("_waist_level", "cm", "height - head_l - waist_line",
            lambda v: v["height"] - v["head_l"] - v["waist_line"]),
    Derived("_leg_length", "cm", "_waist_level - hips_line",
            lambda v: v["height"] - v["head_l"] - v["waist_line"] - v["hips_line"]),
    Derived("_base_sleeve_balance", "cm", "shoulder_w - 2", lambda v: v["shoulder_w"] - 2),
    Derived("_bust_line", "cm", "2/3 vert_bust_line + 1/3 bust_line (bust_line without vert_bust_line)", _bust_line),
    Derived("_hip_inclination", "deg", "hip_inclination / 2", lambda v: v["hip_inclination"] / 2),
    Derived("_shoulder_incl", "deg", "shoulder_incl", lambda v: v["shoulder_incl"]),
    Derived("_armscye_depth", "cm", "armscye_depth + 2.5", lambda v: v["armscye_depth"] + 2.5),
)

DERIVED_BY_NAME: Mapping[str, Derived] = MappingProxyType({d.name: d for d in DERIVED})

# GarmentCode's mean body (assets/bodies/mean_all.yaml): the embedded default, so that no
# body file is needed to compile a design.
MEAN_ALL: Mapping[str, float] = MappingProxyType({
    "arm_length": 53.9697, "arm_pose_angle": 45.483, "armscye_depth": 12.8679,
    "back_width": 47.6761, "bum_points": 18.2342, "bust": 99.8407, "bust_line": 25.6947,
    "bust_points": 16.9463, "crotch_hip_diff": 8.81363, "head_l": 26.3262, "height": 171.99,
    "hip_back_width": 54.8237, "hip_inclination": 9.86489, "hips": 103.478, "hips_line": 23.4837,
    "leg_circ": 60.2039, "neck_w": 18.9328, "shoulder_incl": 21.6777, "shoulder_w": 36.4568,
    "underbust": 86.2455, "vert_bust_line": 21.1388, "waist": 84.3338,
    "waist_back_width": 39.1358, "waist_line": 36.8913, "waist_over_bust_line": 40.5603,
    "wrist": 16.5945,
})


@dataclass(frozen=True)
class Body:
    """A set of body measurements with its derived values; immutable."""

    measurements: Mapping[str, float]
    name: str = "mean_all"
    estimated: frozenset[str] = frozenset()  # the measurements estimated, not measured

    def __post_init__(self) -> None:
        object.__setattr__(self, "measurements", MappingProxyType(dict(self.measurements)))
        object.__setattr__(self, "estimated", frozenset(self.estimated))

    def derived(self) -> dict[str, float]:
        return {d.name: d.compute(self.measurements) for d in DERIVED}

    def __getitem__(self, name: str) -> float:
        if name in DERIVED_BY_NAME:
            return DERIVED_BY_NAME[name].compute(self.measurements)
        return self.measurements[name]

    def __contains__(self, name: object) -> bool:
        return name in self.measurements or name in DERIVED_BY_NAME

    def to_gc(self) -> dict:
        """GarmentCode's body file content (measurements only, in GarmentCode's order)."""
        ordered = {m.name: self.measurements[m.name] for m in MEASUREMENTS if m.name in self.measurements}
        return {"body": ordered}


def default_body() -> Body:
    return Body(MEAN_ALL, "mean_all")


# --- reading body documents -------------------------------------------------------------

def _back_share(part: str, whole: str, low: float, high: float
                ) -> tuple[tuple[str, ...], Callable[[Mapping[str, float]], bool], str]:
    """A rule: the back part of a girth, between the side lines, is ``low``..``high`` of it (a
    part as large as the whole is the part-of-whole rule's, reported once)."""
    return ((part, whole), lambda v: v[part] >= v[whole] or low * v[whole] <= v[part] <= high * v[whole],
            f"{part} must be {low:.0%} to {high:.0%} of {whole} (the back part is about half of it)")


_CONSISTENCY: tuple[tuple[tuple[str, ...], Callable[[Mapping[str, float]], bool], str], ...] = (
    (("waist_back_width", "waist"), lambda v: v["waist_back_width"] < v["waist"],
     "waist_back_width must be smaller than the whole waist"),
    (("hip_back_width", "hips"), lambda v: v["hip_back_width"] < v["hips"],
     "hip_back_width must be smaller than the whole hip circumference"),
    (("back_width", "bust"), lambda v: v["back_width"] < v["bust"],
     "back_width must be smaller than the whole bust circumference"),
    # every body of GarmentCode's data has the back 46 to 54 % of each girth; the drafts split each
    # girth at the side lines, and with one side far narrower than the other the armhole corners,
    # the waistband and the darts have no room (bench/body_range_sweep.py finds where)
    _back_share("back_width", "bust", 0.36, 0.64),
    _back_share("hip_back_width", "hips", 0.40, 0.60),
    _back_share("waist_back_width", "waist", 0.36, 0.64),
    (("neck_w", "shoulder_w"), lambda v: v["neck_w"] < v["shoulder_w"],
     "the neck must be narrower than the shoulders"),
    (("underbust", "bust"), lambda v: v["underbust"] < v["bust"],
     "underbust must be smaller than the bust circumference (it is measured just below the bust)"),
    # the front length runs from the neck side over the bust, the back length straight down the
    # back: every body of GarmentCode's data has the front 3 to 5 cm longer, and the bodice's
    # side and bust darts have no room without it
    (("waist_line", "waist_over_bust_line"), lambda v: v["waist_line"] < v["waist_over_bust_line"],
     "waist_over_bust_line (the front length over the bust) must be longer than waist_line (the back length)"),
    (("height", "head_l", "waist_line", "hips_line"),
     lambda v: v["height"] - v["head_l"] - v["waist_line"] - v["hips_line"] > 20,
     "the leg length (height - head_l - waist_line - hips_line) must be more than 20 cm"),
)


#: the one measurement a body document must give: the others can be estimated from it
ANCHOR = "height"


def read_body(doc: Document, section: str = "body") -> tuple[Body | None, list[Diagnostic]]:
    """Read the ``body:`` section of a document: every measurement checked, all problems at once;
    the measurements left out are estimated from the ones given."""
    data = doc.data
    pointer = pointer_join("", section)
    if not isinstance(data, dict) or section not in data:
        return None, [make("document-kind-unknown", f"expected a top-level `{section}:` key",
                           Location(file=doc.path, line=1, column=1, pointer=""))]
    node = data[section]
    if not isinstance(node, dict):
        return None, [make("expected-mapping", f"`{section}:` should map measurement names to numbers, "
                           f"got {describe(node)}", doc.location(pointer))]
    given, problems = _read_measurements(doc, node, pointer)
    problems += _extra_top_keys(doc, section)
    problems += _missing(doc, node, pointer)
    if any(p.is_error for p in problems):
        return None, problems + _derived_given(doc, node, pointer, given)
    values, estimated, found = _completed(doc, given, pointer)
    problems += found
    problems += _derived_given(doc, node, pointer, values)
    problems += _inconsistent(doc, values, pointer, estimated)
    if any(p.is_error for p in problems):
        return None, problems
    return Body(values, name=_body_name(doc), estimated=estimated), problems


#: the measurements a body must have (or have estimated), by name
_REQUIRED: tuple[str, ...] = tuple(m.name for m in MEASUREMENTS if m.required)


def _has_required(values: Mapping[str, float]) -> bool:
    return all(map(values.__contains__, _REQUIRED))


#: per consistency rule: whether it involves required measurements only (which a body that has
#: every required one has)
_OF_REQUIRED: tuple[bool, ...] = tuple(set(names) <= set(_REQUIRED) for names, _, _ in _CONSISTENCY)


def _completed(doc: Document, given: dict[str, float], pointer: str
               ) -> tuple[dict[str, float], frozenset[str], list[Diagnostic]]:
    """All measurements: the given ones, and estimates for the rest when any required one is left out."""
    if _has_required(given):
        return given, frozenset(), []  # GarmentCode's own bodies may leave out vert_bust_line
    from d2gc.inputs.body_estimate import complete  # it builds on this module's tables

    completion = complete(given)
    names = list(completion.estimated)
    template = _template_text(completion.template)
    source = ", ".join(sorted(given)) if len(given) <= 6 else f"the {len(given)} given"
    info = make("body-estimated", f"{len(names)} body measurement{'s' * (len(names) > 1)} estimated from "
                f"{source}: {', '.join(names)}", doc.location(pointer, key=True),
                hint=f"the estimates scale GarmentCode's {template} body to the measurements given; "
                     "`d2gc body FILE --complete` prints them all: measure and add those the garment depends on",
                estimated=names, given=sorted(given), values={n: completion.values[n] for n in names},
                template=dict(completion.template))
    return dict(completion.values), frozenset(names), [info]


def _template_text(weights: Mapping[str, float]) -> str:
    if len(weights) == 1:
        return next(iter(weights))
    return "-".join(weights) + " blend (" + ", ".join(f"{round(w * 100)} %" for w in weights.values()) + ")"


def _extra_top_keys(doc: Document, section: str) -> list[Diagnostic]:
    if "design" in doc.data:  # a design file with its body: the design reader checks the top level
        return []
    return [make("unknown-key", f"unknown top-level key {key!r}", doc.location(pointer_join("", key), key=True),
                 key=key, candidates=[section], hint=f"a body file has only `{section}:` at the top")
            for key in doc.data if key != section]


def _body_name(doc: Document) -> str:
    if not doc.path:
        return "body"
    return _stem(doc.path)


@lru_cache(maxsize=1024)
def _stem(path: str) -> str:
    """``Path(path).stem``, remembered: a body file is read again and again by its name."""
    return Path(path).stem


def _read_measurements(doc: Document, node: dict, pointer: str) -> tuple[dict[str, float], list[Diagnostic]]:
    values: dict[str, float] = {}
    problems: list[Diagnostic] = []
    plausible = _PLAUSIBLE.get
    for key, value in node.items():
        bounds = plausible(key)
        # what the check keeps of a value it finds nothing to say about, without its machinery:
        # a float or an int (not a bool) within the measurement's range, its tolerance included
        # (NaN is within nothing)
        if bounds is not None and type(value) in _PLAIN_NUMBER_TYPES and bounds[0] <= value <= bounds[1]:
            values[key] = float(value)
            continue
        if key in DERIVED_BY_NAME:
            continue  # reported once all measurements are known (needs them to recompute)
        spec = BY_NAME.get(key)
        if spec is None:
            close = suggest(key, list(BY_NAME) + list(DERIVED_BY_NAME))
            problems.append(make("unknown-key", f"unknown body measurement {key!r}",
                                 doc.location(pointer_join(pointer, key), key=True), key=key, candidates=close,
                                 hint=f"did you mean {' or '.join(close)}?" if close else
                                 "see `d2gc schema body` for the 26 measurement names"))
            continue
        number, found = _checked(spec, value, _UNPLACED)
        if found:  # checked again where the value is, to place what it reports
            number, found = _checked(spec, value, doc.location(pointer_join(pointer, key)))
            problems += [_plausibility_hint(d, spec) for d in found]
        if number is not None:
            values[key] = float(number)
    return values, problems


#: a location for checking a measurement that is placed only when the check finds a problem
_UNPLACED = Location()
#: the types of number read without the check (not bool, which the check refuses)
_PLAIN_NUMBER_TYPES = (float, int)


#: measurement name -> the bounds within which :func:`_checked` finds nothing to say about a
#: float or an int (its range, with the check's tolerance)
_PLAUSIBLE: dict[str, tuple[float, float]] = {
    m.name: (m.low - RANGE_TOLERANCE, m.high + RANGE_TOLERANCE) for m in MEASUREMENTS}


def _checked(spec: Measurement, value: object, loc: Location) -> tuple[float | int | None, list[Diagnostic]]:
    return check_number(value, name=f"body.{spec.name}", low=spec.low, high=spec.high, unit=spec.unit,
                        integer=False, loc=loc, range_code="body-implausible")


def _plausibility_hint(diag: Diagnostic, spec: Measurement) -> Diagnostic:
    if diag.code != "body-implausible":
        return diag
    value = diag.ctx.get("value")
    hint = f"plausible {spec.name} is {spec.low}..{spec.high} {spec.unit}"
    if spec.unit == "cm" and isinstance(value, (int, float)) and 0 < value < spec.low / 10:
        hint += f"; {value} looks like metres ({value * 100:g} cm?)"
    # above the range it is above it in inches too (and may be an int too long to multiply)
    elif spec.unit == "cm" and isinstance(value, (int, float)) and 0 < value <= spec.high and \
            spec.low <= value * 2.54 <= spec.high:
        hint += f"; if it is in inches that is {value * 2.54:.1f} cm"
    return replace(diag, hint=hint)


def _derived_given(doc: Document, node: dict, pointer: str, values: Mapping[str, float]) -> list[Diagnostic]:
    """Derived values in the file; ``effective`` (the recomputed value) when ``values`` is complete."""
    if not any(map(DERIVED_BY_NAME.__contains__, node)):
        return []
    complete = _has_required(values)
    out = []
    for key in node:
        if key in DERIVED_BY_NAME:
            effective = DERIVED_BY_NAME[key].compute(values) if complete else None
            out.append(make("body-derived-ignored", f"{key} is derived ({DERIVED_BY_NAME[key].formula}); "
                            "the value in the file is ignored", doc.location(pointer_join(pointer, key), key=True),
                            key=key, value=node[key] if isinstance(node[key], (int, float)) else None,
                            effective=effective))
    return out


def _missing(doc: Document, node: dict, pointer: str) -> list[Diagnostic]:
    if ANCHOR in node:
        return []
    spec = BY_NAME[ANCHOR]
    return [make("body-missing-measurement", f"body measurement missing: {ANCHOR} (the other measurements "
                 "can be estimated, not this one)", doc.location(pointer, key=True), missing=[ANCHOR],
                 defaults={ANCHOR: MEAN_ALL[ANCHOR]},
                 hint=f"add `{ANCHOR}: <{spec.unit}>` ({spec.description} The mean body has {MEAN_ALL[ANCHOR]}.); "
                      "the measurements left out are estimated from it and the ones given")]


def _inconsistent(doc: Document, values: Mapping[str, float], pointer: str,
                  estimated: frozenset[str] = frozenset()) -> list[Diagnostic]:
    out = []
    complete = _has_required(values)
    for (names, holds, message), of_required in zip(_CONSISTENCY, _OF_REQUIRED):
        if ((complete and of_required) or all(n in values for n in names)) and not holds(values):
            guessed = [n for n in names if n in estimated]
            where = next((n for n in names if n not in estimated), names[0])
            text = message + (f" ({', '.join(guessed)} estimated from the measurements given)" if guessed else "")
            out.append(make("body-inconsistent", text, doc.location(pointer_join(pointer, where)),
                            hint=f"give {', '.join(guessed)} too" if guessed else None,
                            measurements=list(names), values={n: values[n] for n in names}, estimated=guessed))
    return out
