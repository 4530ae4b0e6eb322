"""The line stay (``SimOptions.line_stay``): each closed line of the stayed edges (the waist, the top
of a strapless top) may not grow longer than (1 + line_stay) times its drafted length."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from d2gc.sim.solver import StayedLines

RING = 80  # vertices of a ring of 85 cm: about 1 cm apart, as at the default resolution
RADIUS_CM = 13.5


def halves() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A ring as a front and a back half (41 vertices each, 0-40 and 41-81), sewn at the sides: the
    positions (cm), the segments along both halves and the two seam pairs."""
    t = np.linspace(0.0, 2.0 * np.pi, RING + 1)
    arc = lambda a: np.stack([RADIUS_CM * np.cos(a), np.zeros_like(a), RADIUS_CM * np.sin(a)], axis=1)  # noqa: E731
    x = np.concatenate([arc(t[:41]), arc(t[40:])])
    segments = np.array([[i, i + 1] for i in range(40)] + [[41 + i, 42 + i] for i in range(40)])
    return x, segments, np.array([[40, 41], [0, 81]])


def test_two_halves_sewn_at_the_sides_are_one_closed_line():
    x, segments, seams = halves()
    lines = StayedLines.of(segments, seams)
    assert len(lines.segments) == 80 and set(lines.line_of.tolist()) == {0}
    point = dict(zip(lines.vertices.tolist(), lines.point_of.tolist()))
    assert point[41] == 40 and point[81] == 0 and point[5] == 5  # sewn vertices are one point


def test_an_open_line_is_not_stayed():
    """A line holds a garment up by going round the body: an open one bounds no girth."""
    x, segments, seams = halves()
    lines = StayedLines.of(segments, seams[:1])  # one side left unsewn
    assert len(lines.segments) == 0 and len(lines.vertices) == 0


def test_two_lines_sewn_along_their_length_are_one_line_counted_once():
    square = [[i, (i + 1) % 4] for i in range(4)]
    lines = StayedLines.of(np.array(square + [[a + 4, b + 4] for a, b in square]),
                           np.array([[i, i + 4] for i in range(4)]))
    assert lines.segments.tolist() == square
    assert lines.vertices.tolist() == list(range(8)) and lines.point_of.tolist() == [0, 1, 2, 3] * 2


def test_no_segments_no_lines():
    lines = StayedLines.of(np.zeros((0, 2), dtype=int), np.zeros((0, 2), dtype=int))
    assert len(lines.segments) == len(lines.vertices) == 0


def ring_length(x: np.ndarray, segments: np.ndarray) -> float:
    return float(np.linalg.norm(x[segments[:, 1]] - x[segments[:, 0]], axis=1).sum())


def test_a_ring_grown_30_percent_is_pulled_back_to_its_longest_length_in_one_pass(wp):
    from d2gc.sim import solver as S

    x, segments, seams = halves()
    garment = SimpleNamespace(positions=lambda: x, seam_pairs=seams)
    stay = S._LineStay(wp, garment, StayedLines.of(segments, seams), S.SimOptions(line_stay=0.12, line_stay_passes=1))
    grown = (x * S.CM * 1.3).astype(np.float32)
    state = SimpleNamespace(particle_q=wp.array(grown, dtype=wp.vec3), particle_qd=wp.zeros(len(x), dtype=wp.vec3))
    dt = 1.0 / 1080
    stay.apply(state, dt)
    after = state.particle_q.numpy()
    rest = ring_length(x * S.CM, segments)
    assert ring_length(grown, segments) > rest * 1.29
    assert ring_length(after, segments) == pytest.approx(rest * 1.12, rel=1e-4)
    # the sewn vertices move together, and the ring shrinks towards its centre
    assert np.linalg.norm(after[40] - after[41]) < 1e-6 and np.linalg.norm(after[0] - after[81]) < 1e-6
    radii = np.linalg.norm(after[:, [0, 2]], axis=1)
    assert radii.max() - radii.min() < 1e-5
    assert np.allclose(state.particle_qd.numpy(), (after - grown) / dt, atol=1e-3)
    # a ring no longer than its longest length stays
    state.particle_qd.zero_()
    stay.apply(state, dt)
    assert np.abs(state.particle_q.numpy() - after).max() < 1e-6


