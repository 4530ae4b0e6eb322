"""GarmentCode's interfaces and interface matching (bottoms_assembly.md §4), as pure functions.

GarmentCode refers to edges by object identity and splits them in place when a stitching rule
is created. Here edges live in an immutable :class:`EdgeStore` under integer keys; panels are
tuples of keys (their loops). Every operation returns new values.

API
---
* ``EdgeStore.build({panel: segs})`` / ``store.add_panel(name, segs)`` -> (store, keys);
  ``store.seg(key)``, ``store.loop_segs(panel)``, ``store.replace_edge(panel, key, segs)``.
* ``Entry(panel, edge, flip=False, right_wrong=False)``; ``Section(coeff, start, stop)``.
* ``Interface.make(panel, keys, ruffle=1.0 | [per-edge coeffs], right_wrong=False)``;
  methods ``reversed(with_flip=False)``, ``flipped()``, ``substitute(old, new_keys)``,
  ``projected_lengths(store)``, ``projected_fractions(store)``; ``Interface.concat(*ifaces)``
  (GarmentCode's ``from_multiple``).
* ``fractions_match(f1, f2)``: GarmentCode's "no subdivision needed" test (§4.2).
* ``connect(i1, i2, store)`` -> :class:`Connection` (matched interfaces, updated store, and the
  stitched pairs in GarmentCode's order, §4.3-§4.5). GarmentCode's oddities are kept: reversal
  does not reverse the right_wrong flags nor reorder ruffle sections, and only the two
  interfaces of the rule see split edges (other interfaces keep the now-absent keys).

Failures raise :class:`~d2gc.compiler.geometry.GeometryError` (``interface-projection-failed``,
``interface-empty``, ``interface-edge-not-in-panel``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import Mapping, Sequence

from d2gc.compiler.geometry import GeometryError
from d2gc.compiler.operators import Seg

EdgeKey = int

#: §4.2: projected fractions within this absolute tolerance need no subdivision (numpy allclose).
MATCH_ATOL = 0.05
MATCH_RTOL = 1e-5
#: §4.1: a ruffle coefficient within this of 1 counts as 1.
RUFFLE_ONE_TOL = 1e-3


# ======================================================================================
# edge storage


@dataclass(frozen=True)
class EdgeStore:
    """All edges by key, and each panel's loop as a tuple of keys (loop order)."""

    segs: Mapping[EdgeKey, Seg]
    loops: Mapping[str, tuple[EdgeKey, ...]]
    next_key: int = 0

    @staticmethod
    def build(panels: Mapping[str, Sequence[Seg]]) -> "EdgeStore":
        store = EdgeStore(MappingProxyType({}), MappingProxyType({}), 0)
        for name, segs in panels.items():
            store, _ = store.add_panel(name, segs)
        return store

    def add_panel(self, name: str, segs: Sequence[Seg]) -> tuple["EdgeStore", tuple[EdgeKey, ...]]:
        keys = tuple(range(self.next_key, self.next_key + len(segs)))
        new_segs = dict(self.segs)
        new_segs.update(zip(keys, segs))
        loops = dict(self.loops)
        loops[name] = keys
        return EdgeStore(MappingProxyType(new_segs), MappingProxyType(loops), self.next_key + len(segs)), keys

    def seg(self, key: EdgeKey) -> Seg:
        return self.segs[key]

    def loop_segs(self, panel: str) -> tuple[Seg, ...]:
        return tuple(self.segs[k] for k in self.loops[panel])

    def replace_edge(self, panel: str, old: EdgeKey, segs: Sequence[Seg]) -> tuple["EdgeStore", tuple[EdgeKey, ...]]:
        """Put ``segs`` (new keys) in place of edge ``old`` in the panel's loop; the old edge stays
        retrievable by its key (GarmentCode's stale references)."""
        loop = self.loops[panel]
        if old not in loop:
            raise GeometryError("interface-edge-not-in-panel", edge=old)
        keys = tuple(range(self.next_key, self.next_key + len(segs)))
        new_segs = dict(self.segs)
        new_segs.update(zip(keys, segs))
        i = loop.index(old)
        loops = dict(self.loops)
        loops[panel] = loop[:i] + keys + loop[i + 1:]
        return EdgeStore(MappingProxyType(new_segs), MappingProxyType(loops), self.next_key + len(segs)), keys


# ======================================================================================
# interfaces


@dataclass(frozen=True)
class Entry:
    panel: str
    edge: EdgeKey
    flip: bool = False
    right_wrong: bool = False


@dataclass(frozen=True)
class Section:
    """Ruffle coefficient ``coeff`` on entries [start, stop)."""

    coeff: float
    start: int
    stop: int


