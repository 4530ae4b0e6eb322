"""Safe loading of YAML and JSON documents, keeping where every value came from.

The loader composes the YAML node graph (PyYAML's composer never constructs objects) and
builds plain Python values from it itself, so that:
  * only plain data comes out (no tags, no objects),
  * every value's key and value span is known by its JSON pointer (for diagnostics),
  * duplicate keys, over-deep nesting and alias bombs become diagnostics, not hangs,
  * numbers are read as YAML 1.2 does (``1e-3`` is a number, not a string).
JSON is checked by the JSON parser first (its syntax is stricter), then read the same way.
Design and body files in their usual layout (block mappings of one-line scalars) are read line
by line instead (:mod:`d2gc.inputs.block_yaml`), to the same data; anything else in them, and
anything to report, is read as above.
"""

from __future__ import annotations

import gc
import itertools
import json
import math
import re
import sys
from dataclasses import dataclass, field
from typing import Any, Mapping

import yaml

from d2gc.diagnostics.pointers import pointer_join
from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.inputs import block_yaml

MAX_BYTES = 2_000_000
MAX_DEPTH = 64
MAX_NODES = 200_000

_BaseLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_ScalarNode, _SequenceNode, _MappingNode = yaml.ScalarNode, yaml.SequenceNode, yaml.MappingNode


class _Loader(_BaseLoader):
    """The safe loader (libyaml's where installed), leaving the tag of an untagged plain scalar
    unresolved (None): the composer asks for a tag per node, and a plain scalar's (``1e-3``,
    ``true``, a word) is found by trying a list of regular expressions, where the builder reads
    such a scalar's tag and value together from one table by its text (:func:`_plain_scalar`).
    Every other node's tag follows from its kind, as PyYAML's resolver gives it: no path
    resolver is registered for this class (its own empty table), so the resolver's path
    bookkeeping is skipped too."""

    yaml_path_resolvers: dict = {}

    def resolve(self, kind, value, implicit):
        if kind is _ScalarNode:
            return None if implicit[0] else _STR
        return _SEQ if kind is _SequenceNode else _MAP

    def descend_resolver(self, current_node, current_index):
        return None

    def ascend_resolver(self):
        return None


#: a resolver for plain scalars' tags (the one PyYAML's safe loaders use)
_RESOLVER = yaml.resolver.Resolver()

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
    #: how :mod:`d2gc.inputs.block_yaml` read ``data`` where a template's plan read it: its
    #: layout (:class:`block_yaml.Layout`, whose ``data`` is this data), else None
    layout: block_yaml.Layout | None = field(default=None, compare=False, repr=False)

    def location(self, pointer: str, *, key: bool = False) -> Location:
        """The location of the value (or key) at ``pointer``, falling back to its parent."""
        spans = self.key_spans if key else self.value_spans
        probe = pointer
        while True:
            span = spans.get(probe) or (self.value_spans.get(probe) if key else None)
            if span is not None or probe == "":
                break
            probe = probe.rsplit("/", 1)[0] if "/" in probe else ""  # not a pointer: the document's place
        if span is None:
            return Location(file=self.path, pointer=pointer)
        return Location(self.path, span.line, span.column, span.end_line, span.end_column, pointer)


def _span(node: yaml.Node) -> Span:
    start, end = node.start_mark, node.end_mark
    return Span(start.line + 1, start.column + 1, end.line + 1, end.column + 1)


class _Budget(Exception):
    def __init__(self, code: str, node: yaml.Node, limit: int):
        self.code, self.node, self.limit = code, node, limit


class _Unreadable(Exception):
    """A scalar whose number cannot be read, with its node and pointer, to place the diagnostic."""

    def __init__(self, node: yaml.ScalarNode, pointer: str, error: Exception):
        self.node, self.pointer, self.error = node, pointer, error


