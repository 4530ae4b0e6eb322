"""The parsed and checked library kept on disk between runs, keyed by the content of its files.

Parsing the seventeen library files with lark is most of a cold ``d2gc compile``'s start-up,
and a user's ``--library`` costs the same; so a clean load (entry program, every module it
imports, the checker's diagnostics) is written to a cache file and read back by the next
process. The cache belongs to the user, never to the package:

* where: ``$D2GC_CACHE_DIR``, else ``$XDG_CACHE_HOME/d2gc``, else ``~/.cache/d2gc``
  (folder ``library``); ``D2GC_CACHE=0`` turns it off;
* one file per entry program, library roots and build of d2gc (its name hashes the three; the
  build is d2gc's version, Python's and the size and time of every source file the parser and
  the checker are made of, so an edited d2gc never reads an older entry);
* the file holds every path the load looked at with the SHA-256 of its bytes (or none, where
  no file was) and its real path: an entry is used only while every one of them is the same,
  so an edited, added, removed or relinked library file means a fresh parse, whatever the
  files' times say.

A cache file is never trusted: its folder and itself must be the user's own and writable by no
one else, it must start with the format's magic, its payload must hash to
the checksum written beside it, and it is unpickled by an unpickler that can build only the
syntax tree's, the modules' and the diagnostics' classes (a file written by someone else
cannot name anything else). Whatever fails, the library is parsed as without a cache, and the
entry is rewritten (atomically: a temporary file renamed over it). No failure of the cache,
reading or writing, reaches the user.
"""

from __future__ import annotations

import copyreg
import dataclasses
import hashlib
import io
import os
import pickle
import sys
import time
from pathlib import Path
from typing import Any, Iterable

import d2gc
from d2gc.diagnostics import Diagnostic
from d2gc.files.writing import replace_atomically

MAGIC = b"d2gc-library-cache 1\n"
CHECKSUM_BYTES = 32
#: entries kept per cache folder; the oldest go when a new one is written
MAX_ENTRIES = 64
#: d2gc's sub-packages whose code decides what a load and its check give
_BUILD_PACKAGES = ("lang", "inputs", "diagnostics", "runtime")
_BUILD_SUFFIXES = (".py", ".lark", ".yaml")

#: the classes a cache file may hold, by module: the syntax tree, spans, modules, diagnostics
_ALLOWED_MODULES = ("d2gc.lang.ast", "d2gc.lang.modules", "d2gc.inputs.source", "d2gc.diagnostics.record")


def cache_folder() -> Path | None:
    """The folder of library cache files, or None when the cache is off."""
    if os.environ.get("D2GC_CACHE", "1").strip().lower() in ("0", "off", "no", "false"):
        return None
    explicit = os.environ.get("D2GC_CACHE_DIR")
    if explicit:
        base = Path(explicit)
    else:
        xdg = os.environ.get("XDG_CACHE_HOME")
        try:
            base = (Path(xdg) if xdg and Path(xdg).is_absolute() else Path.home() / ".cache") / "d2gc"
        except (RuntimeError, KeyError):  # no home folder to be found: no cache
            return None
    return base / "library"


_BUILD: str | None = None


def build_fingerprint() -> str:
    """d2gc's version, Python's, and the size and modification time of every source file of
    the parser, the checker and what they read (computed once per process)."""
    global _BUILD
    if _BUILD is None:
        package = Path(d2gc.__file__).resolve().parent
        digest = hashlib.sha256(f"{d2gc.__version__}\0{sys.version}\0{pickle.HIGHEST_PROTOCOL}".encode())
        for path in _source_files(package):
            try:
                st = os.stat(path)
            except OSError:
                continue
            digest.update(f"\0{os.path.relpath(path, package)}\0{st.st_size}\0{st.st_mtime_ns}".encode())
        _BUILD = digest.hexdigest()
    return _BUILD


def _source_files(package: Path) -> list[str]:
    found = [str(package / "__init__.py")]
    for name in _BUILD_PACKAGES:
        for folder, dirs, files in os.walk(package / name):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__")
            found += [os.path.join(folder, f) for f in sorted(files) if f.endswith(_BUILD_SUFFIXES)]
    return found


def entry_path(folder: Path, entry: Path, roots: Iterable[Path]) -> Path:
    """The cache file of one entry program and its library roots."""
    key = "\0".join([build_fingerprint(), str(entry), *(str(r) for r in roots)])
    return folder / (hashlib.sha256(key.encode("utf-8", "surrogatepass")).hexdigest()[:32] + ".pickle")


def file_identity(path: str) -> tuple[str, str | None]:
    """(real path, SHA-256 of the bytes) of a path a load looked at; no hash where no regular
    file is (missing, a folder: what the load saw there too). The safe reader reads it, which
    keeps the bytes for the excerpts of diagnostics, as the parse of the file would have."""
    from d2gc.files.reading import FileRefused, read_file
    from d2gc.lang.modules import MAX_FILE_BYTES

    real = os.path.realpath(path)
    try:
        return real, hashlib.sha256(read_file(real, MAX_FILE_BYTES)).hexdigest()
    except FileRefused:
        return real, None