@dataclass(frozen=True)
class Interface:
    entries: tuple[Entry, ...]
    sections: tuple[Section, ...]

    @staticmethod
    def make(panel: str, edges: Sequence[EdgeKey], ruffle: float | Sequence[float] = 1.0,
             right_wrong: bool = False) -> "Interface":
        """Interface over ``edges`` of one panel; ``ruffle`` one number or one per edge (runs of
        equal coefficients merge into sections)."""
        edges = tuple(edges)
        if not edges:
            raise GeometryError("interface-empty")
        entries = tuple(Entry(panel, e, False, right_wrong) for e in edges)
        if isinstance(ruffle, (int, float)):
            return Interface(entries, (Section(float(ruffle), 0, len(edges)),))
        coeffs = [float(c) for c in ruffle]
        if len(coeffs) != len(edges):
            raise GeometryError("interface-ruffle-count", edges=len(edges), coefficients=len(coeffs))
        sections, start = [], 0
        for i in range(1, len(coeffs) + 1):
            if i == len(coeffs) or coeffs[i] != coeffs[start]:
                sections.append(Section(coeffs[start], start, i))
                start = i
        return Interface(entries, tuple(sections))

    @staticmethod
    def concat(*interfaces: "Interface") -> "Interface":
        """GarmentCode's ``from_multiple``: entries concatenated, sections shifted."""
        entries, sections, offset = [], [], 0
        for it in interfaces:
            entries.extend(it.entries)
            sections.extend(Section(s.coeff, s.start + offset, s.stop + offset) for s in it.sections)
            offset += len(it.entries)
        return Interface(tuple(entries), tuple(sections))

    def __len__(self) -> int:
        return len(self.entries)

    @property
    def edges(self) -> tuple[EdgeKey, ...]:
        return tuple(e.edge for e in self.entries)

    def reversed(self, with_flip: bool = False) -> "Interface":
        """Reverse the entry order (optionally negating flips). As GarmentCode: right_wrong flags
        stay by position and the section list keeps its order (ranges mirrored)."""
        n = len(self.entries)
        rev = self.entries[::-1]
        entries = tuple(
            replace(e, flip=(not e.flip) if with_flip else e.flip, right_wrong=self.entries[i].right_wrong)
            for i, e in enumerate(rev))
        sections = tuple(Section(s.coeff, n - s.stop, n - s.start) for s in self.sections)
        return Interface(entries, sections)

    def flipped(self) -> "Interface":
        """Negate every flip flag (GarmentCode's ``flip_edges``)."""
        return Interface(tuple(replace(e, flip=not e.flip) for e in self.entries), self.sections)

    def substitute(self, old: EdgeKey, new_edges: Sequence[EdgeKey], panel: str | None = None) -> "Interface":
        """Replace the entry of ``old`` by one entry per new edge (same flags); section
        boundaries after it shift by len(new) − 1."""
        idx = self.edges.index(old)
        base = self.entries[idx]
        new = tuple(replace(base, edge=k, panel=panel or base.panel) for k in new_edges)
        shift = len(new) - 1

        def moved(b: int) -> int:
            return b + shift if b > idx else b

        sections = tuple(Section(s.coeff, moved(s.start), moved(s.stop)) for s in self.sections)
        return Interface(self.entries[:idx] + new + self.entries[idx + 1:], sections)

    def projected_lengths(self, store: EdgeStore) -> tuple[float, ...]:
        """Edge length / ruffle coefficient, section by section in list order (§4.1)."""
        out = []
        for s in self.sections:
            for e in self.entries[s.start:s.stop]:
                length = store.seg(e.edge).length()
                out.append(length / s.coeff if abs(s.coeff - 1) >= RUFFLE_ONE_TOL else length)
        return tuple(out)

    def projected_fractions(self, store: EdgeStore) -> tuple[float, ...]:
        lengths = self.projected_lengths(store)
        total = sum(lengths)
        return tuple(x / total for x in lengths)


# ======================================================================================
# matching and stitching


def fractions_match(f1: Sequence[float], f2: Sequence[float]) -> bool:
    """True when GarmentCode stitches edge-by-edge without subdividing (§4.2)."""
    return len(f1) == len(f2) and all(abs(a - b) <= MATCH_ATOL + MATCH_RTOL * abs(b) for a, b in zip(f1, f2))


@dataclass(frozen=True)
class Connection:
    """Result of :func:`connect`: the interfaces after matching, the updated store and the
    stitched pairs (entry of side 1, entry of side 2, right_wrong) in GarmentCode's order."""

    first: Interface
    second: Interface
    store: EdgeStore
    pairs: tuple[tuple[Entry, Entry, bool], ...]


def connect(first: Interface, second: Interface, store: EdgeStore) -> Connection:
    """Create GarmentCode's stitching rule between two interfaces: subdivide both when their
    projected fractions differ (§4.3), then pair entries by position (§4.5, truncating)."""
    f1, f2 = first.projected_fractions(store), second.projected_fractions(store)
    if not fractions_match(f1, f2):
        tol = min(0.01, min(f1 + f2) / 2)
        first, store = subdivide_to(first, f2, tol, store)
        second, store = subdivide_to(second, f1, tol, store)
    pairs = tuple((a, b, a.right_wrong or b.right_wrong) for a, b in zip(first.entries, second.entries))
    return Connection(first, second, store, pairs)


def subdivide_to(iface: Interface, targets: Sequence[float], tol: float,
                 store: EdgeStore) -> tuple[Interface, EdgeStore]:
    """Split edges of ``iface`` so that it has boundaries at the cumulative ``targets`` (§4.3)."""
    a = b = 0
    ci = ca = 0.0
    cur = iface.projected_fractions(store)
    while b < len(iface) and a < len(targets):
        ni, na = min(ci + cur[b], 1.0), min(ca + targets[a], 1.0)
        if abs(ni - na) < tol:
            a, b, ci, ca = a + 1, b + 1, ni, na
        elif ni < na:
            b, ci = b + 1, ni
        else:
            iface, store = _split_entry(iface, b, (cur[b] - (ni - na)) / cur[b], store)
            cur = iface.projected_fractions(store)
            ci, ca = ci + cur[b], na
            a, b = a + 1, b + 1
    if a != len(targets):
        raise GeometryError("interface-projection-failed", matched=a, targets=len(targets))
    return iface, store


def _split_entry(iface: Interface, index: int, x: float, store: EdgeStore) -> tuple[Interface, EdgeStore]:
    entry = iface.entries[index]
    if entry.flip:
        x = 1 - x
    pieces = store.seg(entry.edge).split((x, 1 - x), by="length")
    store, keys = store.replace_edge(entry.panel, entry.edge, pieces)
    return iface.substitute(entry.edge, keys[::-1] if entry.flip else keys), store
