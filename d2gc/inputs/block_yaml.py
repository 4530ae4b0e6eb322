"""The block layout of design and body files: its reader and its writer, line by line.

The layout is the YAML that GarmentCode's design files and body files are written in, and the
ones d2gc writes (design records, ``d2gc normalize``, ``d2gc fit``, ``d2gc design``): nested
block mappings of one-line scalars, with block sequences of scalars (``range:`` lists,
indented or not), comments and blank lines.

:func:`read` reads exactly that subset and gives back the plain data the composer-and-builder
path of :mod:`d2gc.inputs.source` gives for it. It says "not mine" (None) for any text it does
not fully understand: a tab, a carriage return or any character outside printable ASCII, flow
collections, anchors, aliases, tags, block scalars, quotes with escapes or on several lines, a
value continued on another line, a document marker or directive, a mapping inside a sequence, a
repeated key, a key that is not a name, an indentation that is not one of its blocks' own, a
scalar the builder would report (a timestamp, a number it cannot hold), a nesting near the depth
limit. The caller then reads the text the long way, which reports whatever there is to report,
so diagnostics are the long way's. Plain scalars resolve through the caller's table
(``resolve``): the same function the builder uses, so the values are identical by construction.
Nothing is recorded about places while reading; :func:`place` finds one scalar's place in the
text when a diagnostic asks.

Designs of one garment template differ only in their leaves' ``v:`` values: the rest of the
text (the keys, every ``range``, ``type`` and ``default_prob`` line) is the same. The second
time the reader meets such a rest (the text with its ``v:`` values cut out), it reads it once
with a placeholder in each cut, checks that this reading is the line loop's for the text, and
keeps it as a plan: a generated function of the values that makes the document's mappings and
lists (:class:`_Plan`). A text of that rest is then read by finding its ``v:`` values, and goes
the line loop's way where any of them is not a one-line scalar the line loop would read.

:func:`dump` is d2gc's one writer of design and body YAML: the bytes of
``yaml.safe_dump(data, **DUMP_OPTIONS)``, always. Data in the layout (names to names, finite
numbers, bools, nulls and lists of those) it writes line by line itself (:func:`dump_in_layout`,
a tenth of PyYAML's time, which is mostly PyYAML's representer), and :func:`read` reads those
lines back as the same data; anything else goes to an emitter of PyYAML's that writes the same
bytes.
"""

from __future__ import annotations

import ast
import math
import re
from itertools import repeat
from typing import Any, Callable

import yaml

#: the longest nesting read here; deeper documents go the long way (its limit is 64)
MAX_DEPTH = 48
#: implicit keys of libyaml are at most 1024 characters; a key near that goes the long way
MAX_KEY = 1000

_KEY = r"[A-Za-z_][A-Za-z0-9_.-]*"
#: a plain one-line scalar of these characters, not starting a sequence entry (``- ``, ``-``)
_PLAIN = r"(?!-(?: |$))[A-Za-z0-9_.+~-](?:[A-Za-z0-9_.+~ -]*[A-Za-z0-9_.+~-])?"
_QUOTED = r"'[ -&(-~]*'|\"[ !#-\[\]-~]*\""
#: trailing spaces and a comment: every character of a line read here is printable ASCII (no
#: tab, carriage return or other control character, nothing YAML's reader might refuse)
_TAIL = r"(?: +#[ -~]*)? *$"
#: one line: indent, entry dash, key and its colon, plain or quoted value, comment
_LINE = re.compile(
    rf"( *)(?:(- +)(?=[^ #])|(?=[^ #]))(?:({_KEY}):(?= |$))? *(?:({_PLAIN})|({_QUOTED}))?{_TAIL}")
_BLANK_LINE = re.compile(r" *(?:#[ -~]*)?")

#: the kinds of line: a key and its value, a key whose value is below it, a sequence entry
_PAIR, _OPEN, _ITEM = range(3)
#: a blank line or a comment
_BLANK = (0, -1, None, None)
#: per scalar reader: line text -> (indent, kind, key, value), for the lines seen before: every
#: design of GarmentCode's layout has the same ``range:``, ``type:`` and ``default_prob:`` lines
_SEEN: dict[Callable[[str], Any], dict[str, tuple[int, int, str | None, Any]]] = {}
_SEEN_MAX, _SEEN_TEXT_MAX = 50_000, 120


class _NotMine(Exception):
    """The text holds something this reader leaves to the long way."""


