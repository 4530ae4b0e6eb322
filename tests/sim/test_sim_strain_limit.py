"""Strain limiting (``SimOptions.strain_limit``): over-stretched cloth edges are pulled back to
(1 + limit) times their rest length after each substep, and the velocities follow the move."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("warp", reason="strain limiting needs warp-lang (pip install warp-lang==1.19.0)")
pytest.importorskip("newton", reason="strain limiting needs newton (pip install newton==1.8.0)")

from d2gc.sim import solver as S  # noqa: E402

# a unit square of two triangles (cm), flat: its rest shape
SQUARE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
TRIANGLES = np.array([[0, 1, 2], [0, 2, 3]])


@pytest.fixture(scope="module")
def wp():
    _, wp = S._import_newton()
    wp.init()
    return wp


def edge_lengths(x: np.ndarray) -> np.ndarray:
    edges = S.cloth_edges(TRIANGLES)
    return np.linalg.norm(x[edges[:, 1]] - x[edges[:, 0]], axis=1)


def test_cloth_edges_are_each_edge_once():
    assert S.cloth_edges(TRIANGLES).tolist() == [[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]]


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


def test_the_limit_is_off_by_default():
    assert S.SimOptions().strain_limit == 0.0
