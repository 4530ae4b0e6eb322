"""The pure core behind ``d2gc compile`` and ``d2gc check``.

``compile_design``: load the entry program and its imports (from the library roots), check
them statically, evaluate the entry component ``Garment`` on the design and body, and lower
the result to the pattern IR. Every problem is a diagnostic; nothing raises for bad input.
The loaded and checked library is cached per process (keyed by the files' paths, sizes and
modification times), so compiling many designs parses and checks the library once.
"""

from __future__ import annotations

import gc
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

from d2gc.lang import check as checker
from d2gc.runtime import geometry
from d2gc.lang import modules as library
from d2gc.runtime.evaluate import Limits, evaluate
from d2gc.pattern.ir import Pattern
from d2gc.pattern.lower import lower
from d2gc.pattern.precision import emitted_pattern
from d2gc.diagnostics import Diagnostic, Location, has_errors, make, sorted_diagnostics
from d2gc.inputs.body import Body
from d2gc.inputs.design import Design

ENTRY_COMPONENT = "Garment"


@dataclass(frozen=True)
class CompileResult:
    pattern: Pattern | None
    diagnostics: list[Diagnostic] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.pattern is not None and not has_errors(self.diagnostics)


_CHECKED: dict[tuple, tuple[library.LoadedProgram, tuple[Diagnostic, ...]]] = {}


def load_checked(entry: Path, roots: tuple[Path, ...]) -> tuple[library.LoadedProgram, list[Diagnostic]]:
    """Load and check a program, from the per-process cache when no file changed."""
    loaded = library.load(entry, roots)
    key = (str(entry.resolve()), roots, tuple((name, id(m.program)) for name, m in sorted(loaded.modules.items())))
    if key not in _CHECKED:
        problems = list(loaded.diagnostics)
        if not has_errors(problems):
            problems += checker.check_modules(loaded.modules)
        _CHECKED.clear() if len(_CHECKED) > 64 else None
        _CHECKED[key] = (loaded, tuple(problems))
    cached, problems = _CHECKED[key]
    return cached, list(problems)


def compile_design(design: Design, body: Body, *, library_dirs: Iterable[str | Path] = (),
                   program: str | Path | None = None, name: str = "garment",
                   limits: Limits | None = None, validate: bool = True) -> CompileResult:
    """Design + body -> pattern IR, with every diagnostic (warnings included).

    With ``validate`` the pattern is also checked by :func:`d2gc.pattern.validate.validate_pattern`
    (closed simple loops, stitches); its diagnostics point at the program spans through each
    panel's, edge's and stitch's provenance. The pattern is returned even when validation fails,
    so that a caller can write it marked invalid; ``CompileResult.ok`` is then false."""
    geometry.clear_caches()  # memoised curve lengths and samples live for one compile
    with _no_cyclic_gc():
        return _compile(design, body, library_dirs, program, name, limits, validate)


@contextmanager
def _no_cyclic_gc():
    """A compile allocates many short-lived objects (tuples, frames, edges), almost all freed
    by reference counting; the cyclic collector's passes over the cached library cost a tenth
    of the compile time and find nothing. It is paused for the compile (if it was running)."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def _compile(design: Design, body: Body, library_dirs, program, name: str, limits: Limits | None,
             validate: bool) -> CompileResult:
    entry = Path(program) if program is not None else library.BUILTIN_LIBRARY / library.ENTRY_FILE
    roots = library.library_roots(library_dirs, entry if program is not None else None)
    loaded, diagnostics = load_checked(entry, roots)
    if has_errors(diagnostics) or loaded.entry is None:
        return CompileResult(None, sorted_diagnostics(diagnostics))
    module = loaded.entry
    if not isinstance(module.defs.get(ENTRY_COMPONENT), checker.ast.ComponentDecl):
        diagnostics.append(make("entry-not-found", f"{module.file} has no component {ENTRY_COMPONENT}",
                                Location(file=module.file, line=1, column=1), entry=ENTRY_COMPONENT))
        return CompileResult(None, sorted_diagnostics(diagnostics))
    root, problems = evaluate(module, design, body, entry=ENTRY_COMPONENT, limits=limits)
    diagnostics += problems
    if root is None:
        return CompileResult(None, sorted_diagnostics(diagnostics))
    pattern, problems = lower(root, name, design, body)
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
            files += sorted(path.rglob("*.d2g"))
        elif path.is_file():
            files.append(path)
        else:
            diagnostics.append(make("file-not-found", f"no such program file or folder: {raw}",
                                    Location(file=str(raw))))
    return files
