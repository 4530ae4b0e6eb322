"""The one orchestration of a compile, behind ``d2gc compile``, ``d2gc drape``, lint, stats, the
fuzzer and the Python API.

* :func:`compile_design`: load the entry program and its imports (from the library roots),
  check them statically, evaluate the entry component ``Garment`` on the design and body, lower
  the result to the pattern IR and validate it. The loaded and checked library is cached per
  process (keyed by the files' paths, sizes and modification times), so compiling many designs
  parses and checks the library once.
* :func:`compile_pattern`: the whole path, rules -> compile -> validate (or write) -> repair:
  the design rules on the body the design is compiled on (an error among them, such as
  design-empty, stops there), then :func:`compile_design`, then the repair step (which names
  the parameters behind errors that name none; it lives in :mod:`d2gc.tools`, because it
  recompiles variants through this function, and is passed in).
* :func:`compile_document`: the same for a checked design document (its rules already ran on
  its resolved body, :func:`d2gc.inputs.documents.resolve_body`), with the diagnostics tied to
  the design's file.

Every problem is a diagnostic; nothing raises for bad input.
"""

from __future__ import annotations

import gc
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Protocol

from d2gc.lang import ast
from d2gc.runtime import builtins, geometry
from d2gc.lang import library_cache
from d2gc.lang import modules as library
from d2gc.runtime.evaluate import Limits, evaluate
from d2gc.runtime.values import release
from d2gc.pattern.ir import Pattern
from d2gc.pattern.lower import lower
from d2gc.pattern.precision import emitted_pattern
from d2gc.diagnostics import Diagnostic, Location, has_errors, make, sorted_diagnostics
from d2gc.inputs.body import Body
from d2gc.inputs.design import Design
from d2gc.inputs.documents import Checked, point_at_design
from d2gc.inputs.safe_files import scan
from d2gc.inputs.rules import apply_rules

ENTRY_COMPONENT = "Garment"


@dataclass(frozen=True)
class CompileResult:
    pattern: Pattern | None
    diagnostics: list[Diagnostic] = field(default_factory=list)
    # False when nothing was compiled: the design rules (or the document's own problems) refused it
    compiled: bool = True

    @property
    def ok(self) -> bool:
        return self.pattern is not None and not has_errors(self.diagnostics)


_CHECKED: dict[tuple, tuple[library.LoadedProgram, tuple[Diagnostic, ...]]] = {}


def load_checked(entry: Path, roots: tuple[Path, ...]) -> tuple[library.LoadedProgram, list[Diagnostic]]:
    """Load and check a program: from this process's cache while no file changed, else from the
    disk cache (:mod:`d2gc.lang.library_cache`) while no file's content changed, else parsed and
    checked, and a clean parse kept on disk for the next process."""
    loaded = library.load_remembered(entry, roots)
    if loaded is None:
        stored = library_cache.read(entry, roots)
        if stored is not None:
            loaded, problems = stored
            library.remember(entry, roots, loaded)
            _keep_checked(_checked_key(entry, roots, loaded), loaded, problems)
        else:
            loaded = library.load(entry, roots)
    key = _checked_key(entry, roots, loaded)
    if key not in _CHECKED:
        problems = list(loaded.diagnostics)
        if not has_errors(problems):
            problems += _check(loaded)
        _keep_checked(key, loaded, problems)
        if not loaded.diagnostics and loaded.entry is not None:
            library_cache.write(entry, roots, loaded, problems)
    cached, problems = _CHECKED[key]
    return cached, list(problems)


def _check(loaded: library.LoadedProgram) -> list[Diagnostic]:
    from d2gc.lang import check as checker  # loaded on a cache miss only: a stored library is checked

    return checker.check_modules(loaded.modules, builtins.REGISTRY)


#: the last key made, for the loaded program it was made for: a warm compile loads the same
#: (remembered) program again, and its key needs no second resolution of the entry's path
_LAST_KEY: tuple | None = None


def _checked_key(entry: Path, roots: tuple[Path, ...], loaded: library.LoadedProgram) -> tuple:
    global _LAST_KEY
    last = _LAST_KEY
    if last is not None and last[2] is loaded and last[0] == entry and last[1] == roots:
        # the same modules as last time: whatever the entry resolves to now, they check alike
        return last[3]
    key = (str(entry.resolve()), roots, tuple((name, id(m.program)) for name, m in sorted(loaded.modules.items())))
    _LAST_KEY = (entry, roots, loaded, key)
    return key


