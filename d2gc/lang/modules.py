"""Finding and loading garment program files, with imports confined to the library roots.

The roots are the folder of an explicitly named entry program, the folders given with
``--library``, and the built-in library (``d2gc/library``, package data), searched in that order. ``import "bands.d2g" as
bands`` names a file relative to a root; absolute paths, ``..`` components and links that
resolve outside every root are refused (``import-outside-library``), so a program can never
read an arbitrary file. Parsed files are cached per process by path, size and mtime, so the
built-in library is parsed once; a whole clean load (entry + imports) is cached too, and reused
while one ``os.stat`` per file and per import lookup shows nothing changed (no pathlib work,
no parsing), so a compile of the built-in library costs a few dozen system calls.
"""

from __future__ import annotations

import difflib
import os
from dataclasses import dataclass, field, replace
from pathlib import Path, PurePosixPath
from typing import Any

from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.inputs.safe_files import excerpt_text, read_checked
from d2gc.lang import ast

BUILTIN_LIBRARY = Path(__file__).resolve().parent.parent / "library"
ENTRY_FILE = "garment.d2g"
MAX_FILE_BYTES = 262_144  # as d2gc.lang.parse.MAX_SOURCE_CHARS, in bytes

_PARSED: dict[tuple[str, int, int], tuple[ast.Program | None, tuple[Diagnostic, ...]]] = {}


@dataclass(eq=False)
class Module:
    """One loaded program file: its definitions by name and its imports by alias."""

    program: ast.Program
    file: str
    defs: dict[str, Any] = field(default_factory=dict)
    imports: dict[str, "Module"] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for decl in self.program.definitions():
            self.defs.setdefault(decl.name, decl)


def parse_file(path: Path, display: str) -> tuple[ast.Program | None, list[Diagnostic]]:
    try:
        stat = path.stat()
    except (OSError, ValueError):
        return None, [make("file-not-found", f"no such program file: {display}", Location(file=display))]
    key = (str(path), stat.st_size, stat.st_mtime_ns)
    if key not in _PARSED:
        _PARSED[key] = _parse_new(path, display)
    program, problems = _PARSED[key]
    _SOURCE_FILES[display] = str(path)
    return program, list(problems)


def _parse_new(path: Path, display: str) -> tuple[ast.Program | None, tuple[Diagnostic, ...]]:
    raw, problems = read_checked(path, MAX_FILE_BYTES)
    if raw is None:
        return None, tuple(replace(d, location=Location(file=display)) for d in problems)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        return None, (make("file-not-text", f"{display} is not UTF-8 text", Location(file=display)),)
    from d2gc.lang.parse import parse_program  # lark is loaded only when a file is parsed

    program, problems = parse_program(text, display)
    return program, tuple(problems)


#: the file each program display name was last read from, for excerpts (:func:`program_source`)
_SOURCE_FILES: dict[str, str] = {}


def program_source(display: str | None) -> str | None:
    """The text of the program file diagnostics call ``display`` (``bands.d2g``,
    ``library/necklines.d2g``), as it was read in this process; None when none was read
    (a file of the same name in the working directory is never shown instead)."""
    file = _SOURCE_FILES.get(display) if display else None
    return excerpt_text(file) if file else None


@dataclass
class LoadedProgram:
    """An entry module with every module it imports (transitively), keyed by display name."""

    entry: Module | None
    modules: dict[str, Module] = field(default_factory=dict)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    #: every path the load read or looked for (the entry, each import's candidates in each root)
    probes: tuple[str, ...] = ()
    #: the file each module was read from, by display name
    paths: dict[str, str] = field(default_factory=dict)


def library_roots(library_dirs=(), entry: Path | None = None) -> tuple[Path, ...]:
    """Where imports are looked up, first match wins: the entry program's folder, then the
    --library folders in order, then the built-in library (so local files can replace it)."""
    roots = [entry.resolve().parent] if entry is not None else []
    roots += [Path(d).resolve() for d in library_dirs] + [BUILTIN_LIBRARY]
    return tuple(dict.fromkeys(roots))


def display_name(path: Path, roots: tuple[Path, ...]) -> str:
    for root in roots:
        if path.is_relative_to(root):
            return str(path.relative_to(root)) if root != BUILTIN_LIBRARY else "library/" + \
                str(path.relative_to(root))
    return str(path)