class _Builder:
    """Turns a composed node graph into plain data, recording problems. Spans are not recorded:
    :class:`NodeSpans` finds them in the node graph when a diagnostic asks for one. The path
    of the node being built is kept as a list of tokens, made a pointer only for a problem.
    A container reads its plain scalar children itself (the bulk of a document), with the node
    count and depth checks :meth:`build` makes, from the table of plain values seen before."""

    def __init__(self, path: str | None, is_json: bool = False):
        self.path = path
        self.is_json = is_json
        self.diagnostics: list[Diagnostic] = []
        self.nodes = 0
        self._tokens: list[str | int] = []
        self._plain = _PLAIN_VALUES[is_json]

    def pointer(self) -> str:
        pointer = ""
        for token in self._tokens:
            pointer = pointer_join(pointer, token)
        return pointer

    def _loc(self, node: yaml.Node, pointer: str) -> Location:
        s = _span(node)
        return Location(self.path, s.line, s.column, s.end_line, s.end_column, pointer)

    def build(self, node: yaml.Node, depth: int = 0) -> Any:
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise _Budget("input-too-many-nodes", node, MAX_NODES)
        if depth > MAX_DEPTH:
            raise _Budget("input-too-deep", node, MAX_DEPTH)
        kind = type(node)
        if kind is _MappingNode:
            return self._mapping(node, depth)
        if kind is _SequenceNode:
            return self._sequence(node, depth)
        return self._scalar(node)

    def _sequence(self, node: yaml.SequenceNode, depth: int) -> list:
        if node.tag != _SEQ:
            self._check_tag(node, _SEQ)
        out = []
        append, plain, nodes = out.append, self._plain, self.nodes
        tokens = self._tokens
        tokens.append(0)
        shallow = depth < MAX_DEPTH
        for index, item in enumerate(node.value):
            tokens[-1] = index
            if shallow and item.tag is None and nodes < MAX_NODES:  # what build() would check
                nodes += 1
                value = plain.get(item.value, _UNSEEN)
                append(self._scalar(item) if value is _UNSEEN else value)
            else:
                self.nodes = nodes
                append(self.build(item, depth + 1))
                nodes = self.nodes
        self.nodes = nodes
        tokens.pop()
        return out

    def _check_tag(self, node: yaml.Node, expected: str) -> None:
        if node.tag != expected:
            self._refuse_tag(node, node.tag)

    def _refuse_tag(self, node: yaml.Node, tag: str) -> None:
        self.diagnostics.append(make(
            "yaml-unsupported-tag", f"tag {tag!r} is not allowed here",
            self._loc(node, self.pointer()), tag=tag))

    def _mapping(self, node: yaml.MappingNode, depth: int) -> dict:
        if node.tag != _MAP:
            self._check_tag(node, _MAP)
        out: dict[str, Any] = {}
        plain = self._plain
        repeats: dict[str, int] | None = None  # key -> its places so far, for keys given twice
        tokens = self._tokens
        tokens.append("")
        shallow, nodes = depth < MAX_DEPTH, self.nodes
        for key_node, value_node in node.value:
            key = plain.get(key_node.value, _UNSEEN) if key_node.tag is None else _UNSEEN
            if type(key) is not str:
                tokens.pop()  # a key's own problems are placed at its mapping
                key = self._key(key_node)
                tokens.append("")
                if key is _UNSEEN:
                    continue
            tokens[-1] = key
            if key in out:
                repeats = repeats or {}
                repeats[key] = repeats.get(key, 1) + 1
                self._duplicate(node, key_node, key, repeats[key] - 1)
            if shallow and value_node.tag is None and nodes < MAX_NODES:  # what build() would check
                nodes += 1
                value = plain.get(value_node.value, _UNSEEN)
                out[key] = self._scalar(value_node) if value is _UNSEEN else value
            else:
                self.nodes = nodes
                out[key] = self.build(value_node, depth + 1)
                nodes = self.nodes
        self.nodes = nodes
        tokens.pop()
        return out

    def _key(self, key_node: yaml.Node) -> Any:
        """A mapping key's name, or _UNSEEN (reported) where it is not a name."""
        if not isinstance(key_node, yaml.ScalarNode):
            kind = "a list" if isinstance(key_node, yaml.SequenceNode) else "a mapping"
            self.diagnostics.append(make(
                "key-not-string", f"a mapping key is {kind}, not a name",
                self._loc(key_node, self.pointer()), key=kind))
            return _UNSEEN
        key = self._scalar(key_node)
        if not isinstance(key, str):
            self.diagnostics.append(make(
                "key-not-string", f"mapping key {key!r} is not a name",
                self._loc(key_node, self.pointer()), key=repr(key)))
            return _UNSEEN
        return key

    def _duplicate(self, node: yaml.MappingNode, key_node: yaml.Node, key: str, before: int) -> None:
        """duplicate-key, naming the line of the key's previous place (its ``before``-th) in the mapping."""
        places = (other for other, _ in node.value
                  if isinstance(other, yaml.ScalarNode) and _scalar_value(other, self.is_json) == key)
        first = _span(next(itertools.islice(places, before - 1, None)))
        self.diagnostics.append(make(
            "duplicate-key", f"key {key!r} is given twice (first on line {first.line})",
            self._loc(key_node, self.pointer()), key=key, first_line=first.line))

    def _scalar(self, node: yaml.ScalarNode) -> Any:
        tag, text = node.tag, node.value
        try:
            if tag is None:
                refused, value = _plain_scalar(text, self.is_json)
                if refused is not None:
                    self._refuse_tag(node, refused)
                return value
            if tag not in _SCALAR_TAGS:
                self._refuse_tag(node, tag)
                return text
            return _tagged_value(tag, text, node.style in (None, ""), self.is_json)
        except (ValueError, OverflowError) as exc:  # a number Python cannot hold, a sexagesimal
            raise _Unreadable(node, self.pointer(), exc) from None