def read(text: str, table: dict[str, Any], resolve: Callable[[str], Any]) -> dict | None:
    """The data of ``text`` (a block mapping at the top), or None where it is not this subset.

    ``table`` maps plain scalar texts seen before to their values as ``resolve(text)`` gives
    them, which raises ValueError where the long way would report the scalar. Every reading
    makes its own mappings and lists (the scalars in them are immutable)."""
    return read_laid_out(text, table, resolve)[0]


def read_laid_out(text: str, table: dict[str, Any], resolve: Callable[[str], Any]
                  ) -> tuple[dict | None, "Layout | None"]:
    """:func:`read`'s data, with its :class:`Layout` where a template's plan read it (None
    where the line loop did, or the text is not this subset)."""
    try:
        parts = _SLOT.split(text)
        if len(parts) > 1:
            layout = _planned(parts, text, table, resolve)
            if layout is not None:
                return layout.data, layout
        return _structure(text.split("\n"), table, resolve), None
    except (_NotMine, ValueError, OverflowError):
        return None, None


def _line(text: str, table: dict[str, Any], resolve: Callable[[str], Any]) -> tuple[int, int, str | None, Any]:
    """(indent, kind, key, value) of one line; _NotMine for a line of no form read here."""
    found = _LINE.fullmatch(text)
    if found is None:
        if _BLANK_LINE.fullmatch(text):
            return _BLANK
        raise _NotMine
    spaces, dash, key, plain, quoted = found.groups()
    if key is not None:
        if len(key) > MAX_KEY or _scalar(key, None, table, resolve) != key:
            raise _NotMine  # a key the builder reads as null, a bool or a number, or one too long
        if dash is not None:
            raise _NotMine  # a mapping inside a sequence
    if plain is None and quoted is None:
        if key is None:
            raise _NotMine  # an entry without a value on its line
        return len(spaces), _OPEN, key, None
    value = _scalar(plain, quoted, table, resolve)
    if dash is not None:
        return len(spaces), _ITEM, None, value
    if key is None:
        raise _NotMine  # a scalar alone on its line: the top of a document, or a continued one
    return len(spaces), _PAIR, key, value


def _scalar(plain: str | None, quoted: str | None, table: dict[str, Any], resolve: Callable[[str], Any]) -> Any:
    if quoted is not None:
        return quoted[1:-1]  # no escapes, one line: the text between the quotes
    value = table.get(plain, _UNSEEN)
    return resolve(plain) if value is _UNSEEN else value


def _structure(lines: list[str], table: dict[str, Any], resolve: Callable[[str], Any],
               seen: dict[str, tuple[int, int, str | None, Any]] | None = None) -> dict:
    """The block structure of the lines: a block is the run of lines at one indentation, ended
    by a line indented less; a line indented more than its block, where no key opened one, is
    not read here (a continued scalar, or an error the long way reports). ``seen`` is the cache
    of lines read before (by default the one of ``resolve``)."""
    if seen is None:
        seen = _SEEN.get(resolve)
        if seen is None:
            seen = _SEEN[resolve] = {}
    blank, item_kind, open_kind = _BLANK, _ITEM, _OPEN
    known = seen.get
    root: dict = {}
    here: Any = root          # the mapping or sequence the lines at ``indent`` go into
    indent, in_list = 0, False
    outer: list[tuple[Any, int, bool]] = []  # the blocks around ``here``
    opened: tuple[dict, str, int] | None = None  # a key written without a value on its line
    for text in lines:
        entry = known(text)
        if entry is None:
            entry = _line(text, table, resolve)
            if len(text) <= _SEEN_TEXT_MAX:
                if len(seen) >= _SEEN_MAX:
                    seen.clear()
                seen[text] = entry
        if entry is blank:
            continue
        at, kind, key, value = entry
        if opened is not None:  # the line after a key without a value: its block, or the key is null
            parent, name, level = opened
            opened = None
            if at > level or (at == level and kind == item_kind):
                if len(outer) >= MAX_DEPTH:
                    raise _NotMine
                outer.append((here, indent, in_list))
                in_list = kind == item_kind
                here, indent = ([] if in_list else {}), at
                parent[name] = here
        if at != indent or in_list != (kind == item_kind):
            while at < indent or (in_list and at == indent):
                if not outer:
                    raise _NotMine
                here, indent, in_list = outer.pop()
            if at != indent or in_list != (kind == item_kind):
                raise _NotMine
        if in_list:
            here.append(value)
        elif key in here:
            raise _NotMine  # a key given twice: the long way reports it
        else:
            here[key] = value  # null for a key without a value on its line, until its block comes
            if kind == open_kind:
                opened = here, key, at
    if not root:
        raise _NotMine  # comments only: the long way says the document is empty
    return root


