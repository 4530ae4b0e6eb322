"""GarmentCode specification JSON <-> pattern IR.

Writing reproduces what GarmentCode v2's ``serialize()`` writes
(bottoms.md §10.1, §10.2, §10.4): the same key order, 2-space indentation, ``json.dump``'s number
printing (``repr`` of floats), circle flags as 0/1 and a ``panel_order`` computed by
GarmentCode's rule. Panels and stitches are written in IR order, so the same IR always
gives the same bytes.

Reading accepts every file GarmentCode writes (integers where floats are expected, with
or without ``panel_order``) and turns every malformed input into diagnostics with a JSON
pointer and a line/column; it never raises. Each panel, edge and stitch read from a file
carries its JSON location as ``provenance``, so validation points into the file; its line and
column are looked up only when something reads them (see :class:`_Provenance`).
"""

from __future__ import annotations

import json
import math
import os
import re
import struct
from dataclasses import fields
from itertools import chain
from pathlib import PurePath
from typing import Any, Callable

from d2gc.runtime import geometry
from d2gc.pattern.ir import Curvature, Edge, EdgeRef, Panel, Pattern, Stitch
from d2gc.diagnostics import Diagnostic, Location, has_errors, make
from d2gc.diagnostics.pointers import pointer_join
from d2gc.inputs.source import Document, load_json_exact

PROPERTIES = {
    "curvature_coords": "relative",
    "normalize_panel_translation": False,
    "normalized_edge_loops": True,
    "units_in_meter": 100,
}

# The top-level key d2gc adds to a pattern written despite failed validation. GarmentCode's
# loader reads only `pattern`, `parameters`, `parameter_order` and `properties`.
MARKER_KEY = "d2gc"

PANEL_ORDER_TOLERANCE_CM = 10.0


# ----------------------------------------------------------------------------- writing


def dumps(pattern: Pattern, *, marker: dict | None = None) -> str:
    """The specification JSON text of ``pattern`` (no trailing newline, as json.dump)."""
    try:
        return _direct_text(pattern, marker)
    except (_Unusual, TypeError, ValueError):
        # the general path writes whatever the direct one does not cover, or raises its error
        return dumps_indented(_spec_with_marker(pattern, marker))


def _spec_with_marker(pattern: Pattern, marker: dict | None) -> dict[str, Any]:
    spec = to_spec(pattern)
    if marker is not None:
        spec[MARKER_KEY] = marker
    return spec


# json.dumps(..., indent=2) runs json's pure-Python encoder (the C one cannot indent); this
# writes the same bytes from the same kinds of data (dicts with str keys, lists and tuples,
# str, int, float, bool, None) with one list of pieces and no generators, several times faster.
_ENCODE_STRING = json.encoder.encode_basestring_ascii


def dumps_indented(value: Any) -> str:
    """``json.dumps(value, indent=2)``, byte for byte, for plain JSON data."""
    out: list[str] = []
    _write(value, out, "\n")
    return "".join(out)


def _write(value: Any, out: list[str], newline: str) -> None:
    if isinstance(value, str):
        out.append(_ENCODE_STRING(value))
    elif value is None:
        out.append("null")
    elif value is True:
        out.append("true")
    elif value is False:
        out.append("false")
    elif isinstance(value, int):
        out.append(int.__repr__(value))
    elif isinstance(value, float):
        out.append(_float_text(value))
    elif isinstance(value, (list, tuple)):
        if not value:
            out.append("[]")
            return
        inner = newline + "  "
        if all(type(item) is float for item in value):  # vertices, translations: one piece
            out.append("[" + inner + ("," + inner).join(map(_float_text, value)) + newline + "]")
            return
        out.append("[" + inner)
        for k, item in enumerate(value):
            if k:
                out.append("," + inner)
            _write(item, out, inner)
        out.append(newline + "]")
    elif isinstance(value, dict):
        if not value:
            out.append("{}")
            return
        inner = newline + "  "
        out.append("{" + inner)
        for k, (key, item) in enumerate(value.items()):
            if k:
                out.append("," + inner)
            out.append(_ENCODE_STRING(key if isinstance(key, str) else _key_text(key)) + ": ")
            _write(item, out, inner)
        out.append(newline + "}")
    else:
        raise TypeError(f"Object of type {value.__class__.__name__} is not JSON serializable")


def _float_text(x: float) -> str:
    if x != x:
        return "NaN"
    if x == math.inf:
        return "Infinity"
    if x == -math.inf:
        return "-Infinity"
    return float.__repr__(x)


def _key_text(key: Any) -> str:
    """json's conversion of a non-string dict key."""
    if isinstance(key, float):
        return _float_text(key)
    if key is True:
        return "true"
    if key is False:
        return "false"
    if key is None:
        return "null"
    if isinstance(key, int):
        return int.__repr__(key)
    raise TypeError(f"keys must be str, int, float, bool or None, not {key.__class__.__name__}")


# The direct writer: the bytes ``dumps_indented(to_spec(pattern))`` gives, written from the IR
# in one pass, without the intermediate dicts and lists (a fifth of the time). It covers every
# pattern whose numbers are finite and whose panel names differ; any other pattern raises
# _Unusual (or the TypeError / ValueError the general path raises too), and ``dumps`` writes
# it through the general path. tests/compiler/test_gcjson_direct.py checks the two agree.


class _Unusual(Exception):
    """A pattern the direct writer leaves to the general path."""


def _indent(depth: int) -> str:
    return "\n" + "  " * depth


