"""The emitters of patterns ready to cut (docs/print.md): each builds the pattern's cut plan
(:mod:`d2gc.pattern.pieces`) from the print options and draws it. The options every one of
them takes: ``seam_allowance`` and ``hem_allowance`` (cm; defaults 1 and 3), ``edge_allowances``
(``(panel, edge index, cm)`` overrides, see :func:`resolve_edge_allowances`), ``invalid``
(the error codes of a pattern written with allow-invalid: it is marked so), and for the PDF
``paper`` (a key of :data:`d2gc.pattern.pieces.tiling.PAPERS`)."""

from __future__ import annotations

import json
from dataclasses import dataclass

from d2gc.diagnostics import Diagnostic, Location, make
# the largest allowance accepted, one bound for the design file and the options (re-exported)
from d2gc.inputs.allowance_section import MAX_ALLOWANCE_CM
from d2gc.inputs.value_checks import suggest
from d2gc.pattern.ir import Panel, Pattern
from d2gc.pattern.pieces import CutPlan, PrintOptions, build_cut_plan

CUTLIST_PLACES = 4


def print_options(seam_allowance: float | None = None, hem_allowance: float | None = None,
                  edge_allowances: tuple[tuple[str, int, float], ...] = ()) -> PrintOptions:
    """PrintOptions with the given allowances (cm; ``edge_allowances``: ``(panel, edge index, cm)``
    overrides); ValueError outside 0..MAX_ALLOWANCE_CM."""
    defaults = PrintOptions()
    seam = defaults.seam_allowance_cm if seam_allowance is None else float(seam_allowance)
    hem = defaults.hem_allowance_cm if hem_allowance is None else float(hem_allowance)
    edges = tuple((str(panel), int(edge), float(cm)) for panel, edge, cm in edge_allowances)
    named = [("seam allowance", seam), ("hem allowance", hem)] + [(f"allowance of {p}/{e}", cm) for p, e, cm in edges]
    for name, value in named:
        if not 0.0 <= value <= MAX_ALLOWANCE_CM:
            raise ValueError(f"{name} must be between 0 and {MAX_ALLOWANCE_CM:g} cm, not {value:g}")
    return PrintOptions(seam_allowance_cm=seam, hem_allowance_cm=hem, edge_allowances=edges)


def cut_plan(pattern: Pattern, *, seam_allowance: float | None = None, hem_allowance: float | None = None,
             edge_allowances: tuple[tuple[str, int, float], ...] = (), invalid: tuple[str, ...] = ()) -> CutPlan:
    return build_cut_plan(pattern, print_options(seam_allowance, hem_allowance, edge_allowances),
                          invalid=tuple(invalid))


@dataclass(frozen=True)
class UnknownEdge:
    """An edge override naming what the pattern lacks: ``panels`` (all of them) when the panel is
    not there, else ``edges`` (the panel's edge count and its labels)."""

    index: int                      # its position in the overrides given
    panels: tuple[str, ...] = ()
    edges: tuple[int, tuple[str, ...]] | None = None


def resolve_edge_allowances(pattern: Pattern, overrides) -> tuple[tuple[tuple[str, int, float], ...],
                                                                 tuple[UnknownEdge, ...]]:
    """``(panel, index or label, cm)`` overrides -> ``(panel, index, cm)`` ones for
    :func:`print_options`, and those naming a panel or edge the pattern does not have."""
    panels = {panel.name: panel for panel in pattern.panels}
    resolved, unknown = [], []
    for position, (name, edge, cm) in enumerate(overrides):
        panel = panels.get(name)
        if panel is None:
            unknown.append(UnknownEdge(position, panels=tuple(panels)))
            continue
        index = _edge_index(panel, edge)
        if index is None:
            labels = tuple(e.label for e in panel.edges if e.label)
            unknown.append(UnknownEdge(position, edges=(len(panel.edges), labels)))
        else:
            resolved.append((name, index, float(cm)))
    return tuple(resolved), tuple(unknown)


