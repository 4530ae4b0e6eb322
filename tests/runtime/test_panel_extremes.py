"""A panel's box and the points of its normal are taken from the candidates that can be extremes
(Panel._extreme_candidates): the same box and the same points as from every sample of every
curve, with the curves that provably stay inside left unsampled."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from d2gc.runtime import values as v
from d2gc.runtime.geometry import Curvature, GeometryError
from d2gc.runtime.operators import Edge


def _reference_box(panel: v.Panel):
    pts = panel.linearised()
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    return min(xs), min(ys), max(xs), max(ys)


def _reference_bpoints(panel: v.Panel):
    """Panel._outline_bpoints over every sample (what the pruning must not change)."""
    pts = panel.linearised()
    x0, y0, x1, y1 = _reference_box(panel)
    kept = [p for p in pts if p[0] in (x0, x1) or p[1] in (y0, y1)]
    if len(kept) == 2:
        corner = (x0, y0) if (x0, y0) not in kept else (x0, y1)
        kept = [kept[0], corner, kept[1]]
    return tuple(kept)


_coordinate = st.floats(-80, 80, allow_nan=False).map(lambda x: round(x, 3))
_control = st.tuples(st.floats(-0.3, 1.3), st.floats(-0.8, 0.8))
_curvature = st.one_of(
    st.none(),
    _control.map(lambda c: Curvature.quadratic(*c)),
    st.tuples(_control, _control).map(lambda cs: Curvature.cubic(*cs)),
    st.tuples(st.floats(0.0, 1.0), st.floats(-0.05, 0.05)).map(lambda c: Curvature.quadratic(*c)),  # flat
)


@settings(max_examples=300, deadline=None)
@given(corners=st.lists(st.tuples(_coordinate, _coordinate), min_size=3, max_size=7, unique=True),
       curves=st.lists(_curvature, min_size=7, max_size=7))
def test_the_box_and_the_normal_points_are_those_of_every_sample(corners, curves):
    try:
        edges = [Edge(a, b, c) for a, b, c in zip(corners, corners[1:] + corners[:1], curves)]
    except GeometryError:  # two corners closer than an edge may be
        return
    panel = v.Panel(name="p")
    panel.replace_edges(edges)
    assert repr(panel.bbox2d()) == repr(_reference_box(panel))
    assert repr(tuple(panel._outline_bpoints())) == repr(_reference_bpoints(panel))


def test_a_curve_between_two_extreme_corners_that_bulges_inwards_is_not_sampled():
    """The side of a square, curved inwards: its ends are the box's corners (the hull test alone
    keeps it), its samples are well inside, so the normal is taken without sampling it."""
    curve = Edge((10.0, 0.0), (10.0, 10.0), Curvature.cubic((0.3, 0.2), (0.7, 0.2)))
    panel = v.Panel(name="p")
    panel.replace_edges([Edge((0.0, 0.0), (10.0, 0.0)), curve, Edge((10.0, 10.0), (0.0, 10.0)),
                         Edge((0.0, 10.0), (0.0, 0.0))])
    assert panel._bpoints() == _reference_bpoints(panel)
    fresh = Edge((10.0, 0.0), (10.0, 10.0), Curvature.cubic((0.3, 0.2), (0.7, 0.2)))
    panel.replace_edges([Edge((0.0, 0.0), (10.0, 0.0)), fresh, Edge((10.0, 10.0), (0.0, 10.0)),
                         Edge((0.0, 10.0), (0.0, 0.0))])
    panel._bpoints()
    assert "_interiors" not in fresh.__dict__  # never sampled


def test_a_curve_that_bulges_out_of_the_corners_box_is_sampled():
    curve = Edge((10.0, 0.0), (10.0, 10.0), Curvature.cubic((0.3, -0.2), (0.7, -0.2)))
    panel = v.Panel(name="p")
    panel.replace_edges([Edge((0.0, 0.0), (10.0, 0.0)), curve, Edge((10.0, 10.0), (0.0, 10.0)),
                         Edge((0.0, 10.0), (0.0, 0.0))])
    points = panel._bpoints()
    assert points == _reference_bpoints(panel)
    assert max(p[0] for p in points) > 10.0


def _reference_box3d(panel: v.Panel):
    return v._bbox(panel.to_world_all(panel.linearised()))


def _placed_panel(corners, curves, angles, shift) -> "v.Panel | None":
    """A panel of ``corners`` joined by ``curves``, rotated by the Euler ``angles`` and moved by
    ``shift``; None where the corners make no valid outline."""
    from d2gc.runtime import geometry as g

    try:
        edges = [Edge(a, b, c) for a, b, c in zip(corners, corners[1:] + corners[:1], curves)]
    except GeometryError:
        return None
    panel = v.Panel(name="p")
    panel.replace_edges(edges)
    panel.rotation = g.euler_xyz_to_matrix(*angles)
    panel.translation = shift
    return panel


_angle = st.one_of(st.sampled_from([0.0, 90.0, 180.0, -90.0]), st.floats(-180, 180))
#: the arguments of :func:`_placed_panel`: outlines of 3 to 7 corners, any rotation and shift
_placed_panels = given(corners=st.lists(st.tuples(_coordinate, _coordinate), min_size=3, max_size=7, unique=True),
                       curves=st.lists(_curvature, min_size=7, max_size=7),
                       angles=st.tuples(_angle, _angle, _angle),
                       shift=st.tuples(_coordinate, _coordinate, st.sampled_from([0.0, -0.0, 12.5])))


@settings(max_examples=300, deadline=None)
@_placed_panels
def test_the_3d_box_is_that_of_every_sample(corners, curves, angles, shift):
    """The box in 3D: any rotation (those about the axes give exact zeros, so that a coordinate
    is the same for every point), any placement, the sign of a zero kept."""
    panel = _placed_panel(corners, curves, angles, shift)
    if panel is not None:
        assert repr(panel.bbox3d()) == repr(_reference_box3d(panel))


def test_a_flat_panel_in_3d_is_boxed_without_sampling_its_inward_curves():
    fresh = Edge((10.0, 0.0), (10.0, 10.0), Curvature.cubic((0.3, 0.2), (0.7, 0.0)))
    panel = v.Panel(name="p")
    panel.replace_edges([Edge((0.0, 0.0), (10.0, 0.0)), fresh, Edge((10.0, 10.0), (0.0, 10.0)),
                         Edge((0.0, 10.0), (0.0, 0.0))])
    panel.translation = (3.0, 4.0, 25.0)  # z: 25 for every point
    assert panel.bbox3d() == ((3.0, 4.0, 25.0), (13.0, 14.0, 25.0))
    assert "_interiors" not in fresh.__dict__


def _reference_interface_box(interface: v.Interface):
    pts = []
    for e in interface.entries:
        pts += e.panel.to_world_all([e.edge.start, *e.edge.interior(), e.edge.end])
    return v._bbox(pts)


@settings(max_examples=200, deadline=None)
@given(corners=st.lists(st.tuples(_coordinate, _coordinate), min_size=3, max_size=6, unique=True),
       curves=st.lists(_curvature, min_size=6, max_size=6),
       placements=st.lists(st.tuples(st.tuples(_angle, _angle, _angle),
                                     st.tuples(_coordinate, _coordinate, st.sampled_from([0.0, -0.0, 12.5]))),
                           min_size=2, max_size=2),
       chosen=st.lists(st.tuples(st.integers(0, 1), st.integers(0, 5)), min_size=1, max_size=6))
def test_an_interfaces_3d_box_is_that_of_every_sample(corners, curves, placements, chosen):
    """Entries of two panels placed apart (each flat in some axis or none), in any order."""
    from d2gc.runtime import geometry as g

    try:
        edges = [Edge(a, b, c) for a, b, c in zip(corners, corners[1:] + corners[:1], curves)]
    except GeometryError:
        return
    panels = []
    for angles, shift in placements:
        panel = v.Panel(name=f"p{len(panels)}")
        panel.replace_edges(edges)
        panel.rotation = g.euler_xyz_to_matrix(*angles)
        panel.translation = shift
        panels.append(panel)
    entries = [v.Entry(edges[k % len(edges)], panels[p]) for p, k in chosen]
    interface = v.Interface(entries, [[1.0, 0, len(entries)]])
    assert repr(interface.bbox3d()) == repr(_reference_interface_box(interface))


def test_a_curve_leaving_an_extreme_corner_along_the_side_is_not_sampled():
    """A skirt's hip curve: it leaves the box's corner along the box's side (its first control on
    that side too) and bends inwards, so its samples (a tenth of it away from the corner) are
    inside, which its ends' weights show where its inner controls alone do not."""
    fresh = Edge((0.0, 0.0), (2.0, 30.0), Curvature.quadratic(0.6, 0.04))
    panel = v.Panel(name="p")
    panel.replace_edges([fresh, Edge((2.0, 30.0), (20.0, 30.0)), Edge((20.0, 30.0), (20.0, 0.0)),
                         Edge((20.0, 0.0), (0.0, 0.0))])
    points = panel._bpoints()
    assert "_interiors" not in fresh.__dict__  # never sampled (the reference below samples it)
    assert points == _reference_bpoints(panel)


def _normal_by_vectors(panel: v.Panel):
    """Panel.normal as vector operations: the mean of the unit normals of (p − c) × (q − c)."""
    world = panel.to_world_all(panel._bpoints())
    c = tuple(sum(p[i] for p in world) / len(world) for i in range(3))
    normals = []
    for k, p in enumerate(world):
        a, b = v._sub3(p, c), v._sub3(world[(k + 1) % len(world)], c)
        normals.append(v._normalise((a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])))
    mean = tuple(sum(n[i] for n in normals) / len(normals) for i in range(3))
    n = v._normalise(normals[0] if v._norm3(mean) < 1e-4 else mean)
    return tuple(0.0 if abs(x) < 1e-8 else x for x in n)


@settings(max_examples=300, deadline=None)
@_placed_panels
def test_the_normal_is_the_mean_of_the_corner_normals(corners, curves, angles, shift):
    panel = _placed_panel(corners, curves, angles, shift)
    if panel is not None:
        assert repr(panel.normal()) == repr(_normal_by_vectors(panel))
