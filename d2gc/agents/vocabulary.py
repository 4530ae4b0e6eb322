"""The agents' vocabulary: a question and descriptive labels per design parameter.

Built from the label column of the parameter table (:mod:`d2gc.inputs.labels`) on a body: a
label measured in cm becomes the value d2gc stores for that body. From it come the questions
the agents ask, the strict answer schema (each answer one of the labels, or ``unsure``) and
the label -> value map (:mod:`d2gc.agents.questions`).

Which parameters to ask about comes from the rules that know what each garment reads (the
test behind ``param-inactive``): first the switches that decide the garment
(:func:`switches`), then :func:`active_parameters` of the design they make.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Mapping

from d2gc.inputs.body import Body
from d2gc.inputs.design import Design, iter_leaves
from d2gc.inputs.labels import LABELS, UNSURE, label_value
from d2gc.inputs.params import BY_PATH, PARAMS, Kind, Value, defaults
from d2gc.inputs.rules import parameter_read

#: asked first: the parameters that decide which garment (and which pieces) there is
STAGE_ONE: tuple[str, ...] = (
    "meta.upper", "meta.wb", "meta.bottom", "left.enable_asym", "shirt.strapless", "sleeve.sleeveless",
    "collar.component.style", "sleeve.cuff.type", "pants.cuff.type",
)
#: switches of the left half, asked once the top is known to be asymmetric
LEFT_SWITCHES: tuple[str, ...] = ("left.shirt.strapless", "left.sleeve.sleeveless", "left.sleeve.cuff.type")
KINDS = ("switch", "select", "bool", "number")


@dataclass(frozen=True)
class Label:
    """``name``: a short slug; ``value``: the parameter value it stands for; ``text``: the
    words a person uses."""

    name: str
    value: Any
    text: str


@dataclass(frozen=True)
class ParamVocabulary:
    path: str
    question: str
    labels: tuple[Label, ...]
    kind: str

    def label(self, name: str) -> Label:
        for label in self.labels:
            if label.name == name:
                return label
        raise KeyError(f"{self.path} has no label {name!r}: choose from {', '.join(self.names)}")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(label.name for label in self.labels)

    @property
    def default(self) -> Value:
        return BY_PATH[self.path].default


def switches() -> tuple[str, ...]:
    """The stage-1 parameters: garment types, asymmetry, sleeveless, strapless, collar piece, cuffs."""
    return STAGE_ONE


def _kind(path: str) -> str:
    if path in STAGE_ONE or path in LEFT_SWITCHES:
        return "switch"
    param = BY_PATH[path]
    if param.is_select:
        return "select"
    return "bool" if param.kind is Kind.BOOL else "number"


def _entry(path: str, body: Body | None) -> ParamVocabulary:
    row, param = LABELS[path], BY_PATH[path]
    labels: list[Label] = []
    for spec in row.labels:
        value = label_value(param, spec, body)
        # labels in cm may meet at a range end on an extreme body: the first one stands
        if not any(_same(value, seen.value) for seen in labels):
            labels.append(Label(spec.name, value, spec.text))
    return ParamVocabulary(path, row.question, tuple(labels), _kind(path))


def _same(a: Any, b: Any) -> bool:
    return a == b and type(a) is type(b) or (_is_number(a) and _is_number(b) and a == b)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def vocabulary(body: Body | None = None) -> Mapping[str, ParamVocabulary]:
    """Every parameter's question and labels on ``body`` (default: the mean body), by path."""
    return MappingProxyType({p.path: _entry(p.path, body) for p in PARAMS})


def value_of(path: str, label_name: str, body: Body | None = None) -> Any:
    """The value a label stands for; ``unsure`` stands for the parameter's default."""
    if label_name == UNSURE:
        return BY_PATH[path].default
    return _entry(path, body).label(label_name).value


def nearest_label(path: str, value: Any, body: Body | None = None) -> Label:
    """The label whose value is ``value`` (selects, bools) or closest to it (numbers; the first
    of equally close ones)."""
    entry = _entry(path, body)
    exact = [label for label in entry.labels if _same(label.value, value)]
    if exact or not _is_number(value):
        if not exact:
            raise KeyError(f"{path} has no label for {value!r}")
        return exact[0]
    return min(entry.labels, key=lambda label: abs(float(label.value) - float(value)))


def as_design(design: Mapping[str, Any] | Design) -> Design:
    """A :class:`Design` of a Design, a flat ``{dotted path: value}`` mapping or a nested plain
    design (``{"design": {...}}`` or its inside); parameters left out take their defaults."""
    if isinstance(design, Design):
        return design
    inside = design.get("design", design)
    flat = dict(iter_leaves(inside or {}))  # dotted keys and nested groups read alike
    known = {path: value for path, value in flat.items() if path in BY_PATH}
    return Design({**defaults(), **known}, frozenset(known))


def is_active(design: Design, path: str) -> bool:
    """Whether the garment ``design`` selects reads ``path``."""
    if path == "left.enable_asym":
        return design["meta.upper"] is not None
    return parameter_read(design, path)[0]


def active_parameters(design: Mapping[str, Any] | Design) -> tuple[str, ...]:
    """The parameters the garment a design selects reads, in the parameter table's order."""
    checked = as_design(design)
    return tuple(p.path for p in PARAMS if is_active(checked, p.path))
