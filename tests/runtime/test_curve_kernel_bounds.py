"""The curve kernels on inputs garments never make: arcs without a chord, cubics kilometres
long, end points given as lists. Each gets a result or a diagnostic, with bounded work, and
the curves garments do make keep the bits of the previous kernels (``reference_geometry``)."""

from __future__ import annotations

import math
import random

import pytest
import reference_geometry as ref_geo  # tests/runtime is on sys.path: the test file's folder

from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design
from d2gc.pipeline import ProgramText, compile_design
from d2gc.runtime import geometry as geo

# ---- arcs whose ends coincide


@pytest.mark.parametrize("far", [(0.0, 0.0), (1e-170, 0.0), (0.0, -1e-170)])
def test_an_arc_without_a_chord_is_refused_as_degenerate(far):
    """No chord, or one whose square underflows: svgpathtools' set-up would divide by zero."""
    start = (0.0, 0.0)
    end = (start[0] + far[0], start[1] + far[1])
    circle = geo.Curvature.circle(5.0, False, True)
    for kernel in (lambda: geo.circle_geometry(start, end, 5.0, False, True),
                   lambda: geo.edge_point(start, end, circle, 0.5),
                   lambda: geo.edge_derivative(start, end, circle, 0.5),
                   lambda: geo.sample_edge(start, end, circle, 4),
                   lambda: geo.arc_setup(start, end, circle)):
        with pytest.raises(geo.GeometryError) as refused:
            kernel()
        assert refused.value.reason == "arc-degenerate-chord"
        assert refused.value.numbers == {"x": 0.0, "y": 0.0}


def test_an_arc_by_radius_between_one_point_twice_is_refused_as_degenerate():
    with pytest.raises(geo.GeometryError) as refused:
        geo.arc_c_from_radius((3.0, 4.0), (3.0, 4.0), 5.0, False, True)
    assert refused.value.reason == "arc-degenerate-chord"
    assert refused.value.numbers == {"x": 3.0, "y": 4.0}


def test_a_radius_whose_square_underflows_is_a_bad_radius():
    with pytest.raises(geo.GeometryError) as refused:
        geo.circle_geometry((0.0, 0.0), (1e-300, 0.0), 1e-300, False, True)
    assert refused.value.reason == "arc-bad-radius"


def _panel_program(first_edge: str, before: str = "") -> ProgramText:
    """A square panel 10 cm wide whose top edge is ``first_edge`` (from a to b)."""
    text = f"""panel p(name: text) {{
  let a = (0 cm, 0 cm)
  let b = (10 cm, 0 cm)
{before}  outline({first_edge}, line(b, (10 cm, -10 cm)), line((10 cm, -10 cm), (0 cm, -10 cm)), line((0 cm, -10 cm), a))
}}
component Garment() {{
  let x = p("p")
  label(x, "body")
}}
"""
    return ProgramText(text, "degenerate.d2g")


def _only_error(program: ProgramText):
    result = compile_design(default_design(), default_body(), program=program)
    assert result.pattern is None
    (error,) = [d for d in result.diagnostics if d.is_error]
    return error


@pytest.mark.parametrize("line, before, edge", [
    (4, "", "arc(a, a, 5 cm)"),  # an arc by radius from a point to itself
    (4, "  let pieces = split(arc(a, b, 8 cm), [0, 1])\n", "arc(a, b, 8 cm)"),  # a piece of no length
])
def test_a_program_asking_for_an_arc_without_a_chord_gets_a_geometry_diagnostic(line, before, edge):
    """Before, the division by zero came out as eval-error "cannot use these values"."""
    error = _only_error(_panel_program(edge, before))
    assert error.code == "geometry-error"
    assert error.ctx["reason"] == "arc-degenerate-chord"
    assert error.location.file == "degenerate.d2g" and error.location.line == line
    assert error.hint


# ---- bounded work on absurd curves


class _OutOfBudget(BaseException):
    """Raised past the rule budget: through every handler, so that a runaway integral fails the
    test at once instead of hanging it."""


_BUDGET = 200_000


@pytest.fixture
def rules(monkeypatch):
    """The number of 10-point rules evaluated on cubics so far (a list of one count)."""
    count = [0]
    rule = geo._cubic_gauss

    def counted(d, a, b):
        count[0] += 1
        if count[0] > _BUDGET:
            raise _OutOfBudget(count[0])
        return rule(d, a, b)

    monkeypatch.setattr(geo, "_cubic_gauss", counted)
    geo.clear_caches()
    return count


#: Rules of one adaptive integral at most: the first, and two per node of a binary tree
#: of MAX_QUADRATURE_DEPTH + 1 levels; a cubic's length is integrated in at most 3 pieces
#: (one per interval between its near-cusps, of which a cubic's speed has at most 2).
_RULES_PER_INTEGRAL = 2 ** (geo.MAX_QUADRATURE_DEPTH + 2) - 1
_RULES_PER_LENGTH = 3 * _RULES_PER_INTEGRAL


def _reference_length(ctrl, pieces: int = 2048) -> float:
    """The cubic's length by the 10-point rule on equal pieces, summed exactly."""
    d = geo._cubic_differences(ctrl)
    return math.fsum(geo._cubic_gauss(d, k / pieces, (k + 1) / pieces) for k in range(pieces))


_ABSURD = [  # controls about 900 chords off a 100 cm chord: lengths of 1e5 cm and more
    ((0.0, 0.0), (100.0, 0.0), geo.Curvature.cubic((0.3, 900.0), (0.7, 900.0))),
    ((0.0, 0.0), (100.0, 0.0), geo.Curvature.cubic((0.5, 900.0), (0.5, -900.0))),
    ((-5.0, 2.0), (95.0, 30.0), geo.Curvature.cubic((900.0, 900.0), (-900.0, 900.0))),
]