# the nesting depths of the specification: panels' keys sit at 4, a panel's at 8 (etc.)
_PANEL_KEY, _PANEL_FIELD, _FIELD_ITEM, _ITEM_VALUE = _indent(3), _indent(4), _indent(5), _indent(6)
_EDGE_CURVE, _CURVE_ITEM, _CURVE_VALUE = _indent(7), _indent(8), _indent(9)
_STITCH, _SIDE, _SIDE_FIELD = _indent(3), _indent(4), _indent(5)
_EDGE_START = "{" + _ITEM_VALUE + '"endpoints": [' + _EDGE_CURVE + "%d," + _EDGE_CURVE + "%d" + _ITEM_VALUE + "]"
_EDGE_LABEL = "," + _ITEM_VALUE + '"label": '
_EDGE_CURVATURE = "," + _ITEM_VALUE + '"curvature": {' + _EDGE_CURVE + '"type": %s,' + _EDGE_CURVE + '"params": '
_CURVATURE_END = _ITEM_VALUE + "}"
_CIRCLE_PARAMS = "[" + _CURVE_ITEM + "%s," + _CURVE_ITEM + "%d," + _CURVE_ITEM + "%d" + _EDGE_CURVE + "]"
_SIDE_TEXT = "{" + _SIDE_FIELD + '"panel": %s,' + _SIDE_FIELD + '"edge": %d' + _SIDE + "}"
_RIGHT_WRONG = "," + _SIDE + '"right_wrong"'
_FLOAT_TEXT = float.__repr__


def _direct_text(pattern: Pattern, marker: dict | None) -> str:
    panels = pattern.panels
    if len({p.name for p in panels}) != len(panels):  # a dict keeps one panel of each name
        raise _Unusual
    out = ['{\n  "pattern": {\n    "panels": ']
    if panels:
        out.append("{")
        for k, panel in enumerate(panels):
            out.append(("," if k else "") + _PANEL_KEY + _ENCODE_STRING(panel.name) + ": ")
            _panel_text(panel, out)
        out.append("\n    }")
    else:
        out.append("{}")
    out.append(',\n    "stitches": ')
    out.append(_list_text([_stitch_text(s) for s in pattern.stitches], _PANEL_KEY, "\n    "))
    out.append(',\n    "panel_order": ')
    out.append(_list_text(list(map(_ENCODE_STRING, panel_order(pattern))), _PANEL_KEY, "\n    "))
    out.append("\n  }" + _spec_tail())
    if marker is not None:
        out.append(",\n  " + _ENCODE_STRING(MARKER_KEY) + ": ")
        _write(marker, out, "\n  ")
    out.append("\n}")
    return "".join(out)


def _list_text(items: list[str], inner: str, outer: str) -> str:
    """A JSON list of items already written, one per line."""
    if not items:
        return "[]"
    return "[" + inner + ("," + inner).join(items) + outer + "]"


def _floats_text(values, inner: str, outer: str) -> str:
    numbers = tuple(map(float, values))
    if not math.isfinite(sum(numbers)):  # NaN or an infinity among them (or an overflowing sum)
        raise _Unusual
    if not numbers:
        return "[]"
    return _template(("floats", len(numbers), inner, outer)) % numbers


#: format strings by the shape of what they write: a list of n numbers, n points at a depth. Each
#: number is written by ``%r``, which is ``float.__repr__`` of a float (the text json writes), all
#: of a list in one formatting instead of a text per number and joins
_TEMPLATES: dict[tuple, str] = {}


def _template(shape: tuple) -> str:
    found = _TEMPLATES.get(shape)
    if found is None:
        if len(_TEMPLATES) >= 4096:
            _TEMPLATES.clear()
        if shape[0] == "floats":
            _, count, inner, outer = shape
            found = "[" + inner + ("," + inner).join(["%r"] * count) + outer + "]"
        else:
            _, count, depth = shape
            item, value, outer = _POINT_INDENTS.get(depth) or (_indent(depth + 1), _indent(depth + 2), _indent(depth))
            point = item + "[" + value + "%r," + value + "%r" + item + "]"
            found = "[" + ",".join([point] * count) + outer + "]"
        _TEMPLATES[shape] = found
    return found


#: the line breaks around a list of points whose bracket sits at depth d: (d + 1, d + 2, d)
_POINT_INDENTS = {depth: (_indent(depth + 1), _indent(depth + 2), _indent(depth)) for depth in (4, 7)}


def _points_text(points, depth: int) -> str:
    """A list of [x, y] pairs whose opening bracket sits at ``depth``."""
    if not points:
        return "[]"
    numbers = tuple(map(float, chain.from_iterable(points)))
    if len(numbers) != 2 * len(points):
        raise _Unusual  # a point that is not a pair: the general path raises its error
    if not math.isfinite(sum(numbers)):
        raise _Unusual
    return _template(("points", len(points), depth)) % numbers


def _panel_text(panel: Panel, out: list[str]) -> None:
    out.append("{" + _PANEL_FIELD + '"translation": ')
    out.append(_floats_text(panel.translation, _FIELD_ITEM, _PANEL_FIELD))
    out.append("," + _PANEL_FIELD + '"rotation": ')
    out.append(_floats_text(_canonical_rotation(panel.rotation), _FIELD_ITEM, _PANEL_FIELD))
    out.append("," + _PANEL_FIELD + '"vertices": ')
    out.append(_points_text(panel.vertices, 4))
    out.append("," + _PANEL_FIELD + '"edges": ')
    out.append(_list_text([_edge_text(e) for e in panel.edges], _FIELD_ITEM, _PANEL_FIELD))
    if panel.label:
        out.append("," + _PANEL_FIELD + '"label": ' + _ENCODE_STRING(panel.label))
    out.append(_PANEL_KEY + "}")


