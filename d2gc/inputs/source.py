"""Safe loading of YAML and JSON documents, keeping where every value came from.

The loader composes the YAML node graph (PyYAML's composer never constructs objects) and
builds plain Python values from it itself, so that:
  * only plain data comes out (no tags, no objects),
  * every value's key and value span is known by its JSON pointer (for diagnostics),
  * duplicate keys, over-deep nesting and alias bombs become diagnostics, not hangs,
  * numbers are read as YAML 1.2 does (``1e-3`` is a number, not a string).
JSON is checked by the JSON parser first (its syntax is stricter), then read the same way.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

import yaml

from d2gc.diagnostics.pointers import pointer_join
from d2gc.diagnostics import Diagnostic, Location, make

MAX_BYTES = 2_000_000
MAX_DEPTH = 64
MAX_NODES = 200_000

_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_TAG = "tag:yaml.org,2002:"
_SCALAR_TAGS = {_TAG + t for t in ("str", "int", "float", "bool", "null")}
_STR, _INT, _BOOL, _NULL, _SEQ, _MAP = (_TAG + t for t in ("str", "int", "bool", "null", "seq", "map"))
# YAML 1.2 numbers that PyYAML (YAML 1.1) leaves as strings, e.g. 1e-3, 5e+2, 1E6.
_NUMBER_12 = re.compile(r"^[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?$")
# Python's json module reads these bare words as numbers; YAML sees plain strings.
_JSON_CONSTANTS = {"NaN": math.nan, "Infinity": math.inf, "-Infinity": -math.inf}


@dataclass(frozen=True, slots=True)
class Span:
    """A 1-based source span (end just past it): of a YAML value, or of garment-program code."""

    line: int
    column: int
    end_line: int
    end_column: int

    def location(self, file: str | None, pointer: str | None = None) -> Location:
        return Location(file, self.line, self.column, self.end_line, self.end_column, pointer)


@dataclass(frozen=True)
class Document:
    """A loaded document: its plain data and the spans of its keys and values by pointer."""

    path: str | None
    text: str
    data: Any
    value_spans: Mapping[str, Span] = field(default_factory=dict)
    key_spans: Mapping[str, Span] = field(default_factory=dict)

    def location(self, pointer: str, *, key: bool = False) -> Location:
        """The location of the value (or key) at ``pointer``, falling back to its parent."""
        spans = self.key_spans if key else self.value_spans
        probe = pointer
        while True:
            span = spans.get(probe) or (self.value_spans.get(probe) if key else None)
            if span is not None or probe == "":
                break
            probe = probe.rsplit("/", 1)[0]
        if span is None:
            return Location(file=self.path, pointer=pointer)
        return Location(self.path, span.line, span.column, span.end_line, span.end_column, pointer)


def _span(node: yaml.Node) -> Span:
    start, end = node.start_mark, node.end_mark
    return Span(start.line + 1, start.column + 1, end.line + 1, end.column + 1)


class _Budget(Exception):
    def __init__(self, code: str, node: yaml.Node, limit: int):
        self.code, self.node, self.limit = code, node, limit


class _Builder:
    """Turns a composed node graph into plain data, recording spans and problems."""

    def __init__(self, path: str | None, is_json: bool = False):
        self.path = path
        self.is_json = is_json
        self.value_spans: dict[str, Span] = {}
        self.key_spans: dict[str, Span] = {}
        self.diagnostics: list[Diagnostic] = []
        self.nodes = 0

    def _loc(self, node: yaml.Node, pointer: str) -> Location:
        s = _span(node)
        return Location(self.path, s.line, s.column, s.end_line, s.end_column, pointer)

    def build(self, node: yaml.Node, pointer: str = "", depth: int = 0) -> Any:
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise _Budget("input-too-many-nodes", node, MAX_NODES)
        if depth > MAX_DEPTH:
            raise _Budget("input-too-deep", node, MAX_DEPTH)
        if pointer not in self.value_spans:
            self.value_spans[pointer] = _span(node)
        if isinstance(node, yaml.MappingNode):
            return self._mapping(node, pointer, depth)
        if isinstance(node, yaml.SequenceNode):
            if node.tag != _SEQ:
                self._check_tag(node, _SEQ, pointer)
            return [self.build(n, pointer_join(pointer, i), depth + 1) for i, n in enumerate(node.value)]
        return self._scalar(node, pointer)

    def _check_tag(self, node: yaml.Node, expected: str, pointer: str) -> None:
        if node.tag != expected:
            self.diagnostics.append(make(
                "yaml-unsupported-tag", f"tag {node.tag!r} is not allowed here",
                self._loc(node, pointer), tag=node.tag))

    def _mapping(self, node: yaml.MappingNode, pointer: str, depth: int) -> dict:
        if node.tag != _MAP:
            self._check_tag(node, _MAP, pointer)
        out: dict[str, Any] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                kind = "a list" if isinstance(key_node, yaml.SequenceNode) else "a mapping"
                self.diagnostics.append(make(
                    "key-not-string", f"a mapping key is {kind}, not a name",
                    self._loc(key_node, pointer), key=kind))
                continue
            key = self._scalar(key_node, pointer)
            if not isinstance(key, str):
                self.diagnostics.append(make(
                    "key-not-string", f"mapping key {key!r} is not a name",
                    self._loc(key_node, pointer), key=repr(key)))
                continue
            child = pointer_join(pointer, key)
            if key in out:
                first = self.key_spans[child]
                self.diagnostics.append(make(
                    "duplicate-key", f"key {key!r} is given twice (first on line {first.line})",
                    self._loc(key_node, child), key=key, first_line=first.line))
            self.key_spans[child] = _span(key_node)
            self.value_spans.pop(child, None)
            out[key] = self.build(value_node, child, depth + 1)
        return out

    def _scalar(self, node: yaml.ScalarNode, pointer: str) -> Any:
        tag, text = node.tag, node.value
        if tag not in _SCALAR_TAGS:
            self._check_tag(node, _STR, pointer)
            return text
        if tag == _STR:
            plain = node.style in (None, "")  # libyaml writes '' for plain, PyYAML None
            if plain and _NUMBER_12.match(text):
                return _number(text)
            if plain and self.is_json and text in _JSON_CONSTANTS:
                return _JSON_CONSTANTS[text]
            return text
        if tag == _NULL:
            return None
        if tag == _BOOL:
            return text.lower() in ("true", "yes", "on", "y")
        if tag == _INT:
            return _yaml_int(text)
        return _yaml_float(text)


def _number(text: str) -> int | float:
    if re.fullmatch(r"[-+]?\d+", text):
        return int(text)
    return float(text)


def _yaml_int(text: str) -> int:
    clean = text.replace("_", "")
    for prefix, base in (("0x", 16), ("0o", 8), ("0b", 2)):
        if clean.lower().lstrip("+-").startswith(prefix):
            sign = -1 if clean.startswith("-") else 1
            return sign * int(clean.lstrip("+-")[2:], base)
    if ":" in clean:  # YAML 1.1 sexagesimal; keep it rather than guess
        raise ValueError(text)
    return int(clean)


def _yaml_float(text: str) -> float:
    lowered = text.lower().replace("_", "")
    if lowered in (".nan",):
        return math.nan
    if lowered in (".inf", "+.inf"):
        return math.inf
    if lowered == "-.inf":
        return -math.inf
    return float(lowered)


def _syntax_location(path: str | None, mark: Any) -> Location:
    if mark is None:
        return Location(file=path)
    return Location(path, mark.line + 1, mark.column + 1, mark.line + 1, mark.column + 2)


def _decode(raw: bytes, path: str | None) -> tuple[str | None, list[Diagnostic]]:
    if len(raw) > MAX_BYTES:
        return None, [make("file-too-large", f"the file has {len(raw)} bytes; at most {MAX_BYTES} are read",
                           Location(file=path), value=len(raw), max=MAX_BYTES, unit="bytes")]
    if raw.startswith(_UTF16_BOMS):
        return None, [make("file-not-text", "the file is UTF-16 text; d2gc reads UTF-8",
                           Location(file=path), encoding="utf-16")]
    if b"\x00" in raw:
        return None, [make("file-not-text", "the file contains NUL bytes (binary data)",
                           _byte_location(raw, raw.index(b"\x00"), path), offset=raw.index(b"\x00"))]
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        return None, [make("file-not-text", f"the file is not UTF-8 (byte {exc.start}: 0x{raw[exc.start]:02x})",
                           _byte_location(raw, exc.start, path), offset=exc.start)]
    return text, []


_UTF16_BOMS = (b"\xff\xfe", b"\xfe\xff")


def _byte_location(raw: bytes, offset: int, path: str | None) -> Location:
    """Line and column (in characters of the valid text before it) of a byte offset."""
    line_start = raw.rfind(b"\n", 0, offset) + 1
    column = len(raw[line_start:offset].decode("utf-8", "replace")) + 1
    line = raw.count(b"\n", 0, offset) + 1
    return Location(path, line, column, line, column + 1)


def read_bytes(path: str) -> tuple[bytes | None, list[Diagnostic]]:
    """Read a file within the size limit, turning OS errors into diagnostics."""
    p = Path(path)
    try:
        size = p.stat().st_size
        if p.is_dir():
            return None, [make("file-unreadable", f"{path} is a folder, not a file", Location(file=path))]
        if not p.is_file():  # a named pipe or a device would block or never end
            return None, [make("file-unreadable", f"{path} is not a regular file", Location(file=path))]
        if size > MAX_BYTES:
            return None, [make("file-too-large", f"the file has {size} bytes; at most {MAX_BYTES} are read",
                               Location(file=path), value=size, max=MAX_BYTES, unit="bytes")]
        with p.open("rb") as f:
            return f.read(MAX_BYTES + 1), []
    except FileNotFoundError:
        return None, [make("file-not-found", f"no such file: {path}", Location(file=path))]
    except OSError as exc:
        return None, [make("file-unreadable", f"cannot read {path}: {exc.strerror or exc}", Location(file=path))]


def read_text(path: str) -> tuple[str | None, list[Diagnostic]]:
    """A file's text (size-limited, UTF-8), or None and the diagnostics that say why not."""
    raw, problems = read_bytes(path)
    if raw is None:
        return None, problems
    return decode(raw, path)