def read(entry: Path, roots: tuple[Path, ...]) -> tuple[Any, tuple[Diagnostic, ...]] | None:
    """The cached (loaded program, check diagnostics) of ``entry`` in ``roots``, or None when the
    cache is off, has no entry, or its entry is damaged, foreign or out of date."""
    folder = cache_folder()
    if folder is None:
        return None
    path = entry_path(folder, entry, roots)
    try:
        if not (_private(folder) and _private(path)):
            return None
        raw = path.read_bytes()
    except OSError:
        return None
    payload = _verified_payload(raw)
    if payload is None:
        return None
    try:
        stored = _RestrictedUnpickler(io.BytesIO(payload)).load()
    except Exception:  # noqa: BLE001 - any damage to a cache file is a miss, never a failure
        return None
    return _fresh_contents(stored, entry, roots)


def _verified_payload(raw: bytes) -> bytes | None:
    head = len(MAGIC) + CHECKSUM_BYTES
    if len(raw) <= head or not raw.startswith(MAGIC):
        return None
    checksum, payload = raw[len(MAGIC):head], raw[head:]
    return payload if hashlib.sha256(payload).digest() == checksum else None


def _fresh_contents(stored: Any, entry: Path, roots: tuple[Path, ...]):
    """The stored load when it is of this entry and roots and no file it read changed."""
    if not (isinstance(stored, dict) and stored.get("entry") == str(entry)
            and stored.get("roots") == [str(r) for r in roots]):
        return None
    files, loaded, problems = stored.get("files"), stored.get("loaded"), stored.get("diagnostics")
    if not isinstance(files, list) or not isinstance(problems, tuple) or \
            not all(isinstance(d, Diagnostic) for d in problems):
        return None
    from d2gc.lang.modules import LoadedProgram

    if not isinstance(loaded, LoadedProgram) or loaded.entry is None:
        return None
    for item in files:
        if not (isinstance(item, tuple) and len(item) == 3) or file_identity(item[0]) != (item[1], item[2]):
            return None
    return loaded, problems


def write(entry: Path, roots: tuple[Path, ...], loaded: Any, problems: Iterable[Diagnostic]) -> None:
    """Keep a clean load for the next process; a cache that cannot be written is skipped."""
    folder = cache_folder()
    if folder is None:
        return
    stored = {"entry": str(entry), "roots": [str(r) for r in roots],
              "files": [(path, *file_identity(path)) for path in loaded.probes],
              "loaded": loaded, "diagnostics": tuple(problems)}
    try:
        payload = _pickled(stored)
    except Exception:  # noqa: BLE001 - something that does not pickle is not cached
        return
    try:
        folder.mkdir(parents=True, exist_ok=True, mode=0o700)
        if not _private(folder):
            return
        replace_atomically(entry_path(folder, entry, roots), MAGIC + hashlib.sha256(payload).digest() + payload,
                           mode=0o600, durable=False)  # private (see _private); rebuilt when lost
        _prune(folder)
    except OSError:
        return


def _private(path: Path) -> bool:
    """Only this user can have written it: owned by the user, writable by no group and no
    other user (a cache that others may write is not read, as ssh treats its keys)."""
    if not hasattr(os, "getuid"):
        return True
    st = os.stat(path)
    return st.st_uid == os.getuid() and not st.st_mode & 0o022


def _prune(folder: Path) -> None:
    """Keep the newest MAX_ENTRIES cache files (a file per library folder and d2gc build), and
    remove what interrupted writers left (parts older than an hour)."""
    for part in folder.glob(".*.tmp"):  # replace_atomically's temporary names
        try:
            if time.time() - part.stat().st_mtime > 3600:
                part.unlink()
        except OSError:
            continue
    entries = []
    for path in folder.glob("*.pickle"):
        try:
            entries.append((path.stat().st_mtime_ns, path))
        except OSError:
            continue
    for _, path in sorted(entries, reverse=True)[MAX_ENTRIES:]:
        try:
            path.unlink()
        except OSError:
            pass


def _pickled(stored: dict) -> bytes:
    buffer = io.BytesIO()
    pickler = pickle.Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL)
    pickler.dispatch_table = {**copyreg.dispatch_table, **_constructor_reducers()}
    pickler.dump(stored)
    return buffer.getvalue()


def _constructor_reducers() -> dict:
    """The syntax tree's frozen dataclasses pickled as a call of their constructor with their
    fields: read back, each node is built by its ``__init__`` in one call, where the default
    (an empty object, then a Python-level ``__setstate__``) takes twice as long."""
    from d2gc.diagnostics.record import Location
    from d2gc.inputs.source import Span
    from d2gc.lang import ast

    classes = [c for c in vars(ast).values() if isinstance(c, type) and c.__module__ == ast.__name__]
    reducers = {}
    for cls in [*classes, Span, Location]:
        if dataclasses.is_dataclass(cls) and all(f.init for f in dataclasses.fields(cls)):
            names = tuple(f.name for f in dataclasses.fields(cls))
            reducers[cls] = lambda obj, names=names: (type(obj), tuple([getattr(obj, n) for n in names]))
    return reducers


class _RestrictedUnpickler(pickle.Unpickler):
    """Builds the cached classes and nothing else: no function, no other class can be named."""

    def find_class(self, module: str, name: str):
        if module in _ALLOWED_MODULES and not name.startswith("_"):
            found = getattr(sys.modules.get(module) or __import__(module, fromlist=[name]), name, None)
            if isinstance(found, type) and found.__module__ == module:  # defined there, not imported
                return found
        raise pickle.UnpicklingError(f"a library cache file may not name {module}.{name}")