@pytest.mark.parametrize("start, end, curvature", _ABSURD)
def test_absurdly_long_cubics_are_measured_with_bounded_work(rules, start, end, curvature):
    ctrl = geo.bezier_controls(start, end, curvature)
    total = geo.edge_length(start, end, curvature)
    assert rules[0] <= 1_000  # before: millions (22.7 s for one length)
    assert total > 1e5
    assert total == pytest.approx(_reference_length(ctrl), rel=1e-12)
    rules[0] = 0
    t = geo.edge_inverse_length(start, end, curvature, 0.37 * total)
    assert rules[0] <= 100 * _RULES_PER_INTEGRAL  # Newton stops after 100 steps at most
    assert geo.bezier_length(ctrl, 0.0, t) == pytest.approx(0.37 * total, rel=1e-12)
    rules[0] = 0
    points = geo.sample_edge(start, end, curvature, 8, by_length=True)
    assert len(points) == 9 and rules[0] <= 20_000


def test_any_finite_cubic_takes_bounded_work(rules):
    rng = random.Random(12)
    for _ in range(200):
        start = (rng.uniform(-1e5, 1e5), rng.uniform(-1e5, 1e5))
        end = (start[0] + 10 ** rng.uniform(-3, 5), start[1] + rng.uniform(-1e3, 1e3))
        curvature = geo.Curvature.cubic(*((10 ** rng.uniform(0, 4) * rng.choice((-1, 1)),
                                           10 ** rng.uniform(0, 4) * rng.choice((-1, 1))) for _ in range(2)))
        geo.clear_caches()
        rules[0] = 0
        total = geo.edge_length(start, end, curvature)
        assert rules[0] <= _RULES_PER_LENGTH
        assert math.isfinite(total) and total > 0


def test_a_garment_program_with_a_kilometre_long_curve_builds(rules):
    """cubic_of_length between ends 80 m apart and 3 km long: 39 s before, in the rule loop."""
    text = """panel p(name: text) {
  let a = (0 cm, 0 cm)
  let b = (8000 cm, 0 cm)
  outline(cubic_of_length(a, b, (0 cm, 1 cm), (0 cm, -1 cm), 300000 cm), line(b, (8000 cm, -10 cm)),
          line((8000 cm, -10 cm), (0 cm, -10 cm)), line((0 cm, -10 cm), a))
}
component Garment() {
  let x = p("p")
  label(x, "body")
}
"""
    result = compile_design(default_design(), default_body(), program=ProgramText(text, "long.d2g"))
    assert result.pattern is not None, [d.code for d in result.diagnostics]
    (panel,) = result.pattern.panels
    top = next(e for e in panel.edges if e.curvature is not None)
    length = geo.edge_length(panel.vertices[top.start], panel.vertices[top.end], top.curvature)
    assert length == pytest.approx(300000.0, rel=1e-9)


# ---- the curves garments make keep their bits


def _long_garment_curve(rng: random.Random):
    """Curves up to a few metres: the absolute tolerances apply alone below 1,100 cm."""
    start = (rng.uniform(-300, 300), rng.uniform(-300, 300))
    end = (rng.uniform(-300, 300), rng.uniform(-300, 300))
    params = tuple((rng.uniform(-1, 2), rng.uniform(-1.5, 1.5)) for _ in range(rng.choice((1, 2))))
    if rng.random() < 0.2:  # a control on the chord: cusps, turns
        params = tuple((rng.uniform(-0.5, 1.5), 0.0) for _ in params)
    return start, end, geo.Curvature("quadratic" if len(params) == 1 else "cubic", params)


def test_curves_of_garment_size_keep_the_previous_bits():
    rng = random.Random(31)
    checked = 0
    while checked < 400:
        start, end, curvature = _long_garment_curve(rng)
        geo.clear_caches()
        ref_geo.clear_caches()
        total = ref_geo.edge_length(start, end, curvature)
        if not total < 1_000:
            continue
        checked += 1
        assert geo.edge_length(start, end, curvature) == total
        s = total * rng.random()
        assert geo.edge_inverse_length(start, end, curvature, s) == ref_geo.edge_inverse_length(start, end, curvature, s)
        t0 = rng.random()
        t1 = t0 + (1 - t0) * rng.random()
        assert geo.edge_length_between(start, end, curvature, t0, t1) == \
            ref_geo.edge_length_between(start, end, curvature, t0, t1)
        assert geo.sample_edge(start, end, curvature, 10, by_length=True) == \
            ref_geo.sample_edge(start, end, curvature, 10, by_length=True)


# ---- end points as lists


def test_cubic_end_points_may_be_lists():
    """Any sequence of two numbers is a point (the other curve kinds always took lists)."""
    curvature = geo.Curvature.cubic((0.2, 0.4), (0.9, -0.3))
    as_tuples = ((1.0, 2.0), (31.0, -4.0))
    as_lists = ([1.0, 2.0], [31.0, -4.0])
    total = geo.edge_length(*as_tuples, curvature)
    assert geo.edge_length(*as_lists, curvature) == total
    assert geo.edge_length_between(*as_lists, curvature, 0.1, 0.8) == \
        geo.edge_length_between(*as_tuples, curvature, 0.1, 0.8)
    assert geo.edge_inverse_length(*as_lists, curvature, total / 3) == \
        geo.edge_inverse_length(*as_tuples, curvature, total / 3)
    assert geo.sample_edge(*as_lists, curvature, 6, by_length=True) == \
        geo.sample_edge(*as_tuples, curvature, 6, by_length=True)
    ctrl = geo.bezier_controls(*as_tuples, curvature)
    assert geo.bezier_length([list(p) for p in ctrl]) == geo.bezier_length(ctrl)