def decode(raw: bytes, path: str | None = None) -> tuple[str | None, list[Diagnostic]]:
    """Bytes (of a file or standard input) as text, within the size limit, or None and why not."""
    return _decode(raw, path)


def load_path(path: str) -> tuple[Document | None, list[Diagnostic]]:
    raw, problems = read_bytes(path)
    if raw is None:
        return None, problems
    return load_bytes(raw, path)


def load_bytes(raw: bytes, path: str | None = None) -> tuple[Document | None, list[Diagnostic]]:
    text, problems = _decode(raw, path)
    if text is None:
        return None, problems
    return load_text(text, path)


def load_text(text: str, path: str | None = None) -> tuple[Document | None, list[Diagnostic]]:
    """Load YAML or JSON text (JSON when the path ends in .json or the text starts with ``{``)."""
    if len(text.encode("utf-8", "surrogatepass")) > MAX_BYTES:
        return None, [make("file-too-large", f"the document is larger than {MAX_BYTES} bytes",
                           Location(file=path), max=MAX_BYTES, unit="bytes")]
    if not text.strip():
        what = "the file is empty" if not text else "the document is empty (whitespace only)"
        return None, [make("file-empty", what, Location(file=path))]
    is_json = (path or "").lower().endswith(".json") or text.lstrip().startswith(("{", "["))
    if is_json:
        problem = _json_syntax(text, path)
        if problem is not None:
            return None, [problem]
    return _load_yaml(text, path, is_json)


