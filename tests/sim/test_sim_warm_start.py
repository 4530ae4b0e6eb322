"""How one frame runs: where VBD's iterations start (``SimOptions.vbd_start``), where the labelled
edges are held (``SimOptions.hold_sewn``) and how much velocity a frame removes
(``SimOptions.settle_damping``)."""

from __future__ import annotations

import numpy as np
import pytest

DT = 1.0 / 60.0 / 18.0
G = np.array([0.0, -9.81, 0.0])


def forward(wp, x, v, v_before, active=(1, 1, 1, 1), inv_mass=(1.0, 1.0, 1.0, 1.0), mode=0, force=None):
    """One launch of the start's kernel on CPU: (inertial target, start, velocity kept, previous positions)."""
    from d2gc.sim import solver as S

    n = len(x)
    vec = lambda a: wp.array(np.asarray(a, dtype=np.float32), dtype=wp.vec3, device="cpu")  # noqa: E731
    before = vec(v_before)
    inertia, start, prev = vec(np.zeros((n, 3))), vec(np.zeros((n, 3))), vec(np.zeros((n, 3)))
    wp.launch(S._adaptive_forward_step(wp), dim=n, device="cpu",
              inputs=[DT, vec([G]), wp.zeros(n, dtype=wp.int32, device="cpu"), prev, vec(x), vec(v), before,
                      wp.array(np.asarray(inv_mass, dtype=np.float32), dtype=float, device="cpu"),
                      vec(np.zeros((n, 3)) if force is None else force),
                      wp.array(np.asarray(active, dtype=np.int32), dtype=wp.int32, device="cpu"), 1, mode],
              outputs=[inertia, start])
    return inertia.numpy(), start.numpy(), before.numpy(), prev.numpy()


def test_a_vertex_at_rest_starts_where_it_is_and_aims_where_gravity_takes_it(wp):
    x = np.array([[0.1, 1.0, 0.2]] * 4)
    still = np.zeros((4, 3))
    falling = np.tile(G * DT, (4, 1))  # gained g dt since the last step: free fall
    braked = -falling  # slowed against gravity (held up by the body)
    v = np.array([still[0], falling[0], braked[0], falling[0]])
    inertia, start, before, prev = forward(wp, x, v, still, active=(1, 1, 1, 0))
    expected_target = x + (v + G * DT) * DT
    assert np.allclose(inertia[:3], expected_target[:3], atol=1e-7)  # the target keeps all of gravity
    assert np.allclose(start[0], 0.0, atol=1e-9)  # at rest: no g h^2 drop to lift back
    assert np.allclose(start[1], v[1] * DT + G * DT * DT, atol=1e-9)  # falling: as newton starts
    assert np.allclose(start[2], v[2] * DT, atol=1e-9)  # braked: no gravity in the start
    assert np.allclose(inertia[3], x[3]) and np.allclose(start[3], 0.0)  # an inactive particle stays
    assert np.allclose(before[:3], v[:3]) and np.allclose(prev, x)


def test_the_acceleration_along_gravity_is_clamped_to_g(wp):
    x = np.zeros((4, 3))
    v = np.tile(G * DT * 3.0, (4, 1))  # sped up three times as fast as gravity can
    _, start, _, _ = forward(wp, x, v, np.zeros((4, 3)))
    assert np.allclose(start[0], v[0] * DT + G * DT * DT, atol=1e-9)


def skirt_run(wp, skirt_pattern, body_obj_path, **options):
    from d2gc.sim import solver as S
    from d2gc.sim.bodymesh import read_body_mesh
    from d2gc.sim.drape import held_vertices
    from d2gc.sim.mesh import mesh_pattern

    skirt = mesh_pattern(skirt_pattern, 4.0)
    opts = S.for_resolution(S.SimOptions(**options), 4.0)
    return S.prepare_garment(skirt, read_body_mesh(body_obj_path), held_vertices(skirt_pattern, skirt), opts)


def frames(run, count: int) -> list[np.ndarray]:
    out = []
    for _ in range(count):
        run.launch()
        assert run.outcome() is None
        out.append(run.prev)
    return out