def _keep_checked(key: tuple, loaded: library.LoadedProgram, problems) -> None:
    if len(_CHECKED) > 64:
        _CHECKED.clear()
    _CHECKED[key] = (loaded, tuple(problems))


@dataclass(frozen=True)
class ProgramText:
    """An entry program given as text, not as a file; ``name`` is how diagnostics name it. Its
    imports are looked up in the library roots (the --library folders, then the built-in one)."""

    text: str
    name: str = "<program>"


def load_checked_text(program: ProgramText, roots: tuple[Path, ...]
                      ) -> tuple[library.LoadedProgram, list[Diagnostic]]:
    """Load and check an entry program given as text. Its imports are files, loaded (and
    cached) as any program's; the text itself is parsed and checked on every call."""
    from d2gc.lang.parse import parse_program  # lark is loaded only when a program is parsed

    parsed, problems = parse_program(program.text, program.name)
    loaded = library.LoadedProgram(entry=None, diagnostics=list(problems))
    if parsed is None:
        return loaded, list(problems)
    module = library.Module(parsed, program.name)
    loaded.modules[program.name] = module
    for imp in parsed.imports():
        target, problem = library.resolve_import(imp.path, roots, imp.span.location(program.name))
        imported = library.load(target, roots) if problem is None else None
        if imported is None:
            loaded.diagnostics.append(problem)
            continue
        loaded.diagnostics += imported.diagnostics
        loaded.modules.update(imported.modules)
        if imported.entry is not None:
            module.imports[imp.alias] = imported.entry
    loaded.entry = module
    diagnostics = list(loaded.diagnostics)
    if not has_errors(diagnostics):
        diagnostics += _check(loaded)
    return loaded, diagnostics


def compile_design(design: Design, body: Body, *, library_dirs: Iterable[str | Path] = (),
                   program: str | Path | ProgramText | None = None, name: str = "garment",
                   limits: Limits | None = None, validate: bool = True) -> CompileResult:
    """Design + body -> pattern IR, with every diagnostic (warnings included). ``program``: the
    entry program, a file or a :class:`ProgramText` (default: the built-in library's garment.d2g).

    With ``validate`` the pattern is also checked by :func:`d2gc.pattern.validate.validate_pattern`
    (closed simple loops, stitches); its diagnostics point at the program spans through each
    panel's, edge's and stitch's provenance. The pattern is returned even when validation fails,
    so that a caller can write it marked invalid; ``CompileResult.ok`` is then false."""
    geometry.clear_caches()  # memoised curve lengths and samples live for one compile
    # A compile allocates many short-lived objects (tuples, frames, edges), almost all freed by
    # reference counting; the cyclic collector's passes over the cached library cost a tenth of
    # the compile time and find nothing. It is paused for the compile (if it was running); a
    # plain try/finally, cheaper than a generator-based context manager.
    if not gc.isenabled():
        return _compile(design, body, library_dirs, program, name, limits, validate)
    gc.disable()
    try:
        return _compile(design, body, library_dirs, program, name, limits, validate)
    finally:
        gc.enable()


def program_location(program: str | Path | None, library_dirs: Iterable[str | Path]) -> tuple[Path, tuple[Path, ...]]:
    """The entry file a compile loads (``program``, else the built-in library's entry) and the
    library roots its imports are looked up in (the program's folder first, when one is given)."""
    entry = Path(program) if program is not None else library.BUILTIN_LIBRARY / library.ENTRY_FILE
    return entry, library.library_roots(library_dirs, entry if program is not None else None)


def _compile(design: Design, body: Body, library_dirs, program, name: str, limits: Limits | None,
             validate: bool) -> CompileResult:
    if isinstance(program, ProgramText):
        loaded, diagnostics = load_checked_text(program, library.library_roots(library_dirs))
    else:
        loaded, diagnostics = load_checked(*program_location(program, library_dirs))
    if has_errors(diagnostics) or loaded.entry is None:
        return CompileResult(None, sorted_diagnostics(diagnostics))
    module = loaded.entry
    if not isinstance(module.defs.get(ENTRY_COMPONENT), ast.ComponentDecl):
        diagnostics.append(make("entry-not-found", f"{module.file} has no component {ENTRY_COMPONENT}",
                                Location(file=module.file, line=1, column=1), entry=ENTRY_COMPONENT))
        return CompileResult(None, sorted_diagnostics(diagnostics))
    root, problems = evaluate(module, design, body, entry=ENTRY_COMPONENT, limits=limits)
    diagnostics += problems
    if root is None:
        return CompileResult(None, sorted_diagnostics(diagnostics))
    pattern, problems = lower(root, name, design, body)
    release(root)  # read no more: freed now, not by the cyclic collector
    diagnostics += problems
    if pattern is not None and validate:
        from d2gc.pattern.validate import validate_pattern

        # at the written precision: the verdict is on what every emitter writes, the same on any machine
        diagnostics += validate_pattern(emitted_pattern(pattern))
    return CompileResult(pattern, sorted_diagnostics(diagnostics))


