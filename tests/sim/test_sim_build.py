"""The fast model build and contact filters give what newton's own (slow) paths give.

``solver._build`` adds all panels in a few array calls instead of one ``add_cloth_mesh`` per
panel and colours the graph from arrays; ``solver.contact_filters`` replaces newton's
vertex-by-vertex n-ring filter. These tests build both ways on the corpus skirt at a
coarse resolution and require the same model, bit for bit, and the same filter lists.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("warp", reason="the model build needs warp-lang (pip install warp-lang==1.19.0)")
pytest.importorskip("newton", reason="the model build needs newton (pip install newton==1.8.0)")

from d2gc.sim import solver as S  # noqa: E402
from d2gc.sim.bodymesh import read_body_mesh  # noqa: E402
from d2gc.sim.mesh import mesh_pattern  # noqa: E402

CM = 3.0


@pytest.fixture(scope="module")
def newton_wp():
    newton, wp = S._import_newton()
    wp.init()
    return newton, wp


@pytest.fixture(scope="module")
def garment(skirt_pattern):
    return mesh_pattern(skirt_pattern, CM)


@pytest.fixture(scope="module")
def body(body_obj_path):
    return read_body_mesh(body_obj_path)


def _reference_model(newton, wp, garment, body, opts):
    """The model as newton's cloth API builds it: add_cloth_mesh per panel, builder.color; the
    garment and its body in world 0, as the garment of a batch of one."""
    builder = newton.ModelBuilder(up_axis=newton.Axis.Y, gravity=(0.0, -9.81, 0.0))
    builder.begin_world()
    cfg = newton.ModelBuilder.ShapeConfig(mu=opts.friction, ke=opts.contact_ke, kd=opts.contact_kd,
                                          margin=opts.body_gap, has_shape_collision=False)
    builder.add_shape_mesh(body=-1, mesh=newton.Mesh(body.vertices.astype(np.float32),
                                                     body.triangles.flatten().astype(np.int32)), cfg=cfg)
    for panel in garment.panels:
        builder.add_cloth_mesh(
            pos=wp.vec3(0.0, 0.0, 0.0), rot=wp.quat_identity(), scale=1.0, vel=wp.vec3(0.0, 0.0, 0.0),
            vertices=(panel.positions * S.CM).tolist(), indices=panel.triangles.flatten().tolist(),
            density=opts.density, tri_ke=opts.tri_ke, tri_ka=opts.tri_ka, tri_kd=opts.tri_kd,
            edge_ke=opts.edge_ke, edge_kd=opts.edge_kd, particle_radius=opts.particle_radius)
    for i, j in garment.seam_pairs:
        builder.add_spring(int(i), int(j), opts.seam_ke, opts.seam_kd, 0.0)
    builder.end_world()
    builder.color(include_bending=opts.color_bending)
    model = builder.finalize(device="cpu")
    model.spring_rest_length.zero_()
    return model


def test_fast_build_gives_newtons_cloth_model_bit_for_bit(newton_wp, garment, body):
    newton, wp = newton_wp
    opts = S.for_resolution(S.SimOptions(), garment.resolution_cm)  # as simulate_batch does
    ours = S._build(newton, wp, garment, body, opts)
    ref = _reference_model(newton, wp, garment, body, opts)
    compared = 0
    for name, value in vars(ref).items():
        if isinstance(value, wp.array) and not name.startswith("shape_source"):
            assert getattr(ours, name).numpy().tobytes() == value.numpy().tobytes(), name
            compared += 1
    assert compared > 30
    assert ours.particle_count == garment.vertex_count and ours.tri_count == len(garment.triangles())
    groups = [g.numpy() for g in ours.particle_color_groups]
    assert len(groups) == len(ref.particle_color_groups)
    assert all(np.array_equal(a, b.numpy()) for a, b in zip(groups, ref.particle_color_groups))
    for name in ("edge_indices", "edge_tri_indices", "tri_edge_indices"):
        assert np.array_equal(getattr(ours.soft_mesh_adjacency, name), getattr(ref.soft_mesh_adjacency, name))


def test_bending_edges_are_numbered_as_newtons_mesh_adjacency(garment):
    from newton._src.utils.mesh import MeshAdjacency

    for panel in garment.panels:
        assert np.array_equal(S._bending_edges(panel.triangles), MeshAdjacency(panel.triangles).edge_indices)


def _newton_filters(newton_wp, model, seam_pairs, rings):
    """newton's n-ring filter sets with the seam filter added, as CSR (values, offsets)."""
    from newton._src.geometry import tri_mesh_collision as T
    from newton._src.utils.mesh import MeshAdjacency

    edges = model.edge_indices.numpy()
    adj = MeshAdjacency.compute_vertex_adjacency(model.particle_count, edge_indices=model.edge_indices,
                                                 tri_indices=model.tri_indices)
    csr = [np.asarray(a if isinstance(a, np.ndarray) else a.numpy())
           for a in (adj.v_adj_edges, adj.v_adj_edges_offsets, adj.v_adj_tris, adj.v_adj_tris_offsets)]
    vertex_sets = T.build_vertex_n_ring_tris_collision_filter(rings, model.particle_count, edges, *csr)
    edge_sets = T.build_edge_n_ring_edge_collision_filter(rings, edges, csr[0], csr[1])
    # the seam filter as the explicit definition: a seam vertex ignores its partners' triangles,
    # an edge at a seam vertex the edges at the partners
    tris = model.tri_indices.numpy()
    ends = edges[:, 2:4]
    for a, b in seam_pairs.tolist():
        for v, p in ((a, b), (b, a)):
            vertex_sets[v].update(np.nonzero((tris == p).any(axis=1))[0].tolist())
            across = np.nonzero((ends == p).any(axis=1))[0].tolist()
            for e in np.nonzero((ends == v).any(axis=1))[0].tolist():
                edge_sets[e].update(across)
    return T.set_to_csr(vertex_sets), T.set_to_csr(edge_sets)