def design_edge_allowances(pattern, checked) -> tuple[tuple, list[Diagnostic]]:
    """The design's ``allowance.edges`` resolved on its compiled pattern, and a warning for each
    that names a panel or an edge the pattern does not have."""
    overrides = checked.allowance.edges if checked.allowance is not None else ()
    if not overrides:
        return (), []
    resolved, unknown = resolve_edge_allowances(pattern, [(e.panel, e.edge, e.cm) for e in overrides])
    return resolved, [_unknown_edge(overrides[u.index], u, checked) for u in unknown]


def _unknown_edge(override, unknown, checked) -> Diagnostic:
    location = checked.document.location(override.pointer, key=True) if checked.document is not None \
        else Location(file=checked.path, pointer=override.pointer)
    name = f"{override.panel}/{override.edge}"
    if unknown.edges is None:
        return make("allowance-edge-unknown", f"the pattern has no panel {override.panel!r} (allowance for {name} "
                    f"ignored)", location, panels=list(unknown.panels),
                    candidates=suggest(override.panel, unknown.panels),
                    hint=f"the panels are: {', '.join(unknown.panels)}")
    count, labels = unknown.edges
    named = f"edges 0 to {count - 1}" + (f" and the labels {', '.join(labels)}" if labels else "")
    return make("allowance-edge-unknown", f"panel {override.panel!r} has no edge {override.edge!r} (allowance for "
                f"{name} ignored)", location, edges={"count": count, "labels": list(labels)},
                hint=f"{override.panel} has {named}")


def _edge_index(panel: Panel, edge: int | str) -> int | None:
    if isinstance(edge, int):
        return edge if 0 <= edge < len(panel.edges) else None
    labelled = [i for i, e in enumerate(panel.edges) if e.label == edge]
    return labelled[0] if len(labelled) == 1 else None


def render_pdf_file(pattern: Pattern, *, paper: str = "a4", **options) -> bytes:
    from d2gc.pattern.emit.pdf import render_pdf
    from d2gc.pattern.pieces.tiling import PAPERS

    if paper not in PAPERS:
        raise ValueError(f"paper must be one of {', '.join(PAPERS)}, not {paper!r}")
    return render_pdf(cut_plan(pattern, **options), paper=paper)


def render_aama_file(pattern: Pattern, **options) -> bytes:
    from d2gc.pattern.emit.aama import render_aama

    return render_aama(cut_plan(pattern, **options))


def render_marked_svg_file(pattern: Pattern, **options) -> bytes:
    from d2gc.pattern.emit.svg_marks import render_marked_svg

    return render_marked_svg(cut_plan(pattern, **options))


def render_cutlist_file(pattern: Pattern, **options) -> bytes:
    return json.dumps(cutlist_data(cut_plan(pattern, **options)), indent=1, ensure_ascii=False).encode("utf-8") + b"\n"


def cutlist_data(plan: CutPlan) -> dict:
    """The cut list and the seams' matching record as plain data (lengths to 1e-4 cm)."""
    r = _rounded
    return {
        "pattern": plan.pattern, "size": plan.size, "size_code": plan.size_code, "valid": not plan.invalid, "errors": list(plan.invalid),
        "seam_allowance_cm": plan.options.seam_allowance_cm, "hem_allowance_cm": plan.options.hem_allowance_cm,
        "pieces": plan.cut_list(),
        "seams": [{"stitch": s.stitch, "a": {"panel": s.a[0], "edge": s.a[1], "length_cm": r(s.length_a),
                                             "notches_cm": [r(v) for v in s.notches_a]},
                   "b": {"panel": s.b[0], "edge": s.b[1], "length_cm": r(s.length_b),
                         "notches_cm": [r(v) for v in s.notches_b]},
                   "gathered": s.gathered} for s in plan.seams],
    }


def _rounded(value: float) -> float:
    return round(value, CUTLIST_PLACES) + 0.0  # + 0.0: never -0.0
