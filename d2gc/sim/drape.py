"""The drape pipeline as one pure function: ``drape(pattern, body, options) -> DrapeResult``.

check the pattern -> mesh the panels -> simulate on newton -> measure and decide success ->
strain and pressure maps. Writing files (meshes, pictures, report) is :func:`write_drape`'s job, so
``drape`` itself does no I/O and can be called in a loop (the GPU benchmark does).
Expected failures come back as diagnostics, never as exceptions.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Iterator, Sequence

import numpy as np

from d2gc.pattern.ir import Pattern
from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.sim.bodymesh import BodyMesh
from d2gc.sim.checks import CheckResult, decide, measure, where_it_failed
from d2gc.sim.layers import separate_layers
from d2gc.sim.maps import Maps, compute_maps
from d2gc.sim.mesh import GarmentMesh, MeshBudgetError, MeshingError, mesh_pattern
from d2gc.sim.solver import DEVICE_WORK, SimOptions, SimRun

# Edges held at their height during the first frames (GarmentCodeData's attachments).
ATTACHED_LABELS = ("lower_interface", "right_collar", "left_collar", "strapless_top")
# The lines a garment hangs from where nothing but the line's own girth holds it up, which keep
# their drafted length (SimOptions.line_stay): a strapless top's top line, else the waist of a
# garment without a collar (a skirt, a pair of pants). Not a garment with a collar: it hangs from
# the shoulders, and its lower_interface is a hem that GarmentCode may place on a girth larger than
# it is drafted for (random/dev_1049's, 1.36 times too short, pushed into the body and tore its
# seams open when stayed: docs/drape.md)
COLLAR_LABELS = ("right_collar", "left_collar")
STAYED_LABELS = ("strapless_top", "lower_interface")  # the first of them the pattern has

FAILURE_CODES = {
    "explosion": "drape-explosion",
    "timeout": "drape-timeout",
    "penetration": "drape-penetration",
    "self-intersection": "drape-self-intersection",
    "slid-off": "drape-slid-off",
    "seam-open": "drape-seam-open",
    "not-settled": "drape-not-settled",
}


@dataclass(frozen=True)
class DrapeOptions:
    resolution_cm: float = 1.0
    sim: SimOptions = field(default_factory=SimOptions)


@dataclass
class DrapeResult:
    success: bool
    reason: str | None
    diagnostics: list[Diagnostic]
    garment: GarmentMesh | None = None
    run: SimRun | None = None
    checks: CheckResult | None = None
    maps: Maps | None = None
    timings: dict[str, float] = field(default_factory=dict)
    body_fit: dict | None = None  # set by callers that fitted the body: residuals per measurement

    def report(self) -> dict:
        """The JSON report (numbers rounded so that the file is stable to read)."""
        out = {
            "success": self.success,
            "failure_reason": self.reason,
            "failure_reasons": list(self.checks.reasons) if self.checks else ([self.reason] if self.reason else []),
            "diagnostics": [d.to_json() for d in self.diagnostics],
            "timings_s": {k: round(v, 3) for k, v in self.timings.items()},
        }
        if self.garment is not None:
            out["vertex_count"] = self.garment.vertex_count
            out["triangle_count"] = int(len(self.garment.triangles()))
            out["resolution_cm"] = self.garment.resolution_cm
            if self.garment.layer_shifts_cm:
                out["layer_shifts_cm"] = dict(self.garment.layer_shifts_cm)
        if self.run is not None:
            out.update(frames=self.run.frames, settled=self.run.settled, device=self.run.device)
            if self.run.settings:
                out["settings"] = dict(self.run.settings)
        if self.checks is not None:
            out["measures"] = {k: (round(v, 6) if isinstance(v, float) else v) for k, v in self.checks.measures.items()}
        if self.body_fit is not None:
            out["body_fit"] = self.body_fit
        if self.maps is not None:
            out["panels"] = {p.name: p.to_json() for p in self.maps.panels}
        return out


def _labelled_runs(pattern: Pattern, garment: GarmentMesh, labels) -> list[np.ndarray]:
    """The garment's vertex ids along each edge whose label is in ``labels``, in edge order."""
    return [garment.global_edge_vertices(pi, k)
            for pi, panel in enumerate(pattern.panels)
            for k, edge in enumerate(panel.edges)
            if edge.label in labels]


