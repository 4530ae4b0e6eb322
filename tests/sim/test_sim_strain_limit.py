"""Strain limiting (``SimOptions.strain_limit``): over-stretched cloth edges are pulled back to
(1 + limit) times their rest length after each substep, and the velocities follow the move."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("warp", reason="strain limiting needs warp-lang (pip install warp-lang==1.19.0)")
pytest.importorskip("newton", reason="strain limiting needs newton (pip install newton==1.8.0)")

from d2gc.sim import solver as S  # noqa: E402
from d2gc.sim.queries import mesh_edges  # noqa: E402

# a unit square of two triangles (cm), flat: its rest shape
SQUARE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
TRIANGLES = np.array([[0, 1, 2], [0, 2, 3]])


@pytest.fixture(scope="module")
def wp():
    _, wp = S._import_newton()
    wp.init()
    return wp


def edge_lengths(x: np.ndarray) -> np.ndarray:
    edges = mesh_edges(TRIANGLES)
    return np.linalg.norm(x[edges[:, 1]] - x[edges[:, 0]], axis=1)


def test_the_limited_edges_are_each_edge_once():
    assert mesh_edges(TRIANGLES).tolist() == [[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]]


def test_a_stretched_square_is_pulled_back_to_the_limit_and_its_velocities_follow(wp):
    square = SimpleNamespace(positions=lambda: SQUARE, triangles=lambda: TRIANGLES)
    limit = S._StrainLimit(wp, square, S.SimOptions(strain_limit=0.1, strain_limit_passes=50))
    stretched = SQUARE * S.CM
    stretched[2] = [0.03, 0.03, 0.0]  # the far corner pulled out: edges 1-2, 2-3 and 0-2 stretched
    state = SimpleNamespace(particle_q=wp.array(stretched.astype(np.float32), dtype=wp.vec3),
                            particle_qd=wp.zeros(4, dtype=wp.vec3))
    dt = 1.0 / 1080
    limit.apply(state, dt)
    after = state.particle_q.numpy()
    rest = edge_lengths(SQUARE * S.CM)
    assert (edge_lengths(after) <= rest * 1.1 * (1 + 1e-3)).all()
    assert edge_lengths(stretched).max() > rest.max() * 1.4  # it was stretched far beyond
    # the move is also a velocity: (after - before) / dt
    assert np.allclose(state.particle_qd.numpy(), (after - stretched) / dt, atol=1e-2)
    # a shape at the limit stays (within float32 rounding of the lengths)
    state.particle_qd.zero_()
    limit.apply(state, dt)
    assert np.abs(state.particle_q.numpy() - after).max() < 1e-6
    assert np.abs(state.particle_qd.numpy()).max() * dt < 1e-6


def test_the_limit_is_off_unless_chosen():
    """Off by default: at 1 cm it held a sliding skirt but made a top that drapes without it fall
    (random/dev_1212, CPU, session 11)."""
    assert S.SimOptions().strain_limit == 0.0
    assert S.for_resolution(S.SimOptions(), 1.0).strain_limit == 0.0


def test_a_garment_with_a_limit_gets_its_edges_and_stretches_less(wp, skirt_pattern, body_obj_path):
    """The 4 cm skirt over its 60 held frames: without a limit its most stretched edge ends 26 %
    longer than at rest; with 10 % (two Jacobi passes a substep, which a chain of stretched edges
    does not fully satisfy) about 16 %."""
    from d2gc.sim.bodymesh import read_body_mesh
    from d2gc.sim.mesh import mesh_pattern

    garment = mesh_pattern(skirt_pattern, 4.0)
    body = read_body_mesh(body_obj_path)
    none = np.zeros(0, dtype=int)
    limited, free = (S.for_resolution(S.SimOptions(strain_limit=k, max_frames=60), 4.0) for k in (0.1, 0.0))
    edges = mesh_edges(garment.triangles())
    assert S.prepare_garment(garment, body, none, limited).stepper.limits[0].edges.shape[0] == len(edges)
    assert S.prepare_garment(garment, body, none, free).stepper.limits == ()
    rest = garment.positions() * S.CM
    rest_lengths = np.linalg.norm(rest[edges[:, 1]] - rest[edges[:, 0]], axis=1)

    def most_stretched(opts):
        x = S.simulate(garment, body, none, opts).positions
        assert np.isfinite(x).all()
        return (np.linalg.norm(x[edges[:, 1]] - x[edges[:, 0]], axis=1) / rest_lengths).max()

    with_limit, without = most_stretched(limited), most_stretched(free)
    assert without > 1.2 and with_limit < 1.18 and with_limit < without - 0.05


def test_the_limit_starts_with_gravity_not_while_the_seams_are_sewn(wp, skirt_pattern, body_obj_path, monkeypatch):
    """Sewing may stretch the cloth to close a seam (random/dev_1212, limited from frame 0, kept a
    seam 22 cm open and fell): the limit runs in every substep of the frames after sew_frames."""
    from d2gc.sim.bodymesh import read_body_mesh
    from d2gc.sim.mesh import mesh_pattern

    calls = []
    monkeypatch.setattr(S._StrainLimit, "apply", lambda self, state, dt: calls.append(dt))
    garment = mesh_pattern(skirt_pattern, 4.0)
    opts = S.for_resolution(S.SimOptions(strain_limit=0.1, sew_frames=2, hold_frames=3, max_frames=5), 4.0)
    S.simulate(garment, read_body_mesh(body_obj_path), np.zeros(0, dtype=int), opts)
    assert len(calls) == 3 * opts.substeps