def resolve_import(spec: str, roots: tuple[Path, ...], location: Location, probes: list[str] | None = None
                   ) -> tuple[Path | None, Diagnostic | None]:
    """The file an import names (first root that has it), or the diagnostic why there is none.
    ``probes`` collects every path looked at, for the load cache."""
    bad = _unusable_path(spec)
    if bad:
        return None, make("import-path-invalid", f"import {_shown(spec)} is not a usable file name: {bad}", location,
                          path=spec, max=NAME_MAX)
    pure = PurePosixPath(spec)
    if pure.is_absolute() or ".." in pure.parts or spec.startswith(("~", "\\")) or ":" in spec:
        return None, make("import-outside-library", f"import {spec!r} leaves the library", location,
                          path=spec, roots=[str(r) for r in roots])
    for root in roots:
        if probes is not None:
            probes.append(str(root / pure))
        candidate = (root / pure).resolve()
        if not candidate.is_relative_to(root):
            return None, make("import-outside-library", f"import {spec!r} leads outside the library "
                              "(through a link)", location, path=spec)
        if candidate.is_file():
            return candidate, None
    known = sorted({str(p.relative_to(r)) for r in roots if r.is_dir() for p in r.rglob("*.d2g")})
    close = difflib.get_close_matches(spec, known, n=3, cutoff=0.5)
    return None, make("import-not-found", f"no library file {spec!r}", location, path=spec, candidates=close,
                      hint=f"did you mean {' or '.join(close)}?" if close else None)


#: the longest file name (one path component, in UTF-8 bytes) and import path d2gc looks up:
#: Linux's NAME_MAX and a quarter of its PATH_MAX, far beyond any library file's
NAME_MAX, IMPORT_PATH_MAX = 255, 1024


def _unusable_path(spec: str) -> str | None:
    """Why an import path cannot name a file on any system d2gc runs on, or None."""
    if any(ord(ch) < 32 or ord(ch) == 127 for ch in spec):
        return "it contains a control character (NUL, newline, ...)"
    if len(spec.encode("utf-8", "surrogatepass")) > IMPORT_PATH_MAX:
        return f"it is longer than {IMPORT_PATH_MAX} bytes"
    if any(len(part.encode("utf-8", "surrogatepass")) > NAME_MAX for part in spec.split("/")):
        return f"a component is longer than {NAME_MAX} bytes"
    return None


def _shown(spec: str) -> str:
    """The import path for a message: control characters escaped, at most 80 characters."""
    text = repr(spec)[1:-1]
    return "'" + (text if len(text) <= 80 else text[:77] + "...") + "'"


#: clean loads by (entry, roots): (the stat signature of every path looked at, the result)
_LOADED: dict[tuple, tuple[tuple, "LoadedProgram"]] = {}


def _signature(path: str):
    """What must stay the same for a cached load to hold: existence, inode, size, mtime.
    ``os.stat`` follows links, so a link moved to another file changes the inode."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return (st.st_ino, st.st_size, st.st_mtime_ns)


def load(entry: Path, roots: tuple[Path, ...]) -> LoadedProgram:
    """Parse the entry file and everything it imports; report every problem found.
    A load without problems is reused while no file it read or looked for changed."""
    cached = load_remembered(entry, roots)
    if cached is not None:
        return cached
    probes: list[str] = [str(entry)]
    result = LoadedProgram(entry=None)
    result.entry = _load(entry.resolve(), roots, result, stack=(), probes=probes)
    result.probes = tuple(dict.fromkeys(probes))
    if result.diagnostics or result.entry is None:
        _LOADED.pop((str(entry), roots), None)
    else:
        remember(entry, roots, result)
    return result


def remember(entry: Path, roots: tuple[Path, ...], loaded: LoadedProgram) -> None:
    """Keep a clean load (parsed here or read from the disk cache) for the rest of the process,
    valid while none of the paths it looked at changes."""
    if len(_LOADED) > 64:
        _LOADED.clear()
    _LOADED[(str(entry), roots)] = (tuple((path, _signature(path)) for path in loaded.probes), loaded)
    _SOURCE_FILES.update(loaded.paths)


def load_remembered(entry: Path, roots: tuple[Path, ...]) -> LoadedProgram | None:
    """This process's clean load of ``entry`` in ``roots`` while no path it looked at changed."""
    cached = _LOADED.get((str(entry), roots))
    if cached is not None and all(_signature(path) == sig for path, sig in cached[0]):
        return cached[1]
    return None


def _load(path: Path, roots, result: LoadedProgram, stack: tuple[str, ...], probes: list[str]) -> Module | None:
    name = display_name(path, roots)
    if name in result.modules:
        return result.modules[name]
    probes.append(str(path))
    program, problems = parse_file(path, name)
    result.diagnostics.extend(problems)
    if program is None:
        return None
    module = Module(program, name)
    result.modules[name] = module
    result.paths[name] = str(path)
    for imp in program.imports():
        location = imp.span.location(name)
        target, problem = resolve_import(imp.path, roots, location, probes)
        if problem is not None:
            result.diagnostics.append(problem)
            continue
        target_name = display_name(target, roots)
        if target_name in stack or target_name == name:
            result.diagnostics.append(make("import-cycle", f"{name} imports {target_name}, which imports it back",
                                           location, cycle=list(stack) + [name, target_name]))
            continue
        imported = _load(target, roots, result, stack + (name,), probes)
        if imported is not None:
            module.imports[imp.alias] = imported
    return module