def test_the_corpus_skirt_gets_its_waist_stayed_and_the_shirt_nothing(wp, skirt_pattern, shirt_pattern, body_obj_path):
    from d2gc.sim import solver as S
    from d2gc.sim.bodymesh import read_body_mesh
    from d2gc.sim.drape import stayed_segments
    from d2gc.sim.mesh import mesh_pattern

    body = read_body_mesh(body_obj_path)
    none = np.zeros(0, dtype=int)
    opts = S.for_resolution(S.SimOptions(line_stay=0.12), 4.0)
    skirt = mesh_pattern(skirt_pattern, 4.0)
    run = S.prepare_garment(skirt, body, none, opts, stayed_segments(skirt_pattern, skirt))
    stay = next(limit for limit in run.stepper.limits if isinstance(limit, S._LineStay))
    # the waist of the straight skirt: mean_all's 84.3 cm
    assert stay.lines == 1 and stay.longest.numpy()[0] == pytest.approx(0.843 * 1.12, rel=0.01)
    shirt = mesh_pattern(shirt_pattern, 4.0)
    run = S.prepare_garment(shirt, body, none, opts, stayed_segments(shirt_pattern, shirt))
    assert not any(isinstance(limit, S._LineStay) for limit in run.stepper.limits)


def test_a_draped_skirt_is_stayed_from_the_first_frame_with_gravity(wp, skirt_pattern, body_obj_path, monkeypatch):
    """The drape hands the waist's segments to the solver; the stay pulls the line back in every
    substep of every frame from the first with gravity (sew_frames)."""
    from d2gc.sim import solver as S
    from d2gc.sim.bodymesh import read_body_mesh
    from d2gc.sim.drape import DrapeOptions, drape

    applied = []
    monkeypatch.setattr(S._LineStay, "apply", lambda self, state, dt: applied.append(dt))
    sim = S.SimOptions(line_stay=0.12, sew_frames=2, hold_frames=3, max_frames=5)
    drape(skirt_pattern, read_body_mesh(body_obj_path), DrapeOptions(4.0, sim))
    substeps = S.for_resolution(sim, 4.0).substeps
    assert len(applied) == 3 * substeps  # frames 2, 3 and 4


def test_a_wrinkled_ring_is_brought_to_its_longest_length_in_one_pass(wp):
    """A waist on the body is wrinkled, and the gradient of its length is largest at the wrinkles:
    steps along it did not reach the longest length (a drape of base__AsymmSkirtCircle: 1-3 % too
    long after four); the scale about the centre reaches it in one."""
    from d2gc.sim import solver as S

    x, segments, seams = halves()
    garment = SimpleNamespace(positions=lambda: x, seam_pairs=seams)
    stay = S._LineStay(wp, garment, StayedLines.of(segments, seams), S.SimOptions(line_stay=0.12))
    angle = np.arctan2(x[:, 2], x[:, 0])
    wrinkled = x * S.CM * 1.25
    wrinkled[:, :] *= (1.0 + 0.04 * np.cos(40 * angle))[:, None]  # a wrinkle every 2 cm
    wrinkled[:, 1] = 0.003 * np.sin(40 * angle)
    wrinkled = wrinkled.astype(np.float32)
    state = SimpleNamespace(particle_q=wp.array(wrinkled, dtype=wp.vec3), particle_qd=wp.zeros(len(x), dtype=wp.vec3))
    stay.apply(state, 1.0 / 1080)
    assert ring_length(state.particle_q.numpy(), segments) == pytest.approx(ring_length(x * S.CM, segments) * 1.12,
                                                                           rel=1e-4)


def test_only_a_garment_without_a_collar_is_stayed_and_a_strapless_top_by_its_top_line(
        skirt_pattern, shirt_pattern):
    """A skirt hangs from its waist; a shirt from its shoulders (its lower_interface is a hem, which
    GarmentCode may place on a girth larger than drafted: random/dev_1049's, stayed, was pushed into
    the body); a strapless dress from its top line (its waist ring may sit on the hips, held up)."""
    from d2gc.sim.drape import stayed_segments
    from d2gc.sim.mesh import mesh_pattern
    from simcase import load_case

    skirt = mesh_pattern(skirt_pattern, 4.0)
    assert len(stayed_segments(skirt_pattern, skirt)) > 0
    shirt_with_hem = load_case("random/dev_1049")
    assert len(stayed_segments(shirt_with_hem, mesh_pattern(shirt_with_hem, 4.0))) == 0
    strapless = load_case("random/dev_1168")
    garment = mesh_pattern(strapless, 4.0)
    labels = {(pi, k) for pi, p in enumerate(strapless.panels) for k, e in enumerate(p.edges) if e.label == "strapless_top"}
    top = np.unique(np.concatenate([garment.global_edge_vertices(pi, k) for pi, k in labels]))
    assert set(np.unique(stayed_segments(strapless, garment)).tolist()) == set(top.tolist())