def test_without_gravity_the_adaptive_start_drapes_as_newton_does(wp, skirt_pattern, body_obj_path):
    """While sewing (no gravity) both start from x + h v: the override reproduces newton's step."""
    from d2gc.sim import solver as S

    plain = frames(skirt_run(wp, skirt_pattern, body_obj_path, sew_frames=3, max_frames=10, vbd_start="inertia"), 3)
    run = skirt_run(wp, skirt_pattern, body_obj_path, sew_frames=3, max_frames=10, vbd_start="adaptive")
    assert type(run.stepper.solver).__name__ == "WarmStartedVBD"
    assert isinstance(run.stepper.solver, S._import_newton()[0].solvers.SolverVBD)
    adaptive = frames(run, 3)
    assert all(np.array_equal(a, b) for a, b in zip(plain, adaptive))
    # with gravity they part: newton's starts every vertex g h^2 lower
    later = frames(run, 2)[-1]
    assert np.isfinite(later).all()


def test_hold_sewn_holds_the_edges_where_the_sewing_left_them(wp, skirt_pattern, body_obj_path):
    run = skirt_run(wp, skirt_pattern, body_obj_path, sew_frames=3, hold_frames=6, max_frames=10, hold_sewn=True)
    held = run.stepper.held.numpy()
    placed = run.stepper.held_y.numpy().copy()
    sewn = frames(run, 3)[-1]  # the last frame without gravity
    assert not np.allclose(sewn[held, 1], placed)  # the sewing moved them (nothing held them)
    after = frames(run, 2)
    assert np.allclose(run.stepper.held_y.numpy(), sewn[held, 1])
    assert np.allclose(after[-1][held, 1], sewn[held, 1], atol=1e-6)  # held at those heights


def test_by_default_the_edges_are_held_at_their_placed_heights_from_the_first_frame(wp, skirt_pattern, body_obj_path):
    run = skirt_run(wp, skirt_pattern, body_obj_path, sew_frames=3, hold_frames=6, max_frames=10)
    held = run.stepper.held.numpy()
    placed = run.stepper.held_y.numpy().copy()
    x = frames(run, 4)[-1]
    assert np.allclose(x[held, 1], placed, atol=1e-6)


def test_an_applied_force_counts_as_gravity_does(wp):
    """The start follows the whole external acceleration (gravity + force / mass), as the target does."""
    push = np.tile([0.0, 9.81, 0.0], (4, 1))  # a force per unit mass that cancels gravity
    v = np.tile(G * DT, (4, 1))  # sped up by g dt since the last step
    inertia, start, _, _ = forward(wp, np.zeros((4, 3)), v, np.zeros((4, 3)), force=push)
    # no external acceleration left: the start is x + h v and the target too
    assert np.allclose(start, v * DT, atol=1e-9)
    assert np.allclose(inertia, v * DT, atol=1e-9)


def test_the_velocity_start_leaves_the_acceleration_out(wp):
    x = np.zeros((4, 3))
    v = np.tile(G * DT, (4, 1))  # falling
    inertia, start, _, _ = forward(wp, x, v, np.zeros((4, 3)), mode=1)
    assert np.allclose(start, v * DT, atol=1e-9)
    assert np.allclose(inertia, x + (v + G * DT) * DT, atol=1e-9)


def test_an_unknown_start_is_refused(wp, skirt_pattern, body_obj_path):
    with pytest.raises(ValueError, match="vbd_start must be one of inertia, adaptive, velocity"):
        skirt_run(wp, skirt_pattern, body_obj_path, vbd_start="guess")


def test_the_settle_damping_comes_at_its_frame_and_changes_nothing_before(wp, skirt_pattern, body_obj_path):
    common = dict(sew_frames=1, hold_frames=2, max_frames=10, damping=0.05, settle_damping_frame=3)
    light = skirt_run(wp, skirt_pattern, body_obj_path, settle_damping=0.0, **common)
    heavy = skirt_run(wp, skirt_pattern, body_obj_path, settle_damping=0.9, **common)
    assert [heavy.opts.damping_at(n) for n in (0, 2, 3, 9)] == [0.05, 0.05, 0.9, 0.9]
    assert [light.opts.damping_at(n) for n in (0, 3, 9)] == [0.05, 0.05, 0.05]  # 0: off
    before = zip(frames(light, 3), frames(heavy, 3))
    assert all(np.array_equal(a, b) for a, b in before)  # frames 0-2 run alike, to the bit
    light_3, light_4 = frames(light, 2)
    heavy_3, heavy_4 = frames(heavy, 2)
    assert not np.array_equal(light_3, heavy_3)  # frame 3 is damped
    moved_light = np.linalg.norm(light_4 - light_3, axis=1).mean()
    moved_heavy = np.linalg.norm(heavy_4 - heavy_3, axis=1).mean()
    assert moved_heavy < 0.5 * moved_light  # nine tenths of the velocity gone each frame
