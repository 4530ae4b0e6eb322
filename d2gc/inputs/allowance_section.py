"""The ``allowance:`` section of a design document: the seam allowances its printed pattern is
cut with (docs/print.md).

    allowance:
      seam: 1.5          # cm, every seam (default 1)
      hem: 4             # cm, every hem (default 3)
      edges:             # single edges: "panel/edge" -> cm
        skirt_front/2: 2.5
        pant_b_l/waist: 1

An edge is named by its panel and either its index in the pattern JSON's ``edges`` list (from 0)
or its label. Which panels and edges exist is known only once the pattern is compiled, so they
are checked against it then (:func:`d2gc.pattern.emit.printing.resolve_edge_allowances`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from d2gc.diagnostics import Diagnostic, make
from d2gc.diagnostics.pointers import pointer_join
from d2gc.inputs.source import LONE_SURROGATE, Document
from d2gc.inputs.value_checks import describe, is_number, suggest

SECTION = "allowance"
#: the largest allowance a design may ask for (cm); the same bound as --seam-allowance
MAX_ALLOWANCE_CM = 10.0
KEYS = ("seam", "hem", "edges")


@dataclass(frozen=True)
class EdgeAllowance:
    """One edge's allowance as the design names it: ``edge`` is an index or a label."""

    panel: str
    edge: int | str
    cm: float
    pointer: str  # where it is in the document


@dataclass(frozen=True)
class Allowance:
    """A design's allowances (cm); None: not given, the compile options' or the defaults apply."""

    seam: float | None = None
    hem: float | None = None
    edges: tuple[EdgeAllowance, ...] = ()

    def to_data(self) -> dict[str, Any]:
        """The section as a document holds it (what was given only)."""
        data: dict[str, Any] = {key: value for key, value in (("seam", self.seam), ("hem", self.hem))
                                if value is not None}
        if self.edges:
            data["edges"] = {f"{e.panel}/{e.edge}": e.cm for e in self.edges}
        return data


def read_allowance(doc: Document) -> tuple[Allowance | None, list[Diagnostic]]:
    """The document's ``allowance:`` section (None when it has none, or when it has errors)."""
    data = doc.data
    if not isinstance(data, dict) or data.get(SECTION) is None:
        return None, []
    node, pointer = data[SECTION], pointer_join("", SECTION)
    if not isinstance(node, dict):
        return None, [_invalid(doc, pointer, f"`{SECTION}:` should map seam, hem and edges to cm, "
                                             f"got {describe(node)}")]
    problems = [_invalid(doc, pointer_join(pointer, str(key)), f"unknown key {key!r} in `{SECTION}:`",
                         key=True, candidates=suggest(str(key), KEYS))
                for key in node if key not in KEYS]
    seam = _cm(doc, node, "seam", pointer, problems)
    hem = _cm(doc, node, "hem", pointer, problems)
    edges = _edges(doc, node.get("edges"), pointer_join(pointer, "edges"), problems)
    if problems:
        return None, problems
    return Allowance(seam, hem, edges), []


def _cm(doc: Document, node: dict, key: str, pointer: str, problems: list[Diagnostic],
        name: str | None = None) -> float | None:
    if node.get(key) is None:
        return None
    value, at = node[key], pointer_join(pointer, key)
    # an int is finite however long (and may be too long for a float): only a float can be NaN or infinite
    if not is_number(value) or isinstance(value, float) and not math.isfinite(value) or \
            not 0.0 <= value <= MAX_ALLOWANCE_CM:
        problems.append(_invalid(doc, at, f"`{name or SECTION + '.' + key}` is a number of cm from 0 to "
                                          f"{MAX_ALLOWANCE_CM:g}, not {describe(value)}", value=_plain(value)))
        return None
    return float(value)


def _edges(doc: Document, node: Any, pointer: str, problems: list[Diagnostic]) -> tuple[EdgeAllowance, ...]:
    if node is None:
        return ()
    if not isinstance(node, dict):
        problems.append(_invalid(doc, pointer, f"`{SECTION}.edges` should map \"panel/edge\" to cm, "
                                               f"got {describe(node)}"))
        return ()
    out = []
    for key in node:
        at = pointer_join(pointer, str(key))
        if isinstance(key, str) and LONE_SURROGATE.search(key):
            problems.append(_invalid(doc, at, f"the edge name {key!r} holds a lone surrogate (from a JSON escape), "
                                              "which no panel or edge name holds and no file can", key=True))
            continue
        cm = _cm(doc, node, key, pointer, problems, f"{SECTION}.edges.{key}") if isinstance(key, str) else None
        named = _edge_name(key)
        if named is None:
            problems.append(_invalid(doc, at, f"an edge is named \"panel/edge\" (an index from 0 or a label), "
                                              f"not {describe(key)}", key=True))
        elif cm is not None:
            out.append(EdgeAllowance(named[0], named[1], cm, at))
    return tuple(out)


def _edge_name(key: Any) -> tuple[str, int | str] | None:
    """``"panel/edge"`` -> (panel, index or label); the panel is everything before the last ``/``."""
    if not isinstance(key, str) or "/" not in key:
        return None
    panel, edge = key.rsplit("/", 1)
    if not panel or not edge:
        return None
    # decimal digits only (a superscript is a digit int() does not read), and no more than an index has
    return panel, int(edge) if edge.isdecimal() and len(edge) <= _INDEX_DIGITS else edge


#: the most digits of an edge index: longer runs of digits name no edge of a pattern, and are labels
_INDEX_DIGITS = 9


def _invalid(doc: Document, pointer: str, message: str, *, key: bool = False, **ctx: Any) -> Diagnostic:
    return make("allowance-invalid", message, doc.location(pointer, key=key), **ctx)


def _plain(value: Any) -> Any:
    return value if isinstance(value, (int, float, str, bool)) and not (
        isinstance(value, float) and not math.isfinite(value)) else describe(value)
