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

import functools

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from d2gc.sim.bodymesh import BodyMesh
from d2gc.sim.mesh import GarmentMesh

CM = 0.01


@dataclass(frozen=True)
class SimOptions:
    solver: str = "vbd"
    device: str = "cpu"
    fps: float = 60.0
    substeps: int = 6
    iterations: int = 6
    sew_frames: int = 40  # no gravity, seams pulled shut
    hold_frames: int = 60  # labelled edges held at their height
    # seams close gradually: each seam spring's rest length shrinks from its start gap to 0
    # over this many frames (0: zero rest length from the first frame). Measured: with zero
    # rest length at once, seams 50 cm apart close in ~10 frames, faster than the body's
    # contacts can stop them, and shirts are sewn through the arms and shoulders
    seam_ramp_frames: int = 40
    max_frames: int = 400
    timeout_s: float = 600.0
    # fabric (a light cotton): areal density kg/m^2, membrane and bending stiffness
    density: float = 0.15
    tri_ke: float = 3.0e3
    tri_ka: float = 3.0e3
    tri_kd: float = 1.0e-2
    edge_ke: float = 2.0e-3
    edge_kd: float = 1.0e-4
    seam_ke: float = 2.0e3
    seam_kd: float = 1.0e-2
    particle_radius: float = 0.004
    body_gap: float = 0.004  # collision distance kept to the body
    friction: float = 0.5
    contact_ke: float = 1.0e4
    contact_kd: float = 1.0e-2
    damping: float = 0.05  # fraction of velocity removed per frame
    self_contact: bool = True  # measured: needed for layered garments (docs/drape.md)
    self_contact_distance: float = 0.002  # cloth-cloth interaction distance, m
    # self-contact ignores the triangles and edges around a vertex's seam partner: sewn
    # vertices coincide, so without the filter every seam is a contact pushing itself open
    seam_contact_filter: bool = True
    # rings of mesh neighbours whose self-contacts VBD ignores; newton builds the 2-ring filter in
    # Python, measured at ~9 s of the ~15 s set-up of a 16,700-vertex garment (CPU); below 2 only
    # the seam filter map applies
    contact_filter_rings: int = 2
    # static: fewer than settle_fraction of the vertices move more than settle_cm in a frame
    settle_cm: float = 0.03
    settle_fraction: float = 0.015
    # measured over a window of frames (net motion / window): contact jitter that goes back
    # and forth does not count, a slow slide does
    settle_window: int = 10
    seed: int = 0
    cuda_graph: bool = True  # replay each frame as a CUDA graph where Warp can capture it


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


def _import_newton():
    import newton  # noqa: F401 - imported here: the sim package must load without it
    import warp as wp

    wp.config.quiet = True
    return newton, wp


def _build(newton, wp, garment: GarmentMesh, body: BodyMesh, opts: SimOptions):
    builder = newton.ModelBuilder(up_axis=newton.Axis.Y, gravity=(0.0, -9.81, 0.0))
    shape_cfg = newton.ModelBuilder.ShapeConfig(mu=opts.friction, ke=opts.contact_ke, kd=opts.contact_kd,
                                                margin=opts.body_gap, has_shape_collision=False)
    body_mesh = newton.Mesh(body.vertices.astype(np.float32), body.triangles.flatten().astype(np.int32))
    builder.add_shape_mesh(body=-1, mesh=body_mesh, cfg=shape_cfg)
    for panel in garment.panels:
        builder.add_cloth_mesh(
            pos=wp.vec3(0.0, 0.0, 0.0), rot=wp.quat_identity(), scale=1.0, vel=wp.vec3(0.0, 0.0, 0.0),
            vertices=(panel.positions * CM).tolist(), indices=panel.triangles.flatten().tolist(),
            density=opts.density, tri_ke=opts.tri_ke, tri_ka=opts.tri_ka, tri_kd=opts.tri_kd,
            edge_ke=opts.edge_ke, edge_kd=opts.edge_kd, particle_radius=opts.particle_radius,
        )
    for i, j in garment.seam_pairs:
        builder.add_spring(int(i), int(j), opts.seam_ke, opts.seam_kd, 0.0)
    if opts.solver == "vbd":
        builder.color(include_bending=True)
    model = builder.finalize(device=opts.device)
    if model.spring_count:
        model.spring_rest_length.zero_()  # sewn: zero rest length (simulate ramps it down from the start gap)
    model.soft_contact_ke = opts.contact_ke
    model.soft_contact_kd = opts.contact_kd
    model.soft_contact_mu = opts.friction
    return model