#: the text of a straight edge without a label by its (start, end): a pattern's edges share a few
_STRAIGHT_EDGES: dict[tuple, str] = {}


def _edge_text(edge: Edge) -> str:
    curvature = edge.curvature
    if curvature is not None and curvature.kind != "circle" and not edge.label:
        return _bezier_edge_text(edge, curvature)
    if curvature is None and not edge.label:
        ends = (edge.start, edge.end)
        text = _STRAIGHT_EDGES.get(ends)
        if text is None:
            if len(_STRAIGHT_EDGES) >= 4096:
                _STRAIGHT_EDGES.clear()
            text = _STRAIGHT_EDGES[ends] = _EDGE_START % (int(edge.start), int(edge.end)) + _FIELD_ITEM + "}"
        return text
    text = _EDGE_START % (int(edge.start), int(edge.end))
    if edge.label:
        text += _EDGE_LABEL + _ENCODE_STRING(edge.label)
    if curvature is not None:
        text += _EDGE_CURVATURE % _ENCODE_STRING(curvature.kind) + _params_text(curvature) + _CURVATURE_END
    return text + _FIELD_ITEM + "}"


def _bezier_edge_text(edge: Edge, curvature: Curvature) -> str:
    """An unlabelled edge with control points: its ends and every coordinate in one formatting."""
    numbers = tuple(map(float, chain.from_iterable(curvature.params)))
    if len(numbers) != 2 * len(curvature.params):
        raise _Unusual  # a point that is not a pair: the general path raises its error
    if not math.isfinite(sum(numbers)):
        raise _Unusual
    shape = ("edge", curvature.kind, len(curvature.params))
    template = _TEMPLATES.get(shape)
    if template is None:
        if len(_TEMPLATES) >= 4096:
            _TEMPLATES.clear()
        kind = (_EDGE_CURVATURE % _ENCODE_STRING(curvature.kind)).replace("%", "%%")  # the kind is text, not a field
        template = _TEMPLATES[shape] = (_EDGE_START + kind + _template(("points", len(curvature.params), 7))
                                        + _CURVATURE_END + _FIELD_ITEM + "}")
    return template % (int(edge.start), int(edge.end), *numbers)


def _params_text(curvature: Curvature) -> str:
    if curvature.kind == "circle":
        radius, large_arc, right = curvature.params
        radius = float(radius)
        if not math.isfinite(radius):
            raise _Unusual
        return _CIRCLE_PARAMS % (_FLOAT_TEXT(radius), bool(large_arc), bool(right))
    return _points_text(curvature.params, 7)


#: a stitch's text, without and with its right_wrong flag: its two sides' panels and edges to fill in
_STITCH_TEXTS = tuple("[" + _SIDE + _SIDE_TEXT + "," + _SIDE + _SIDE_TEXT + flag + _STITCH + "]"
                      for flag in ("", _RIGHT_WRONG))


def _stitch_text(stitch: Stitch) -> str:
    a, b = stitch.a, stitch.b
    return _STITCH_TEXTS[bool(stitch.right_wrong)] % (_ENCODE_STRING(a.panel), int(a.edge),
                                                       _ENCODE_STRING(b.panel), int(b.edge))


_TAIL: tuple[tuple, str] | None = None


def _spec_tail() -> str:
    """The text after the pattern: the empty parameters and the properties (written once)."""
    global _TAIL
    key = tuple(PROPERTIES.items())
    if _TAIL is None or _TAIL[0] != key:
        text = dumps_indented({"parameters": {}, "parameter_order": [], "properties": dict(PROPERTIES)})
        _TAIL = (key, "," + text[1:-2])  # the keys of the top-level object, without its braces
    return _TAIL[1]


def to_spec(pattern: Pattern) -> dict[str, Any]:
    """The specification as plain data, keys in GarmentCode's order."""
    return {
        "pattern": {
            "panels": {p.name: _panel_spec(p) for p in pattern.panels},
            "stitches": [_stitch_spec(s) for s in pattern.stitches],
            "panel_order": panel_order(pattern),
        },
        "parameters": {},
        "parameter_order": [],
        "properties": dict(PROPERTIES),
    }


def _panel_spec(panel: Panel) -> dict[str, Any]:
    spec: dict[str, Any] = {
        "translation": [float(v) for v in panel.translation],
        "rotation": [float(v) for v in _canonical_rotation(panel.rotation)],
        "vertices": [[float(x), float(y)] for x, y in panel.vertices],
        "edges": [_edge_spec(e) for e in panel.edges],
    }
    if panel.label:
        spec["label"] = panel.label
    return spec


def _edge_spec(edge: Edge) -> dict[str, Any]:
    spec: dict[str, Any] = {"endpoints": [int(edge.start), int(edge.end)]}
    if edge.label:
        spec["label"] = edge.label
    if edge.curvature is not None:
        spec["curvature"] = _curvature_spec(edge.curvature)
    return spec


def _curvature_spec(curvature: Curvature) -> dict[str, Any]:
    if curvature.kind == "circle":
        radius, large_arc, right = curvature.params
        params: list = [float(radius), int(bool(large_arc)), int(bool(right))]
    else:
        params = [[float(u), float(w)] for u, w in curvature.params]
    return {"type": curvature.kind, "params": params}


def _stitch_spec(stitch: Stitch) -> list:
    sides: list = [{"panel": r.panel, "edge": int(r.edge)} for r in (stitch.a, stitch.b)]
    if stitch.right_wrong:
        sides.append("right_wrong")
    return sides


