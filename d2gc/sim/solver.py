"""The cloth simulation on newton (Warp): a garment mesh dropped and sewn onto a body.

Units are SI (metres, kilograms, seconds); the pattern's centimetres are converted on the
way in. The garment is one newton model: every panel is a cloth mesh (its rest shape is
its flat pattern), every stitch vertex pair a spring, the body a static triangle-mesh
collider. The run has two phases, as GarmentCodeData's simulation does: sewing (no
gravity, labelled edges held at their height, and each seam spring's rest length shrinking
from its start gap to zero, so seams close at a bounded speed and the body's contacts can
steer them around the arms and shoulders) and drape (gravity on, holds released), until
the garment is static or a frame cap is reached. Cloth self-contact ignores the pairs of
primitives a seam joins (they coincide once sewn).

Solvers are a registry; ``docs/drape.md`` records the measured comparison that picked
the default.
"""

from __future__ import annotations

import contextlib
import functools
import gc
import itertools
import math
import threading
import time
from dataclasses import asdict, dataclass, field, replace
from typing import Callable, Iterable, Iterator, Sequence

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from d2gc.sim.bodymesh import BodyMesh
from d2gc.sim.defaults import FRAME_CAP
from d2gc.sim.mesh import GarmentMesh
from d2gc.sim.queries import mesh_edges

CM = 0.01


@dataclass(frozen=True)
class SimOptions:
    """How a drape runs: solver, time stepping, fabric, contacts and the settle criterion. The
    measurement behind each default is in docs/drape.md, "Why the defaults are what they are"."""

    solver: str = "vbd"  # a key of SOLVERS
    device: str = "cpu"
    fps: float = 60.0
    # substeps per frame; 0: by the mesh's resolution (substeps_for)
    substeps: int = 0
    # substeps of the sewing frames (no gravity), at most ``substeps``; 0: the same as substeps
    sew_substeps: int = 6
    iterations: int = 6
    sew_frames: int = 40  # no gravity, seams pulled shut
    hold_frames: int = 60  # labelled edges held at their height
    # each seam spring's rest length shrinks from its start gap to 0 over this many frames, so seams
    # close at a bounded speed; 0: zero rest length from the first frame
    seam_ramp_frames: int = 40
    max_frames: int = FRAME_CAP  # the frame cap (GarmentCodeData's max_sim_steps)
    timeout_s: float = 600.0
    # fabric (a light cotton): areal density kg/m^2, membrane and bending stiffness
    density: float = 0.15
    tri_ke: float = 3.0e3
    tri_ka: float = 3.0e3
    tri_kd: float = 1.0e-2
    edge_ke: float = 2.0e-3
    edge_kd: float = 1.0e-4
    # seam spring stiffness, N/m; 0: by the mesh's resolution (seam_ke_for)
    seam_ke: float = 0.0
    seam_kd: float = 1.0e-2
    particle_radius: float = 0.004
    body_gap: float = 0.004  # collision distance kept to the body
    friction: float = 0.5
    # VBD smooths friction below this sliding speed (m/s; newton's default): static friction
    # is a stiff drag up to it
    friction_epsilon: float = 1.0e-2
    contact_ke: float = 1.0e4
    contact_kd: float = 1.0e-2
    damping: float = 0.05  # fraction of velocity removed per frame
    # the damping from frame settle_damping_frame on, for a garment not static by then (a slow
    # swing); a garment static earlier drapes as without it. 0 (or = damping): off
    settle_damping: float = 0.15
    settle_damping_frame: int = 300
    self_contact: bool = True  # cloth-cloth contact (layered garments need it)
    self_contact_distance: float = 0.002  # cloth-cloth interaction distance, m
    # self-contact ignores the triangles and edges around a vertex's seam partner: sewn
    # vertices coincide, so without the filter every seam is a contact pushing itself open
    seam_contact_filter: bool = True
    # rings of mesh neighbours whose self-contacts VBD ignores (newton's topological filter, built
    # here by contact_filters); below 2 only the seam filter applies (a vertex never meets its own
    # triangles, nor an edge those sharing an end)
    contact_filter_rings: int = 1
    # static: fewer than settle_fraction of the vertices move more than settle_cm in a frame
    settle_cm: float = 0.03
    settle_fraction: float = 0.015
    # measured over a window of frames (net motion / window): contact jitter that goes back
    # and forth does not count, a slow slide does
    settle_window: int = 10
    # colour the vertices of bending stencils apart too (newton's include_bending); off: colours by
    # the triangles alone (fewer colours, so fewer passes over the model per iteration)
    color_bending: bool = False
    # cloth self-contact detection per substep: "pre" (before VBD's initial guess), "pre_post"
    # (before and after it, newton's default) or "" (by the substep count: self_contact_detection_for)
    self_contact_detection: str = ""
    cuda_graph: bool = True  # replay each frame as a CUDA graph where Warp can capture it
    # where VBD's iterations start each substep (a key of VBD_STARTS): "adaptive" x + h v + h^2 a
    # (_adaptive_forward_step), "velocity" x + h v, "inertia" newton's x + h v + h^2 g
    vbd_start: str = "adaptive"
    # newton's VBD on CUDA only (ignored on CPU): its tiled elasticity solve and fast-math kernels
    # (approximate division and square root), newton's defaults
    vbd_tile_solve: bool = True
    vbd_fast_math: bool = True
    # VBD's contact sums in a fixed order (newton's run-to-run deterministic mode); on CUDA it
    # defeats the frame's graph capture. CPU runs are deterministic either way
    deterministic: bool = False
    # strain limiting (Provot 1995): from the first frame with gravity, after each substep, cloth
    # edges longer than (1 + strain_limit) times their rest length are pulled back to it in
    # strain_limit_passes Jacobi passes; 0: off
    strain_limit: float = 0.0
    strain_limit_passes: int = 2
    # the stay of the lines a garment hangs from (drape.stayed_segments): from the first frame with
    # gravity, after each substep, a closed line longer than (1 + line_stay) times its drafted length
    # is scaled about its centre back to it (_LineStay); 0: off
    line_stay: float = 0.0
    line_stay_passes: int = 1
    # a floor (a plane at the body's lowest point, with the body's friction): a hem longer than the
    # body below it lies on the floor instead of hanging past the feet
    floor: bool = False
    # hold the labelled edges from the first frame with gravity, at the heights the sewing left them,
    # instead of from the first frame at their placed heights
    hold_sewn: bool = False

    def damping_at(self, frame: int) -> float:
        """The share of velocity frame ``frame`` removes: settle_damping from settle_damping_frame on
        (where both are set), damping before."""
        late = self.settle_damping and self.settle_damping_frame and frame >= self.settle_damping_frame
        return self.settle_damping if late else self.damping


def parse_sim_overrides(items: list[str]) -> dict:
    """``FIELD=VALUE`` texts (the benchmarks' ``--set``) as SimOptions keyword arguments, each value
    read as its field's type (bools: 1/true/yes; an optional number: a float). ValueError names a
    field SimOptions does not have."""
    from dataclasses import fields

    kinds = {f.name: (float if f.default is None else type(f.default)) for f in fields(SimOptions)}
    out = {}
    for item in items:
        key, _, text = item.partition("=")
        if key not in kinds:
            raise ValueError(f"SimOptions has no field {key!r} (fields: {', '.join(kinds)})")
        kind = kinds[key]
        out[key] = text.lower() in ("1", "true", "yes") if kind is bool else kind(text)
    return out