_UNSEEN = object()


# --- plans: the documents of one template, read from their v: values -------------------------

#: a leaf's value line (its key ``v``, after the line's indentation): the part of a design that
#: differs between the designs of one template. The plan checks that each cut is such a line.
_SLOT = re.compile(r"v: ([^\n]*)")
#: what follows ``v: `` on a value line the plan reads: the value the line loop reads there
#: (the line's one scalar, nothing after it but spaces and a comment)
_SLOT_VALUE = re.compile(rf"(?:({_PLAIN})|({_QUOTED})){_TAIL}")
#: per scalar reader: the text around the v: values (``\x00`` where they were cut out) -> its
#: plan, or _ONCE (met once), or _NO_PLAN (what the line loop reads there is not a plan's)
_PLANS: dict[Callable[[str], Any], dict[str, Any]] = {}
#: per scalar reader: a v: line's text after ``v: `` -> its value, for the texts seen before
_SLOT_VALUES: dict[Callable[[str], Any], dict[str, Any]] = {}
_PLANS_MAX = 64
_ONCE, _NO_PLAN = object(), object()


class Slot:
    """The placeholder of the ``index``-th v: value: in the reading a plan is made from, and in
    :meth:`Layout.marked`."""

    __slots__ = ("index",)

    def __init__(self, index: int):
        self.index = index


class _Plan:
    """The reading of the texts around one set of v: lines: ``build(values)`` makes the data
    the line loop reads from the text with those values (each a new mapping or list)."""

    def __init__(self, build: Callable[[list], dict], slots: int):
        self.build, self.slots = build, slots


class Layout:
    """A text as its template's plan read it: ``data`` is ``plan.build(values)``, ``values`` are
    its v: values in the text's order and ``raw`` the texts they were read from (what follows
    each ``v: `` on its line). Every text of one template has the same plan, so a reader of
    the data may do once per plan what depends only on the texts around the values (which keys
    there are, where each value is) and read the values alone for each text."""

    __slots__ = ("plan", "raw", "values", "data")

    def __init__(self, plan: _Plan, raw: list[str], values: list, data: dict):
        self.plan, self.raw, self.values, self.data = plan, raw, values, data

    def marked(self) -> dict:
        """The plan's data with a :class:`Slot` in each v: value's place."""
        return self.plan.build([Slot(index) for index in range(self.plan.slots)])

    def __reduce__(self):
        # a plan's code is generated in this process, for it: a pickled or copied document has
        # no layout, and its data is read as the line loop reads it
        return _no_layout, ()


def _no_layout() -> None:
    return None


def _planned(parts: list[str], text: str, table: dict[str, Any], resolve: Callable[[str], Any]) -> Layout | None:
    """The reading of the text split at its v: values (``parts``, the texts around them and the
    values in turn) by its template's plan; None where there is none yet or a value is not one
    the plan reads (the line loop reads the text then)."""
    plans = _PLANS.get(resolve)
    if plans is None:
        plans = _PLANS[resolve] = {}
    around = "\x00".join(parts[::2])  # no \x00 in a text the line loop reads: the cuts are known
    plan = plans.get(around)
    if type(plan) is _Plan:
        return _filled(plan, parts[1::2], table, resolve)
    if plan is None:
        if len(plans) >= _PLANS_MAX:
            _forget_met_once(plans)
        plans[around] = _ONCE  # a template is planned when it comes again
    elif plan is _ONCE:
        plans[around] = _plan(parts, text, table, resolve)
    return None


def _forget_met_once(plans: dict[str, Any]) -> None:
    """Room for more templates: those met once go (a stream of designs each of its own template,
    such as GarmentCode's random samples, whose ranges differ), the plans stay unless they fill it.
    Threads share ``plans``: it is walked in a copy (made in one step) and a key another thread
    removed first is no error."""
    for around in [around for around, plan in plans.copy().items() if plan is _ONCE]:
        plans.pop(around, None)
    if len(plans) >= _PLANS_MAX // 2:
        plans.clear()