def rotation_in_range(rotation: tuple[float, float, float]) -> bool:
    a, b, c = rotation
    isfinite = math.isfinite
    return isfinite(a) and isfinite(b) and isfinite(c) and abs(a) <= 180 and abs(b) <= 90 and abs(c) <= 180


def _canonical_rotation(rotation: tuple[float, float, float]) -> tuple[float, float, float]:
    # GarmentCode's Euler ranges are part of the format (the schema checks them); an IR
    # rotation outside them is rewritten as the same rotation matrix, anything in range is
    # written exactly as stored so that round trips are the identity.
    if rotation_in_range(rotation) or not all(math.isfinite(v) for v in rotation):
        return rotation
    return tuple(geometry.matrix_to_euler_xyz(geometry.euler_xyz_to_matrix(*rotation)))


# ----------------------------------------------------------------------------- panel_order


def panel_order(pattern: Pattern) -> list[str]:
    """GarmentCode's ``define_panel_order`` (bottoms.md §10.4): fuzzy x, then y, then z of each panel's
    highest bounding-box side midpoint, ties broken by name."""
    location = {p.name: _universal_translation(p) for p in pattern.panels}
    return _fuzzy_sort([p.name for p in pattern.panels], location, 0)


def _fuzzy_sort(names: list[str], location: dict[str, tuple], dim: int) -> list[str]:
    ordered = sorted((location[n][dim], n) for n in names)
    values = [v for v, _ in ordered]
    result = [n for _, n in ordered]
    if dim == 2:
        return result
    start = 0
    for end in range(1, len(values) + 1):
        run_ends = end == len(values) or values[end] - values[start] >= PANEL_ORDER_TOLERANCE_CM
        if run_ends:
            if end - start > 1:
                result[start:end] = _fuzzy_sort(result[start:end], location, dim + 1)
            start = end
    return result


def _universal_translation(panel: Panel) -> tuple[float, float, float]:
    if not panel.vertices:
        return tuple(float(v) for v in panel.translation)
    xs = [v[0] for v in panel.vertices]
    ys = [v[1] for v in panel.vertices]
    high_x, low_x, high_y, low_y = max(xs), min(xs), max(ys), min(ys)
    mid_x, mid_y = (high_x + low_x) / 2, (high_y + low_y) / 2
    sides = ((mid_x, high_y), (mid_x, low_y), (high_x, mid_y), (low_x, mid_y))
    rot = reader_rotation(panel.rotation)
    (r10, r11, _), t1 = rot[1], panel.translation[1]
    heights = [float(r10 * x + r11 * y + t1) for x, y in sides]  # the world y of each, as _to_world gives it
    best = 0  # the first maximum: max() keeps an item until a later one is greater (>), as here
    for i in (1, 2, 3):
        if heights[i] > heights[best]:
            best = i
    return _to_world(rot, panel.translation, sides[best])


#: reader rotations by the bits of their Euler triple (-0.0 and 0.0 apart); panels share a few
_READER_ROTATIONS: dict[bytes, tuple] = {}
_TRIPLE_BITS = struct.Struct("<3d").pack


def reader_rotation(rotation: tuple[float, float, float]):
    """The rotation matrix GarmentCode's *readers* use for an Euler triple: Rz(c) Ry(b) Rx(a)
    (bottoms.md §10.3 [bug]); panel_order is defined with it, so it is reproduced here."""
    a, b, c = rotation
    try:
        key = _TRIPLE_BITS(a, b, c)
    except struct.error:  # not numbers: the matrix code raises its own error
        return _reader_rotation(a, b, c)
    found = _READER_ROTATIONS.get(key)
    if found is None:
        if len(_READER_ROTATIONS) >= 4096:
            _READER_ROTATIONS.clear()
        found = _READER_ROTATIONS[key] = _reader_rotation(a, b, c)
    return found


def _reader_rotation(a: float, b: float, c: float):
    rz = geometry.euler_xyz_to_matrix(0.0, 0.0, c)
    ry = geometry.euler_xyz_to_matrix(0.0, b, 0.0)
    rx = geometry.euler_xyz_to_matrix(a, 0.0, 0.0)
    return geometry.matmul3(geometry.matmul3(rz, ry), rx)


def _to_world(rot, translation, point) -> tuple[float, float, float]:
    x, y = point
    (r00, r01, _), (r10, r11, _), (r20, r21, _) = rot
    return (float(r00 * x + r01 * y + translation[0]), float(r10 * x + r11 * y + translation[1]),
            float(r20 * x + r21 * y + translation[2]))


# ----------------------------------------------------------------------------- reading

_NON_FINITE_WORDS = {"NaN", "Infinity", "-Infinity"}
_SPEC_SUFFIX = re.compile(r"_specification$")


def read_pattern(text: str, path: str | None = None, *, name: str | None = None
                 ) -> tuple[Pattern | None, list[Diagnostic]]:
    """Parse specification JSON text into a Pattern; (None, diagnostics) when it has errors."""
    # The values come from the JSON parser itself (exact JSON numbers: the YAML-based loader
    # reads some exponent forms its own way); the loader gives the checks and, when asked, spans.
    doc, problems = load_json_exact(text, path if path else "<pattern>.json")
    if doc is None:
        return None, [_drop_placeholder(d, path) for d in problems]
    doc = Document(path or None, doc.text, doc.data, doc.value_spans, doc.key_spans)
    reader = _Reader(doc)
    pattern = reader.pattern(name or pattern_name_from_path(path))
    diagnostics = [_drop_placeholder(d, path) for d in problems] + reader.diagnostics
    if has_errors(diagnostics):
        return None, diagnostics
    return pattern, diagnostics