_UNSEEN = object()
#: plain scalar text -> its value, for YAML and for JSON (which reads NaN and Infinity as
#: numbers): a document's keys and most of its values are the same words in every design
_PLAIN_VALUES: tuple[dict[str, Any], dict[str, Any]] = ({}, {})
_PLAIN_VALUES_MAX, _PLAIN_TEXT_MAX = 50_000, 80


def _plain_scalar(text: str, is_json: bool) -> tuple[str | None, Any]:
    """(None, value) of an untagged plain scalar, remembered by its text; (tag, text) where
    its resolved tag (a timestamp, ``<<``) is not one d2gc reads."""
    values = _PLAIN_VALUES[is_json]
    value = values.get(text, _UNSEEN)
    if value is not _UNSEEN:
        return None, value
    tag = _RESOLVER.resolve(_ScalarNode, text, (True, False))
    if tag not in _SCALAR_TAGS:
        return tag, text
    value = _tagged_value(tag, text, True, is_json)
    if len(text) <= _PLAIN_TEXT_MAX:
        if len(values) >= _PLAIN_VALUES_MAX:
            values.clear()
        values[text] = value
    return None, value


def _block_scalar(text: str) -> Any:
    """The value of a plain YAML scalar for :mod:`d2gc.inputs.block_yaml`; ValueError where the
    builder would report it (a tag d2gc does not read), to leave the text to the builder."""
    refused, value = _plain_scalar(text, False)
    if refused is not None:
        raise ValueError(refused)
    return value


def _scalar_value(node: yaml.ScalarNode, is_json: bool) -> Any:
    """The plain value of a scalar node, as YAML 1.2 reads it (a tag not allowed keeps the text)."""
    tag, text = node.tag, node.value
    if tag is None:
        return _plain_scalar(text, is_json)[1]
    if tag not in _SCALAR_TAGS:
        return text
    return _tagged_value(tag, text, node.style in (None, ""), is_json)


def _tagged_value(tag: str, text: str, plain: bool, is_json: bool) -> Any:
    """The value of a scalar's text under an allowed tag (``plain``: written without quotes)."""
    if tag == _STR:
        if plain and _NUMBER_12.match(text):
            return _number(text)
        if plain and is_json and text in _JSON_CONSTANTS:
            return _JSON_CONSTANTS[text]
        return text
    if tag == _NULL:
        return None
    if tag == _BOOL:
        return text.lower() in ("true", "yes", "on", "y")
    if tag == _INT:
        return _yaml_int(text)
    return _yaml_float(text)


