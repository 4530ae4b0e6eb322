"""Designs: reading GarmentCode's and the plain format, the effective full design, writing both.

A design document has a top-level ``design:`` mapping. Inside it every parameter may be
written in either of two ways, and the two may be mixed:
  * GarmentCode's leaf ``{v: VALUE, range: [...], type: ..., default_prob: ...}``;
  * a plain value ``name: VALUE``.
Omitted parameters take their default from the parameter table, always (never sampled).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Iterator, Mapping

from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.inputs.params import BY_PATH, GROUP_PATHS, PARAMS, Param, Value, defaults
from d2gc.diagnostics.pointers import pointer_join
from d2gc.inputs import block_yaml
from d2gc.inputs.source import Document
from d2gc.inputs.value_checks import check_param, describe, suggest

if TYPE_CHECKING:
    from d2gc.inputs.allowance_section import Allowance
    from d2gc.inputs.body import Body

GC_LEAF_KEYS = frozenset({"v", "range", "type", "default_prob"})
DESIGN_TOP_KEYS = frozenset({"design", "body", "allowance"})
#: BY_PATH as a plain dict, which the reader looks each key up in (faster than a read-only view)
_PARAMS: dict[str, Param] = dict(BY_PATH)


@dataclass(frozen=True)
class Design:
    """A complete design: all 122 values, which of them were given, and where each one is.

    ``body``, ``allowance`` and ``source_path`` are what :func:`d2gc.read_design` found beside the
    values: the document's own ``body:`` and ``allowance:`` sections and the file it was read from
    (None for text and data), so that ``d2gc.compile`` of the design compiles it on the body
    ``d2gc compile FILE`` would (:func:`d2gc.inputs.documents.resolve_body`) and prints it with the
    same allowances. None of them takes part in equality."""

    values: Mapping[str, Value]
    given: frozenset[str] = frozenset()
    pointers: Mapping[str, str] = field(default_factory=dict)
    source_format: str = "plain"
    body: Body | None = field(default=None, compare=False, repr=False)
    source_path: str | None = field(default=None, compare=False)
    allowance: Allowance | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", MappingProxyType(dict(self.values)))
        object.__setattr__(self, "pointers", MappingProxyType(dict(self.pointers)))

    def __getitem__(self, path: str) -> Value:
        return self.values[path]

    def pointer(self, path: str) -> str:
        """JSON pointer of the parameter's value in the source document (or where it would be)."""
        return self.pointers.get(path) or "/design/" + path.replace(".", "/")

    def with_values(self, changes: Mapping[str, Value]) -> "Design":
        """A copy with some values (by dotted path) changed and marked as given."""
        unknown = set(changes) - set(self.values)
        if unknown:
            raise KeyError(f"not design parameters: {sorted(unknown)}")
        return replace(self, values={**self.values, **changes}, given=self.given | set(changes))

    def to_plain(self, *, sparse: bool = False) -> dict:
        """The plain format: ``{"design": {group: {name: value}}}`` (only non-defaults if sparse)."""
        leaves = {p.path: self.values[p.path] for p in PARAMS
                  if not sparse or self.values[p.path] != p.default}
        return {"design": nest(leaves)}

    def model(self):
        """The typed pydantic model of this design (see d2gc.inputs.models)."""
        from d2gc.inputs.models import to_model  # pydantic is only imported when models are asked for
        return to_model(self.to_plain()["design"])

    def to_gc(self) -> dict:
        """GarmentCode's format: every parameter as a ``{v, range, type, default_prob}`` leaf."""
        return {"design": nest({p.path: gc_leaf(p, self.values[p.path]) for p in PARAMS})}


def gc_leaf(param: Param, value: Value) -> dict[str, Any]:
    leaf: dict[str, Any] = {"v": value, "range": list(param.gc_range), "type": param.kind.value}
    if param.default_prob is not None:
        leaf["default_prob"] = param.default_prob
    return leaf


def nest(flat: Mapping[str, Any]) -> dict:
    """``{"a.b.c": 1}`` -> ``{"a": {"b": {"c": 1}}}``, keeping the order of ``flat``."""
    out: dict = {}
    for path, value in flat.items():
        *groups, leaf = path.split(".")
        node = out
        for g in groups:
            node = node.setdefault(g, {})
        node[leaf] = value
    return out


def default_design() -> Design:
    return Design(defaults())


#: every parameter's default, made once: a reader starts from a copy
_DEFAULTS: Mapping[str, Value] = MappingProxyType(defaults())
#: a location for checking a value that is placed only when the check finds a problem
_UNPLACED = Location()
#: (parameter, type, value) -> the value kept, for values that passed their check: a check is
#: a pure function of the value, and designs give the same few values to most parameters
_PASSED: dict[tuple[str, type, Value], Value] = {}
_PASSED_MAX, _PASSED_TEXT_MAX = 20_000, 80
_UNCHECKED = object()