def _drop_placeholder(diagnostic: Diagnostic, path: str | None) -> Diagnostic:
    return diagnostic if path else diagnostic.with_file(None)


def pattern_name_from_path(path: str | None) -> str:
    """``out/skirt_specification.json`` -> ``skirt``; a corpus ``<case>/specification.json``
    takes the folder's name."""
    if not path:
        return "pattern"
    p = PurePath(path)
    stem = _SPEC_SUFFIX.sub("", p.stem)
    if stem in ("specification", "") and p.parent.name:
        return p.parent.name
    return stem or "pattern"


def read_pattern_file(path: str | os.PathLike) -> tuple[Pattern | None, list[Diagnostic]]:
    """Read a pattern file from disk (size and encoding checked by the safe loader)."""
    from d2gc.inputs.source import decode, read_bytes

    path = os.fspath(path)  # the locations name the file as text
    raw, problems = read_bytes(path)
    if raw is None:
        return None, problems
    text, problems = decode(raw, path)
    if text is None:
        return None, problems
    return read_pattern(text, path)


# Location's own slot descriptors: _Provenance keeps the looked-up span in them.
_LOCATION_SLOTS = {f.name: Location.__dict__[f.name] for f in fields(Location)}
_SPAN_FIELDS = ("line", "column", "end_line", "end_column")
_FILE_SLOT, _POINTER_SLOT = _LOCATION_SLOTS["file"], _LOCATION_SLOTS["pointer"]


def _looked_up(name: str) -> property:
    """A span field of :class:`_Provenance`: the stored value, after the first look-up."""
    slot = _LOCATION_SLOTS[name]

    def read(self: "_Provenance"):
        if self._doc is not None:
            self._look_up()
        return slot.__get__(self)
    return property(read)


class _Provenance(Location):
    """A read node's location whose line and column are looked up the first time they are read.

    Finding a span means building the position mapping of the whole document (most of a read),
    and a pattern that reads and validates cleanly never needs one; a diagnostic about the node
    reads them and gets exactly what ``doc.location(pointer)`` gives. It is a :class:`Location`
    in every other way: equal to (and hashed like) the plain one, pickled and copied as it.
    """

    __slots__ = ("_doc",)

    def __init__(self, file: str | None = None, line: int | None = None, column: int | None = None,
                 end_line: int | None = None, end_column: int | None = None, pointer: str | None = None,
                 *, doc: Document | None = None):
        for name, value in zip(_LOCATION_SLOTS, (file, line, column, end_line, end_column, pointer)):
            _LOCATION_SLOTS[name].__set__(self, value)
        object.__setattr__(self, "_doc", doc)

    @classmethod
    def deferred(cls, doc: Document, pointer: str) -> "_Provenance":
        """The location of ``pointer`` in ``doc``, its span left to look up (on every read node:
        only the three slots that are known are set)."""
        self = cls.__new__(cls)
        _FILE_SLOT.__set__(self, doc.path)
        _POINTER_SLOT.__set__(self, pointer)
        object.__setattr__(self, "_doc", doc)
        return self

    line, column, end_line, end_column = (_looked_up(name) for name in _SPAN_FIELDS)

    def _look_up(self) -> None:
        found = self._doc.location(self.pointer)
        for name in _SPAN_FIELDS:
            _LOCATION_SLOTS[name].__set__(self, getattr(found, name))
        object.__setattr__(self, "_doc", None)

    def plain(self) -> Location:
        return Location(*(getattr(self, name) for name in _LOCATION_SLOTS))

    def __eq__(self, other: object) -> bool:
        return self.plain() == other if isinstance(other, Location) else NotImplemented

    def __hash__(self) -> int:
        return hash(self.plain())

    def __repr__(self) -> str:
        return repr(self.plain())

    def __reduce__(self):
        return Location, tuple(getattr(self, name) for name in _LOCATION_SLOTS)