def held_vertices(pattern: Pattern, garment: GarmentMesh) -> np.ndarray:
    ids = _labelled_runs(pattern, garment, ATTACHED_LABELS)
    return np.unique(np.concatenate(ids)) if ids else np.zeros(0, dtype=int)


def stayed_segments(pattern: Pattern, garment: GarmentMesh) -> np.ndarray:
    """The (m, 2) vertex pairs of consecutive vertices along the lines the garment hangs from: the
    edges with the first of STAYED_LABELS the pattern has, none where it has a collar."""
    labels = {edge.label for panel in pattern.panels for edge in panel.edges}
    if labels & set(COLLAR_LABELS):
        return np.zeros((0, 2), dtype=int)
    label = next((name for name in STAYED_LABELS if name in labels), None)
    runs = _labelled_runs(pattern, garment, (label,))
    pairs = [np.stack([r[:-1], r[1:]], axis=1) for r in runs if len(r) > 1]
    return np.concatenate(pairs).astype(int) if pairs else np.zeros((0, 2), dtype=int)


def _mesh_failure(pattern: Pattern, exc: MeshingError) -> Diagnostic:
    panel = next((p for p in pattern.panels if p.name == exc.panel), None)
    loc = panel.provenance if panel is not None and panel.provenance else Location(pointer=f"/pattern/panels/{exc.panel}")
    return make("drape-meshing-failed", f"panel {exc.panel!r} cannot be meshed: {exc.reason}", loc,
                panel=exc.panel, reason=exc.reason)


def _budget_failure(exc: MeshBudgetError, resolution_cm: float) -> Diagnostic:
    where = f"panel {exc.panel!r} would get" if exc.panel else "the mesh would get"
    return make("drape-mesh-too-large", f"at {resolution_cm:g} cm {where} about {exc.estimate} {exc.what}; "
                f"the drape meshes at most {exc.limit}", Location(), estimate=exc.estimate, max=exc.limit,
                resolution_cm=resolution_cm, **({"panel": exc.panel} if exc.panel else {}))


def _failure_diagnostic(checks: CheckResult) -> Diagnostic:
    m = checks.measures
    message = f"the drape failed: {checks.reason} (all failed checks: {', '.join(checks.reasons)})"
    message += "".join(f"; {place}" for place in where_it_failed(m))
    return make(FAILURE_CODES[checks.reason], message, Location(), reasons=list(checks.reasons),
                **{k: v for k, v in m.items() if isinstance(v, (int, float))},
                **{k: m[k] for k in ("body_poke_panel", "seam_slit_panels") if m.get(k)})


@dataclass(frozen=True)
class Meshed:
    """One pattern's outcome before simulation (the garment, or why there is none: the reason and
    its diagnostics) and its seconds. Plain data, so that meshing can run in other processes
    while a batch simulates."""

    garment: GarmentMesh | None
    failures: tuple[Diagnostic, ...]
    seconds: float
    reason: str | None = None  # "pattern" (the pattern checks found errors) or "meshing"


def mesh_for_drape(pattern: Pattern, resolution_cm: float) -> Meshed:
    """The pattern checked (``validate_pattern``: a pattern with errors is not simulated, e.g. a
    seam whose sides differ 3:1 or more, as a compiled design with them is not emitted), meshed
    at the resolution, and its coplanar overlapping panels moved apart into layers
    (:func:`d2gc.sim.layers.separate_layers`); ``seconds`` counts all three."""
    from d2gc.pattern.validate import validate_pattern

    t0 = time.perf_counter()
    errors = tuple(d for d in validate_pattern(pattern) if d.is_error)
    if errors:
        return Meshed(None, errors, time.perf_counter() - t0, "pattern")
    try:
        garment = separate_layers(mesh_pattern(pattern, resolution_cm))
    except MeshingError as exc:
        return Meshed(None, (_mesh_failure(pattern, exc),), time.perf_counter() - t0, "meshing")
    except MeshBudgetError as exc:
        return Meshed(None, (_budget_failure(exc, resolution_cm),), time.perf_counter() - t0, "meshing")
    return Meshed(garment, (), time.perf_counter() - t0)


