"""The drape pipeline as one pure function: ``drape(pattern, body, options) -> DrapeResult``.

check the pattern -> mesh the panels -> simulate on newton -> measure and decide success ->
strain and pressure maps. Writing files (meshes, pictures, report) is :func:`write_drape`'s job, so
``drape`` itself does no I/O and can be called in a loop (the GPU benchmark does).
Expected failures come back as diagnostics, never as exceptions.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from d2gc.compiler.ir import Pattern
from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.sim.bodymesh import BodyMesh
from d2gc.sim.checks import CheckResult, decide, measure
from d2gc.sim.layers import separate_layers
from d2gc.sim.maps import Maps, compute_maps
from d2gc.sim.mesh import GarmentMesh, MeshingError, mesh_pattern
from d2gc.sim.solver import DEVICE_WORK, PreparedBatch, SimOptions, SimRun, prepare_batch, run_batch

# Edges held at their height during the first frames (GarmentCodeData's attachments).
ATTACHED_LABELS = ("lower_interface", "right_collar", "left_collar", "strapless_top")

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
        if self.checks is not None:
            out["measures"] = {k: (round(v, 6) if isinstance(v, float) else v) for k, v in self.checks.measures.items()}
        if self.body_fit is not None:
            out["body_fit"] = self.body_fit
        if self.maps is not None:
            out["panels"] = {p.name: p.to_json() for p in self.maps.panels}
        return out


def held_vertices(pattern: Pattern, garment: GarmentMesh) -> np.ndarray:
    ids = [
        garment.global_edge_vertices(pi, k)
        for pi, panel in enumerate(pattern.panels)
        for k, edge in enumerate(panel.edges)
        if edge.label in ATTACHED_LABELS
    ]
    return np.unique(np.concatenate(ids)) if ids else np.zeros(0, dtype=int)


def _mesh_failure(pattern: Pattern, exc: MeshingError) -> Diagnostic:
    panel = next((p for p in pattern.panels if p.name == exc.panel), None)
    loc = panel.provenance if panel is not None and panel.provenance else Location(pointer=f"/pattern/panels/{exc.panel}")
    return make("drape-meshing-failed", f"panel {exc.panel!r} cannot be meshed: {exc.reason}", loc,
                panel=exc.panel, reason=exc.reason)


def _failure_diagnostic(checks: CheckResult) -> Diagnostic:
    m = checks.measures
    message = f"the drape failed: {checks.reason} (all failed checks: {', '.join(checks.reasons)})"
    return make(FAILURE_CODES[checks.reason], message, Location(), reasons=list(checks.reasons),
                **{k: v for k, v in m.items() if isinstance(v, (int, float))})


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
    from d2gc.compiler.validate import validate_pattern

    t0 = time.perf_counter()
    errors = tuple(d for d in validate_pattern(pattern) if d.is_error)
    if errors:
        return Meshed(None, errors, time.perf_counter() - t0, "pattern")
    try:
        garment = separate_layers(mesh_pattern(pattern, resolution_cm))
    except MeshingError as exc:
        return Meshed(None, (_mesh_failure(pattern, exc),), time.perf_counter() - t0, "meshing")
    return Meshed(garment, (), time.perf_counter() - t0)


def drape(pattern: Pattern, body: BodyMesh, options: DrapeOptions = DrapeOptions(),
          progress: Callable[[int, int], None] | None = None) -> DrapeResult:
    return drape_batch([pattern], body, options, progress)[0]


def drape_batch(patterns: Sequence[Pattern], body: BodyMesh, options: DrapeOptions = DrapeOptions(),
                progress: Callable[[int, int], None] | None = None,
                meshed: Sequence[Meshed] | None = None) -> list[DrapeResult]:
    """:func:`drape` for several patterns simulated together in one model (``simulate_batch``):
    the same checks and maps per garment. A garment's ``timings`` are its own meshing and
    checks plus an equal share of the batch's build and steps; ``batch_size`` and
    ``batch_wall_s`` say what was shared. ``meshed``: the patterns' :func:`mesh_for_drape`
    outcomes when the caller meshed them already (e.g. ahead, in other processes)."""
    return finish_drapes(prepare_drapes(patterns, body, options, meshed), progress)


@dataclass
class PreparedDrapes:
    """A batch of drapes up to its first frame (:func:`prepare_drapes`): the meshing failures, the
    garments to simulate, the body queries and the built simulation."""

    patterns: Sequence[Pattern]
    body: BodyMesh
    options: DrapeOptions
    results: list[DrapeResult | None]  # pattern, meshing or simulator failures, else None
    garments: list[tuple[int, GarmentMesh, float]]  # (index, garment, meshing seconds)
    queries: object = None
    initials: list[np.ndarray] = field(default_factory=list)
    batch: PreparedBatch | None = None
    build_s: float = 0.0


def prepare_drapes(patterns: Sequence[Pattern], body: BodyMesh, options: DrapeOptions = DrapeOptions(),
                   meshed: Sequence[Meshed] | None = None) -> PreparedDrapes:
    """Everything :func:`drape_batch` does before the first frame; no frame runs, so a caller can
    prepare the next batch while one simulates (:func:`finish_drapes` runs it)."""
    if meshed is None:
        meshed = [mesh_for_drape(pattern, options.resolution_cm) for pattern in patterns]
    results: list[DrapeResult | None] = [None] * len(patterns)
    garments = []
    for k, outcome in enumerate(meshed):
        if outcome.garment is None:
            results[k] = DrapeResult(False, outcome.reason, list(outcome.failures),
                                     timings={"meshing_s": outcome.seconds})
        else:
            garments.append((k, outcome.garment, outcome.seconds))
    prepared = PreparedDrapes(patterns, body, options, results, garments)
    if not garments:
        return prepared
    t0 = time.perf_counter()
    try:
        from d2gc.sim.queries import BodyQueries

        with DEVICE_WORK:  # no launch of these may fall into another thread's graph capture
            prepared.queries = BodyQueries(body.vertices, body.triangles, options.sim.device)
            prepared.initials = [prepared.queries.signed_distance(g.positions() * 0.01) for _, g, _ in garments]
            prepared.batch = prepare_batch([g for _, g, _ in garments], body,
                                           [held_vertices(patterns[k], g) for k, g, _ in garments], options.sim)
    except ImportError as exc:
        diag = make("drape-simulator-missing", f"the cloth simulator cannot be loaded ({exc})", Location(),
                    missing=str(exc))
        for k, g, t_mesh in garments:
            results[k] = DrapeResult(False, "simulator-missing", [diag], g, timings={"meshing_s": t_mesh})
        prepared.garments = []
    prepared.build_s = time.perf_counter() - t0
    return prepared


def finish_drapes(prepared: PreparedDrapes, progress: Callable[[int, int], None] | None = None) -> list[DrapeResult]:
    """The frames, checks and maps of a prepared batch: :func:`drape_batch`'s results."""
    results = list(prepared.results)
    if not prepared.garments:
        return results
    t0 = time.perf_counter() - prepared.build_s
    runs = run_batch(prepared.batch, progress)
    batch_wall = time.perf_counter() - t0
    shared = len(prepared.garments)
    for (k, garment, t_mesh), initial, run in zip(prepared.garments, prepared.initials, runs):
        timings = {"meshing_s": t_mesh}
        timings.update(run.timings)  # the garment's own build and its share of the frames
        if shared > 1:
            timings.update(batch_size=float(shared), batch_wall_s=batch_wall)
        results[k] = _judge(garment, run, prepared.body, prepared.queries, initial, prepared.options, timings)
        timings["total_s"] = t_mesh + batch_wall / shared + timings["checks_s"]
    return results