@dataclass
class SimRun:
    """What a simulation produced: positions per checkpoint and how it went."""

    positions: np.ndarray  # (n, 3) metres, final
    frames: int
    settled: bool
    timed_out: bool
    exploded: bool
    moving_fraction: float
    timings: dict[str, float] = field(default_factory=dict)
    device: str = "cpu"
    # the SimOptions it ran with, the fields "by resolution" filled in (the report's "settings")
    settings: dict = field(default_factory=dict)


def _import_newton():
    import newton  # noqa: F401 - imported here: the sim package must load without it

    from d2gc.sim.device import load_warp

    return newton, load_warp()


def _build(newton, wp, garment: GarmentMesh, body: BodyMesh, opts: SimOptions):
    """The newton model of ``garment`` on the body, both where they stand (near the origin)."""
    builder = newton.ModelBuilder(up_axis=newton.Axis.Y, gravity=(0.0, -9.81, 0.0))
    shape_cfg = newton.ModelBuilder.ShapeConfig(mu=opts.friction, ke=opts.contact_ke, kd=opts.contact_kd,
                                                margin=opts.body_gap, has_shape_collision=False)
    body_mesh = _body_collider(newton, body)
    # newton's builder keeps everything as Python lists (a few hundred thousand of them for a
    # garment at 1 cm); the cyclic garbage collector scanning them took half the build time
    with _gc_paused():
        # the garment and the body form world 0: the body collision pipeline pairs a particle
        # with the shapes of its own world, as when batches shared one model (their pairs kept)
        builder.begin_world()
        builder.add_shape_mesh(body=-1, mesh=body_mesh, cfg=shape_cfg)
        if opts.floor:
            builder.add_ground_plane(height=float(body.vertices[:, 1].min()), cfg=shape_cfg)
        tris, edges = _add_cloth(wp, builder, garment, opts)
        builder.end_world()
        for i, j in garment.seam_pairs.tolist():
            builder.add_spring(i, j, opts.seam_ke, opts.seam_kd, 0.0)
        if opts.solver == "vbd":
            _color(wp, builder, tris, edges, opts)
        model = builder.finalize(device=opts.device)
    if model.spring_count:
        model.spring_rest_length.zero_()  # sewn: zero rest length (simulate ramps it down from the start gap)
    model.soft_contact_ke = opts.contact_ke
    model.soft_contact_kd = opts.contact_kd
    model.soft_contact_mu = opts.friction
    return model


#: newton meshes of the bodies draped on lately: id(body) -> (body, mesh). The garments of a run
#: share their body's mesh, and newton keeps a mesh's device copy and its BVH once per device
#: (built for the first model, 0.05 s a garment at 1 cm); the body itself is kept so that its
#: id cannot be reused by another.
_BODY_COLLIDERS: dict[int, tuple[BodyMesh, object]] = {}


def _body_collider(newton, body: BodyMesh):
    kept = _BODY_COLLIDERS.get(id(body))
    if kept is None:
        while len(_BODY_COLLIDERS) >= 4:
            _BODY_COLLIDERS.pop(next(iter(_BODY_COLLIDERS)))
        mesh = newton.Mesh(body.vertices.astype(np.float32), body.triangles.flatten().astype(np.int32))
        kept = _BODY_COLLIDERS[id(body)] = (body, mesh)
    return kept[1]


@contextlib.contextmanager
def _gc_paused():
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _add_cloth(wp, builder, garment: GarmentMesh, opts: SimOptions) -> tuple[np.ndarray, np.ndarray]:
    """Every panel as a cloth mesh: what newton's ``add_cloth_mesh`` adds panel by panel (the same
    particles, masses, triangles and bending edges, in the same order), in one call per kind.

    ``add_cloth_mesh`` converts the builder's whole particle list to an array twice per panel,
    spreads the masses in a Python loop and numbers the edges in another: about 1 s for a
    garment at 1 cm. tests/sim/test_sim_build.py checks that both give the same model.
    Returns the triangles and bending edges added (vertex ids of the builder).
    """
    start, tri_start, edge_start = builder.particle_count, len(builder.tri_indices), len(builder.edge_indices)
    x = garment.positions() * CM + 0.0  # + 0.0: no negative zeros, as add_cloth_mesh's transform
    n = len(x)
    builder.add_particles(x.tolist(), [wp.vec3(0.0, 0.0, 0.0)] * n, mass=[0.0] * n,
                          radius=[opts.particle_radius] * n)
    tris = garment.triangles() + start
    m = len(tris)
    areas = np.asarray(builder.add_triangles(tris[:, 0], tris[:, 1], tris[:, 2], tri_ke=[opts.tri_ke] * m,
                                             tri_ka=[opts.tri_ka] * m, tri_kd=[opts.tri_kd] * m,
                                             tri_drag=[builder.default_tri_drag] * m,
                                             tri_lift=[builder.default_tri_lift] * m), dtype=float)
    # each triangle gives a third of its mass to each corner, added in triangle order
    mass = np.bincount(tris.ravel() - start, weights=np.repeat(opts.density * areas / 3.0, 3), minlength=n)
    builder.particle_mass[start:start + n] = mass.tolist()
    # add_triangles skips degenerate triangles: each panel's range among those it kept
    kept = np.cumsum(np.r_[0, [np.count_nonzero(areas[a:b] > 0.0) for a, b in _tri_ranges(garment)]])
    kept_tris = np.asarray(builder.tri_indices[tri_start:], dtype=np.int64).reshape(-1, 3)
    edges = [_bending_edges(kept_tris[kept[k]:kept[k + 1]]) for k in range(len(garment.panels))]
    rows = np.concatenate(edges) if edges else np.zeros((0, 4), dtype=np.int64)
    if len(rows):
        ke, kd = float(np.float32(opts.edge_ke)), float(np.float32(opts.edge_kd))  # add_cloth_mesh's rounding
        builder.add_edges(rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3], edge_ke=[ke] * len(rows),
                          edge_kd=[kd] * len(rows))
    particle_ends = start + np.cumsum([0] + [len(p.uv) for p in garment.panels])
    edge_ends = edge_start + np.cumsum([0] + [len(e) for e in edges])
    for k in range(len(garment.panels)):
        # the per-cloth records add_cloth_mesh keeps (the model's surface ranges)
        builder._record_surface_deformable_object(
            None, (int(particle_ends[k]), int(particle_ends[k + 1])),
            (tri_start + int(kept[k]), tri_start + int(kept[k + 1])), (int(edge_ends[k]), int(edge_ends[k + 1])))
    return kept_tris, rows


def _tri_ranges(garment: GarmentMesh) -> list[tuple[int, int]]:
    ends = np.cumsum([len(p.triangles) for p in garment.panels])
    return list(zip(np.r_[0, ends[:-1]].tolist(), ends.tolist()))


def _bending_edges(tris: np.ndarray) -> np.ndarray:
    """Rows (opposite 0, opposite 1 or -1, end 0, end 1) of a triangle mesh's edges, numbered in
    the order newton's MeshAdjacency numbers them: by first appearance, walking the triangles'
    sides (v0 v1), (v1 v2), (v2 v0); the ends as the first side that has the edge lists them."""
    if len(tris) == 0:
        return np.zeros((0, 4), dtype=np.int64)
    ends0 = tris.ravel()
    ends1 = tris[:, [1, 2, 0]].ravel()
    opposite = tris[:, [2, 0, 1]].ravel()
    stride = int(tris.max()) + 1
    key = np.minimum(ends0, ends1) * stride + np.maximum(ends0, ends1)
    _, first, inverse, count = np.unique(key, return_index=True, return_inverse=True, return_counts=True)
    # rank of each side among the sides of its edge (0: first); a third side is left out, as newton does
    by_edge = np.argsort(inverse, kind="stable")
    rank = np.empty(len(key), dtype=np.int64)
    rank[by_edge] = np.arange(len(key)) - np.repeat(np.cumsum(count) - count, count)
    order = np.argsort(first, kind="stable")  # unique ids -> edge rows by first appearance
    row_of = np.empty(len(order), dtype=np.int64)
    row_of[order] = np.arange(len(order))
    rows = np.full((len(order), 4), -1, dtype=np.int64)
    rows[:, 0] = opposite[first[order]]
    rows[:, 2] = ends0[first[order]]
    rows[:, 3] = ends1[first[order]]
    second = rank == 1  # the other side of an inner edge
    rows[row_of[inverse[second]], 1] = opposite[second]
    return rows