#: ``progress(frames, frame_cap, moving_fraction)`` after every frame (moving_fraction: the
#: largest share of a garment's vertices still moving, what ends a drape once it is small)
Progress = Callable[[int, int, float], None]
#: ``phase(name)`` as each setup step or the checks begin (meshing, building, checking)
Phase = Callable[[str], None]


def drape(pattern: Pattern, body: BodyMesh, options: DrapeOptions = DrapeOptions(),
          progress: Progress | None = None, phase: Phase | None = None) -> DrapeResult:
    return drape_batch([pattern], body, options, progress, phase=phase)[0]


def drape_batch(patterns: Sequence[Pattern], body: BodyMesh, options: DrapeOptions = DrapeOptions(),
                progress: Progress | None = None,
                meshed: Sequence[Meshed] | None = None, phase: Phase | None = None) -> list[DrapeResult]:
    """:func:`drape` for several patterns on one body, all simulated side by side
    (:func:`drape_side_by_side` with a slot for each). ``meshed``: the patterns'
    :func:`mesh_for_drape` outcomes when the caller meshed them already (e.g. in other processes)."""
    jobs = [DrapeJob(pattern, body, meshed[k] if meshed is not None else None) for k, pattern in enumerate(patterns)]
    t0 = time.perf_counter()
    results = dict(drape_side_by_side(jobs, options, max(1, len(jobs)), progress, phase))
    if len(jobs) > 1:
        wall = time.perf_counter() - t0
        for result in results.values():
            result.timings.update(batch_size=float(len(jobs)), batch_wall_s=wall)
    return [results[k] for k in range(len(jobs))]


@dataclass(frozen=True)
class DrapeJob:
    """A pattern to drape on a body; ``meshed``: its :func:`mesh_for_drape` outcome if the caller
    has it, or a callable giving it (e.g. a future's ``result``, meshed in another process)."""

    pattern: Pattern
    body: BodyMesh
    meshed: Meshed | Callable[[], Meshed] | None = None

    def meshing(self, resolution_cm: float) -> Meshed:
        if self.meshed is None:
            return mesh_for_drape(self.pattern, resolution_cm)
        return self.meshed() if callable(self.meshed) else self.meshed


@dataclass
class _Draping:
    """What the checks of a garment being simulated need once its run has ended."""

    job: int
    garment: GarmentMesh
    body: BodyMesh
    queries: object
    initial: np.ndarray
    meshing_s: float
    held: np.ndarray


def drape_side_by_side(jobs: Iterable[DrapeJob], options: DrapeOptions = DrapeOptions(), slots: int = 1,
                       progress: Progress | None = None,
                       phase: Phase | None = None) -> Iterator[tuple[int, DrapeResult]]:
    """:func:`drape` for every job, ``slots`` garments simulating at a time
    (:func:`d2gc.sim.solver.run_side_by_side`: the next job is meshed, if it was not, and built
    as a slot frees up); yields (the job's index, its result) as each ends, in no fixed order. A
    job whose pattern or meshing fails takes no slot. Each garment drapes as it does alone, and
    its timings are its own meshing, build and checks and its share of the frames' wall time."""
    from d2gc.sim.solver import for_resolution, prepare_garment, run_side_by_side

    sim = options.sim
    phase = phase or (lambda name: None)
    done_early: list[tuple[int, DrapeResult]] = []  # jobs that ended before simulating
    draping: list[_Draping] = []  # by run index
    queries_of: dict[int, object] = {}  # id(body) -> its BodyQueries

    def garment_runs():
        for k, job in enumerate(jobs):
            phase("meshing")
            outcome = job.meshing(options.resolution_cm)
            if outcome.garment is None:
                done_early.append((k, DrapeResult(False, outcome.reason, list(outcome.failures),
                                                  timings={"meshing_s": outcome.seconds})))
                continue
            garment = outcome.garment
            phase("building the simulation")
            try:
                with DEVICE_WORK:  # no launch of these may fall into another thread's graph capture
                    queries = queries_of.get(id(job.body))
                    if queries is None:
                        from d2gc.sim.queries import BodyQueries

                        queries = queries_of[id(job.body)] = BodyQueries(job.body.vertices, job.body.triangles,
                                                                         sim.device)
                    initial = queries.signed_distance(garment.positions() * 0.01)
                    held = held_vertices(job.pattern, garment)
                    stayed = stayed_segments(job.pattern, garment) if sim.line_stay > 0.0 else None
                    run = prepare_garment(garment, job.body, held, for_resolution(sim, garment.resolution_cm), stayed)
            except ImportError as exc:
                diag = make("drape-simulator-missing", f"the cloth simulator cannot be loaded ({exc})", Location(),
                            missing=str(exc))
                done_early.append((k, DrapeResult(False, "simulator-missing", [diag], garment,
                                                  timings={"meshing_s": outcome.seconds})))
                continue
            draping.append(_Draping(k, garment, job.body, queries, initial, outcome.seconds, held))
            yield run

    for index, run in run_side_by_side(garment_runs(), slots, progress):
        yield from _drain(done_early)
        d = draping[index]
        phase("checking the drape")
        timings = {"meshing_s": d.meshing_s, **run.timings}
        result = _judge(d, run, options, timings)
        timings["total_s"] = d.meshing_s + sum(run.timings.values()) + timings["checks_s"]
        yield d.job, result
    yield from _drain(done_early)