class NodeGraph:
    """A loaded document's composed node graph, walked by JSON pointer: a pointer leads where the
    builder's data has its value, through string keys (the last of duplicated ones) and list
    indexes. Each mapping's keys are indexed the first time a pointer passes through it, and
    each pointer's end is kept, so a reader that asks for the location of every value it reads
    pays about what a table of spans made while loading cost, and a loader that is never asked
    pays nothing. The graph itself may be deferred (:class:`DeferredGraph`)."""

    def __init__(self, root: "yaml.Node | DeferredGraph | None", is_json: bool):
        self._source, self.is_json = root, is_json
        self._ends: dict[str, tuple[yaml.Node | None, yaml.Node] | None] = {}
        self._keys: dict[int, dict[str, tuple[yaml.Node, yaml.Node]]] = {}

    @property
    def root(self) -> yaml.Node | None:
        source = self._source
        return source.node() if isinstance(source, DeferredGraph) else source

    def end(self, pointer: str) -> tuple[yaml.Node | None, yaml.Node] | None:
        """(key node or None, value node) at ``pointer``; None where the data has no value."""
        if pointer in self._ends:
            return self._ends[pointer]
        found = self._walk(pointer)
        self._ends[pointer] = found
        return found

    def _walk(self, pointer: str) -> tuple[yaml.Node | None, yaml.Node] | None:
        node, key_node = self.root, None
        if node is None or not isinstance(pointer, str) or (pointer and not pointer.startswith("/")):
            return None
        for token in (pointer.split("/")[1:] if pointer else ()):
            token = token.replace("~1", "/").replace("~0", "~")
            if isinstance(node, yaml.MappingNode):
                pair = self.entries(node).get(token)
                if pair is None:
                    return None
                key_node, node = pair
            elif isinstance(node, yaml.SequenceNode):
                if not (token.isdigit() and str(int(token)) == token and int(token) < len(node.value)):
                    return None
                key_node, node = None, node.value[int(token)]
            else:
                return None
        return key_node, node

    def entries(self, node: yaml.MappingNode) -> dict[str, tuple[yaml.Node, yaml.Node]]:
        """A mapping's string keys -> (key node, value node), the last of duplicated keys."""
        index = self._keys.get(id(node))
        if index is None:
            index = {}
            for key_node, value_node in node.value:
                if isinstance(key_node, yaml.ScalarNode):
                    key = _scalar_value(key_node, self.is_json)
                    if isinstance(key, str):
                        index.pop(key, None)  # a duplicated key takes the later place, as in the data
                        index[key] = (key_node, value_node)
            self._keys[id(node)] = index
        return index


class _Mark:
    __slots__ = ("line", "column")

    def __init__(self, line: int, column: int):
        self.line, self.column = line, column


class _Placed:
    """A scalar's place as a node's marks (what :func:`_span` reads)."""

    __slots__ = ("start_mark", "end_mark")

    def __init__(self, place: block_yaml.Place):
        self.start_mark, self.end_mark = _Mark(place[0], place[1]), _Mark(place[2], place[3])


class BlockGraph(NodeGraph):
    """The node graph of a text :mod:`d2gc.inputs.block_yaml` read: the place of a scalar
    written on its line (the most a diagnostic asks for) is found in the text; anything else
    (a mapping's or list's place, every place at once) in the graph composed the first time
    one is asked for."""

    def __init__(self, text: str, data: Any):
        super().__init__(DeferredGraph(text, is_json=False), False)
        self._lined, self._data = "\n" + text, data

    def _walk(self, pointer: str) -> tuple[yaml.Node | None, yaml.Node] | None:
        tokens = _data_tokens(self._data, pointer)
        if tokens is None:
            return None
        key_place, value_place = block_yaml.place(self._lined, self._data, tokens)
        if value_place is block_yaml.ELSEWHERE:
            if key_place is None:
                return super()._walk(pointer)
            return _Placed(key_place), _Composed(self, pointer)
        return (None if key_place is None else _Placed(key_place)), _Placed(value_place)


class _Composed:
    """A value's node in the composed graph, composed when its marks are read (a mapping's key
    is placed from the text, its value only where its own place is asked for)."""

    __slots__ = ("_graph", "_pointer")

    def __init__(self, graph: BlockGraph, pointer: str):
        self._graph, self._pointer = graph, pointer

    def _node(self) -> yaml.Node:
        return NodeGraph._walk(self._graph, self._pointer)[1]

    @property
    def start_mark(self):
        return self._node().start_mark

    @property
    def end_mark(self):
        return self._node().end_mark


def _data_tokens(data: Any, pointer: str) -> list[str] | None:
    """The tokens of ``pointer`` where it leads to a value of ``data`` as :meth:`NodeGraph._walk`
    follows one (string keys, list indexes written plainly), else None."""
    if not isinstance(pointer, str) or (pointer and not pointer.startswith("/")):
        return None
    tokens = [token.replace("~1", "/").replace("~0", "~") for token in pointer.split("/")[1:]] if pointer else []
    node = data
    for token in tokens:
        if type(node) is dict:
            if token not in node:
                return None
            node = node[token]
        elif type(node) is list:
            if not (token.isdigit() and str(int(token)) == token and int(token) < len(node)):
                return None
            node = node[int(token)]
        else:
            return None
    return tokens