def _judge(garment: GarmentMesh, run: SimRun, body: BodyMesh, queries, initial: np.ndarray,
           options: DrapeOptions, timings: dict[str, float]) -> DrapeResult:
    """The checks, the maps and the diagnostics of one simulated garment."""
    t1 = time.perf_counter()
    signed = queries.signed_distance(run.positions) if np.isfinite(run.positions).all() else np.full(len(run.positions), -1.0)
    checks = decide(run, measure(run, garment, float(body.vertices[:, 1].min()), signed, queries,
                                 options.sim.device, initial))
    band = options.sim.body_gap + options.sim.particle_radius
    maps = compute_maps(garment, run.positions, signed, band, options.sim.contact_ke)
    timings["checks_s"] = time.perf_counter() - t1
    diags = [] if checks.success else [_failure_diagnostic(checks)]
    return DrapeResult(checks.success, checks.reason, diags, garment, run, checks, maps, timings)


def write_drape(result: DrapeResult, body: BodyMesh, out_dir: Path, pictures: bool = True) -> list[Diagnostic]:
    """Write drape.obj, drape.glb, report.json and the four PNG views into ``out_dir``."""
    from d2gc.sim.export import write_outputs

    diags: list[Diagnostic] = []
    out_dir = Path(out_dir)
    report = result.report()
    if result.garment is None or result.run is None:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "report.json").write_text(json.dumps(report, indent=2, sort_keys=True) + "\n")
        return diags
    if pictures:
        diags += _write_pictures(result, body, out_dir)
    report["diagnostics"] = [d.to_json() for d in result.diagnostics + diags]
    write_outputs(out_dir, result.garment, result.run.positions, report)
    return diags


STRAIN_LEGEND_MAX = 0.10  # the colour scale's top: 10 % stretch and more is red


def _write_pictures(result: DrapeResult, body: BodyMesh, out_dir: Path) -> list[Diagnostic]:
    from d2gc.sim.render import GARMENT_RGB, RenderError, render_views, strain_colors

    garment, x = result.garment, result.run.positions
    tris = garment.triangles()
    shade = 0.85 + 0.15 * (garment.triangle_panel() % 2)  # neighbouring panels told apart
    plain = np.asarray(GARMENT_RGB)[None, :] * shade[:, None]
    strain = strain_colors(np.clip(result.maps.strain, 0, None), STRAIN_LEGEND_MAX)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        render_views(body.vertices, body.triangles, x, tris, plain,
                     {"front": out_dir / "front.png", "back": out_dir / "back.png"})
        render_views(body.vertices, body.triangles, x, tris, strain,
                     {"front": out_dir / "front_strain.png", "back": out_dir / "back_strain.png"},
                     legend=("stretch", STRAIN_LEGEND_MAX))
    except RenderError as exc:
        return [make("drape-render-unavailable", f"no pictures: {exc}", Location(out_dir.as_posix()))]
    return []


def with_device(options: DrapeOptions, device: str) -> DrapeOptions:
    return replace(options, sim=replace(options.sim, device=device))
