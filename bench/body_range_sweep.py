"""Compile designs on bodies at the ends of the documented measurement ranges.

    python bench/body_range_sweep.py [--designs DIR] [--measurement NAME ...]

Every measurement of d2gc's body table is set, one at a time, to its documented low and high end on
GarmentCode's mean body, and every design of examples/ (skirts, pants, tops, dresses) is compiled on
that body, as `d2gc compile` does (the body read and checked by `read_body`, the pattern validated).

A body inside the ranges is a promise: a compile on it either builds or fails with a diagnostic about
the design or the body (one that names design parameters or measurements). A body the table's
consistency rules refuse (`body-inconsistent`: a back width wider than the bust) is not compiled: that
diagnostic names the measurements. A row is printed for each error that breaks the promise: an
evaluation error inside the library (`eval-error`: division by zero, a failed builtin ...), whatever
it names, or a geometry or pattern error that names neither a design parameter nor a measurement.
The row is (measurement, end, design, code, location). The last line counts the failing compiles;
the exit status is 1 when there is any.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

from d2gc.diagnostics import Diagnostic, has_errors
from d2gc.inputs.body import BY_NAME, MEAN_ALL, MEASUREMENTS, read_body
from d2gc.inputs.design import read_design
from d2gc.inputs.source import load_path, load_text
from d2gc.pipeline import compile_design

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

#: codes the garment programs' own checks raise about the design or the body (they name both)
_ABOUT_THE_INPUT = ("body-", "design-", "param-")


@dataclass(frozen=True)
class Row:
    measurement: str
    end: str
    design: str
    code: str
    location: str

    def __str__(self) -> str:
        return f"{self.measurement:22s} {self.end:4s} {self.design:22s} {self.code:28s} {self.location}"


def body_text(measurement: str, value: float) -> str:
    values = dict(MEAN_ALL, **{measurement: value})
    return "body:\n" + "".join(f"  {name}: {number!r}\n" for name, number in values.items())


def end_values(measurement: str) -> dict[str, float]:
    spec = BY_NAME[measurement]
    return {"min": float(spec.low), "max": float(spec.high)}


def example_designs(folder: Path) -> list[Path]:
    """The design files of ``folder`` (those with a top-level ``design:``)."""
    found = []
    for path in sorted(folder.glob("*.yaml")):
        doc, _ = load_path(str(path))
        if doc is not None and isinstance(doc.data, dict) and "design" in doc.data:
            found.append(path)
    return found


#: errors of the evaluator itself: never about the input, wherever they point
_INTERNAL = frozenset({"eval-error"})


def _names_input(diag: Diagnostic) -> bool:
    """Whether the diagnostic tells the user which design parameter or measurement to change."""
    if diag.code.startswith(_ABOUT_THE_INPUT) or diag.params or diag.related:
        return True
    return any(key in diag.ctx for key in ("measurement", "measurements"))


def broken_promises(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    """The errors a body inside the ranges must never cause."""
    return [d for d in diagnostics if d.is_error and (d.code in _INTERNAL or not _names_input(d))]


def _where(diag: Diagnostic) -> str:
    loc = diag.location
    return f"{loc.file or '?'}:{loc.line}"


def sweep_one(measurement: str, end: str, value: float, design_path: Path) -> list[Row]:
    body_doc, problems = load_text(body_text(measurement, value), f"{measurement}_{end}.yaml")
    body, found = read_body(body_doc)
    problems = list(problems) + list(found)
    if body is None or has_errors(problems):
        # the body table's consistency rules refused it: a diagnostic that names the measurements
        return []
    design_doc, _ = load_path(str(design_path))
    design, _ = read_design(design_doc)
    result = compile_design(design, body, name=design_path.stem)
    return [Row(measurement, end, design_path.stem, d.code, _where(d))
            for d in broken_promises(list(result.diagnostics))]


def sweep(designs: list[Path], measurements: list[str]) -> tuple[list[Row], int, int]:
    """(failing rows, failing compiles, compiles)."""
    rows: list[Row] = []
    failing = total = 0
    for name in measurements:
        for end, value in end_values(name).items():
            for design in designs:
                found = sweep_one(name, end, value, design)
                total += 1
                failing += bool(found)
                rows += found
    return rows, failing, total


def compiles_cleanly(measurement: str, value: float, designs: list[Path]) -> bool:
    return not any(sweep_one(measurement, "", value, design) for design in designs)


def furthest_clean(measurement: str, end: str, designs: list[Path], step: float = 0.5) -> float:
    """The value nearest the range end, on a ``step`` grid from the mean body, at which every design
    builds or fails about the input (bisection: assumes one threshold between the mean and the end)."""
    inside, outside = MEAN_ALL[measurement], end_values(measurement)[end]
    while abs(outside - inside) > step:
        middle = (inside + outside) / 2
        if compiles_cleanly(measurement, middle, designs):
            inside = middle
        else:
            outside = middle
    return inside


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--designs", type=Path, default=EXAMPLES, help="folder of design files (default examples/)")
    parser.add_argument("--measurement", action="append", choices=[m.name for m in MEASUREMENTS],
                        help="only this measurement (repeatable; default all)")
    parser.add_argument("--limits", action="store_true",
                        help="for each failing end, also print the furthest value at which every design passes")
    args = parser.parse_args(argv)
    designs = example_designs(args.designs)
    rows, failing, total = sweep(designs, args.measurement or [m.name for m in MEASUREMENTS])
    for row in rows:
        print(row)
    for measurement, end in dict.fromkeys((row.measurement, row.end) for row in rows) if args.limits else ():
        print(f"limit {measurement} {end}: {furthest_clean(measurement, end, designs):.2f} "
              f"(documented {end_values(measurement)[end]:g})")
    print(f"body range sweep: {failing} of {total} compiles break the body-range promise "
          f"({len(designs)} designs, {len(args.measurement or MEASUREMENTS)} measurements x 2 ends)")
    return 1 if failing else 0


if __name__ == "__main__":
    sys.exit(main())
