"""The pure core of ``d2gc lint``: check a garment library folder the way CI should.

For a folder, in one pass:

1. **Programs**: every ``*.d2g`` under it gets the static checks of ``d2gc check``.
2. **Entry corners** (when the folder has ``garment.d2g`` and the programs check clean): for
   every garment type (meta.upper x meta.wb x meta.bottom, not all three none) the default
   design with that type is compiled while recording which design parameters the program
   reads. A type whose base compile is refused on purpose (a ``fail(...)`` of the program, or
   an error of the design rules) is reported as not built (info). For a built type, each
   parameter it read (the meta ones excepted) is then set, one at a time on the base design,
   to each of its corners (:func:`d2gc.tools.space.corner_values`); parameters first read by such
   a corner join the sweep, until no new parameter turns up. With coverage "each" (the
   default) a (parameter, corner) pair is compiled once, on the first built type that reads
   it; with "all" on every built type that reads it. Every corner must give a pattern
   that passes validation; one refused on purpose is reported as an info.
3. **Component corners**: every component whose parameters all have defaults is built on its
   own, through a generated entry program (text, no file), with each bool parameter at true and false and
   each ratio/count parameter whose default is a design parameter at that parameter's
   corners, one at a time on the default design.
4. **Documents**: every design document under the folder compiles (with the folder's entry
   program, else the built-in one), and every design and body document validates. The
   summary's built garment types are those a corner sweep or a design document built.

A library may declare, in ``lint.yaml`` at the top of its folder, the entry corners that cannot
give a valid pattern (``known_infeasible``: parameter, corner value, the error codes and panels
of the failure, and why; see :func:`load_config`): such a corner, failing exactly as declared,
is reported as an info; any other failure there is still an error, and an entry whose corner
builds is a warning, so the list cannot hide new failures or go stale.

Diagnostics locations are rewritten to real file paths (relative to the working folder when
under it), so SARIF and GitHub annotations point at files in the repository.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Iterable, Sequence

from d2gc.lang import modules as library
from d2gc.pipeline import ENTRY_COMPONENT, CompileResult, ProgramText, check_programs, compile_design, \
    compile_document, compile_pattern
from d2gc.diagnostics import Diagnostic, Location, has_errors, make, sorted_diagnostics
from d2gc.lang import ast
from d2gc.inputs.body import Body, default_body
from d2gc.inputs.design import Design, default_design
from d2gc.inputs.documents import DOCUMENT_SUFFIXES, check_path
from d2gc.inputs.params import BY_PATH, Value
from d2gc.inputs.safe_files import IO_CODES as FILE_IO_CODES
from d2gc.inputs.safe_files import scan
from d2gc.inputs.source import Document, load_path
from d2gc.inputs.mentions import named_parameters, parameter_path
from d2gc.tools.space import GARMENT_TYPE_PARAMS, RecordingDesign, corner_values, garment_type_label, \
    garment_type_of, garment_types

REFUSAL_CODE = "eval-failed"  # fail(...) in a program: a refusal on purpose, not a bug


def _design_codes() -> frozenset[str]:
    from d2gc.diagnostics.codes import design_codes
    return frozenset(entry.code for entry in design_codes.CODES)


# Refusals on purpose: the program's fail(...), and the design rules' errors (design-empty ...)
REFUSALS = frozenset({REFUSAL_CODE}) | _design_codes()


def _refused(errors: list[Diagnostic]) -> bool:
    """A refusal on purpose: only fail(...) and design-rule errors, or an error that names the
    design parameters whose values cannot be built (garment-too-long ...), the outcome
    :data:`d2gc.tools.space.INFEASIBLE`. Anything else at a corner is a library bug."""
    if not errors:
        return False
    return all(d.code in REFUSALS for d in errors) or any(named_parameters(d) for d in errors)


CORNER_TYPES = {"ratio", "count"}


@dataclass(frozen=True)
class LintOptions:
    bodies: tuple[Body, ...] = ()
    entry_corners: bool = True
    # "each": every corner of every parameter once, on the first built garment type that reads
    # it (a few hundred compiles); "all": every corner on every garment type that reads it.
    coverage: str = "each"
    component_corners: bool = True

    def effective_bodies(self) -> tuple[Body, ...]:
        return self.bodies or (default_body(),)


@dataclass
class LintResult:
    diagnostics: list[Diagnostic] = field(default_factory=list)
    programs: list[str] = field(default_factory=list)
    documents: list[str] = field(default_factory=list)
    compiles: int = 0
    built_types: list[str] = field(default_factory=list)
    io_failure: bool = False
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return not has_errors(self.diagnostics)

    def merge(self, other: "LintResult") -> None:
        self.diagnostics += other.diagnostics
        self.programs += other.programs
        self.documents += other.documents
        self.compiles += other.compiles
        self.built_types += [t for t in other.built_types if t not in self.built_types]
        self.io_failure |= other.io_failure

    def summary(self) -> dict:
        counts = {"errors": 0, "warnings": 0, "infos": 0}
        for d in self.diagnostics:
            counts[d.severity.value + "s"] += 1
        return {"programs": len(self.programs), "documents": len(self.documents), "compiles": self.compiles,
                "built_garment_types": list(self.built_types), "seconds": round(self.seconds, 3), **counts}


def lint_paths(paths: Sequence[str | Path], options: LintOptions = LintOptions()) -> LintResult:
    """Lint each folder; a path that is not a folder is an I/O problem (exit code 2)."""
    started = time.perf_counter()
    total = LintResult()
    for raw in paths:
        folder = Path(raw)
        if not folder.is_dir():
            total.diagnostics.append(make("file-not-found", f"no such library folder: {raw}", Location(file=str(raw))))
            total.io_failure = True
            continue
        total.merge(lint_folder(folder, options))
    unique = {(d.code, d.message, d.location): d for d in total.diagnostics}
    total.diagnostics = sorted_diagnostics(unique.values())
    total.seconds = time.perf_counter() - started
    return total


def lint_folder(folder: Path, options: LintOptions = LintOptions()) -> LintResult:
    result = LintResult()
    programs, refused = scan(folder, (".d2g",))
    config_file = folder / CONFIG_FILE
    found, refused_documents = scan(folder, DOCUMENT_SUFFIXES)
    documents = [f for f in found if f != config_file]
    result.diagnostics += refused + refused_documents
    result.io_failure |= any(d.code in FILE_IO_CODES for d in refused + refused_documents)
    result.programs = [str(p) for p in programs]
    known, problems = load_config(config_file)
    result.diagnostics += problems
    entry = folder / library.ENTRY_FILE
    program_errors = False
    if programs:
        found = check_programs([folder], library_dirs=(folder,))
        program_errors = has_errors(found)
        result.diagnostics += found
        if not entry.is_file():
            result.diagnostics.append(make(
                "lint-no-entry", f"{folder} has {len(programs)} garment program(s) but no {library.ENTRY_FILE}",
                Location(file=str(folder)), folder=str(folder)))
    if not program_errors:
        if entry.is_file() and options.entry_corners:
            for body in options.effective_bodies():
                _entry_corners(entry, folder, body, result, options.coverage, known)
            result.diagnostics += [_stale(k) for k in known if k.compiled and not k.matched]
        if options.component_corners:
            _component_corners(folder, programs, result)
    _documents(folder, documents, entry if entry.is_file() else None, result)
    if not programs and not result.documents:
        result.diagnostics.append(make("lint-nothing-found", f"{folder} has no garment program and no design or "
                                       "body document", Location(file=str(folder)), folder=str(folder)))
    result.diagnostics = [_real_location(d, folder) for d in result.diagnostics]
    return result


# --- entry corners -----------------------------------------------------------------------------

@dataclass
class _Sweep:
    entry: Path
    folder: Path
    body: Body
    result: LintResult
    covered: set | None = None  # (parameter, corner) pairs already compiled, for coverage "each"
    known: Sequence["KnownInfeasible"] = ()

    def compile(self, design: Design) -> tuple[CompileResult, set[str]]:
        """The design rules, then (unless they refuse it, as `d2gc compile` does) the program,
        recording which design parameters it reads."""
        recording = RecordingDesign.of(design)
        compiled = compile_pattern(recording, self.body, library_dirs=(self.folder,), program=self.entry,
                                   name="lint")
        self.result.compiles += compiled.compiled
        return compiled, set(recording.reads)


def _entry_corners(entry: Path, folder: Path, body: Body, result: LintResult, coverage: str = "each",
                   known: Sequence["KnownInfeasible"] = ()) -> None:
    sweep = _Sweep(entry, folder, body, result, set() if coverage == "each" else None, known)
    for garment_type in garment_types():
        if all(part is None for part in garment_type):
            continue  # no garment at all: the empty design, refused by the design rules
        base = default_design().with_values(dict(zip(GARMENT_TYPE_PARAMS, garment_type)))
        label = garment_type_label(garment_type)
        compiled, reads = sweep.compile(base)
        errors = [d for d in compiled.diagnostics if d.is_error]
        if _refused(errors):
            result.diagnostics.append(make(
                "lint-garment-type-not-built", f"{label}: the library does not build this garment type "
                f"({errors[0].message})", errors[0].location, garment_type=label, body=body.name))
            continue
        if errors:
            result.diagnostics.append(_corner_failure(label, None, None, body, errors))
            continue
        _built(result, label)
        _sweep_corners(sweep, base, label, reads)


def _sweep_corners(sweep: _Sweep, base: Design, label: str, reads: set[str]) -> None:
    queue = sorted(reads - set(GARMENT_TYPE_PARAMS))
    seen = set(queue) | set(GARMENT_TYPE_PARAMS)
    while queue:
        path = queue.pop(0)
        for value in corner_values(BY_PATH[path]):
            if value == base[path] and type(value) is type(base[path]):
                continue
            key = (path, type(value).__name__, value)
            if sweep.covered is not None:
                if key in sweep.covered:
                    continue
                sweep.covered.add(key)
            compiled, more = sweep.compile(base.with_values({path: value}))
            _report_corner(sweep, label, path, value, [d for d in compiled.diagnostics if d.is_error])
            fresh = sorted(more - seen)
            seen.update(fresh)
            queue += fresh


def _report_corner(sweep: _Sweep, label: str, path: str, value: Value, errors: list[Diagnostic]) -> None:
    """A corner's errors: none, a refusal on purpose (info), a failure lint.yaml declares (info),
    or a library bug (error)."""
    declared = [k for k in sweep.known if k.is_corner(path, value)]
    for k in declared:
        k.compiled += 1
    if not errors:
        return
    if _refused(errors):
        sweep.result.diagnostics.append(make(
            "lint-corner-refused", f"{label}: {path} = {value!r} is refused: {errors[0].message}",
            errors[0].location, garment_type=label, param=path, value=value, body=sweep.body.name,
            first=errors[0].message))
        return
    failure = _corner_failure(label, path, value, sweep.body, errors)
    match = next((k for k in declared if k.explains(errors)), None)
    if match is None:
        sweep.result.diagnostics.append(failure)
        return
    match.matched += 1
    sweep.result.diagnostics.append(_known(match, failure, sweep.folder))


def _corner_failure(label: str, path: str | None, value: Value, body: Body, errors: list[Diagnostic]) -> Diagnostic:
    first = errors[0]
    which = f"{path} = {value!r} on the default design" if path else "the default design"
    return make("lint-corner-fails", f"{label}: {which} fails ({body.name} body): [{first.code}] {first.message}",
                first.location, garment_type=label, param=path, value=value, body=body.name,
                codes=sorted({d.code for d in errors}), panels=sorted(failing_panels(errors)),
                first=first.message, params=list(named_parameters(first)))


def failing_panels(errors: Iterable[Diagnostic]) -> set[str]:
    """The panels the errors are about (validation errors name theirs in ctx.panel)."""
    return {str(d.ctx["panel"]) for d in errors if d.ctx.get("panel") is not None}


# --- known infeasible corners (lint.yaml) --------------------------------------------------------

CONFIG_FILE = "lint.yaml"
_ENTRY_KEYS = {"param", "value", "codes", "reason", "panels", "garmentcode"}


@dataclass(eq=False)
class KnownInfeasible:
    """One declared infeasible corner; ``compiled`` and ``matched`` count what the lint saw."""

    param: str
    value: Value
    codes: frozenset[str]
    reason: str
    location: Location
    panels: frozenset[str] | None = None
    garmentcode: str | None = None
    compiled: int = 0
    matched: int = 0

    def is_corner(self, param: str, value: Value) -> bool:
        return param == self.param and same_value(value, self.value)

    def explains(self, errors: list[Diagnostic]) -> bool:
        """Every error is of a declared code and (when panels are declared) about a declared panel."""
        if not errors or any(d.code not in self.codes for d in errors):
            return False
        panels = failing_panels(errors)
        return self.panels is None or bool(panels) and panels <= self.panels


def same_value(a: Value, b: Value) -> bool:
    """Corner values as YAML gives them: 2 and 2.0 are the same number; true is not 1."""
    numbers = all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in (a, b))
    return float(a) == float(b) if numbers else (type(a) is type(b) and a == b)


def load_config(path: Path) -> tuple[list[KnownInfeasible], list[Diagnostic]]:
    """The ``known_infeasible`` entries of a library's lint.yaml (none when there is no file).

    Each entry: ``param`` (a design parameter), ``value`` (one of its corners), ``codes`` (the
    registered error codes the failure consists of), ``reason`` (why no valid pattern exists
    there), optionally ``panels`` (the panels the failure is about) and ``garmentcode`` (what
    GarmentCode does there). A malformed entry is a lint-config-invalid error and is ignored."""
    if not path.is_file():
        return [], []
    doc, problems = load_path(str(path))
    if doc is None:
        return [], problems
    data = doc.data
    if not isinstance(data, dict) or set(data) - {"known_infeasible"}:
        extra = sorted(set(data) - {"known_infeasible"}) if isinstance(data, dict) else []
        return [], problems + [_config_problem(doc, f"/{extra[0]}" if extra else "",
                                               "a lint.yaml is a mapping whose only key is known_infeasible")]
    entries = data.get("known_infeasible")
    entries = [] if entries is None else entries  # the key alone: an empty list
    if not isinstance(entries, list):
        return [], problems + [_config_problem(doc, "/known_infeasible", "known_infeasible must be a list")]
    known = []
    for i, raw in enumerate(entries):
        entry, problem = _config_entry(doc, f"/known_infeasible/{i}", raw)
        if problem is not None:
            problems.append(problem)
        else:
            known.append(entry)
    return known, problems


def _config_entry(doc: Document, pointer: str, raw) -> tuple[KnownInfeasible | None, Diagnostic | None]:
    from d2gc.diagnostics.codes import registry

    if not isinstance(raw, dict):
        return None, _config_problem(doc, pointer, "an entry must be a mapping")
    unknown = sorted(set(raw) - _ENTRY_KEYS)
    if unknown:
        return None, _config_problem(doc, f"{pointer}/{unknown[0]}", f"unknown key {unknown[0]!r} (allowed: "
                                     f"{', '.join(sorted(_ENTRY_KEYS))})")
    param = BY_PATH.get(str(raw.get("param")))
    if param is None:
        return None, _config_problem(doc, f"{pointer}/param", f"{raw.get('param')!r} is not a design parameter")
    corners = corner_values(param)
    value = raw.get("value")
    if not any(same_value(value, c) for c in corners):
        return None, _config_problem(doc, f"{pointer}/value", f"{value!r} is not a corner of {param.path} "
                                     f"(its corners: {', '.join(repr(c) for c in corners)})")
    codes = raw.get("codes")
    table = registry()
    if not isinstance(codes, list) or not codes or not all(isinstance(c, str) and c in table for c in codes):
        return None, _config_problem(doc, f"{pointer}/codes", "codes must be a non-empty list of registered "
                                     "diagnostic codes")
    reason = raw.get("reason")
    if not isinstance(reason, str) or not reason.strip():
        return None, _config_problem(doc, f"{pointer}/reason", "every entry needs a reason (a non-empty text)")
    panels = raw.get("panels")
    if panels is not None and (not isinstance(panels, list) or not panels
                               or not all(isinstance(x, str) for x in panels)):
        return None, _config_problem(doc, f"{pointer}/panels", "panels must be a non-empty list of panel names")
    garmentcode = raw.get("garmentcode")
    if garmentcode is not None and not isinstance(garmentcode, str):
        return None, _config_problem(doc, f"{pointer}/garmentcode", "garmentcode must be a text")
    return KnownInfeasible(param.path, next(c for c in corners if same_value(value, c)), frozenset(codes),
                           " ".join(reason.split()), doc.location(pointer),
                           frozenset(panels) if panels is not None else None, garmentcode), None


def _config_problem(doc: Document, pointer: str, message: str) -> Diagnostic:
    return make("lint-config-invalid", f"{doc.path}: {message}", doc.location(pointer), pointer=pointer)


def _known(entry: KnownInfeasible, failure: Diagnostic, folder: Path) -> Diagnostic:
    ctx = failure.ctx
    at = failure.location
    file = real_path(at.file, folder) if at.file else None
    return make("lint-corner-known-infeasible",
                f"{ctx['garment_type']}: {entry.param} = {entry.value!r} fails as {CONFIG_FILE} declares "
                f"({', '.join(ctx['codes'])} in {', '.join(ctx['panels']) or 'the pattern'}): {entry.reason}",
                entry.location, garment_type=ctx["garment_type"], param=entry.param, value=entry.value,
                body=ctx["body"], codes=ctx["codes"], panels=ctx["panels"], first=ctx["first"],
                reason=entry.reason, garmentcode=entry.garmentcode,
                at=f"{file}:{at.line}:{at.column}" if at.line else file)


def _stale(entry: KnownInfeasible) -> Diagnostic:
    return make("lint-known-infeasible-stale",
                f"{entry.param} = {entry.value!r} is declared infeasible in {CONFIG_FILE}, but none of its "
                f"{entry.compiled} compile(s) failed as declared", entry.location, param=entry.param,
                value=entry.value, compiles=entry.compiled)


# --- component corners -------------------------------------------------------------------------

def _is_design_member(expr) -> str | None:
    """``design.skirt.rise`` -> "skirt.rise"; anything else -> None."""
    names = []
    while isinstance(expr, ast.Member):
        names.append(expr.name)
        expr = expr.obj
    if not (isinstance(expr, ast.Name) and expr.name == "design") or not names:
        return None
    return parameter_path(".".join(reversed(names)))


def _parameter_corners(param: ast.Param) -> tuple[Value, ...]:
    if param.type.optional or param.type.element is not None:
        return ()
    if param.type.name == "bool":
        return (False, True)
    design_param = _is_design_member(param.default)
    if param.type.name in CORNER_TYPES and design_param is not None:
        return tuple(v for v in corner_values(BY_PATH[design_param]) if isinstance(v, (int, float))
                     and not isinstance(v, bool))
    return ()


def _literal(value: Value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)


def _component_corners(folder: Path, programs: list[Path], result: LintResult) -> None:
    for path in programs:
        program, _ = library.parse_file(path, str(path))
        if program is None:
            continue
        for decl in program.definitions():
            if isinstance(decl, ast.ComponentDecl) and decl.params and \
                    all(p.default is not None for p in decl.params):
                _one_component(folder, path, decl, result)


def string_literal(text: str) -> str:
    """``text`` as a string of the garment language, with its four escapes (a file name with a
    quote, a backslash or a line break cannot end the string early and inject code)."""
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t")
    return f'"{escaped}"'


# how diagnostics name the generated entry program that builds one component at one corner
CORNER_PROGRAM = "<component corner>"


def corner_program(import_path: str, component: str, param: str, value: Value) -> ProgramText:
    """An entry program that builds ``component`` (of the file ``import_path``, relative to the
    library folder) with one parameter at a corner value."""
    return ProgramText(f"import {string_literal(import_path)} as target\n"
                       f"component {ENTRY_COMPONENT}() {{\n"
                       f"  let instance = target.{component}({param}: {_literal(value)})\n}}\n", CORNER_PROGRAM)


def _one_component(folder: Path, path: Path, decl: ast.ComponentDecl, result: LintResult) -> None:
    where = decl.span.location(str(path))
    import_path = path.resolve().relative_to(folder.resolve()).as_posix()
    for param in decl.params:
        for value in _parameter_corners(param):
            compiled = compile_design(default_design(), default_body(), library_dirs=(folder,),
                                      program=corner_program(import_path, decl.name, param.name, value), name="lint")
            result.compiles += 1
            errors = [d for d in compiled.diagnostics if d.is_error]
            if _refused(errors):
                result.diagnostics.append(make(
                    "lint-corner-refused", f"{decl.name}({param.name}: {_literal(value)}) is refused: "
                    f"{errors[0].message}", where, garment_type=decl.name, param=param.name, value=value,
                    first=errors[0].message))
            elif errors:
                first = errors[0]
                at = where if first.location.file in (None, CORNER_PROGRAM) else first.location
                result.diagnostics.append(make(
                    "lint-component-corner-fails", f"{decl.name}({param.name}: {_literal(value)}) fails: "
                    f"[{first.code}] {first.message}", at, component=decl.name, param=param.name, value=value,
                    codes=sorted({d.code for d in errors}), first=first.message))


# --- documents ---------------------------------------------------------------------------------

def _documents(folder: Path, files: Iterable[Path], entry: Path | None, result: LintResult) -> None:
    for path in files:
        checked = check_path(str(path), beside=True)
        if checked.kind is None and all(d.code == "document-kind-unknown" for d in checked.diagnostics):
            continue  # some other YAML/JSON file (a CI config, a pattern): not the lint's business
        result.documents.append(str(path))
        result.diagnostics += checked.diagnostics
        if checked.kind != "design" or checked.design is None or not checked.ok:
            continue  # (a body.yaml beside it that cannot be read is reported when it is linted)
        compiled = compile_document(checked, library_dirs=(folder,) if entry else (), program=entry,
                                    name=path.stem)
        result.compiles += 1
        errors = [d for d in compiled.diagnostics if d.is_error]
        if errors:
            result.diagnostics.append(_design_failure(checked, errors))
        else:
            _built(result, garment_type_label(garment_type_of(checked.design.values)))


def _built(result: LintResult, label: str) -> None:
    """Count a garment type as built (once), whether by its corner sweep or by a design document."""
    if label not in result.built_types:
        result.built_types.append(label)


def _design_failure(checked, errors: list[Diagnostic]) -> Diagnostic:
    first = errors[0]
    named = [p for p in named_parameters(first) if p in checked.design.given]
    doc_location = Location(file=checked.path, line=1, column=1, pointer="")
    if named:
        from d2gc.inputs.source import load_text
        doc, _ = load_text(checked.source or "", checked.path)
        if doc is not None:
            doc_location = doc.location(checked.design.pointer(named[0]))
    return make("lint-design-fails", f"{checked.path} does not compile: [{first.code}] {first.message}",
                doc_location, design=checked.path, codes=sorted({d.code for d in errors}), first=first.message,
                params=list(named_parameters(first)))


# --- locations ---------------------------------------------------------------------------------

def real_path(file: str, folder: Path) -> str:
    """A program's display name (``library/skirt2.d2g``, ``bands.d2g``) as a real file path."""
    candidates = [Path(file), folder / file]
    if file.startswith("library/"):
        candidates.insert(0, library.BUILTIN_LIBRARY / file[len("library/"):])
    for candidate in candidates:
        if candidate.exists():
            resolved = candidate.resolve()
            try:
                return resolved.relative_to(Path.cwd().resolve()).as_posix()
            except ValueError:
                return str(resolved)
    return file


def _real_location(diagnostic: Diagnostic, folder: Path) -> Diagnostic:
    file = diagnostic.location.file
    if not file:
        return diagnostic
    return replace(diagnostic, location=replace(diagnostic.location, file=real_path(file, folder)))