@pytest.mark.parametrize("rings", [2, 3])
def test_contact_filters_equal_newtons_n_ring_filter_with_the_seams(newton_wp, garment, body, rings):
    newton, wp = newton_wp
    model = S._build(newton, wp, garment, body, S.SimOptions())
    ours = S.contact_filters(model.particle_count, model.tri_indices.numpy(), model.edge_indices.numpy(),
                             garment.seam_pairs, rings)
    for m, (values, offsets) in zip(ours, _newton_filters(newton_wp, model, garment.seam_pairs, rings)):
        assert np.array_equal(m.indices, values) and np.array_equal(m.indptr, offsets)


@pytest.mark.parametrize("rings", [1, 2])  # the default (seam filter only) and newton's two rings
def test_vbd_detector_gets_the_filter_lists(newton_wp, garment, body, rings):
    newton, wp = newton_wp
    opts = S.SimOptions(contact_filter_rings=rings)
    model = S._build(newton, wp, garment, body, opts)
    solver = S._vbd(newton, model, opts, garment.seam_pairs)
    vertex_tris, edge_edges = S.contact_filters(model.particle_count, model.tri_indices.numpy(),
                                                model.edge_indices.numpy(), garment.seam_pairs, rings)
    detector = solver.trimesh_collision_detector
    assert np.array_equal(detector.vertex_triangle_filtering_list.numpy(), vertex_tris.indices)
    assert np.array_equal(detector.vertex_triangle_filtering_list_offsets.numpy(), vertex_tris.indptr)
    assert np.array_equal(detector.edge_filtering_list.numpy(), edge_edges.indices)
    assert np.array_equal(detector.edge_filtering_list_offsets.numpy(), edge_edges.indptr)


@pytest.mark.parametrize("tile,fast", [(True, True), (False, False)])
def test_vbd_gets_the_gpu_solve_options(newton_wp, garment, body, monkeypatch, tile, fast):
    # the tiled solve and fast math act on CUDA only, so what newton is asked for is what is checked
    newton, wp = newton_wp
    asked = {}
    real = newton.solvers.SolverVBD

    def recording(model, **kwargs):
        asked.update(kwargs)
        return real(model, **kwargs)

    monkeypatch.setattr(newton.solvers, "SolverVBD", recording)
    monkeypatch.setattr(S, "_warm_started_vbd", lambda newton, mode: recording)
    opts = S.SimOptions(vbd_tile_solve=tile, vbd_fast_math=fast)
    S._vbd(newton, S._build(newton, wp, garment, body, opts), opts, garment.seam_pairs)
    assert asked["particle_enable_tile_solve"] is tile and asked["enable_fast_math"] is fast


def test_each_garment_of_a_batch_gets_a_model_of_its_own_where_it_stands(skirt_pattern, shirt_pattern, body):
    """No garment of a batch is moved away from the origin (float32 positions there are coarse:
    session 8's unsettled skirts); each model holds one garment, one body and one body
    collision candidate per particle."""
    from d2gc.sim.mesh import mesh_pattern

    a, b = mesh_pattern(skirt_pattern, 4.0), mesh_pattern(shirt_pattern, 4.0)
    none = np.zeros(0, dtype=int)
    batch = S.prepare_batch([a, b], body, [none, none], S.SimOptions())
    assert batch.count == 2 and len(batch.runs) == 2
    for garment, run in zip((a, b), batch.runs):
        model = run.model
        assert model.particle_count == garment.vertex_count and model.shape_count == 1
        assert model.world_count == 1 and (model.particle_world.numpy() == 0).all()
        assert np.allclose(run.stepper.positions(), garment.positions() * S.CM, atol=1e-6)
        assert run.stepper.pipeline.soft_contact_pair_count == garment.vertex_count