class NodeSpans(Mapping):
    """The spans of a loaded document's values (or, with ``keys``, of its mapping keys) by JSON
    pointer, looked up in its :class:`NodeGraph` when asked: loading computes none, a
    diagnostic's location computes the one it needs."""

    def __init__(self, graph: NodeGraph, keys: bool = False):
        self._graph, self._keys = graph, keys
        self._every: dict[str, Span] | None = None

    def __getitem__(self, pointer: str) -> Span:
        found = self._graph.end(pointer)
        chosen = None if found is None else found[0] if self._keys else found[1]
        if chosen is None:
            raise KeyError(pointer)
        return _span(chosen)

    def __contains__(self, pointer: object) -> bool:
        try:
            self[pointer]  # type: ignore[index]
        except KeyError:
            return False
        return True

    def _all(self) -> dict[str, Span]:
        if self._every is None:
            every: dict[str, Span] = {}
            root = self._graph.root
            if root is not None:
                self._collect(root, None, "", 0, every)
            self._every = every
        return self._every

    def _collect(self, node: yaml.Node, key_node: yaml.Node | None, pointer: str, depth: int,
                 every: dict[str, Span]) -> None:
        chosen = key_node if self._keys else node
        if chosen is not None:
            every[pointer] = _span(chosen)
        if depth >= MAX_DEPTH:
            return
        if isinstance(node, yaml.MappingNode):
            for key, (k, v) in self._graph.entries(node).items():
                self._collect(v, k, pointer_join(pointer, key), depth + 1, every)
        elif isinstance(node, yaml.SequenceNode):
            for index, item in enumerate(node.value):
                self._collect(item, None, pointer_join(pointer, index), depth + 1, every)

    def __iter__(self):
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())


def _number(text: str) -> int | float:
    if re.fullmatch(r"[-+]?\d+", text):
        return int(text)
    return float(text)


_LONG_DIGITS = re.compile(r"\d{%d,}" % (sys.get_int_max_str_digits() + 1))


def _unreadable_number(text: str, path: str | None, stop: _Unreadable) -> Diagnostic:
    """A number the reader cannot hold: one longer than Python converts (placed at its digits),
    or another number the conversion refused (placed at its scalar)."""
    found = _LONG_DIGITS.search(text, min(stop.node.start_mark.index, len(text)), stop.node.end_mark.index)
    if found is None:
        return make("yaml-syntax", f"cannot read a number: {stop.error}", _span(stop.node).location(path, stop.pointer))
    line = text.count("\n", 0, found.start()) + 1
    column = found.start() - (text.rfind("\n", 0, found.start()) + 1) + 1
    digits = found.end() - found.start()
    return make("yaml-syntax", f"a number of {digits} digits: d2gc reads numbers of at most "
                f"{sys.get_int_max_str_digits()} digits", Location(path, line, column, line, column + digits),
                hint="Write the value in range (every design parameter and measurement is a small number).")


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
    """Read a regular file within the size limit (:mod:`d2gc.inputs.safe_files`), turning
    refusals and OS errors into diagnostics."""
    from d2gc.inputs.safe_files import read_checked

    return read_checked(path, MAX_BYTES)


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
    # a character is at most 4 bytes of UTF-8: most texts need no encoding to tell
    if len(text) * 4 > MAX_BYTES and len(text.encode("utf-8", "surrogatepass")) > MAX_BYTES:
        return None, [make("file-too-large", f"the document is larger than {MAX_BYTES} bytes",
                           Location(file=path), max=MAX_BYTES, unit="bytes")]
    if not text.strip():
        what = "the file is empty" if not text else "the document is empty (whitespace only)"
        return None, [make("file-empty", what, Location(file=path))]
    surrogate = None if text.isascii() else LONE_SURROGATE.search(text)
    if surrogate is not None:  # text from a caller, not a file: a file's bytes decode to none
        return None, [_surrogate_problem(text, surrogate.start(), path)]
    is_json = (path or "").lower().endswith(".json") or text.lstrip().startswith(("{", "["))
    if is_json:
        problem = _json_syntax(text, path)
        if problem is not None:
            return None, [problem]
    return _load_yaml(text, path, is_json)