class _Reader:
    """Walks the loaded document once, building IR nodes and collecting every problem."""

    def __init__(self, doc: Document):
        self.doc = doc
        self.diagnostics: list[Diagnostic] = []

    # -- reporting

    def loc(self, pointer: str) -> Location:
        return self.doc.location(pointer)

    def provenance(self, pointer: str) -> Location:
        """Where a built node is, for diagnostics that may never come: looked up when read."""
        return _Provenance.deferred(self.doc, pointer)

    def report(self, code: str, message: str, pointer: str, **ctx: Any) -> None:
        self.diagnostics.append(make(code, message, self.loc(pointer), **ctx))

    def wrong(self, pointer: str, expected: str, value: Any) -> None:
        if isinstance(value, str) and value in _NON_FINITE_WORDS:
            self.report("pattern-not-finite", f"{value} is not a finite number", pointer, value=value)
            return
        self.report("pattern-wrong-type", f"expected {expected}, found {_describe(value)}",
                    pointer, expected=expected, got=_describe(value))

    # -- typed accessors: each returns None after reporting a problem

    def obj(self, value: Any, pointer: str, what: str) -> dict | None:
        if isinstance(value, dict):
            return value
        self.wrong(pointer, what, value)
        return None

    def field(self, obj: dict, key: str, pointer: str, parse: Callable[[Any, str], Any]) -> Any:
        """``parse(obj[key], its pointer)``; a missing key is reported and gives None."""
        if key not in obj:
            self.report("pattern-missing-key", f"missing key {key!r}", pointer, key=key)
            return None
        return parse(obj[key], pointer_join(pointer, key))

    def unknown_keys(self, obj: dict, allowed: tuple[str, ...], pointer: str) -> None:
        for key in obj:
            if key not in allowed:
                self.report("pattern-unknown-key", f"unknown key {key!r} is ignored",
                            pointer_join(pointer, key), key=key, allowed=list(allowed))

    def number(self, value: Any, pointer: str) -> float | None:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.wrong(pointer, "a number", value)
            return None
        number = _finite_float(value)
        if number is None:
            text = _number_text(value)
            self.report("pattern-not-finite", f"{text} is not a finite number", pointer, value=text)
        return number

    def index(self, value: Any, pointer: str) -> int | None:
        whole_float = isinstance(value, float) and value.is_integer()
        if isinstance(value, bool) or not (isinstance(value, int) or whole_float) or value < 0:
            self.wrong(pointer, "a whole number >= 0", value)
            return None
        return int(value)

    def vector(self, value: Any, pointer: str, size: int) -> tuple[float, ...] | None:
        if type(value) is list and len(value) == size:
            numbers = _finite_floats(value)
            if numbers is not None:
                return numbers
        expected = f"a list of {size} numbers"
        if not isinstance(value, list) or len(value) != size:
            self.wrong(pointer, expected, value)
            return None
        items = [self.number(v, pointer_join(pointer, i)) for i, v in enumerate(value)]
        return None if any(v is None for v in items) else tuple(items)

    def points(self, value: Any, pointer: str) -> list | None:
        if type(value) is list:
            points = [_finite_floats(item) if type(item) is list and len(item) == 2 else None for item in value]
            if None not in points:
                return points
        return self.each(value, pointer, "a list of [x, y] vertices", lambda item, q: self.vector(item, q, 2))

    def label(self, obj: dict, pointer: str) -> str | None:
        if "label" not in obj:
            return None
        value = obj["label"]
        if not isinstance(value, str):
            self.wrong(pointer_join(pointer, "label"), "a string", value)
            return None
        return value or None  # GarmentCode omits empty labels

    def each(self, value: Any, pointer: str, what: str, build: Callable[[Any, str], Any]) -> list | None:
        if not isinstance(value, list):
            self.wrong(pointer, what, value)
            return None
        return [build(item, pointer_join(pointer, i)) for i, item in enumerate(value)]

    # -- the document

    def pattern(self, name: str) -> Pattern | None:
        top = self.doc.data
        if not isinstance(top, dict) or not isinstance(top.get("pattern"), dict):
            found, pointer = _describe(top), ""
            if isinstance(top, dict):
                found = "no `pattern` key" if "pattern" not in top else f"`pattern` is {_describe(top['pattern'])}"
                pointer = "/pattern" if "pattern" in top else ""
            self.report("pattern-not-object", "not a GarmentCode pattern: expected an object with a "
                        f"`pattern` object, found {found}", pointer, got=found)
            return None
        self.unknown_keys(top, ("pattern", "parameters", "parameter_order", "properties", MARKER_KEY), "")
        self.properties(top)
        self.marker(top)
        body = top["pattern"]
        self.unknown_keys(body, ("panels", "stitches", "panel_order"), "/pattern")
        panels = self.field(body, "panels", "/pattern", self.panels)
        stitches = self.field(body, "stitches", "/pattern",
                              lambda v, p: self.each(v, p, "a list of stitches", self.stitch))
        if panels is not None and "panel_order" in body:
            self.check_panel_order(body["panel_order"], list(body["panels"]))
        if panels is None or stitches is None or None in panels or None in stitches:
            return None
        return Pattern(name=name, panels=tuple(panels), stitches=tuple(stitches))

    def properties(self, top: dict) -> None:
        if "properties" not in top:
            return
        props = self.obj(top["properties"], "/properties", "an object")
        for key, expected in (props or {}).items():
            pointer = pointer_join("/properties", key)
            if key not in PROPERTIES:
                self.report("pattern-unknown-key", f"unknown property {key!r} is ignored", pointer, key=key)
            elif key != "normalized_edge_loops" and (props[key] != PROPERTIES[key]
                                                      or type(props[key]) is not type(PROPERTIES[key])):
                self.report("pattern-properties-unsupported",
                            f"property {key!r} is {props[key]!r}; d2gc reads only {PROPERTIES[key]!r}",
                            pointer, key=key, value=props[key], expected=PROPERTIES[key])

    def marker(self, top: dict) -> None:
        marker = top.get(MARKER_KEY)
        if isinstance(marker, dict) and marker.get("valid") is False:
            self.report("pattern-marked-invalid", "the file says the pattern failed validation",
                        pointer_join("", MARKER_KEY))

    def check_panel_order(self, value: Any, names: list[str]) -> None:
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            self.wrong("/pattern/panel_order", "a list of panel names", value)
            return
        missing = sorted(set(names) - set(value))
        extra = sorted(set(value) - set(names))
        if missing or extra or len(value) != len(set(value)):
            self.report("pattern-panel-order-mismatch", "panel_order is not a permutation of the panels",
                        "/pattern/panel_order", missing=missing, extra=extra)

    def panels(self, value: Any, pointer: str) -> list | None:
        panels = self.obj(value, pointer, "an object of panel name -> panel")
        if panels is None:
            return None
        return [self.panel(name, item, pointer_join(pointer, name)) for name, item in panels.items()]

    def panel(self, name: str, value: Any, pointer: str) -> Panel | None:
        clean = _clean_panel(value)
        if clean is not None:  # nothing to report: only the provenances' pointers are needed
            vertices, edges, translation, rotation, label = clean
            edges_pointer = pointer + "/edges"
            return Panel(name=name, vertices=vertices, translation=translation, rotation=rotation, label=label,
                         edges=tuple(Edge(start=start, end=end, curvature=curvature, label=edge_label,
                                          provenance=self.provenance(f"{edges_pointer}/{k}"))
                                     for k, (start, end, curvature, edge_label) in enumerate(edges)),
                         provenance=self.provenance(pointer))
        obj = self.obj(value, pointer, "a panel object")
        if obj is None:
            return None
        self.unknown_keys(obj, ("translation", "rotation", "vertices", "edges", "label"), pointer)
        translation = self.field(obj, "translation", pointer, lambda v, p: self.vector(v, p, 3))
        rotation = self.field(obj, "rotation", pointer, lambda v, p: self.vector(v, p, 3))
        vertices = self.field(obj, "vertices", pointer, self.points)
        edges = self.field(obj, "edges", pointer, lambda v, p: self.each(v, p, "a list of edges", self.edge))
        label = self.label(obj, pointer)
        if None in (translation, rotation, vertices, edges) or None in vertices or None in edges:
            return None
        return Panel(name=name, vertices=tuple(vertices), edges=tuple(edges), translation=translation,
                     rotation=rotation, label=label, provenance=self.provenance(pointer))

    def edge(self, value: Any, pointer: str) -> Edge | None:
        clean = _clean_edge(value)
        if clean is not None:  # nothing to report: no pointer inside the edge is needed
            start, end, curvature, label = clean
            return Edge(start=start, end=end, curvature=curvature, label=label, provenance=self.provenance(pointer))
        obj = self.obj(value, pointer, "an edge object")
        if obj is None:
            return None
        self.unknown_keys(obj, ("endpoints", "label", "curvature"), pointer)
        ends = self.field(obj, "endpoints", pointer, self.endpoints)
        curvature = self.curvature(obj["curvature"], pointer + "/curvature") if "curvature" in obj else False
        label = self.label(obj, pointer)
        if ends is None or None in ends or curvature is None:
            return None
        return Edge(start=ends[0], end=ends[1], curvature=curvature or None, label=label,
                    provenance=self.provenance(pointer))

    def endpoints(self, value: Any, pointer: str) -> list | None:
        if type(value) is list and len(value) == 2 and all(type(v) is int and v >= 0 for v in value):
            return value
        if not isinstance(value, list) or len(value) != 2:
            self.wrong(pointer, "a list of two vertex indices", value)
            return None
        return [self.index(v, pointer_join(pointer, i)) for i, v in enumerate(value)]

    def curvature(self, value: Any, pointer: str) -> Curvature | None:
        obj = self.obj(value, pointer, "a curvature object {type, params}")
        if obj is None:
            return None
        self.unknown_keys(obj, ("type", "params"), pointer)
        missing = [key for key in ("type", "params") if key not in obj]
        for key in missing:
            self.report("pattern-missing-key", f"missing key {key!r}", pointer, key=key)
        if missing:
            return None
        kind, params = obj["type"], obj["params"]
        build = _CURVATURE_READERS.get(kind) if isinstance(kind, str) else None
        if build is None:
            self.report("pattern-curvature-unknown", f"unknown curvature type {kind!r}", pointer + "/type",
                        value=repr(kind), allowed=sorted(_CURVATURE_READERS))
            return None
        return build(self, params, pointer + "/params")

    def bezier(self, params: Any, pointer: str, count: int) -> Curvature | None:
        if not isinstance(params, list) or len(params) != count:
            self.wrong(pointer, f"a list of {count} control point(s) [u, w]", params)
            return None
        points = [self.vector(p, pointer_join(pointer, i), 2) for i, p in enumerate(params)]
        if None in points:
            return None
        return Curvature.quadratic(*points[0]) if count == 1 else Curvature.cubic(*points)

    def circle(self, params: Any, pointer: str) -> Curvature | None:
        if not isinstance(params, list) or len(params) != 3:
            self.wrong(pointer, "[radius, large_arc, right]", params)
            return None
        radius = self.number(params[0], pointer + "/0")
        flags = [self.flag(v, pointer_join(pointer, i)) for i, v in ((1, params[1]), (2, params[2]))]
        if radius is None or None in flags:
            return None
        return Curvature.circle(radius, flags[0], flags[1])

    def flag(self, value: Any, pointer: str) -> bool | None:
        if value in (0, 1) and isinstance(value, (int, float)):  # bools included: tolerant
            return bool(value)
        self.wrong(pointer, "0 or 1", value)
        return None

    def stitch(self, value: Any, pointer: str) -> Stitch | None:
        clean = _clean_stitch(value)
        if clean is not None:
            a, b, right_wrong = clean
            return Stitch(a=a, b=b, right_wrong=right_wrong, provenance=self.provenance(pointer))
        shaped = isinstance(value, list) and len(value) in (2, 3) and (len(value) == 2 or value[2] == "right_wrong")
        if not shaped:
            self.report("pattern-stitch-shape", f"expected [side, side] or [side, side, \"right_wrong\"], "
                        f"found {_describe(value)}", pointer, got=_describe(value))
            return None
        sides = [self.stitch_side(v, pointer_join(pointer, i)) for i, v in enumerate(value[:2])]
        if None in sides:
            return None
        return Stitch(a=sides[0], b=sides[1], right_wrong=len(value) == 3, provenance=self.provenance(pointer))

    def stitch_side(self, value: Any, pointer: str) -> EdgeRef | None:
        obj = self.obj(value, pointer, "a stitch side {\"panel\": NAME, \"edge\": K}")
        if obj is None:
            return None
        self.unknown_keys(obj, ("panel", "edge"), pointer)
        panel = self.field(obj, "panel", pointer, self.panel_name)
        edge = self.field(obj, "edge", pointer, self.index)
        if panel is None or edge is None:
            return None
        return EdgeRef(panel=panel, edge=edge)


    def panel_name(self, value: Any, pointer: str) -> str | None:
        if isinstance(value, str):
            return value
        self.wrong(pointer, "a panel name", value)
        return None


