"""Diversity statistics of a set of sewing patterns (``d2gc stats``), like the table of the
Design2GarmentCode paper: mean and standard deviation of panels per pattern, edges per
panel and stitches per pattern, over all patterns and per garment type.

Inputs are design documents (compiled with the built-in library or ``--library``) or, with
``patterns=True``, GarmentCode specification JSON files; a pattern file's garment type comes
from the design beside it: the ``<name>_design.yaml`` d2gc writes with every pattern, else a
``design.yaml`` (GarmentCode's corpus layout), else it is ``unknown``.
Standard deviations are population ones (over the patterns or panels given, ddof 0).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

from d2gc.pattern.ir import Pattern
from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.inputs.documents import DOCUMENT_SUFFIXES, check_path
from d2gc.inputs.safe_files import scan
from d2gc.tools.space import garment_type_label, garment_type_of

ALL = "all"
UNKNOWN_TYPE = "unknown"
SIBLING_DESIGN = "design.yaml"


@dataclass(frozen=True)
class Sample:
    """One pattern's counts, with its garment type and where it came from."""

    source: str
    garment_type: str
    panels: int
    edges: tuple[int, ...]  # per panel
    stitches: int

    @staticmethod
    def of(pattern: Pattern, source: str, garment_type: str) -> "Sample":
        return Sample(source, garment_type, len(pattern.panels), tuple(len(p.edges) for p in pattern.panels),
                      len(pattern.stitches))


def mean_std(values: Sequence[float]) -> dict[str, float | None]:
    if not values:
        return {"mean": None, "std": None, "n": 0}
    mean = math.fsum(values) / len(values)
    var = math.fsum((v - mean) ** 2 for v in values) / len(values)
    return {"mean": mean, "std": math.sqrt(var), "n": len(values)}


def group_stats(samples: Sequence[Sample]) -> dict:
    return {
        "patterns": len(samples),
        "panels_per_pattern": mean_std([s.panels for s in samples]),
        "edges_per_panel": mean_std([e for s in samples for e in s.edges]),
        "stitches_per_pattern": mean_std([s.stitches for s in samples]),
    }


@dataclass
class StatsResult:
    samples: list[Sample] = field(default_factory=list)
    failures: list[tuple[str, list[Diagnostic]]] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    io_failure: bool = False

    def groups(self) -> dict[str, dict]:
        """``all`` first, then each garment type in sorted order."""
        by_type: dict[str, list[Sample]] = {}
        for s in self.samples:
            by_type.setdefault(s.garment_type, []).append(s)
        out = {ALL: group_stats(self.samples)}
        out.update({t: group_stats(by_type[t]) for t in sorted(by_type)})
        return out

    def to_json(self) -> dict:
        return {
            "groups": [{"garment_type": name, **stats} for name, stats in self.groups().items()],
            "failed": [{"path": path, "codes": sorted({d.code for d in ds if d.is_error})}
                       for path, ds in self.failures],
            "skipped": list(self.skipped),
        }


def _files(paths: Iterable[str], refused: list[Diagnostic]) -> tuple[list[Path], list[str]]:
    files, missing = [], []
    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            found, problems = scan(p, DOCUMENT_SUFFIXES)
            files += found
            refused += problems
        elif os.path.lexists(p):  # a pipe or a device named outright: the reader refuses it
            files.append(p)
        else:
            missing.append(raw)
    return files, missing


def _is_pattern_file(path: Path) -> bool:
    return path.suffix.lower() == ".json" and "specification" in path.stem


def collect(paths: Sequence[str], *, patterns: bool = False, library_dirs: Sequence[str] = (),
            program: str | None = None) -> StatsResult:
    """Compile (or read) every input and count; designs that fail are listed, not counted."""
    result = StatsResult()
    refused: list[Diagnostic] = []
    files, missing = _files(paths, refused)
    result.failures += [(d.location.file, [d]) for d in refused]
    for raw in missing:
        result.failures.append((raw, [make("file-not-found", f"no such file or folder: {raw}", Location(file=raw))]))
        result.io_failure = True
    explicit = {Path(p) for p in paths if Path(p).is_file()}
    for path in files:
        if _is_pattern_file(path) and (patterns or path in explicit):
            _read_pattern(path, result)
        elif not patterns:
            _compile_design(path, result, library_dirs, program, explicit=path in explicit)
    return result


def _read_pattern(path: Path, result: StatsResult) -> None:
    from d2gc.pattern.gcjson import read_pattern_file

    pattern, problems = read_pattern_file(str(path))
    if pattern is None:
        result.failures.append((str(path), problems))
        return
    result.samples.append(Sample.of(pattern, str(path), _sibling_type(path)))


def _sibling_type(path: Path) -> str:
    """The garment type of the design beside a pattern file: the ``<name>_design.yaml`` d2gc
    writes with it, else a corpus folder's ``design.yaml``."""
    from d2gc.pattern.emit import RECORD_SUFFIX, SPECIFICATION_SUFFIX

    name = path.stem.removesuffix(SPECIFICATION_SUFFIX)
    for sibling in (path.parent / f"{name}{RECORD_SUFFIX}", path.parent / SIBLING_DESIGN):
        if sibling.is_file():
            checked = check_path(str(sibling))
            if checked.design is not None and checked.ok:
                return garment_type_label(garment_type_of(checked.design.values))
    return UNKNOWN_TYPE


def _compile_design(path: Path, result: StatsResult, library_dirs, program, *, explicit: bool) -> None:
    from d2gc.pipeline import compile_document

    checked = check_path(str(path), beside=True)
    if checked.kind != "design":
        if explicit:
            result.failures.append((str(path), list(checked.diagnostics) or [make(
                "document-kind-unknown", f"{path} is not a design", Location(file=str(path), line=1, column=1))]))
        else:
            result.skipped.append(str(path))
        return
    compiled = compile_document(checked, library_dirs=library_dirs, program=program, name=path.stem)
    if not compiled.ok:
        result.failures.append((str(path), compiled.diagnostics))
        return
    label = garment_type_label(garment_type_of(checked.design.values))
    result.samples.append(Sample.of(compiled.pattern, str(path), label))