def _color(wp, builder, tris: np.ndarray, bend: np.ndarray, opts: SimOptions) -> None:
    """VBD's vertex colouring, as ``builder.color(include_bending=True)`` makes it for a builder
    holding only the cloth's ``tris`` and bending edges ``bend``, with the graph's edges made
    unique by one integer sort instead of newton's row-wise np.unique."""
    builder.set_coloring(_color_groups(wp, builder.particle_count, tris, bend, opts))


def _color_groups(wp, n: int, tris: np.ndarray, bend: np.ndarray, opts: SimOptions) -> list[np.ndarray]:
    """The colour groups of one garment of ``n`` vertices (ids 0..n-1)."""
    from newton.utils import color_graph

    pairs = []
    if opts.tri_ke != 0.0 or opts.tri_ka != 0.0:  # newton colours around active triangles only
        pairs += [tris[:, [0, 1]], tris[:, [0, 2]], tris[:, [1, 2]]]
    if opts.color_bending and (opts.edge_ke != 0.0 or opts.edge_kd != 0.0):
        pairs += [bend[:, [a, b]] for a, b in ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))]
    both = np.concatenate(pairs) if pairs else np.zeros((0, 2), dtype=np.int64)
    both = both[(both >= 0).all(axis=1)]
    lo, hi = both.min(axis=1), both.max(axis=1)
    key = np.unique(lo * n + hi)
    graph = np.stack([key // n, key % n], axis=1).astype(np.int32)
    if len(graph):
        # builder.color's defaults: balanced colours, max/min size ratio 1.1, the MCS algorithm
        return [np.asarray(group) for group in color_graph(n, wp.array(graph, dtype=int, device="cpu"), True, 1.1)]
    return [np.arange(n, dtype=int)]


def _incidence(elements: np.ndarray, rows: int) -> sp.csr_matrix:
    """(rows x len(elements)) 0/1 matrix: entry (v, e) is 1 where element e (a row of vertex ids) uses v."""
    count, width = elements.shape
    ids = elements.ravel()
    cols = np.repeat(np.arange(count), width)
    used = ids >= 0
    return _binary(sp.csr_matrix((np.ones(int(used.sum()), np.int32), (ids[used], cols[used])), shape=(rows, count)))


def _binary(m) -> sp.csr_matrix:
    m = sp.csr_matrix(m)
    m.eliminate_zeros()
    m.data = np.ones_like(m.data, dtype=np.int32)
    return m


def _without(m: sp.csr_matrix, drop: sp.csr_matrix) -> sp.csr_matrix:
    """The entries of m that drop does not have (both 0/1)."""
    return _binary(m - m.multiply(drop))


def contact_filters(particle_count: int, tri_indices: np.ndarray, edge_indices: np.ndarray,
                    seam_pairs: np.ndarray, rings: int, seams: bool = True):
    """The self-contact pairs VBD ignores, as 0/1 sparse matrices with sorted rows:
    (vertex x triangle) and (edge x edge); ``None`` for a side that ignores nothing.

    Topology (``rings`` >= 2), as newton's n-ring filter defines it: a vertex ignores the
    triangles of the vertices within ``rings - 1`` edge rings of it, but not its own; an edge
    ignores the edges at the vertices within ``rings - 1`` rings of either end, but not those
    sharing an end with it. newton builds the same sets vertex by vertex in Python (seconds
    for a garment at 1 cm); these are a few sparse products.

    Seams (``seams``): within one panel the rings cover neighbours, but a seam joins two
    panels by springs, which are no topology to VBD, and the sewn vertices coincide: without
    a filter every seam is a contact pushing itself open. Each seam vertex ignores the
    triangles at its partners, and each edge at a seam vertex the edges at the partners.
    """
    n = particle_count
    tri_at = _incidence(np.asarray(tri_indices).reshape(-1, 3), n)  # vertex x triangle
    ends = np.asarray(edge_indices).reshape(-1, 4)[:, 2:4]
    edge_at = _incidence(ends, n)  # vertex x edge (as an end)
    edge_ends = edge_at.T.tocsr()  # edge x vertex
    vertex_tris = sp.csr_matrix((n, tri_at.shape[1]), dtype=np.int32)
    edge_edges = sp.csr_matrix((edge_at.shape[1], edge_at.shape[1]), dtype=np.int32)
    if rings >= 2 and len(ends):
        adjacent = _binary(edge_at @ edge_ends)  # vertices sharing an edge, and each vertex itself
        reach = adjacent
        for _ in range(rings - 2):
            reach = _binary(reach @ adjacent)
        vertex_tris = _without(_binary(reach @ tri_at), tri_at)
        edge_edges = _without(_binary(_binary(edge_ends @ reach) @ edge_at), _binary(edge_ends @ edge_at))
    if seams and len(seam_pairs):
        a, b = np.asarray(seam_pairs, dtype=np.int64).T
        partner = _binary(sp.csr_matrix((np.ones(2 * len(a), np.int32), (np.r_[a, b], np.r_[b, a])), shape=(n, n)))
        vertex_tris = _binary(vertex_tris + partner @ tri_at)
        edge_edges = _binary(edge_edges + edge_ends @ (partner @ edge_at))
    out = []
    for m in (vertex_tris, edge_edges):
        m.sort_indices()
        out.append(m if m.nnz else None)
    return tuple(out)


def _filter_lists(wp, m: sp.csr_matrix | None, device):
    """A filter matrix as newton's detector keeps it: sorted ids per row, and row offsets."""
    if m is None:
        return None, None
    return (wp.array(m.indices.astype(np.int32), dtype=wp.int32, device=device),
            wp.array(m.indptr.astype(np.int32), dtype=wp.int32, device=device))


#: SimOptions.self_contact_detection -> newton's schedule (CollisionFrequencyType) of the self-contact slot
SELF_CONTACT_DETECTION: dict[str, str] = {"pre_post": "PRE_POST_INIT", "pre": "PRE_INIT"}


def _vbd(newton, model, opts: SimOptions, seam_pairs: np.ndarray):
    import warp as wp

    filters = (None, None)
    if opts.self_contact:
        filters = contact_filters(model.particle_count, model.tri_indices.numpy(), model.edge_indices.numpy(),
                                  seam_pairs, opts.contact_filter_rings, opts.seam_contact_filter)
    detection = opts.self_contact_detection or self_contact_detection_for(opts.substeps)
    if detection not in SELF_CONTACT_DETECTION:
        raise ValueError(f"self_contact_detection must be one of {', '.join(SELF_CONTACT_DETECTION)} or '' "
                         f"(by the substep count), not {opts.self_contact_detection!r}")
    base = newton.solvers.SolverBase
    schedule = {base.CollisionSlot.SOFT_SELF_CONTACT:
                getattr(base.CollisionFrequencyType, SELF_CONTACT_DETECTION[detection])}
    # the filters are handed to the detector below, so newton is asked to build none (threshold 1)
    if opts.vbd_start not in VBD_STARTS:
        raise ValueError(f"vbd_start must be one of {', '.join(VBD_STARTS)}, not {opts.vbd_start!r}")
    mode = VBD_STARTS[opts.vbd_start]
    kind = newton.solvers.SolverVBD if mode is None else _warm_started_vbd(newton, mode)
    solver = kind(model, iterations=opts.iterations, friction_epsilon=opts.friction_epsilon,
                                      particle_enable_self_contact=opts.self_contact,
                                      particle_self_contact_margin=opts.self_contact_distance,
                                      particle_self_contact_gap=opts.self_contact_distance,
                                      particle_topological_contact_filter_threshold=1,
                                      particle_enable_tile_solve=opts.vbd_tile_solve,
                                      enable_fast_math=opts.vbd_fast_math,
                                      deterministic=(wp.DeterministicMode.RUN_TO_RUN if opts.deterministic
                                                     else wp.DeterministicMode.NOT_GUARANTEED),
                                      collision_frequency_type=schedule if opts.self_contact else None)
    if opts.self_contact:
        solver.trimesh_collision_detector.set_collision_filter_list(
            *_filter_lists(wp, filters[0], model.device), *_filter_lists(wp, filters[1], model.device))
    return solver


#: SimOptions.vbd_start -> the start _adaptive_forward_step computes (None: newton's own forward step)
VBD_STARTS: dict[str, int | None] = {"inertia": None, "adaptive": 0, "velocity": 1}


@functools.lru_cache(maxsize=None)
def _adaptive_forward_step(wp):
    """newton's VBD forward step (the inertial target x + h v + h^2 g of every particle, and where
    the iterations start) with the VBD paper's adaptive start (Chen et al. 2024, section 3.6): the
    iterations start from x + h v + h^2 a, a the part of the last step's acceleration along the
    external one (gravity and any applied force), clamped between 0 and it; the target keeps the
    whole of it. newton starts from the target itself: every substep each vertex of a garment at rest is
    moved g h^2 down and the iterations must lift it back, which six Gauss-Seidel passes do for each
    vertex's neighbourhood but not for a whole waist, whose length is the slowest mode of the cloth: the
    waist stretches a little every substep and the skirt creeps down over the hips (docs/drape.md)."""
    @wp.kernel
    def forward_step(dt: float, gravity: wp.array(dtype=wp.vec3), particle_world: wp.array(dtype=wp.int32),
                     pos_prev: wp.array(dtype=wp.vec3), pos: wp.array(dtype=wp.vec3), vel: wp.array(dtype=wp.vec3),
                     vel_before: wp.array(dtype=wp.vec3), inv_mass: wp.array(dtype=float),
                     external_force: wp.array(dtype=wp.vec3), flags: wp.array(dtype=wp.int32), active: int,
                     mode: int, inertia_out: wp.array(dtype=wp.vec3), displacements_out: wp.array(dtype=wp.vec3)):
        i = wp.tid()
        pos_prev[i] = pos[i]
        if (flags[i] & active) == 0 or inv_mass[i] == 0.0:
            inertia_out[i] = pos[i]
            displacements_out[i] = wp.vec3(0.0, 0.0, 0.0)
            return
        # the external acceleration: gravity and any applied force (none in a drape)
        outer = gravity[particle_world[i]] + external_force[i] * inv_mass[i]
        v = vel[i]
        inertia_out[i] = pos[i] + (v + outer * dt) * dt
        start = v * dt
        outer_length = wp.length(outer)
        if mode == 0 and outer_length > 0.0 and dt > 0.0:
            way = outer / outer_length
            along = wp.clamp(wp.dot(v - vel_before[i], way) / dt, 0.0, outer_length)
            start = start + way * (along * dt * dt)
        displacements_out[i] = start
        vel_before[i] = v

    return forward_step


@functools.lru_cache(maxsize=None)
def _warm_started_vbd(newton, mode: int = 0):
    """SolverVBD whose iterations start where :func:`_adaptive_forward_step` says (``mode``: 0 the
    adaptive start, 1 x + h v)."""
    # _initialize_particles is newton 1.8.0's own (the version pinned), its forward step swapped:
    # tests/sim/test_sim_warm_start.py checks that without gravity it drapes to newton's bits
    class WarmStartedVBD(newton.solvers.SolverVBD):
        def __init__(self, model, **kwargs):
            import warp as wp

            super().__init__(model, **kwargs)
            # each particle's velocity at the start of the last step (allocated here: none may be
            # while a frame's CUDA graph is captured)
            self._velocity_before = wp.zeros_like(model.particle_qd)

        def _initialize_particles(self, state_in, state_out, contacts, dt):
            import warp as wp

            model = self.model
            if model.particle_count == 0:
                return
            if not self.rigid_soft_enable_dat and not self.particle_enable_self_contact:
                self.pos_prev_collision_detection.assign(state_in.particle_q)
                self.particle_displacements.zero_()
            wp.launch(_adaptive_forward_step(wp), dim=model.particle_count,
                      inputs=[dt, model.gravity, model.particle_world, self.particle_q_prev, state_in.particle_q,
                              state_in.particle_qd, self._velocity_before, model.particle_inv_mass,
                              state_in.particle_f, model.particle_flags, int(newton.ParticleFlags.ACTIVE), mode],
                      outputs=[self.inertia, self.particle_displacements], device=self.device)
            self._penetration_free_truncation(state_in, contacts)

    return WarmStartedVBD


def _xpbd(newton, model, opts: SimOptions, seam_pairs: np.ndarray):
    return newton.solvers.SolverXPBD(model, iterations=opts.iterations)


SOLVERS: dict[str, Callable] = {"vbd": _vbd, "xpbd": _xpbd}


@functools.lru_cache(maxsize=None)
def _kernels(wp):
    """Warp kernels of the run, built once per process (Warp caches their compilation)."""
    @wp.kernel
    def hold_height(q: wp.array(dtype=wp.vec3), qd: wp.array(dtype=wp.vec3),
                    ids: wp.array(dtype=wp.int32), target: wp.array(dtype=wp.float32)):
        k = wp.tid()
        i = ids[k]
        p = q[i]
        q[i] = wp.vec3(p[0], target[k], p[2])
        v = qd[i]
        qd[i] = wp.vec3(v[0], 0.0, v[2])

    @wp.kernel
    def damp(qd: wp.array(dtype=wp.vec3), keep: float):
        i = wp.tid()
        qd[i] = qd[i] * keep

    return hold_height, damp


@functools.lru_cache(maxsize=None)
def _take_heights_kernel(wp):
    """The kernel that sets each held vertex's target height to its height now (hold_sewn)."""
    @wp.kernel
    def take_heights(q: wp.array(dtype=wp.vec3), ids: wp.array(dtype=wp.int32), target: wp.array(dtype=wp.float32)):
        k = wp.tid()
        target[k] = q[ids[k]][1]

    return take_heights


@functools.lru_cache(maxsize=None)
def _strain_kernels(wp):
    """The two kernels of a strain-limiting pass: each over-stretched edge asks for a correction of
    its two ends (half the excess each), then each vertex moves by the mean of what its edges asked
    (Jacobi with constraint averaging: stable whatever a vertex's valence) and its velocity follows."""
    @wp.kernel
    def ask(q: wp.array(dtype=wp.vec3), edges: wp.array(dtype=wp.vec2i), longest: wp.array(dtype=wp.float32),
            delta: wp.array(dtype=wp.vec3), count: wp.array(dtype=wp.float32)):
        e = wp.tid()
        i = edges[e][0]
        j = edges[e][1]
        d = q[j] - q[i]
        length = wp.length(d)
        if length > longest[e]:
            c = d * (0.5 * (length - longest[e]) / length)
            wp.atomic_add(delta, i, c)
            wp.atomic_add(delta, j, -c)
            wp.atomic_add(count, i, 1.0)
            wp.atomic_add(count, j, 1.0)

    @wp.kernel
    def move(q: wp.array(dtype=wp.vec3), qd: wp.array(dtype=wp.vec3), delta: wp.array(dtype=wp.vec3),
             count: wp.array(dtype=wp.float32), inv_dt: float):
        i = wp.tid()
        n = count[i]
        if n > 0.0:
            dx = delta[i] / n
            q[i] = q[i] + dx
            qd[i] = qd[i] + dx * inv_dt
            delta[i] = wp.vec3(0.0, 0.0, 0.0)
            count[i] = 0.0

    return ask, move


class _StrainLimit:
    """A garment's strain limit on the device: its edges, their longest allowed lengths (rest length
    times 1 + limit; the rest shape is the flat panel, as the triangles'), and the scratch buffers."""

    def __init__(self, wp, garment: GarmentMesh, opts: SimOptions):
        x = garment.positions() * CM
        edges = mesh_edges(garment.triangles())
        longest = np.linalg.norm(x[edges[:, 1]] - x[edges[:, 0]], axis=1) * (1.0 + opts.strain_limit)
        self.wp, self.passes = wp, opts.strain_limit_passes
        # from the first frame with gravity: while seams are pulled shut the cloth may stretch
        # (random/dev_1212, a top, limited while sewn: a seam stayed 22 cm open and it fell 28 cm;
        # 1 cm, CPU)
        self.first_frame = opts.sew_frames
        self.edges = wp.array(edges.astype(np.int32), dtype=wp.vec2i)
        self.longest = wp.array(longest.astype(np.float32), dtype=wp.float32)
        self.delta = wp.zeros(len(x), dtype=wp.vec3)
        self.count = wp.zeros(len(x), dtype=wp.float32)

    def apply(self, state, dt: float) -> None:
        ask, move = _strain_kernels(self.wp)
        for _ in range(self.passes):
            self.wp.launch(ask, dim=self.edges.shape[0],
                           inputs=[state.particle_q, self.edges, self.longest, self.delta, self.count])
            self.wp.launch(move, dim=self.delta.shape[0],
                           inputs=[state.particle_q, state.particle_qd, self.delta, self.count, 1.0 / dt])


@functools.lru_cache(maxsize=None)
def _stay_kernels(wp):
    """The kernels of the line stay: each line's length and centre (the mean of its points; a
    point: the vertices a seam sews together, which coincide), then each over-long line scaled
    about its centre to its longest length, its vertices' velocities following the move. A
    uniform scale meets the one constraint 'length <= longest' exactly in one pass whatever the
    line's shape; a step along the length's gradient (the minimal move) does not on a wrinkled
    line, whose gradient is largest at the wrinkles (measured on a drape of
    sweep_levels_skirt.base__AsymmSkirtCircle: four such steps left its waist 1-3 % too long)."""
    @wp.kernel
    def reset(length: wp.array(dtype=wp.float32), centre: wp.array(dtype=wp.vec3), count: wp.array(dtype=wp.float32)):
        c = wp.tid()
        length[c] = 0.0
        centre[c] = wp.vec3(0.0, 0.0, 0.0)
        count[c] = 0.0

    @wp.kernel
    def measure(q: wp.array(dtype=wp.vec3), segments: wp.array(dtype=wp.vec2i), line_of: wp.array(dtype=wp.int32),
                length: wp.array(dtype=wp.float32)):
        s = wp.tid()
        wp.atomic_add(length, line_of[s], wp.length(q[segments[s][1]] - q[segments[s][0]]))

    @wp.kernel
    def gather(q: wp.array(dtype=wp.vec3), points: wp.array(dtype=wp.int32), point_line: wp.array(dtype=wp.int32),
               centre: wp.array(dtype=wp.vec3), count: wp.array(dtype=wp.float32)):
        k = wp.tid()
        wp.atomic_add(centre, point_line[k], q[points[k]])
        wp.atomic_add(count, point_line[k], 1.0)

    @wp.kernel
    def scale(q: wp.array(dtype=wp.vec3), qd: wp.array(dtype=wp.vec3), vertices: wp.array(dtype=wp.int32),
              vertex_line: wp.array(dtype=wp.int32), length: wp.array(dtype=wp.float32),
              longest: wp.array(dtype=wp.float32), centre: wp.array(dtype=wp.vec3),
              count: wp.array(dtype=wp.float32), inv_dt: float):
        k = wp.tid()
        v = vertices[k]
        c = vertex_line[k]
        if length[c] > longest[c] and count[c] > 0.0:
            middle = centre[c] / count[c]
            dx = (q[v] - middle) * (longest[c] / length[c] - 1.0)
            q[v] = q[v] + dx
            qd[v] = qd[v] + dx * inv_dt

    return reset, measure, gather, scale


def _components(n: int, links: np.ndarray) -> np.ndarray:
    links = np.asarray(links, dtype=int).reshape(-1, 2)
    graph = sp.coo_matrix((np.ones(len(links)), (links[:, 0], links[:, 1])), shape=(n, n))
    return connected_components(graph, directed=False)[1]


@dataclass(frozen=True)
class StayedLines:
    """The closed lines among a garment's stayed segments. A point is a set of vertices a seam sews
    together (they coincide once sewn; the front and back halves of a waist meet at the side
    seams); a line is a connected set of segments; a line is closed when each of its points has
    two segments, and only closed lines are stayed: a line holds a garment up by going round the
    body, and the length of an open one bounds no girth."""

    segments: np.ndarray  # (m, 2) vertex ids, on closed lines only, one per pair of points
    line_of: np.ndarray  # (m,) each segment's line, 0..
    vertices: np.ndarray  # (k,) every vertex of a point on a stayed line (sewn partners too)
    point_of: np.ndarray  # (k,) each one's point: the smallest vertex id sewn to it
    vertex_line: np.ndarray  # (k,) each one's line

    @classmethod
    def of(cls, segments: np.ndarray, seam_pairs: np.ndarray) -> "StayedLines":
        segments = np.asarray(segments, dtype=int).reshape(-1, 2)
        on_line = np.unique(segments)  # sorted: a vertex's local index by searchsorted
        point = _points(on_line, np.asarray(seam_pairs, dtype=int).reshape(-1, 2))
        ends = point[np.searchsorted(on_line, segments)]  # each segment's two points (local indices)
        # two labelled lines sewn to each other along their length (a waistband's lower edge and
        # a skirt's top) are one line: their segments join the same points, and each is kept once
        once = np.sort(np.unique(np.sort(ends, axis=1), axis=0, return_index=True)[1])
        segments, ends = segments[once], ends[once]
        line = _components(len(on_line), ends)  # by point
        keep = _closed(line, ends)[line[ends[:, 0]]]
        kept_lines, line_of = np.unique(line[ends[keep, 0]], return_inverse=True)
        on_kept = np.isin(line[point], kept_lines)
        return cls(segments[keep], line_of.astype(int), on_line[on_kept], on_line[point[on_kept]],
                   np.searchsorted(kept_lines, line[point[on_kept]]).astype(int))


def _points(on_line: np.ndarray, seam_pairs: np.ndarray) -> np.ndarray:
    """Each vertex of ``on_line`` (sorted ids) as its point: the local index of the smallest vertex
    a seam pair among them sews it to (itself where none)."""
    pairs = seam_pairs[np.isin(seam_pairs, on_line).all(axis=1)]
    group = _components(len(on_line), np.searchsorted(on_line, pairs))
    smallest = np.full(group.max() + 1 if len(group) else 0, len(on_line))
    np.minimum.at(smallest, group, np.arange(len(on_line)))
    return smallest[group]


def _closed(line: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """By line label: whether each point of the line has exactly two of its segments."""
    degree = np.bincount(ends.ravel(), minlength=len(line))
    closed = np.ones(len(line), dtype=bool)
    np.logical_and.at(closed, line[ends[:, 0]], (degree[ends] == 2).all(axis=1))
    return closed


class _LineStay:
    """A garment's stayed lines on the device (:class:`StayedLines`): their segments, each line's
    longest allowed length ((1 + line_stay) times its drafted length, the flat panels'), and the
    scratch buffers."""

    def __init__(self, wp, garment: GarmentMesh, lines: StayedLines, opts: SimOptions):
        x = garment.positions() * CM
        count = int(lines.line_of.max()) + 1
        rest = np.linalg.norm(x[lines.segments[:, 1]] - x[lines.segments[:, 0]], axis=1)
        longest = np.bincount(lines.line_of, weights=rest, minlength=count) * (1.0 + opts.line_stay)
        points, first = np.unique(lines.point_of, return_index=True)
        self.wp, self.passes, self.lines = wp, opts.line_stay_passes, count
        self.first_frame = opts.sew_frames
        i32 = lambda a: wp.array(np.asarray(a).astype(np.int32), dtype=wp.int32)  # noqa: E731
        f32 = lambda a: wp.array(np.asarray(a).astype(np.float32), dtype=wp.float32)  # noqa: E731
        self.segments = wp.array(lines.segments.astype(np.int32), dtype=wp.vec2i)
        self.line_of = i32(lines.line_of)
        self.vertices, self.vertex_line = i32(lines.vertices), i32(lines.vertex_line)
        self.points, self.point_line = i32(points), i32(lines.vertex_line[first])
        self.longest = f32(longest)
        self.length, self.count = wp.zeros(count, dtype=wp.float32), wp.zeros(count, dtype=wp.float32)
        self.centre = wp.zeros(count, dtype=wp.vec3)

    def _measure(self, state) -> None:
        reset, measure, gather, _ = _stay_kernels(self.wp)
        launch = self.wp.launch
        launch(reset, dim=self.lines, inputs=[self.length, self.centre, self.count])
        launch(measure, dim=self.segments.shape[0], inputs=[state.particle_q, self.segments, self.line_of, self.length])
        launch(gather, dim=self.points.shape[0],
               inputs=[state.particle_q, self.points, self.point_line, self.centre, self.count])

    def apply(self, state, dt: float) -> None:
        scale = _stay_kernels(self.wp)[3]
        for _ in range(self.passes):
            self._measure(state)
            self.wp.launch(scale, dim=self.vertices.shape[0],
                           inputs=[state.particle_q, state.particle_qd, self.vertices, self.vertex_line, self.length,
                                   self.longest, self.centre, self.count, 1.0 / dt])


def _gravity(model, on: bool):
    model.set_gravity((0.0, -9.81 if on else 0.0, 0.0))  # every world's


def _seam_gaps(x: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    return np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1) if len(pairs) else np.zeros(0)


def _set_seam_rest(model, start_gaps: np.ndarray, frame: int, opts: SimOptions) -> None:
    """Rest lengths of the seam springs for ``frame``: the start gaps shrinking linearly to 0."""
    left = max(0.0, 1.0 - (frame + 1) / opts.seam_ramp_frames) if opts.seam_ramp_frames else 0.0
    model.spring_rest_length.assign((start_gaps * left).astype(np.float32))


def _moving_fraction(before: np.ndarray, now: np.ndarray, frames_between: int, opts: SimOptions) -> float:
    """Share of vertices moving faster than settle_cm per frame, on average over the frames."""
    step = np.linalg.norm(now - before, axis=1) / max(frames_between, 1)
    return float((step > opts.settle_cm * CM).mean())


#: Held while a CUDA graph is captured, while a batch's frames are launched and while anything is
#: launched for a batch being prepared (the body's queries, the models): a capture records whatever
#: its stream runs meanwhile, and Warp's current stream is the device's, shared by all threads, so no
#: other thread may launch then (a caller may prepare the next batch in a thread while one steps).
#: Re-entrant: ``drape_side_by_side`` holds it around ``prepare_garment``, which takes it too. Body
#: queries launched outside it while another thread captures a graph end in "Warp error: unknown
#: stream" and a segmentation fault.
DEVICE_WORK = threading.RLock()


class _Stepper:
    """Runs one frame of substeps of one garment's model; on CUDA on a stream of its own (the
    garments of a batch run side by side), replaying a captured graph of the frame when Warp can
    capture one (one graph per kind of frame: with or without the height holds, and per substep
    count), else eagerly."""

    def __init__(self, wp, model, solver, pipeline, contacts, held, held_y, opts: SimOptions,
                 limits: Sequence = ()):
        self.wp, self.model, self.solver, self.pipeline, self.contacts = wp, model, solver, pipeline, contacts
        # the projections after each substep of the frames with gravity (strain limit, line stay)
        self.limits = tuple(limits)
        self.s0, self.s1, self.control = model.state(), model.state(), model.control()
        self.held, self.held_y, self.opts = held, held_y, opts
        is_cuda = wp.get_device(opts.device).is_cuda
        self.stream = wp.Stream(opts.device) if is_cuda else None
        # where the positions come back to the host: page-locked, so the copy runs on the stream
        self.host_q = wp.empty(model.particle_count, dtype=wp.vec3, device="cpu", pinned=True) if is_cuda else None
        self.on_cuda = opts.cuda_graph and is_cuda
        self.graphs: dict[tuple[bool, int], object] = {}

    def take_held_heights(self) -> None:
        """The held vertices are held from now on at the heights they are at."""
        if self.held.shape[0]:
            with self.on_stream():
                self.wp.launch(_take_heights_kernel(self.wp), dim=self.held.shape[0],
                               inputs=[self.s0.particle_q, self.held, self.held_y])

    def on_stream(self):
        """The context in which this garment's work is launched: its stream (CUDA), or its device."""
        return self.wp.ScopedStream(self.stream) if self.stream is not None else self.wp.ScopedDevice(self.opts.device)

    def _substeps(self, holding: bool, count: int, active: tuple[bool, ...], damping: float) -> None:
        wp = self.wp
        hold_height, damp = _kernels(wp)
        dt = 1.0 / self.opts.fps / count
        keep = float((1.0 - damping) ** (1.0 / count))
        for _ in range(count):
            self.s0.clear_forces()
            self.pipeline.collide(self.s0, self.contacts)
            self.solver.step(self.s0, self.s1, self.control, self.contacts, dt)
            self.s0, self.s1 = self.s1, self.s0
            for limit, on in zip(self.limits, active):
                if on:
                    limit.apply(self.s0, dt)
            if holding and self.held.shape[0]:
                wp.launch(hold_height, dim=self.held.shape[0],
                          inputs=[self.s0.particle_q, self.s0.particle_qd, self.held, self.held_y])
            wp.launch(damp, dim=self.model.particle_count, inputs=[self.s0.particle_qd, keep])

    def _graph(self, holding: bool, count: int, active: tuple[bool, ...], damping: float):
        key = (holding, count, active, damping)
        if key not in self.graphs:
            states = (self.s0, self.s1)
            try:
                with DEVICE_WORK, self.on_stream(), self.wp.ScopedCapture() as capture:
                    self._substeps(holding, count, active, damping)
                self.graphs[key] = capture.graph
            except Exception:  # a host call inside the solver cannot be captured: run eagerly
                self.graphs[key] = None
            self.s0, self.s1 = states
        return self.graphs[key]

    def frame(self, holding: bool, count: int, number: int = 0) -> None:
        """Launches frame ``number`` on the garment's stream; it runs on while the caller goes on.
        A limit (strain limit, line stay) runs from its first frame on."""
        active = tuple(number >= limit.first_frame for limit in self.limits)
        # graphs replay fixed buffers: an even substep count brings s0 back to where it started
        damping = self.opts.damping_at(number)
        graph = self._graph(holding, count, active, damping) if self.on_cuda and count % 2 == 0 else None
        with self.on_stream():
            if graph is None:
                self._substeps(holding, count, active, damping)
            else:
                self.wp.capture_launch(graph)

    def positions(self) -> np.ndarray:
        """Every particle's position once the launched frames have run."""
        if self.stream is None:
            return self.s0.particle_q.numpy().copy()
        # copied on the garment's stream, after its frames: array.numpy() copies on the CUDA
        # default stream, which would wait for the other garments' frames too
        self.wp.copy(self.host_q, self.s0.particle_q, stream=self.stream)
        self.wp.synchronize_stream(self.stream)
        return self.host_q.numpy().copy()


def substeps_for(resolution_cm: float) -> int:
    """The default substep count: ceil(18 cm / h), at least 6, even (CUDA graphs replay an even
    number of state swaps): 6 at 3 cm and coarser, 12 at 1.5 cm, 18 at 1 cm. The time step in
    proportion to the edge length keeps a vertex's inertia, m/dt², in ratio to the stiffness;
    the constant is the one that holds the corpus skirt (docs/drape.md, "Why the defaults are
    what they are")."""
    n = max(6, math.ceil(18.0 / max(resolution_cm, 1e-3) - 1e-9))
    return n + n % 2


def seam_ke_for(resolution_cm: float) -> float:
    """The default seam spring stiffness (N/m): 2e3 at 3 cm and coarser, 1e4 at 1 cm and finer,
    linear in 1/h between: soft seams leave stretched garments open at 1 cm, stiff ones pull
    the cloth of a coarse mesh past the body's vertex contacts (docs/drape.md, "Why the
    defaults are what they are")."""
    coarse, fine = 2.0e3, 1.0e4
    share = (1.0 / max(resolution_cm, 1e-3) - 1.0 / 3.0) / (1.0 - 1.0 / 3.0)
    return coarse + (fine - coarse) * min(1.0, max(0.0, share))


#: From this many substeps a frame (1 cm and finer) self-contact is detected once per substep
#: (self_contact_detection_for)
FINE_SUBSTEPS = 18


def self_contact_detection_for(substeps: int) -> str:
    """The default self-contact schedule: once per substep ("pre") on fine meshes, where a substep
    moves the cloth little and one detection costs a third of a frame; twice ("pre_post") with
    fewer, longer substeps, where once leaves seams open (docs/drape.md, "Why the defaults are
    what they are")."""
    return "pre" if substeps >= FINE_SUBSTEPS else "pre_post"


def for_resolution(opts: SimOptions, resolution_cm: float) -> SimOptions:
    """``opts`` with the fields left at 0 or "" ("by the mesh's resolution") filled in for this one."""
    substeps = opts.substeps or substeps_for(resolution_cm)
    return replace(opts, substeps=substeps, seam_ke=opts.seam_ke or seam_ke_for(resolution_cm),
                   self_contact_detection=opts.self_contact_detection or self_contact_detection_for(substeps))


def simulate(garment: GarmentMesh, body: BodyMesh, held: np.ndarray, opts: SimOptions,
             progress: Callable[[int, int, float], None] | None = None) -> SimRun:
    """Sew and drape ``garment`` on ``body``; ``held`` are the vertex ids held at their height."""
    return simulate_batch([garment], body, [held], opts, progress)[0]


def simulate_batch(garments: Sequence[GarmentMesh], body: BodyMesh, helds: Sequence[np.ndarray], opts: SimOptions,
                   progress: Callable[[int, int, float], None] | None = None) -> list[SimRun]:
    """Drape several garments side by side: each in a model of its own, on the body where both
    stand, and on CUDA on a stream of its own, so that the GPU runs the garments' frames at the
    same time (one garment at 1 cm is too small to fill it). A garment drapes exactly as it does
    alone, whatever else is in its batch; it settles, explodes or runs out of frames on its own,
    and from then on no more of its frames run. The frames go on until every garment has ended;
    ``opts.timeout_s`` bounds each garment's build and frames. A garment's timings are its own
    build and its share of the frames' wall time (:func:`run_side_by_side`).

    Why not one model for the batch, the garments standing apart: far from the origin float32
    positions are coarse (0.5 um at 4 m against 0.1 um within 1.7 m) and VBD's small corrections
    are lost in them; heavy skirts 4 m and more from the origin never settled (docs/drape.md,
    "Speed"). newton's cloth self-contact is not kept within a world, so garments of one model
    could not share the origin either."""
    return run_batch(prepare_batch(garments, body, helds, opts), progress)


class _GarmentRun:
    """One garment being draped: its model and stepper, its frames so far and what they have shown."""

    def __init__(self, garment: GarmentMesh, model, stepper: _Stepper, opts: SimOptions, build_s: float):
        self.model, self.stepper, self.opts = model, stepper, opts
        self.prev = stepper.positions()
        self.start_gaps = _seam_gaps(self.prev, garment.seam_pairs)
        self.history = [self.prev]  # positions of the last settle_window frames
        self.moving = 1.0
        self.frame = 0  # frames run
        self.t0 = time.perf_counter() - build_s  # its timeout counts its build
        self.timings = {"build_s": build_s, "first_frame_s": 0.0, "steps_s": 0.0}

    def launch(self) -> None:
        """Sets up the next frame (gravity, seam rest lengths) and launches it."""
        opts, model, frame = self.opts, self.model, self.frame
        with self.stepper.on_stream():
            if frame in (0, opts.sew_frames):
                _gravity(model, frame >= opts.sew_frames)
            if frame <= opts.seam_ramp_frames and model.spring_count:
                _set_seam_rest(model, self.start_gaps, frame, opts)
        sewing = frame < opts.sew_frames and opts.sew_substeps
        if opts.hold_sewn and frame == opts.sew_frames:
            self.stepper.take_held_heights()
        holding = frame < opts.hold_frames and (frame >= opts.sew_frames or not opts.hold_sewn)
        self.stepper.frame(holding, min(opts.sew_substeps, opts.substeps) if sewing else opts.substeps,
                           frame)

    def outcome(self) -> tuple | None:
        """After the launched frame ran: (positions, frames, settled, timed_out, exploded, moving) if
        the garment has ended with it (exploded: its last finite positions), else None."""
        opts, now, frame = self.opts, self.stepper.positions(), self.frame
        self.frame += 1
        if not np.isfinite(now).all() or np.abs(now).max() > 10.0:
            return self.prev, self.frame, False, False, True, self.moving
        self.history = (self.history + [now])[-(opts.settle_window + 1):]
        self.moving = _moving_fraction(self.history[0], now, len(self.history) - 1, opts)
        self.prev = now
        if frame >= opts.hold_frames + opts.settle_window and self.moving < opts.settle_fraction:
            return now, self.frame, True, False, False, self.moving
        if time.perf_counter() - self.t0 > opts.timeout_s:
            return self.unfinished(timed_out=True)
        if self.frame >= opts.max_frames:
            return self.unfinished(timed_out=False)
        return None

    def unfinished(self, timed_out: bool) -> tuple:
        return self.prev, self.frame, False, timed_out, False, self.moving

    def charge(self, seconds: float) -> None:
        """Its share of a frame's wall time (the first frame, with its graph captures, apart)."""
        self.timings["first_frame_s" if self.frame == 1 else "steps_s"] += seconds

    def result(self, ended: tuple) -> SimRun:
        """The garment's SimRun; it has ended, so its narrow phase is free for the next garment."""
        x, frames, settled, timed_out, exploded, moving = ended
        if self.stepper.pipeline is not None:
            _release_narrow_phase(self.model, self.stepper.pipeline)
            self.stepper.pipeline = None
        return SimRun(x, frames, settled, timed_out, exploded, float(moving), dict(self.timings), self.opts.device,
                      asdict(self.opts))


def prepare_garment(garment: GarmentMesh, body: BodyMesh, held: np.ndarray, opts: SimOptions,
                    stayed: np.ndarray | None = None) -> _GarmentRun:
    """The model, solver, collision pipeline and stepper of one garment, on the host and the
    device, before any frame (``opts`` with the fields "by resolution" filled in). ``stayed``: the
    (m, 2) vertex pairs of the segments along the stayed lines (``opts.line_stay``)."""
    t0 = time.perf_counter()
    newton, wp = _import_newton()
    with DEVICE_WORK, wp.ScopedDevice(opts.device):
        model = _build(newton, wp, garment, body, opts)
        solver = SOLVERS[opts.solver](newton, model, opts, garment.seam_pairs)
        pipeline = _collision_pipeline(newton, model, opts)
        held = np.asarray(held, dtype=int)
        held_ids = wp.array(held.astype(np.int32), dtype=wp.int32)
        held_y = wp.array((garment.positions()[held, 1] * CM).astype(np.float32), dtype=wp.float32)
        limits = []
        if opts.strain_limit > 0.0 and opts.strain_limit_passes > 0:
            limits.append(_StrainLimit(wp, garment, opts))
        lines = StayedLines.of(stayed, garment.seam_pairs) if opts.line_stay > 0.0 and stayed is not None else None
        if lines is not None and len(lines.segments) and opts.line_stay_passes > 0:
            limits.append(_LineStay(wp, garment, lines, opts))
        stepper = _Stepper(wp, model, solver, pipeline, pipeline.contacts(), held_ids, held_y, opts, limits)
        wp.synchronize_device()
        return _GarmentRun(garment, model, stepper, opts, time.perf_counter() - t0)


#: Narrow phases free for the next garment's collision pipeline, by (device, shape count). A
#: garment's model holds one shape, the body, and no shape pair, so its narrow phase never finds a
#: pair; newton nonetheless generates and loads its rigid-contact kernels for each pipeline it
#: constructs (0.057 s of a 7,000-vertex garment's 0.2 s build on CPU). A garment takes one from
#: here when it is built and gives it back when it has ended: one narrow phase serves one live
#: garment at a time, since collide() writes the shapes' bounds into its buffers (and a CUDA
#: graph replays them), so garments side by side never share one.
_FREE_NARROW_PHASES: dict[tuple[str, int], list] = {}


def _free_narrow_phases(model) -> list | None:
    """The free list a model's narrow phase is taken from and given back to; None for a model with
    shape pairs, whose narrow phase does real work and is not shared."""
    pairs = getattr(model, "shape_contact_pairs", None)
    if pairs is not None and len(pairs) > 0:
        return None
    return _FREE_NARROW_PHASES.setdefault((str(model.device), model.shape_count), [])


def _collision_pipeline(newton, model, opts: SimOptions):
    """The body collision pipeline of a garment's model, on a narrow phase from the free list where
    there is one (else newton builds one)."""
    free = _free_narrow_phases(model)
    if free:
        return newton.CollisionPipeline(model, soft_contact_gap=opts.body_gap,
                                        broad_phase=newton.geometry.BroadPhaseExplicit(), narrow_phase=free.pop())
    return newton.CollisionPipeline(model, soft_contact_gap=opts.body_gap)


def _release_narrow_phase(model, pipeline) -> None:
    """Gives an ended garment's narrow phase back to its free list (models without shape pairs only)."""
    free = _free_narrow_phases(model)
    if free is not None:
        free.append(pipeline.narrow_phase)


@dataclass
class PreparedBatch:
    """A batch built and ready for its first frame (:func:`prepare_batch`); :func:`run_batch` runs it once."""

    runs: list[_GarmentRun]
    opts: SimOptions  # with the fields "by resolution" filled in

    @property
    def count(self) -> int:
        return len(self.runs)


def prepare_batch(garments: Sequence[GarmentMesh], body: BodyMesh, helds: Sequence[np.ndarray],
                  opts: SimOptions) -> PreparedBatch:
    """The garments of :func:`simulate_batch`, each prepared (:func:`prepare_garment`): so that a
    caller can build the next batch while one steps."""
    opts = for_resolution(opts, garments[0].resolution_cm)
    runs = [prepare_garment(g, body, held, opts) for g, held in zip(garments, helds, strict=True)]
    return PreparedBatch(runs, opts)


def run_side_by_side(runs: Iterable[_GarmentRun], slots: int,
                     progress: Callable[[int, int, float], None] | None = None) -> Iterator[tuple[int, SimRun]]:
    """Drapes the garments ``runs`` yields, at most ``slots`` at a time, taking the next one as a
    slot frees up (``runs`` may build each only when it is asked for); yields (its index in
    ``runs``, its SimRun) as each ends. On CUDA each garment runs on its own stream: a round
    waits for each garment's frame in turn, looks at it and at once launches the garment's next
    one, so the GPU runs the others' frames meanwhile, and the frames launched last run while
    the caller deals with the garments that ended and this builds the next ones. A garment's
    ``steps_s`` is its share of the rounds it was in (their wall time divided among the
    garments in them). ``progress(rounds, max_frames, moving)`` after every round, ``moving`` the
    largest share of a garment's vertices still moving (the drape ends when it is small)."""
    source = enumerate(runs)
    live: dict[int, _GarmentRun] = {}
    rounds = 0
    while True:
        for k, run in itertools.islice(source, max(0, slots - len(live))):
            if run.opts.max_frames <= 0:
                yield k, run.result(run.unfinished(timed_out=False))
                continue
            with DEVICE_WORK:
                run.launch()
            live[k] = run
        if not live:
            return
        t = time.perf_counter()
        ended = []
        for k, run in live.items():
            outcome = run.outcome()
            if outcome is not None:
                ended.append((k, outcome))
            else:
                with DEVICE_WORK:
                    run.launch()
        share = (time.perf_counter() - t) / len(live)
        for run in live.values():
            run.charge(share)
        rounds += 1
        if progress is not None:
            progress(rounds, max(run.opts.max_frames for run in live.values()),
                     max(run.moving for run in live.values()))
        for k, outcome in ended:
            yield k, live.pop(k).result(outcome)


def run_batch(batch: PreparedBatch, progress: Callable[[int, int, float], None] | None = None) -> list[SimRun]:
    """The frames of a prepared batch, all its garments side by side, until every one has ended
    (see :func:`simulate_batch`); each garment's ``opts.timeout_s`` counts its build and frames."""
    _, wp = _import_newton()
    with wp.ScopedDevice(batch.opts.device):
        ended = dict(run_side_by_side(batch.runs, batch.count, progress))
    return [ended[k] for k in range(batch.count)]