def _incident(elements: np.ndarray, wanted: np.ndarray) -> dict[int, set[int]]:
    """For every wanted vertex: the ids of the elements (rows of vertex ids) that use it."""
    rows, cols = np.nonzero(wanted[elements])
    out: dict[int, set[int]] = {}
    for v, e in zip(elements[rows, cols].tolist(), rows.tolist()):
        out.setdefault(v, set()).add(e)
    return out


def _seam_contact_filters(model, seam_pairs: np.ndarray) -> tuple[dict, dict]:
    """Self-contact pairs to ignore across seams, as newton's VBD filter maps.

    Within one panel VBD skips contacts between primitives a ring or two apart; a seam
    joins two panels by springs, which are no topology to it, so the sewn vertices (which
    coincide) would be a contact pushing every seam open. Each seam vertex therefore
    ignores the triangles around its partners, and each edge at a seam vertex the edges
    at the partners.
    """
    if len(seam_pairs) == 0:
        return {}, {}
    partners: dict[int, set[int]] = {}
    for a, b in seam_pairs.tolist():
        partners.setdefault(a, set()).add(b)
        partners.setdefault(b, set()).add(a)
    sewn = np.zeros(model.particle_count, dtype=bool)
    sewn[list(partners)] = True
    tris_at = _incident(model.tri_indices.numpy(), sewn)
    edges_at = _incident(model.edge_indices.numpy()[:, 2:4], sewn)
    vertex_map = {v: set().union(*(tris_at.get(p, set()) for p in ps)) for v, ps in partners.items()}
    edge_map: dict[int, set[int]] = {}
    for v, ps in partners.items():
        across = set().union(*(edges_at.get(p, set()) for p in ps))
        for e in edges_at.get(v, ()):
            edge_map.setdefault(e, set()).update(across)
    return vertex_map, edge_map


def _vbd(newton, model, opts: SimOptions, seam_pairs: np.ndarray):
    vertex_map, edge_map = (_seam_contact_filters(model, seam_pairs)
                            if opts.self_contact and opts.seam_contact_filter else (None, None))
    return newton.solvers.SolverVBD(model, iterations=opts.iterations,
                                    particle_enable_self_contact=opts.self_contact,
                                    particle_self_contact_margin=opts.self_contact_distance,
                                    particle_self_contact_gap=opts.self_contact_distance,
                                    particle_topological_contact_filter_threshold=opts.contact_filter_rings,
                                    particle_external_vertex_contact_filtering_map=vertex_map or None,
                                    particle_external_edge_contact_filtering_map=edge_map or None)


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


def _gravity(model, wp, on: bool):
    g = np.array([[0.0, -9.81 if on else 0.0, 0.0]], dtype=np.float32)
    model.gravity.assign(wp.array(g, dtype=wp.vec3, device=model.device))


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