def _passed_key(param: Param, value: Any) -> tuple[str, type, Value] | None:
    """The key of ``value`` in _PASSED, None for a value not remembered: one that is not a plain
    scalar, a long text, and a float that equals a float it is not (0.0 and -0.0, whose sign
    the check keeps; NaN, which equals nothing)."""
    kind = type(value)
    if kind is float:
        if value == 0 or value != value:
            return None
    elif kind is str:
        if len(value) > _PASSED_TEXT_MAX:
            return None
    elif kind is not int and kind is not bool and value is not None:
        return None
    return param.path, kind, value


@dataclass
class _Reader:
    doc: Document
    values: dict[str, Value] = field(default_factory=lambda: dict(_DEFAULTS))
    given: set[str] = field(default_factory=set)
    pointers: dict[str, str] = field(default_factory=dict)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    gc_leaves: int = 0

    def loc(self, pointer: str, *, key: bool = False) -> Location:
        return self.doc.location(pointer, key=key)

    def walk(self, node: Any, prefix: str, pointer: str) -> None:
        if not isinstance(node, dict):
            self.diagnostics.append(make(
                "expected-mapping", f"{prefix.rstrip('.') or 'design'} should be a mapping, got {describe(node)}",
                self.loc(pointer), value=describe(node)))
            return
        for key, value in node.items():
            path = prefix + key
            param = _PARAMS.get(path)
            # a parameter's or group's name has no `~` or `/` to escape in a pointer
            if param is not None:
                self.leaf(param, value, pointer + "/" + key)
            elif path in GROUP_PATHS:
                self.walk(value, path + ".", pointer + "/" + key)
            else:
                self.unknown(path, pointer_join(pointer, key))

    def leaf(self, param: Param, value: Any, pointer: str) -> None:
        if isinstance(value, dict):
            if "v" not in value or not GC_LEAF_KEYS.issuperset(value):
                extra = sorted(set(value) - GC_LEAF_KEYS)
                self.diagnostics.append(make(
                    "gc-leaf-malformed",
                    f"{param.path} is a mapping without a `v` value" if "v" not in value
                    else f"{param.path} has keys GarmentCode does not write: {', '.join(extra)}",
                    self.loc(pointer, key=True), param=param.path, extra=extra))
                if "v" not in value:
                    return
            self.gc_leaves += 1
            value, pointer = value["v"], pointer + "/v"
        self.values[param.path] = self.checked(param, value, pointer)
        self.given.add(param.path)
        self.pointers[param.path] = pointer

    def checked(self, param: Param, value: Any, pointer: str) -> Value:
        """The value kept for a parameter (its default where the value is refused, reported)."""
        key = _passed_key(param, value)
        checked = _PASSED.get(key, _UNCHECKED) if key is not None else _UNCHECKED
        if checked is not _UNCHECKED:
            return checked
        checked, problems = check_param(param, value, _UNPLACED)
        if problems:  # checked again where the value is, to place what it reports
            checked, problems = check_param(param, value, self.loc(pointer))
            self.diagnostics.extend(problems)
        elif key is not None:
            if len(_PASSED) >= _PASSED_MAX:
                _PASSED.clear()
            _PASSED[key] = checked
        return checked

    def unknown(self, path: str, pointer: str) -> None:
        last = path.rsplit(".", 1)[-1]
        same_name = [p for p in BY_PATH if p.rsplit(".", 1)[-1] == last and p != path]
        candidates = list(BY_PATH) + sorted(GROUP_PATHS)
        suggestions = list(dict.fromkeys(suggest(path, candidates) + same_name[:3]))[:4]
        hint = f"did you mean {' or '.join(suggestions)}?" if suggestions else \
            "see `d2gc schema design` for the 122 parameter names"
        self.diagnostics.append(make(
            "unknown-key", f"unknown design parameter {describe(path)}", self.loc(pointer, key=True),
            hint=hint, key=path, candidates=suggestions))


def read_design(doc: Document) -> tuple[Design | None, list[Diagnostic]]:
    """Read the ``design:`` section of a document into a complete Design, with every problem."""
    data = doc.data
    if not isinstance(data, dict) or "design" not in data:
        return None, [make("document-kind-unknown", "expected a top-level `design:` key",
                           Location(file=doc.path, line=1, column=1, pointer=""))]
    layout = doc.layout
    if layout is not None and layout.data is data:
        design = _read_planned(layout)
        if design is not None:
            return design, []
    reader = _read(_Reader(doc), data)
    design = Design(reader.values, frozenset(reader.given), reader.pointers, _source_format(reader))
    return design, reader.diagnostics