def _filled(plan: _Plan, raw: list[str], table: dict[str, Any], resolve: Callable[[str], Any]) -> Layout | None:
    if len(raw) != plan.slots:
        return None  # a \x00 of the text's own: not the plan's text
    values = _values(raw, table, resolve)
    return None if values is None else Layout(plan, raw, values, plan.build(values))


def _values(raw: list[str], table: dict[str, Any], resolve: Callable[[str], Any]) -> list | None:
    """The values of the v: lines with ``raw`` after ``v: ``; None where one is not read by a plan."""
    known = _SLOT_VALUES.get(resolve)
    if known is None:
        known = _SLOT_VALUES[resolve] = {}
    try:  # every text seen before (the common case), in one pass
        return list(map(known.__getitem__, raw))
    except KeyError:
        pass
    values = list(map(known.get, raw, repeat(_UNSEEN)))
    if _UNSEEN in values:
        for index, value in enumerate(values):
            if value is _UNSEEN:
                value = values[index] = _slot_value(raw[index], table, resolve)
                if value is _UNSEEN:
                    return None
                if len(raw[index]) <= _SEEN_TEXT_MAX:
                    if len(known) >= _SEEN_MAX:
                        known.clear()
                    known[raw[index]] = value
    return values


def _slot_value(raw: str, table: dict[str, Any], resolve: Callable[[str], Any]) -> Any:
    """The value of a v: line with ``raw`` after ``v: ``, _UNSEEN where the line loop would not
    read it as the line's one scalar (or not at all: a scalar the builder reports)."""
    found = _SLOT_VALUE.fullmatch(raw)
    if found is None:
        return _UNSEEN
    try:
        return _scalar(found.group(1), found.group(2), table, resolve)
    except (ValueError, OverflowError):
        return _UNSEEN


def _plan(parts: list[str], text: str, table: dict[str, Any], resolve: Callable[[str], Any]) -> Any:
    """The plan of the texts around the v: values in ``parts``; _ONCE to try again with another
    text's values, where this text's are not all read by a plan; _NO_PLAN where the texts
    around them are not read as a plan reads them."""
    raw = parts[1::2]
    values = _values(raw, table, resolve)
    if values is None:
        return _ONCE
    if not all(_starts_line(before) for before in parts[0:-1:2]):
        return _NO_PLAN  # "v: " after something else on its line: not a leaf's value
    marked = "".join(part if number % 2 == 0 else f"v: {_PLACEHOLDER}{number // 2}"
                     for number, part in enumerate(parts))
    slots = {f"{_PLACEHOLDER}{index}": Slot(index) for index in range(len(raw))}
    try:
        skeleton = _structure(marked.split("\n"), slots, resolve, seen={})
        expected = _structure(text.split("\n"), table, resolve)
    except (_NotMine, ValueError, OverflowError):
        return _NO_PLAN
    build = _builder(skeleton, len(raw))
    if build is None or not _same(build(values), expected):
        return _NO_PLAN
    return _Plan(build, len(raw))


#: the plain scalar put in the place of each v: value, numbered, in the reading a plan is made
#: from (a text that holds one itself gets no plan: its placeholders are not each found once)
_PLACEHOLDER = "d2gc_value_"


def _starts_line(before: str) -> bool:
    """Whether the text ``before`` a cut ends in a line's indentation."""
    return not before[before.rfind("\n") + 1:].strip(" ")


def _builder(skeleton: dict, slots: int) -> Callable[[list], dict] | None:
    """A function of the v: values that makes ``skeleton``'s data anew with them in its
    placeholders' places; None where the skeleton holds a scalar no literal writes or does not
    hold each placeholder once."""
    found: list[int] = []
    body = _literal(skeleton, found)
    if body is None or sorted(found) != list(range(slots)):
        return None
    arguments = ast.arguments(posonlyargs=[], args=[ast.arg("v", **_AT)], kwonlyargs=[], kw_defaults=[], defaults=[])
    tree = ast.Expression(ast.Lambda(arguments, body, **_AT))
    return eval(compile(tree, "<block layout plan>", "eval"), {"__builtins__": {}})


_LITERAL_SCALARS = (str, int, float, bool, type(None))
#: the one place of every node of a plan's code (set here: ast.fix_missing_locations would take
#: half the time a plan takes to make)
_AT = {"lineno": 1, "col_offset": 0}