class _Stepper:
    """Runs one frame of substeps; on CUDA, replays a captured graph of it when Warp can
    capture one (two graphs: with and without the height holds), else runs it eagerly."""

    def __init__(self, wp, model, solver, pipeline, contacts, held, held_y, opts: SimOptions):
        self.wp, self.model, self.solver, self.pipeline, self.contacts = wp, model, solver, pipeline, contacts
        self.s0, self.s1, self.control = model.state(), model.state(), model.control()
        self.held, self.held_y, self.opts = held, held_y, opts
        self.dt = 1.0 / opts.fps / opts.substeps
        self.keep = float((1.0 - opts.damping) ** (1.0 / opts.substeps))
        # graphs replay fixed buffers: an even substep count brings s0 back to where it started
        self.use_graphs = opts.cuda_graph and wp.get_device(opts.device).is_cuda and opts.substeps % 2 == 0
        self.graphs: dict[bool, object] = {}

    def _substeps(self, holding: bool) -> None:
        wp = self.wp
        hold_height, damp = _kernels(wp)
        for _ in range(self.opts.substeps):
            self.s0.clear_forces()
            self.pipeline.collide(self.s0, self.contacts)
            self.solver.step(self.s0, self.s1, self.control, self.contacts, self.dt)
            self.s0, self.s1 = self.s1, self.s0
            if holding and self.held.shape[0]:
                wp.launch(hold_height, dim=self.held.shape[0],
                          inputs=[self.s0.particle_q, self.s0.particle_qd, self.held, self.held_y])
            wp.launch(damp, dim=self.model.particle_count, inputs=[self.s0.particle_qd, self.keep])

    def _graph(self, holding: bool):
        if holding not in self.graphs:
            states = (self.s0, self.s1)
            try:
                with self.wp.ScopedCapture() as capture:
                    self._substeps(holding)
                self.graphs[holding] = capture.graph
            except Exception:  # a host call inside the solver cannot be captured: run eagerly
                self.graphs[holding] = None
            self.s0, self.s1 = states
        return self.graphs[holding]

    def frame(self, holding: bool) -> None:
        graph = self._graph(holding) if self.use_graphs else None
        if graph is None:
            self._substeps(holding)
        else:
            self.wp.capture_launch(graph)

    def positions(self) -> np.ndarray:
        return self.s0.particle_q.numpy().copy()


def simulate(garment: GarmentMesh, body: BodyMesh, held: np.ndarray, opts: SimOptions,
             progress: Callable[[int, int], None] | None = None) -> SimRun:
    """Sew and drape ``garment`` on ``body``; ``held`` are the vertex ids held at their height."""
    t0 = time.perf_counter()
    newton, wp = _import_newton()
    wp.init()
    wp.rand_init(opts.seed)
    with wp.ScopedDevice(opts.device):
        model = _build(newton, wp, garment, body, opts)
        solver = SOLVERS[opts.solver](newton, model, opts, garment.seam_pairs)
        pipeline = newton.CollisionPipeline(model, soft_contact_gap=opts.body_gap)
        held_ids = wp.array(held.astype(np.int32), dtype=wp.int32)
        held_y = wp.array((garment.positions()[held, 1] * CM).astype(np.float32), dtype=wp.float32)
        stepper = _Stepper(wp, model, solver, pipeline, pipeline.contacts(), held_ids, held_y, opts)
        t_build = time.perf_counter() - t0
        prev = now = stepper.positions()
        start_gaps = _seam_gaps(now, garment.seam_pairs)
        history = [prev]  # positions of the last settle_window frames
        frames, settled, exploded, timed_out, moving = 0, False, False, False, 1.0
        t_first = None
        for frame in range(opts.max_frames):
            _gravity(model, wp, frame >= opts.sew_frames)
            if frame <= opts.seam_ramp_frames and model.spring_count:
                _set_seam_rest(model, start_gaps, frame, opts)
            stepper.frame(frame < opts.hold_frames)
            now = stepper.positions()
            frames = frame + 1
            if t_first is None:
                t_first = time.perf_counter() - t0 - t_build
            if progress is not None:
                progress(frames, opts.max_frames)
            if not np.isfinite(now).all() or np.abs(now).max() > 10.0:
                exploded = True
                break
            history = (history + [now])[-(opts.settle_window + 1):]
            moving = _moving_fraction(history[0], now, len(history) - 1, opts)
            prev = now
            if frame >= opts.hold_frames + opts.settle_window and moving < opts.settle_fraction:
                settled = True
                break
            if time.perf_counter() - t0 > opts.timeout_s:
                timed_out = True
                break
    t_end = time.perf_counter() - t0
    return SimRun(prev if exploded else now, frames, settled, timed_out, exploded, moving,
                  {"build_s": t_build, "first_frame_s": t_first or 0.0,
                   "steps_s": t_end - t_build - (t_first or 0.0)}, opts.device)