#: a UTF-16 surrogate on its own: a str may hold one, UTF-8 (and so YAML) cannot
LONE_SURROGATE = re.compile("[\ud800-\udfff]")


def _surrogate_problem(text: str, index: int, path: str | None) -> Diagnostic:
    line = text.count("\n", 0, index) + 1
    column = index - (text.rfind("\n", 0, index) + 1) + 1
    return make("file-not-text", f"the text holds a lone surrogate (U+{ord(text[index]):04X}), which is not "
                "UTF-8 text", Location(path, line, column, line, column + 1), character=index)


def _json_syntax(text: str, path: str | None) -> Diagnostic | None:
    try:
        json.loads(text, parse_constant=float)
    except json.JSONDecodeError as exc:
        return make("json-syntax", exc.msg, Location(path, exc.lineno, exc.colno, exc.lineno, exc.colno + 1))
    except RecursionError:
        return _too_deep_at(None, path)
    except ValueError:  # valid JSON the parser cannot hold (an integer past Python's digit limit):
        return None     # the YAML reader below reports it at its place
    return None


def _load_yaml(text: str, path: str | None, is_json: bool) -> tuple[Document | None, list[Diagnostic]]:
    """:func:`_read_yaml` with Python's cyclic garbage collection paused (where it runs): composing
    and building a document allocates a few objects per character, and the collector, run every
    700 of them, walks more and more of a warm process's objects the more often it runs, to find
    no cycle (nodes and plain data hold none, but for an alias inside its anchor), a third of the
    loading time. Once resumed, it looks at what was allocated meanwhile in one pass. (A plain
    try/finally: a generator-based context manager costs more than the pause saves on a small file.)"""
    if not gc.isenabled():
        return _read_yaml(text, path, is_json)
    gc.disable()
    try:
        return _read_yaml(text, path, is_json)
    finally:
        gc.enable()


def _read_yaml(text: str, path: str | None, is_json: bool) -> tuple[Document | None, list[Diagnostic]]:
    if not is_json and _tree_within_budget(text):
        data, layout = block_yaml.read_laid_out(text, _PLAIN_VALUES[False], _block_scalar)
        if data is not None:  # nothing to report: the node graph is composed only for a location
            graph = BlockGraph(text, data)
            return Document(path, text, data, NodeSpans(graph), NodeSpans(graph, keys=True), layout), []
    crowded = _crowded(text, path, is_json)
    if crowded is not None:
        return None, [crowded]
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
    except _Unreadable as stop:
        return None, [_unreadable_number(text, path, stop)]
    graph = NodeGraph(node, is_json)
    doc = Document(path, text, data, NodeSpans(graph), NodeSpans(graph, keys=True))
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


_NODE_EVENTS = (yaml.ScalarEvent, yaml.SequenceStartEvent, yaml.MappingStartEvent, yaml.AliasEvent)


def _crowded(text: str, path: str | None, is_json: bool) -> Diagnostic | None:
    """input-too-many-nodes for a document with more than MAX_NODES values written out,
    counted on the parser's events before anything is composed: composing a 950,000-item list
    only for the builder to stop at MAX_NODES took seconds. Texts too short to hold that many
    are not parsed twice; a syntax error is left to the composer to report."""
    if 2 * len(text) + 1 <= MAX_NODES:
        return None
    count = 0
    try:
        for event in yaml.parse(_json_as_yaml(text) if is_json else text, Loader=_Loader):
            count += isinstance(event, _NODE_EVENTS)
            if count > MAX_NODES:
                return make("input-too-many-nodes", _BUDGET_MESSAGES["input-too-many-nodes"].format(
                    limit=MAX_NODES), _syntax_location(path, event.start_mark), max=MAX_NODES)
    except (yaml.YAMLError, RecursionError):
        return None
    return None


