"""The emitters of patterns ready to cut (docs/print.md): each builds the pattern's cut plan
(:mod:`d2gc.pattern.pieces`) from the print options and draws it. The options every one of
them takes: ``seam_allowance`` and ``hem_allowance`` (cm; defaults 1 and 3), ``invalid``
(the error codes of a pattern written with allow-invalid: it is marked so), and for the PDF
``paper`` (a key of :data:`d2gc.pattern.pieces.tiling.PAPERS`)."""

from __future__ import annotations

import json

from d2gc.pattern.ir import Pattern
from d2gc.pattern.pieces import CutPlan, PrintOptions, build_cut_plan

#: the largest seam or hem allowance accepted (cm): beyond it a number is a mistake (mm for cm)
MAX_ALLOWANCE_CM = 10.0
CUTLIST_PLACES = 4


def print_options(seam_allowance: float | None = None, hem_allowance: float | None = None) -> PrintOptions:
    """PrintOptions with the given allowances (cm); ValueError outside 0..MAX_ALLOWANCE_CM."""
    defaults = PrintOptions()
    seam = defaults.seam_allowance_cm if seam_allowance is None else float(seam_allowance)
    hem = defaults.hem_allowance_cm if hem_allowance is None else float(hem_allowance)
    for name, value in (("seam allowance", seam), ("hem allowance", hem)):
        if not 0.0 <= value <= MAX_ALLOWANCE_CM:
            raise ValueError(f"{name} must be between 0 and {MAX_ALLOWANCE_CM:g} cm, not {value:g}")
    return PrintOptions(seam_allowance_cm=seam, hem_allowance_cm=hem)


def cut_plan(pattern: Pattern, *, seam_allowance: float | None = None, hem_allowance: float | None = None,
             invalid: tuple[str, ...] = ()) -> CutPlan:
    return build_cut_plan(pattern, print_options(seam_allowance, hem_allowance), invalid=tuple(invalid))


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