def check_programs(paths: Iterable[str | Path], *, library_dirs: Iterable[str | Path] = ()) -> list[Diagnostic]:
    """Lint program files (or folders of ``*.d2g``): syntax, imports and static checks."""
    diagnostics: list[Diagnostic] = []
    for path in _program_files(paths, diagnostics):
        roots = library.library_roots(library_dirs, path)
        _, problems = load_checked(path, roots)
        diagnostics += problems
    unique = {(d.code, d.message, d.location): d for d in diagnostics}
    return sorted_diagnostics(unique.values())


def _program_files(paths, diagnostics: list[Diagnostic]) -> list[Path]:
    files: list[Path] = []
    for raw in paths:
        path = Path(raw)
        if path.is_dir():
            found, refused = scan(path, (".d2g",))
            files += found
            diagnostics += refused
        elif os.path.lexists(path):  # a pipe or a device named outright: the reader refuses it
            files.append(path)
        else:
            diagnostics.append(make("file-not-found", f"no such program file or folder: {raw}",
                                    Location(file=str(raw))))
    return files


class RepairStep(Protocol):
    """What runs on a compile with errors: ``(design, body, result, compile options) -> diagnostics``
    (:class:`d2gc.tools.space.Attribution` names the parameters behind errors that name none)."""

    def __call__(self, design: Design, body: Body, result: CompileResult, options: dict) -> list[Diagnostic]: ...


#: writes a valid compile's pattern and returns the pattern's validation diagnostics (the emitters
#: validate what they write, so the compile does not validate it twice)
WriteStep = Callable[[Pattern], list[Diagnostic]]


def design_rules(design: Design, body: Body) -> list[Diagnostic]:
    """The design rules on ``body``, run on a plain copy of the design (a recording design
    records what the program reads, not what the rules read) in its source format."""
    return apply_rules(Design(design.values, design.given, source_format=design.source_format), body)


def compile_pattern(design: Design, body: Body, *, rules: Iterable[Diagnostic] | None = None,
                    repair: RepairStep | None = None, write: WriteStep | None = None,
                    **options) -> CompileResult:
    """Rules -> compile -> validate (or ``write``) -> repair, for one design on one body.

    ``rules``: the design rules' diagnostics when they ran already (a checked document's), else
    they run here, on a plain copy of the design (a recording design records what the program
    reads, not what the rules read) in the design's source format (a GarmentCode file gives
    every parameter: it gets no note for each one its garment does not read, as in
    :func:`d2gc.inputs.documents.check_path`). An error among them stops the compile.
    ``options`` go to :func:`compile_design` and to the repair step (library_dirs, program,
    name, limits, validate). ``write``, when given, replaces the validation: it is called with a
    pattern built without errors and returns its validation diagnostics. The rules' diagnostics
    are kept with the compiler's."""
    found = list(rules) if rules is not None else design_rules(design, body)
    if has_errors(found):
        return CompileResult(None, sorted_diagnostics(found), compiled=False)
    result = compile_design(design, body, **({**options, "validate": False} if write is not None else options))
    diagnostics = list(result.diagnostics)
    if write is not None and result.pattern is not None and not has_errors(diagnostics):
        diagnostics += write(result.pattern)
    result = CompileResult(result.pattern, sorted_diagnostics(diagnostics + found))
    if repair is not None and has_errors(result.diagnostics):
        result = CompileResult(result.pattern, repair(design, body, result, options))
    return result


def compile_document(checked: Checked, *, repair: RepairStep | None = None, write: WriteStep | None = None,
                     **options) -> CompileResult:
    """:func:`compile_pattern` for a checked design document (``Checked.compile_body`` is its
    body). The document's own problems come first: with an error among them nothing is
    compiled. The compile's diagnostics are tied to the design (:func:`point_at_design`)."""
    problems = list(checked.diagnostics)
    if checked.design is None or checked.compile_body is None or has_errors(problems):
        return CompileResult(None, sorted_diagnostics(problems), compiled=False)
    result = compile_pattern(checked.design, checked.compile_body, rules=(), repair=repair, write=write,
                             **options)
    return CompileResult(result.pattern, sorted_diagnostics(problems + point_at_design(result.diagnostics, checked)),
                         compiled=result.compiled)
