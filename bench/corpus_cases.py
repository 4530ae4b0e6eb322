"""Shared by the corpus benchmarks: find GarmentCode's reference cases and compile them with d2gc."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

from d2gc.pattern import gcjson
from d2gc.pipeline import compile_design
from d2gc.pattern.validate import validate_pattern
from d2gc.diagnostics import has_errors
from d2gc.inputs.body import read_body
from d2gc.inputs.design import read_design
from d2gc.inputs.source import load_path

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
CORPUS = SHARED / "corpus"


@dataclass(frozen=True)
class Case:
    folder: Path
    meta: dict

    @property
    def name(self) -> str:
        return self.folder.name

    @property
    def subset(self) -> str:
        return self.folder.parent.name

    @property
    def status(self) -> str:
        """GarmentCode's outcome for the design (meta.json): ok, self_intersecting, exception, ..."""
        return self.meta["status"]


def case_at(folder: Path) -> Case:
    """The corpus case in ``folder``."""
    return Case(folder, json.loads((folder / "meta.json").read_text()))


def cases(subsets=("random", "sweep"), statuses=("ok",)) -> list[Case]:
    """The corpus cases of ``subsets`` whose GarmentCode status is one of ``statuses`` (None: any)."""
    found = (case_at(folder) for subset in subsets for folder in sorted((CORPUS / subset).iterdir()))
    return [case for case in found if statuses is None or case.status in statuses]


def read_inputs(case: Case):
    """(design, body) of one case, as `d2gc compile --body` reads them."""
    design_doc, _ = load_path(str(case.folder / "design.yaml"))
    body_doc, _ = load_path(str(case.folder / "body.yaml"))
    design, _ = read_design(design_doc)
    body, _ = read_body(body_doc)
    return design, body


def compile_result(case: Case, program: str | Path | None = None):
    """One case compiled and validated: the pattern (kept when only validation fails) and every diagnostic."""
    design, body = read_inputs(case)
    return compile_design(design, body, name=case.name, program=program)


@dataclass(frozen=True)
class Compiled:
    case: Case
    json_text: str | None
    codes: tuple[str, ...]
    seconds: float
    read_seconds: float


def compile_case(case: Case) -> Compiled:
    """Compile one case. ``seconds`` is compile + validate + JSON (GarmentCode's build_s also
    starts from a loaded design); ``read_seconds`` is reading the two YAML files."""
    started = time.perf_counter()
    design, body = read_inputs(case)
    read_seconds = time.perf_counter() - started
    started = time.perf_counter()
    result = compile_design(design, body, name=case.name, validate=False)
    problems = list(result.diagnostics)
    text = None
    if result.pattern is not None and not has_errors(problems):
        problems += validate_pattern(result.pattern)
        text = gcjson.dumps(result.pattern)
    elapsed = time.perf_counter() - started
    return Compiled(case, text, tuple(sorted({d.code for d in problems if d.is_error})), elapsed, read_seconds)