def _json_syntax(text: str, path: str | None) -> Diagnostic | None:
    try:
        json.loads(text, parse_constant=float)
    except json.JSONDecodeError as exc:
        return make("json-syntax", exc.msg, Location(path, exc.lineno, exc.colno, exc.lineno, exc.colno + 1))
    except RecursionError:
        return _too_deep_at(None, path)
    return None


def _load_yaml(text: str, path: str | None, is_json: bool) -> tuple[Document | None, list[Diagnostic]]:
    try:
        node = yaml.compose(_json_as_yaml(text) if is_json else text, Loader=_Loader)
    except yaml.MarkedYAMLError as exc:
        if is_json:  # valid JSON that PyYAML cannot compose: fall back to the JSON parser
            return _load_json_plain(text, path)
        if _LIBYAML_DEPTH_LIMIT in (exc.problem or ""):
            return None, [_too_deep_at(exc.problem_mark, path)]
        return None, [_yaml_syntax(exc, text, path)]
    except yaml.YAMLError as exc:
        return None, [make("yaml-syntax", str(exc).splitlines()[0], Location(file=path))]
    except RecursionError:
        return None, [_too_deep_at(None, path)]
    if node is None:
        return None, [make("file-empty", "the document is empty", Location(file=path))]
    builder = _Builder(path, is_json)
    try:
        if not _tree_within_budget(text):
            _check_expansion(node)
        data = builder.build(node)
    except _Budget as stop:
        return None, [make(stop.code, _BUDGET_MESSAGES[stop.code].format(limit=stop.limit),
                           builder._loc(stop.node, ""), max=stop.limit)]
    except (ValueError, OverflowError) as exc:
        return None, [make("yaml-syntax", f"cannot read a number: {exc}", Location(file=path))]
    doc = Document(path, text, data, MappingProxyType(builder.value_spans), MappingProxyType(builder.key_spans))
    return doc, builder.diagnostics