def _source_format(reader) -> str:
    """"garmentcode" where every given parameter was read from a GarmentCode leaf, else "plain"."""
    return "garmentcode" if reader.gc_leaves and reader.gc_leaves == len(reader.given) else "plain"


def _read(reader: "_Reader", data: dict) -> "_Reader":
    """``reader`` after reading the document's top level and its ``design:`` section."""
    doc = reader.doc
    for key in data:
        if key not in DESIGN_TOP_KEYS:
            reader.diagnostics.append(make(
                "unknown-key", f"unknown top-level key {key!r}", doc.location(pointer_join("", key), key=True),
                hint="a design file has `design:` (and optionally `body:` and `allowance:`) at the top", key=key,
                candidates=suggest(key, DESIGN_TOP_KEYS)))
    if data["design"] is None:
        data_design: Any = {}
    else:
        data_design = data["design"]
    reader.walk(data_design, "", "/design")
    return reader


# --- designs of one template: their v: values checked by the template's plan ------------------

class _Marking(_Reader):
    """A reader of a template's data with a :class:`block_yaml.Slot` in each v: value's place
    (:meth:`block_yaml.Layout.marked`): it notes where each parameter's value comes from (a
    slot, or a value the template itself writes) instead of checking it."""

    def __init__(self, doc: Document):
        super().__init__(doc)
        self.sources: list[tuple[Param, Any]] = []

    def checked(self, param: Param, value: Any, pointer: str) -> Value:
        self.sources.append((param, value))
        return param.default


class _DesignPlan:
    """What reading a design of one template does, but for checking its v: values: the values
    its template writes itself (``base``: the defaults with those), which parameters are given and
    where, the source format; and for each v: value its parameter and the values that passed
    its check before, by their text (a text's value is always the same, sign and type included)."""

    __slots__ = ("base", "given", "pointers", "source_format", "slots")

    def __init__(self, base: dict[str, Value], given: frozenset[str], pointers: dict[str, str],
                 source_format: str, slots: list[tuple[int, str, Param, dict[str, Value]]]):
        self.base, self.given, self.pointers, self.source_format = base, given, pointers, source_format
        self.slots = slots

    def read(self, layout: block_yaml.Layout) -> Design | None:
        """The design of ``layout``'s values, None where one of them has a problem (the reader
        then reads the document the long way, which reports it in its place)."""
        values, raw, kept = layout.values, layout.raw, self.base.copy()
        for slot, path, param, passed in self.slots:
            text = raw[slot]
            value = passed.get(text, _UNCHECKED)
            if value is _UNCHECKED:
                value, problems = check_param(param, values[slot], _UNPLACED)
                if problems:
                    return None
                if len(passed) >= _PASSED_PER_SLOT:
                    passed.clear()
                passed[text] = value
            kept[path] = value
        return Design(kept, self.given, self.pointers, self.source_format)


def _design_plan(layout: block_yaml.Layout) -> _DesignPlan | None:
    """The plan of ``layout``'s template, None where reading its data finds anything to report
    that does not depend on the v: values (an unknown key, a malformed leaf, a value the
    template writes that is refused): the long way reads such designs."""
    marked = layout.marked()
    marking = _read(_Marking(Document(None, "", marked)), marked)
    if marking.diagnostics:
        return None
    base, slots = dict(_DEFAULTS), []
    for param, source in marking.sources:
        if type(source) is block_yaml.Slot:
            slots.append((source.index, param.path, param, {}))
            continue
        value, problems = check_param(param, source, _UNPLACED)
        if problems:
            return None
        base[param.path] = value
    return _DesignPlan(base, frozenset(marking.given), dict(marking.pointers), _source_format(marking), slots)


#: block layout plan -> its design plan, or _NO_PLAN where its designs are read the long way
_DESIGN_PLANS: dict[object, Any] = {}
_DESIGN_PLANS_MAX, _PASSED_PER_SLOT = 64, 32
_NO_PLAN = object()


def _read_planned(layout: block_yaml.Layout) -> Design | None:
    plan = _DESIGN_PLANS.get(layout.plan)
    if plan is None:
        if len(_DESIGN_PLANS) >= _DESIGN_PLANS_MAX:
            _DESIGN_PLANS.clear()
        plan = _DESIGN_PLANS[layout.plan] = _design_plan(layout) or _NO_PLAN
    return None if plan is _NO_PLAN else plan.read(layout)


def iter_leaves(node: Any, prefix: str = "") -> Iterator[tuple[str, Any]]:
    """Dotted paths and values of a nested plain mapping."""
    for key, value in node.items():
        path = prefix + key
        if isinstance(value, dict) and path not in BY_PATH:
            yield from iter_leaves(value, path + ".")
        else:
            yield path, value