_CURVATURE_READERS: dict[str, Callable[[_Reader, Any, str], Curvature | None]] = {
    "quadratic": lambda r, params, p: r.bezier(params, p, 1),
    "cubic": lambda r, params, p: r.bezier(params, p, 2),
    "circle": lambda r, params, p: r.circle(params, p),
}


# --- the clean fast path: values the reader accepts as they are, recognised without pointers.
# Each returns None for anything else, which the reader's checks then read (and report) as before.

_EDGE_KEYS = frozenset(("endpoints", "label", "curvature"))
_CURVATURE_KEYS = frozenset(("type", "params"))
_SIDE_KEYS = frozenset(("panel", "edge"))
_BEZIER_CONTROLS = {"quadratic": 1, "cubic": 2}


_PANEL_KEYS = frozenset(("translation", "rotation", "vertices", "edges", "label"))
_PANEL_REQUIRED = frozenset(("translation", "rotation", "vertices", "edges"))


def _clean_panel(value: Any) -> tuple | None:
    """(vertices, each edge's :func:`_clean_edge`, translation, rotation, label) of a panel object
    with nothing to report, as :meth:`_Reader.panel` builds them; None when it has anything else."""
    if type(value) is not dict or not _PANEL_REQUIRED <= value.keys() <= _PANEL_KEYS:
        return None
    translation, rotation = _clean_vector(value["translation"], 3), _clean_vector(value["rotation"], 3)
    vertices, edges, label = value["vertices"], value["edges"], value.get("label")
    if translation is None or rotation is None or type(vertices) is not list or type(edges) is not list:
        return None
    if label is not None and type(label) is not str or "label" in value and label is None:
        return None
    points = tuple(_clean_vector(item, 2) for item in vertices)
    clean_edges = [_clean_edge(item) for item in edges]
    if None in points or None in clean_edges:
        return None
    return points, clean_edges, translation, rotation, label or None