def _check_expansion(root: yaml.Node) -> None:
    """Refuse an alias bomb before building anything: its expanded size, from the shared node graph.

    An alias is the same node object as its anchor, so sizes are memoized by identity and
    the check is linear in the text, however large the expansion.
    """
    sizes: dict[int, int] = {}
    open_nodes: set[int] = set()

    def size(node: yaml.Node, depth: int) -> int:
        if id(node) in open_nodes:  # an alias inside its own anchor (`&a [*a]`): an endless expansion
            raise _Budget("input-too-many-nodes", node, MAX_NODES)
        if id(node) not in sizes:
            open_nodes.add(id(node))
            # Over-deep documents are left to the builder, which reports input-too-deep.
            kids = _children(node) if depth <= MAX_DEPTH else []
            sizes[id(node)] = 1 + sum(size(k, depth + 1) for k in kids)
            open_nodes.discard(id(node))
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


class DeferredGraph:
    """The YAML node graph of a text read without it (JSON by the JSON parser, YAML by
    :mod:`d2gc.inputs.block_yaml`), composed the first time a span is asked for (None where
    PyYAML cannot compose what the JSON parser read: no spans, as :func:`load_text` gives)."""

    def __init__(self, text: str, is_json: bool = True):
        self._text: str | None = text
        self._is_json = is_json
        self._node: yaml.Node | None = None

    def node(self) -> yaml.Node | None:
        if self._text is not None:
            text, self._text = self._text, None
            try:
                self._node = yaml.compose(_json_as_yaml(text) if self._is_json else text, Loader=_Loader)
            except (yaml.YAMLError, RecursionError):
                self._node = None
        return self._node


def load_json_exact(text: str, path: str | None = None) -> tuple[Document | None, list[Diagnostic]]:
    """JSON text as the JSON parser reads it (exact JSON numbers, where the YAML-based loader
    reads some exponent forms its own way), with :func:`load_text`'s checks, diagnostics and
    spans. A text that passes every check (the common case: a file d2gc wrote) is parsed once,
    by the JSON parser, and its node graph is composed only if a location is asked for;
    anything else goes through :func:`load_text`, which reports it."""
    data = _clean_json(text, path)
    if data is _NOT_CLEAN:
        doc, problems = load_text(text, path)
        if doc is None:
            return None, problems
        return Document(doc.path, doc.text, json.loads(text, parse_constant=float), doc.value_spans,
                        doc.key_spans), problems
    graph = NodeGraph(DeferredGraph(text), True)
    return Document(path, text, data, NodeSpans(graph), NodeSpans(graph, keys=True)), []


_NOT_CLEAN = object()
#: a character that YAML's reader may refuse where JSON takes it (controls, DEL, whatever is not
#: ASCII): such a text is read the long way, which reports what the reader says about it; the
#: JSON d2gc writes is plain ASCII (non-ASCII characters escaped)
_BEYOND_PLAIN_ASCII = re.compile(r"[^\t\n\r\x20-\x7e]")


class _DuplicateKey(Exception):
    pass


def _unique_pairs(pairs: list[tuple[str, Any]]) -> dict:
    out = dict(pairs)
    if len(out) != len(pairs):
        raise _DuplicateKey
    return out


def _clean_json(text: str, path: str | None) -> Any:
    """The JSON parser's data of a text :func:`load_text` reads as JSON without a problem, or
    _NOT_CLEAN: a size, emptiness, syntax, duplicate key, depth or size limit to report."""
    is_json = (path or "").lower().endswith(".json") or text.lstrip().startswith(("{", "["))
    if not is_json or not text.strip() or len(text) > MAX_BYTES or _BEYOND_PLAIN_ASCII.search(text):
        return _NOT_CLEAN
    try:
        data = json.loads(text, parse_constant=float, object_pairs_hook=_unique_pairs)
    except (ValueError, RecursionError, _DuplicateKey):
        return _NOT_CLEAN
    # the builder's budgets: every value counts, the root at depth 0; a container's children are
    # counted at once (at its depth + 1) and only containers are walked: most values are numbers
    nodes, stack = 1, [(data, 0)] if isinstance(data, (dict, list)) else []
    while stack:
        value, depth = stack.pop()
        children = value.values() if isinstance(value, dict) else value
        if children:
            nodes += len(children)
            if nodes > MAX_NODES or depth >= MAX_DEPTH:
                return _NOT_CLEAN
            for child in children:
                if isinstance(child, (dict, list)):
                    stack.append((child, depth + 1))
    return data


def _load_json_plain(text: str, path: str | None) -> tuple[Document | None, list[Diagnostic]]:
    return Document(path, text, json.loads(text, parse_constant=float)), []