#: libyaml (as bundled with PyYAML 6.0.5) stops deeply nested flow collections (about 1,000
#: levels) with a scanner error of this text, where older releases and the pure-Python parser hit
#: Python's recursion limit: the same input problem as MAX_DEPTH, so both get input-too-deep.
_LIBYAML_DEPTH_LIMIT = "exceeded maximum nesting depth"


def _too_deep_at(mark, path: str | None) -> Diagnostic:
    """input-too-deep, at the parser's mark where it has one."""
    where = (Location(path, mark.line + 1, mark.column + 1, mark.line + 1, mark.column + 2)
             if mark is not None else Location(file=path))
    return make("input-too-deep", f"the document nests deeper than {MAX_DEPTH} levels", where, max=MAX_DEPTH)


def _yaml_syntax(exc: yaml.MarkedYAMLError, text: str, path: str | None) -> Diagnostic:
    mark = exc.problem_mark or exc.context_mark
    message = " ".join(p for p in (exc.context, exc.problem) if p) or "cannot parse"
    hint = None
    lines = text.splitlines()
    line = lines[mark.line] if mark is not None and mark.line < len(lines) else ""
    at = line[mark.column] if mark is not None and mark.column < len(line) else ""
    indent = line[:len(line) - len(line.lstrip(" \t"))]
    if at == "\t" or (mark is not None and "\t" in indent and mark.column <= len(indent)):
        message = "a tab character where YAML expects spaces (" + message + ")"
        hint = "indent with spaces only; YAML does not allow tabs for indentation"
    elif _at_end(exc, lines) and exc.context_mark is not None:
        mark = exc.context_mark  # the unclosed quote or bracket, not the end of the file
        message += f" (opened at line {mark.line + 1}, column {mark.column + 1})"
        hint = "close the quote or bracket that starts here"
    elif at == ":" and mark is not None and mark.column > _YAML_KEY_LIMIT:
        message = f"a key longer than {_YAML_KEY_LIMIT} characters ({message})"
        hint = f"YAML limits implicit keys to {_YAML_KEY_LIMIT} characters; use a real parameter name"
    return make("yaml-syntax", message, _syntax_location(path, mark), hint=hint)


_YAML_KEY_LIMIT = 1024


def _at_end(exc: yaml.MarkedYAMLError, lines: list[str]) -> bool:
    """The parser ran out of text (an unclosed quote, bracket or brace): its mark is past the
    last line, where no excerpt can show the problem."""
    mark = exc.problem_mark
    return "end of stream" in (exc.problem or "") or "<stream end>" in (exc.problem or "") or \
        (mark is not None and mark.line >= len(lines))

def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _tree_within_budget(text: str) -> bool:
    """True when the node graph can be neither an alias bomb nor too big, from the text alone:
    without a ``*`` there is no alias (the graph is a tree), and a tree has at most about one
    node per character (an empty value still takes its ``:``, ``-``, ``?`` or ``,``), so a text
    of under MAX_NODES / 2 characters cannot reach MAX_NODES. Then the walk of
    :func:`_check_expansion` (a third of the loading time) cannot find anything."""
    return "*" not in text and 2 * len(text) + 1 <= MAX_NODES


def _check_expansion(root: yaml.Node) -> None:
    """Refuse an alias bomb before building anything: its expanded size, from the shared node graph.

    An alias is the same node object as its anchor, so sizes are memoized by identity and
    the check is linear in the text, however large the expansion.
    """
    sizes: dict[int, int] = {}

    def size(node: yaml.Node, depth: int) -> int:
        if id(node) not in sizes:
            # Over-deep documents are left to the builder, which reports input-too-deep.
            kids = _children(node) if depth <= MAX_DEPTH else []
            sizes[id(node)] = 1 + sum(size(k, depth + 1) for k in kids)
        return sizes[id(node)]

    if size(root, 0) <= MAX_NODES:
        return
    node = root
    while True:  # the innermost value that alone is too big: where the aliases fan out
        bigger = [k for k in _children(node) if sizes.get(id(k), 0) > MAX_NODES]
        if not bigger:
            raise _Budget("input-too-many-nodes", node, MAX_NODES)
        node = bigger[0]


_BUDGET_MESSAGES = {
    "input-too-many-nodes": "the document expands to more than {limit} values (alias expansion counted)",
    "input-too-deep": "the document nests deeper than {limit} levels",
}


def _json_as_yaml(text: str) -> str:
    # JSON allows tabs between tokens; YAML's flow context accepts spaces everywhere tabs may be.
    return text.replace("\t", " ")


def _load_json_plain(text: str, path: str | None) -> tuple[Document | None, list[Diagnostic]]:
    return Document(path, text, json.loads(text, parse_constant=float)), []