def _drain(items: list) -> Iterator:
    while items:
        yield items.pop(0)


def _judge(d: _Draping, run: SimRun, options: DrapeOptions, timings: dict[str, float]) -> DrapeResult:
    """The checks, the maps and the diagnostics of one simulated garment."""
    t1 = time.perf_counter()
    garment, queries = d.garment, d.queries
    signed = queries.signed_distance(run.positions) if np.isfinite(run.positions).all() else np.full(len(run.positions), -1.0)
    checks = decide(run, measure(run, garment, float(d.body.vertices[:, 1].min()), signed, queries,
                                 options.sim.device, d.initial, d.held))
    band = options.sim.body_gap + options.sim.particle_radius
    maps = compute_maps(garment, run.positions, signed, band, options.sim.contact_ke)
    timings["checks_s"] = time.perf_counter() - t1
    diags = [] if checks.success else [_failure_diagnostic(checks)]
    return DrapeResult(checks.success, checks.reason, diags, garment, run, checks, maps, timings)


def write_drape(result: DrapeResult, body: BodyMesh, out_dir: Path, pictures: bool = True,
                inputs: Sequence[str | Path] = ()) -> list[Diagnostic]:
    """Write drape.obj, drape.glb, report.json and the four PNG views into ``out_dir``, through
    the safe-output layer: never over one of the run's ``inputs`` (FileRefused)."""
    from d2gc.sim.export import write_outputs

    diags: list[Diagnostic] = []
    out_dir = Path(out_dir)
    report = result.report()
    if result.garment is None or result.run is None:
        from d2gc.files.writing import write_file
        from d2gc.sim.export import report_bytes

        write_file(out_dir / "report.json", report_bytes(report), folder=out_dir, inputs=inputs)
        return diags
    if pictures:
        diags += _write_pictures(result, body, out_dir, inputs)
    report["diagnostics"] = [d.to_json() for d in result.diagnostics + diags]
    write_outputs(out_dir, result.garment, result.run.positions, report, inputs)
    return diags


STRAIN_LEGEND_MAX = 0.10  # the colour scale's top: 10 % stretch and more is red


def _write_pictures(result: DrapeResult, body: BodyMesh, out_dir: Path, inputs: Sequence = ()) -> list[Diagnostic]:
    from d2gc.sim.pictures import GARMENT_RGB, RenderError, render_views, strain_colors

    garment, x = result.garment, result.run.positions
    tris = garment.triangles()
    shade = 0.85 + 0.15 * (garment.triangle_panel() % 2)  # neighbouring panels told apart
    plain = np.asarray(GARMENT_RGB)[None, :] * shade[:, None]
    strain = strain_colors(np.clip(result.maps.strain, 0, None), STRAIN_LEGEND_MAX)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        render_views(body.vertices, body.triangles, x, tris, plain,
                     {"front": out_dir / "front.png", "back": out_dir / "back.png"}, inputs=inputs)
        render_views(body.vertices, body.triangles, x, tris, strain,
                     {"front": out_dir / "front_strain.png", "back": out_dir / "back_strain.png"},
                     legend=("stretch", STRAIN_LEGEND_MAX), inputs=inputs)
    except RenderError as exc:
        return [make("drape-render-unavailable", f"no pictures: {exc}", Location(out_dir.as_posix()))]
    return []