def _literal(node: Any, found: list[int]) -> ast.expr | None:
    if type(node) is dict:
        values = [_literal(value, found) for value in node.values()]
        if None in values:
            return None
        return ast.Dict([ast.Constant(key, **_AT) for key in node], values, **_AT)
    if type(node) is list:
        items = [_literal(item, found) for item in node]
        return None if None in items else ast.List(items, ast.Load(), **_AT)
    if type(node) is Slot:
        found.append(node.index)
        return ast.Subscript(ast.Name("v", ast.Load(), **_AT), ast.Constant(node.index, **_AT), ast.Load(), **_AT)
    return ast.Constant(node, **_AT) if type(node) in _LITERAL_SCALARS else None


def _same(made: Any, read: Any) -> bool:
    """Whether two readings are the same data: types, values (a float's sign and NaN too), order."""
    if type(made) is not type(read):
        return False
    if type(made) is dict:
        return list(made) == list(read) and all(_same(made[key], read[key]) for key in made)
    if type(made) is list:
        return len(made) == len(read) and all(map(_same, made, read))
    return made.hex() == read.hex() if type(made) is float else made == read


# --- places, found when a diagnostic asks for one ---------------------------------------------

#: (line, column, end line, end column), 0-based as YAML's marks
Place = tuple[int, int, int, int]
#: the place of a value this module does not place (a mapping, a list, an empty value)
ELSEWHERE = object()

_INDENT = re.compile(r"\n( *)(?=[^ \n#])")
_ENDS: dict[tuple[int, bool], re.Pattern] = {}


def _block_end(indent: int, entries: bool) -> re.Pattern:
    """The first content line that ends a block under a key at ``indent``: one indented as much
    or less, or for the entries of a sequence at the key's own indentation (``entries``), one
    indented less or one at that indentation that is not an entry."""
    pattern = _ENDS.get((indent, entries))
    if pattern is None:
        pattern = re.compile(rf"\n {{0,{indent - 1}}}(?=[^ \n#])|\n {{{indent}}}(?=[^ \n#-])" if entries and indent
                             else rf"\n(?=[^ \n#-])" if entries else rf"\n {{0,{indent}}}(?=[^ \n#])")
        _ENDS[(indent, entries)] = pattern
    return pattern


def place(lined: str, data: Any, tokens: list[str]) -> tuple[Place | None, Any]:
    """(the key's place or None for a list entry, the value's place or ELSEWHERE) of the value
    at ``tokens`` in the data :func:`read` gave for a text; ``lined`` is that text after a line
    feed. The tokens must lead to a value of ``data``."""
    start, end, indent, node = 0, len(lined), 0, data
    line_at, key_place = None, None
    for number, token in enumerate(tokens):
        if type(node) is dict:
            line_at = lined.find("\n" + " " * indent + token + ":", start, end)
            key_place = (line_at, indent, indent + len(token))
        else:  # a list of scalars: its entry of that index
            line_at = start - 1
            for _ in range(int(token) + 1):
                line_at = lined.find("\n" + " " * indent + "-", line_at + 1, end)
            key_place = None
        node = node[token] if type(node) is dict else node[int(token)]
        if number + 1 < len(tokens):  # into the block under this key
            start = lined.find("\n", line_at + 1)
            indent = len(_INDENT.search(lined, start).group(1))
            level = key_place[1]
            end_at = _block_end(level, indent == level).search(lined, start)
            end = end_at.start() if end_at is not None else len(lined)
    return _places(lined, line_at, key_place, node)


def _places(lined: str, line_at: int, key_place: tuple[int, int, int] | None, node: Any) -> tuple[Place | None, Any]:
    if line_at is None:
        return None, ELSEWHERE  # the document itself
    row = lined.count("\n", 0, line_at)
    keyed = None if key_place is None else (row, key_place[1], row, key_place[2])
    if type(node) is dict or type(node) is list:
        return keyed, ELSEWHERE
    line_end = lined.find("\n", line_at + 1)
    found = _LINE.fullmatch(lined, line_at + 1, len(lined) if line_end < 0 else line_end)
    group = 4 if found.group(4) is not None else 5 if found.group(5) is not None else 0
    if not group:
        return keyed, ELSEWHERE  # an empty value
    first = line_at + 1
    return keyed, (row, found.start(group) - first, row, found.end(group) - first)


# --- the writer --------------------------------------------------------------------------------

#: the options d2gc writes every design and body file with: keys in their order, text as it is,
#: block style throughout
DUMP_OPTIONS = {"sort_keys": False, "allow_unicode": True, "default_flow_style": False}