def _clean_vector(value: Any, size: int) -> tuple[float, ...] | None:
    return _finite_floats(value) if type(value) is list and len(value) == size else None


def _clean_edge(value: Any) -> tuple[int, int, Curvature | None, str | None] | None:
    """(start, end, curvature, label) of an edge object with nothing to report, as
    :meth:`_Reader.edge` builds them; None when it has anything else (a circle's arc included)."""
    if type(value) is not dict or not value.keys() <= _EDGE_KEYS:
        return None
    ends = value.get("endpoints")
    if type(ends) is not list or len(ends) != 2:
        return None
    start, end = ends
    if type(start) is not int or type(end) is not int or start < 0 or end < 0:
        return None
    label = value.get("label")
    if label is not None and type(label) is not str or "label" in value and label is None:
        return None
    if "curvature" not in value:
        return start, end, None, label or None
    curvature = _clean_bezier(value["curvature"])
    return None if curvature is None else (start, end, curvature, label or None)


def _clean_bezier(value: Any) -> Curvature | None:
    if type(value) is not dict or value.keys() != _CURVATURE_KEYS:
        return None
    count, params = _BEZIER_CONTROLS.get(value["type"]) if type(value["type"]) is str else None, value["params"]
    if count is None or type(params) is not list or len(params) != count:
        return None
    points = [_finite_floats(p) if type(p) is list and len(p) == 2 else None for p in params]
    if None in points:
        return None
    return Curvature.quadratic(*points[0]) if count == 1 else Curvature.cubic(*points)


def _clean_stitch(value: Any) -> tuple[EdgeRef, EdgeRef, bool] | None:
    if type(value) is not list or not (len(value) == 2 or len(value) == 3 and value[2] == "right_wrong"):
        return None
    sides = [_clean_side(side) for side in value[:2]]
    return None if None in sides else (sides[0], sides[1], len(value) == 3)


def _clean_side(value: Any) -> EdgeRef | None:
    if type(value) is not dict or value.keys() != _SIDE_KEYS:
        return None
    panel, edge = value["panel"], value["edge"]
    if type(panel) is not str or type(edge) is not int or edge < 0:
        return None
    return EdgeRef(panel=panel, edge=edge)


def _finite_float(value: int | float) -> float | None:
    try:
        number = float(value)
    except OverflowError:  # an integer beyond the largest float
        return None
    return number if math.isfinite(number) else None


def _finite_floats(values: list) -> tuple[float, ...] | None:
    """Every value as a float when all are finite JSON numbers: the common case, checked without
    a pointer per value. None when any is not; the reader's slow path then reports it."""
    for value in values:
        if type(value) is not float and type(value) is not int:
            return None
    numbers = tuple(map(_finite_float, values))
    return None if None in numbers else numbers


def _number_text(value: int | float) -> str:
    text = repr(value)
    return text if len(text) <= 40 else f"{text[:12]}... ({len(text)} digits)"


def _describe(value: Any) -> str:
    kinds = {dict: "an object", list: "a list", str: "a string", bool: "a boolean", type(None): "null"}
    for kind, word in kinds.items():
        if isinstance(value, kind):
            if kind is list:
                return f"a list of {len(value)}"
            if kind is str:
                return f"the string {value[:40]!r}"
            return word
    return f"the number {value!r}"