def test_a_floor_is_a_plane_at_the_bodys_lowest_point_that_the_cloth_collides_with(newton_wp, garment, body):
    """``SimOptions.floor``: a second static shape, a plane facing up at the body's lowest height,
    with the body's friction; each particle then has two collision candidates."""
    newton, wp = newton_wp
    opts = S.for_resolution(S.SimOptions(floor=True), garment.resolution_cm)
    run = S.prepare_garment(garment, body, np.zeros(0, dtype=int), opts)
    model = run.model
    assert model.shape_count == 2
    assert int(model.shape_type.numpy()[1]) == int(newton.GeoType.PLANE)
    floor_height = float(model.shape_transform.numpy()[1][1])  # the plane's origin, y up
    assert floor_height == pytest.approx(float(body.vertices[:, 1].min()), abs=1e-6)
    assert model.shape_material_mu.numpy()[1] == pytest.approx(opts.friction)
    assert run.stepper.pipeline.soft_contact_pair_count == 2 * garment.vertex_count
    # without it the body is alone
    alone = S.prepare_garment(garment, body, np.zeros(0, dtype=int), S.for_resolution(S.SimOptions(), 4.0))
    assert alone.model.shape_count == 1


@pytest.mark.parametrize("bending", [True, False])
def test_colouring_separates_what_each_vertex_solve_reads(newton_wp, garment, body, bending):
    """No two vertices of a triangle share a colour; with ``color_bending`` neither do two of a
    bending stencil. Without it, far fewer colours (the stencils' weak bending terms then see
    a same-colour neighbour's previous position, as in a Jacobi step)."""
    newton, wp = newton_wp
    opts = S.for_resolution(S.SimOptions(color_bending=bending), garment.resolution_cm)
    model = S._build(newton, wp, garment, body, opts)
    colour = model.particle_colors.numpy()
    tris = model.tri_indices.numpy()
    for i, j in ((0, 1), (0, 2), (1, 2)):
        assert (colour[tris[:, i]] != colour[tris[:, j]]).all()
    stencils = model.edge_indices.numpy()
    inner = stencils[(stencils >= 0).all(axis=1)]
    clash = colour[inner[:, 0]] == colour[inner[:, 1]]
    groups = len(model.particle_color_groups)
    if bending:
        assert not clash.any() and groups >= 6
    else:
        assert clash.any() and groups <= 5


def test_the_garments_on_one_body_share_its_collider(newton_wp, skirt_pattern, shirt_pattern, body):
    """newton keeps a mesh's device copy and BVH once per device: the models of the garments on
    one body point at the same one (built once), another body gets its own."""
    from dataclasses import replace as _replace

    from d2gc.sim.mesh import mesh_pattern

    newton, wp = newton_wp
    opts = S.for_resolution(S.SimOptions(), 4.0)
    a, b = (S._build(newton, wp, mesh_pattern(p, 4.0), body, opts) for p in (skirt_pattern, shirt_pattern))
    assert a.shape_source_ptr.numpy()[0] == b.shape_source_ptr.numpy()[0]
    other = _replace(body, vertices=body.vertices.copy())
    c = S._build(newton, wp, mesh_pattern(skirt_pattern, 4.0), other, opts)
    assert c.shape_source_ptr.numpy()[0] != a.shape_source_ptr.numpy()[0]


def test_an_ended_garments_narrow_phase_serves_the_next_garment_and_never_two_at_once(skirt_pattern, shirt_pattern,
                                                                                      body):
    """newton generates a narrow phase's kernels anew for each pipeline; a garment's model has no
    shape pair, so the next garment takes over an ended one's narrow phase, while garments built
    side by side each get their own (collide writes the body's bounds into it)."""
    from d2gc.sim.mesh import mesh_pattern

    S._FREE_NARROW_PHASES.clear()
    a, b = mesh_pattern(skirt_pattern, 4.0), mesh_pattern(shirt_pattern, 4.0)
    none = np.zeros(0, dtype=int)
    first, second = (S.prepare_garment(g, body, none, S.SimOptions()) for g in (a, b))
    used = first.stepper.pipeline.narrow_phase
    assert second.stepper.pipeline.narrow_phase is not used
    first.result(first.unfinished(timed_out=False))
    assert first.stepper.pipeline is None
    third = S.prepare_garment(a, body, none, S.SimOptions())
    assert third.stepper.pipeline.narrow_phase is used
    assert third.stepper.pipeline.soft_contact_pair_count == a.vertex_count


def test_self_contact_is_detected_once_per_substep_at_1cm_and_twice_on_coarse_meshes():
    """At 1 cm (18 substeps) one detection per substep drapes as well as two, a third of a frame
    faster (GPU, session 11); at 4 cm (6 substeps) once left the CI shirt's seams open."""
    assert S.for_resolution(S.SimOptions(), 1.0).self_contact_detection == "pre"
    assert S.for_resolution(S.SimOptions(), 4.0).self_contact_detection == "pre_post"
    assert S.for_resolution(S.SimOptions(), 1.5).self_contact_detection == "pre_post"  # 12 substeps: not measured
    chosen = S.SimOptions(self_contact_detection="pre_post")
    assert S.for_resolution(chosen, 1.0).self_contact_detection == "pre_post"