#: a string that yaml.safe_dump writes plain, unquoted: a name (no indicator, space or quote; a
#: letter first, so never a number, a date or a null) that no implicit YAML 1.1 tag claims; short
#: enough to be a simple key
_YAML_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_-]{0,99}")
_YAML_WORDS = frozenset({"y", "Y", "n", "N", "yes", "Yes", "YES", "no", "No", "NO", "true", "True", "TRUE",
                         "false", "False", "FALSE", "on", "On", "ON", "off", "Off", "OFF", "null", "Null", "NULL"})
_PLAIN_ASCII = re.compile(r"[\x20-\x7e]*")


def dump(data: Any) -> str:
    """``yaml.safe_dump(data, **DUMP_OPTIONS)``, byte for byte (and its RepresenterError for
    what it cannot write). Data in the layout is written here (:func:`dump_in_layout`); other
    data goes to libyaml's emitter (four times faster than PyYAML's), which writes the same
    bytes for a mapping or list whose strings are all printable ASCII, and anything else to
    PyYAML's: libyaml's quotes control and non-ASCII characters otherwise, and ends a document
    of one scalar without PyYAML's ``...`` line."""
    text = dump_in_layout(data)
    if text is not None:
        return text
    fast = getattr(yaml, "CSafeDumper", None)
    dumper = fast if fast is not None and type(data) in (dict, list) and _plain_ascii(data) else yaml.SafeDumper
    return yaml.dump(data, Dumper=dumper, **DUMP_OPTIONS)


def dump_in_layout(data: Any) -> str | None:
    """``yaml.safe_dump(data, **DUMP_OPTIONS)`` for a non-empty dict of names to names, finite
    numbers, bools, nulls, lists of those and such dicts, none of them twice (PyYAML writes a
    second reference to one as an alias); None for anything else (:func:`dump` then asks
    PyYAML). What it writes, :func:`read` reads back as ``data`` (an empty mapping or list is
    written ``{}`` or ``[]``, flow, which the long way reads)."""
    lines: list[str] = []
    if type(data) is not dict or not data or not _block_mapping(data, "", lines, {id(data)}):
        return None
    lines.append("")
    return "\n".join(lines)


def _block_mapping(mapping: dict, indent: str, lines: list[str], seen: set[int]) -> bool:
    for key, value in mapping.items():
        if not _yaml_name(key):
            return False
        if type(value) in (dict, list):
            if id(value) in seen:
                return False
            seen.add(id(value))
        if type(value) is dict and value:
            lines.append(f"{indent}{key}:")
            if not _block_mapping(value, indent + "  ", lines, seen):
                return False
        elif type(value) is list and value:
            items = [None if type(item) in (dict, list) else _yaml_scalar(item) for item in value]
            if None in items:
                return False
            lines.append(f"{indent}{key}:")
            lines += [f"{indent}- {text}" for text in items]  # a sequence in a mapping is not indented
        else:
            text = _yaml_scalar(value)
            if text is None:
                return False
            lines.append(f"{indent}{key}: {text}")
    return True


def _yaml_scalar(value) -> str | None:
    """A scalar as PyYAML's SafeRepresenter spells it, or None for what is not written plain here."""
    if value is None:
        return "null"
    kind = type(value)
    if kind is bool:
        return "true" if value else "false"
    if kind is int:
        return str(value)
    if kind is float:
        if not math.isfinite(value):
            return None
        text = repr(value).lower()
        return text.replace("e", ".0e", 1) if "." not in text and "e" in text else text
    if kind is dict and not value:
        return "{}"
    if kind is list and not value:
        return "[]"
    return value if _yaml_name(value) else None


def _yaml_name(value) -> bool:
    return type(value) is str and _YAML_NAME.fullmatch(value) is not None and value not in _YAML_WORDS


def _simple_key(key) -> bool:
    """Whether both emitters write the key as ``key: value``: PyYAML writes an empty key, or one
    of 123 characters or more (128 with its tag), as ``? key``; libyaml only one of 129 or more."""
    return not isinstance(key, str) or 0 < len(key) < 123


def _plain_ascii(value) -> bool:
    if isinstance(value, str):
        return _PLAIN_ASCII.fullmatch(value) is not None
    if isinstance(value, dict):
        return all(_simple_key(k) and _plain_ascii(k) and _plain_ascii(v) for k, v in value.items())
    if isinstance(value, (list, tuple)):
        return all(_plain_ascii(v) for v in value)
    return value is None or isinstance(value, (bool, int, float))
