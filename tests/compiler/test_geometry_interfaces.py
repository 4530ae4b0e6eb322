"""Interfaces, projected fractions and interface matching (bottoms_assembly.md §4)."""

from __future__ import annotations

import pytest

from d2gc.compiler.geometry import GeometryError
from d2gc.compiler.interfaces import (
    EdgeStore,
    Interface,
    Section,
    connect,
    fractions_match,
    subdivide_to,
)
from d2gc.compiler.operators import Seg, chain_from_verts


def band(width, height):
    return chain_from_verts([(0, 0), (0, height), (width, height), (width, 0)], loop=True)


def test_ruffle_projection():
    store = EdgeStore.build({"skirt": (Seg.line((0, 0), (50, 0)), Seg.line((50, 0), (50, 10)),
                                       Seg.line((50, 10), (0, 0)))})
    top = Interface.make("skirt", [store.loops["skirt"][0]], ruffle=1.25)
    assert top.projected_lengths(store) == pytest.approx((40.0,))
    almost = Interface.make("skirt", [store.loops["skirt"][0]], ruffle=1.0005)
    assert almost.projected_lengths(store) == (50.0,)  # |coeff − 1| < 1e-3 counts as 1


def test_sections_from_per_edge_ruffles_and_concat():
    it = Interface.make("p", [1, 2, 3, 4], ruffle=[1.0, 1.0, 2.0, 1.0])
    assert it.sections == (Section(1.0, 0, 2), Section(2.0, 2, 3), Section(1.0, 3, 4))
    both = Interface.concat(it, Interface.make("q", [7, 8], ruffle=1.5))
    assert both.edges == (1, 2, 3, 4, 7, 8) and both.sections[-1] == Section(1.5, 4, 6)


def test_reverse_keeps_garmentcode_oddities():
    it = Interface.make("p", [1, 2, 3], ruffle=[2.0, 1.0, 1.0])
    it = Interface(tuple(e if i else e.__class__(e.panel, e.edge, e.flip, True) for i, e in enumerate(it.entries)),
                   it.sections)
    rev = it.reversed(with_flip=True)
    assert rev.edges == (3, 2, 1) and all(e.flip for e in rev.entries)
    assert [e.right_wrong for e in rev.entries] == [True, False, False]  # flags stay by position
    assert rev.sections == (Section(2.0, 2, 3), Section(1.0, 0, 2))  # ranges mirrored, order kept
    assert rev.flipped().entries[0].flip is False


def test_substitute_shifts_sections():
    it = Interface.make("p", [1, 2, 3], ruffle=[1.0, 2.0, 2.0])
    sub = it.substitute(1, [10, 11])
    assert sub.edges == (10, 11, 2, 3)
    assert sub.sections == (Section(1.0, 0, 2), Section(2.0, 2, 4))


def test_fractions_match_tolerance():
    assert fractions_match((0.5, 0.5), (0.54, 0.46))
    assert not fractions_match((0.5, 0.5), (0.56, 0.44))
    assert not fractions_match((1.0,), (0.5, 0.5))


def test_connect_subdivides_the_single_edge():
    store = EdgeStore.build({"a": band(10, 2), "b": band(3, 2) })
    store, extra = store.add_panel("c", band(7, 2))
    one = Interface.make("a", [store.loops["a"][1]])  # top of a: (0,2)->(10,2)
    two = Interface.concat(Interface.make("b", [store.loops["b"][3]]), Interface.make("c", [store.loops["c"][3]]))
    conn = connect(one, two, store)
    assert len(conn.first) == 2 and len(conn.pairs) == 2
    pieces = [conn.store.seg(k) for k in conn.first.edges]
    assert [p.length() for p in pieces] == pytest.approx([3.0, 7.0])
    assert len(conn.store.loops["a"]) == 5  # the loop got the two pieces in place of the top
    assert conn.store.loop_segs("a")[1].end == pytest.approx((3, 2))
    assert all(p.label is None for p in pieces)
    assert conn.pairs[0][0].edge == conn.first.edges[0] and conn.pairs[0][1].panel == "b"


def test_connect_flipped_entry_splits_from_the_other_end():
    store = EdgeStore.build({"a": band(10, 2), "b": band(3, 2), "c": band(7, 2)})
    one = Interface.make("a", [store.loops["a"][1]]).flipped()
    two = Interface.concat(Interface.make("b", [store.loops["b"][3]]), Interface.make("c", [store.loops["c"][3]]))
    conn = connect(one, two, store)
    lengths = [conn.store.seg(k).length() for k in conn.first.edges]
    assert lengths == pytest.approx([3.0, 7.0])  # interface order still matches the other side
    loop_top = conn.store.loop_segs("a")[1:3]
    assert [s.length() for s in loop_top] == pytest.approx([7.0, 3.0])  # geometric order in the loop


def test_connect_without_split_when_close():
    store = EdgeStore.build({"a": band(10, 2), "b": band(10.2, 2)})
    one = Interface.make("a", [store.loops["a"][1]])
    two = Interface.make("b", [store.loops["b"][1]])
    conn = connect(one, two, store)
    assert conn.store is store and len(conn.pairs) == 1


def test_ruffled_side_matches_by_projection():
    # a gathered edge of 20 with coefficient 2 projects to 10 and is split 3:7 like the plain side
    store = EdgeStore.build({"a": band(20, 2), "b": band(3, 2), "c": band(7, 2)})
    one = Interface.make("a", [store.loops["a"][1]], ruffle=2.0)
    two = Interface.concat(Interface.make("b", [store.loops["b"][3]]), Interface.make("c", [store.loops["c"][3]]))
    conn = connect(one, two, store)
    assert [conn.store.seg(k).length() for k in conn.first.edges] == pytest.approx([6.0, 14.0])


def test_subdivide_to_skips_boundaries_within_tolerance_and_fails_cleanly():
    store = EdgeStore.build({"a": band(10, 2)})
    it = Interface.make("a", [store.loops["a"][1]])
    same, store2 = subdivide_to(it, (1.0,), 0.01, store)
    assert same == it and store2 is store
    split, store3 = subdivide_to(it, (0.995, 0.005), 0.0025, store)
    assert [store3.seg(k).length() for k in split.edges] == pytest.approx([9.95, 0.05])
    # a boundary within tol of the edge end is taken as existing, leaving a target unmatched
    with pytest.raises(GeometryError) as err:
        subdivide_to(it, (0.995, 0.005), 0.01, store)
    assert err.value.reason == "interface-projection-failed"
