"""Reading untrusted files: regular files only, within a size limit, each read once.

A design folder, a library folder or a pull request may hold anything a file system can:
links to ``/proc/self/environ`` or a credentials file, named pipes that block a reader
forever, devices that never end. :func:`read_file` opens a path only after ``stat`` shows a
regular file outside the system's pseudo-file systems, checks the size before reading and
reads at most the limit. :func:`scan_folder` lists a folder's files of some suffixes without
following links out of it. The bytes read are remembered (up to a total budget), so that the
excerpt a diagnostic shows comes from the bytes that were parsed, never from a file opened
again by a name that may now mean something else.
"""

from __future__ import annotations

import os
import stat
import threading
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path, PurePath
from typing import Iterable

#: folders of the kernel's pseudo-files and devices: nothing a design or program can be
PSEUDO_ROOTS = ("/proc", "/sys", "/dev")
#: bytes of files read kept for excerpts (oldest forgotten first)
RECALL_BUDGET = 64 * 1024 * 1024


class FileRefused(Exception):
    """A file d2gc will not read or write; ``code`` is the diagnostic code to report."""

    def __init__(self, code: str, message: str, path: str | os.PathLike, **ctx):
        super().__init__(message)
        self.code, self.message, self.path, self.ctx = code, message, os.fspath(path), ctx


def _pseudo_devices() -> frozenset[int]:
    """The file systems mounted at PSEUDO_ROOTS; not the root's (where /dev is a plain folder of
    the root file system, as in some chroots, its device says nothing)."""
    devices = set()
    for root in PSEUDO_ROOTS:
        try:
            devices.add(os.stat(root).st_dev)
        except OSError:
            continue
    try:
        devices.discard(os.stat("/").st_dev)
    except OSError:
        pass
    return frozenset(devices)


_PSEUDO_DEVICES = _pseudo_devices()


def is_pseudo_file(path: str | os.PathLike, st: os.stat_result | None = None, *, real: str | None = None) -> bool:
    """True for what lies in /proc, /sys or /dev (by resolved path or by file system); ``real`` is
    ``os.path.realpath(path)`` when the caller has it already."""
    real = os.path.realpath(path) if real is None else real
    if any(real == root or real.startswith(root + "/") for root in PSEUDO_ROOTS):
        return True
    return st is not None and st.st_dev in _PSEUDO_DEVICES


def check_regular(path: str | os.PathLike, st: os.stat_result, real: str | None = None) -> None:
    """Refuse a folder, a named pipe, a socket, a device or a pseudo-file (``real``: the resolved
    path when the caller has it already)."""
    if stat.S_ISDIR(st.st_mode):
        raise FileRefused("file-unreadable", f"{os.fspath(path)} is a folder, not a file", path)
    if not stat.S_ISREG(st.st_mode):
        raise FileRefused("file-unreadable", f"{os.fspath(path)} is not a regular file ({_kind(st)}); "
                          "d2gc reads regular files only", path, kind=_kind(st))
    if is_pseudo_file(path, st, real=real):
        raise FileRefused("file-unreadable", f"{os.fspath(path)} is a system file (in "
                          f"{' or '.join(PSEUDO_ROOTS)}); d2gc does not read those", path, kind="system file")


def _kind(st: os.stat_result) -> str:
    for test, name in ((stat.S_ISFIFO, "a named pipe"), (stat.S_ISSOCK, "a socket"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device")):
        if test(st.st_mode):
            return name
    return "not a plain file"


def read_file(path: str | os.PathLike, limit: int) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes, or :class:`FileRefused`."""
    try:
        before = os.stat(path)
        # resolved once: the file opened is the one stat'ed (its identity is compared after the
        # open), so its resolved path is the one the checks and the recalled bytes need
        real = os.path.realpath(path)
        check_regular(path, before, real)
        _check_size(path, before.st_size, limit)
        # O_NONBLOCK: a file swapped for a pipe after the stat must not block the open
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0))
    except FileRefused:
        raise
    except (FileNotFoundError, NotADirectoryError):
        raise FileRefused("file-not-found", f"no such file: {os.fspath(path)}", path) from None
    except (OSError, ValueError) as exc:  # ValueError: a NUL in the name
        raise FileRefused("file-unreadable", f"cannot read {os.fspath(path)}: "
                          f"{getattr(exc, 'strerror', None) or exc}", path) from None
    try:
        return _read_open(fd, path, before, limit, real)
    finally:
        os.close(fd)


def _read_open(fd: int, path, before: os.stat_result, limit: int, real: str) -> bytes:
    st = os.fstat(fd)
    if (st.st_dev, st.st_ino) != (before.st_dev, before.st_ino):
        raise FileRefused("file-unreadable", f"{os.fspath(path)} changed while it was opened", path)
    check_regular(path, st, real)
    chunks, size = [], 0
    try:
        while size <= limit:
            chunk = os.read(fd, min(1 << 20, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        raise FileRefused("file-unreadable", f"cannot read {os.fspath(path)}: {exc.strerror or exc}", path) from None
    _check_size(path, size, limit)  # a file that grew after its stat
    data = b"".join(chunks)
    remember(path, data, real)
    return data


def _check_size(path, size: int, limit: int) -> None:
    if size > limit:
        raise FileRefused("file-too-large", f"{os.fspath(path)} has {size} bytes; at most {limit} are read",
                          path, value=size, max=limit, unit="bytes")


# --- the bytes read, for excerpts --------------------------------------------------------------

_RECALLED: OrderedDict[str, bytes] = OrderedDict()
_recalled_bytes = 0
#: held while the record and its byte count change together: threads read files at once (an
#: update of the count by one, interleaved with another's, would be lost, and the record
#: emptied below a count that says it is not)
_RECALLING = threading.Lock()


def remember(path: str | os.PathLike, data: bytes, real: str | None = None) -> None:
    """Keep the bytes read from ``path`` (resolved: ``real``) for :func:`recall`, within
    :data:`RECALL_BUDGET`."""
    global _recalled_bytes
    key = os.path.realpath(path) if real is None else real
    with _RECALLING:
        old = _RECALLED.pop(key, None)
        _recalled_bytes -= len(old) if old is not None else 0
        if len(data) > RECALL_BUDGET:
            return
        _RECALLED[key] = data
        _recalled_bytes += len(data)
        while _recalled_bytes > RECALL_BUDGET:
            _, dropped = _RECALLED.popitem(last=False)
            _recalled_bytes -= len(dropped)


def recall(path: str | os.PathLike) -> bytes | None:
    """The bytes this process last read from ``path``, if still kept; never reads the file."""
    try:
        return _RECALLED.get(os.path.realpath(path))
    except (OSError, ValueError):
        return None


# --- scanning folders --------------------------------------------------------------------------

@dataclass(frozen=True)
class Scan:
    """A folder's files of the wanted suffixes, and those refused (as :class:`FileRefused`)."""

    files: tuple[Path, ...]
    refused: tuple[FileRefused, ...]


def scan_folder(root: str | os.PathLike, suffixes: Iterable[str]) -> Scan:
    """Every file under ``root`` whose suffix is one of ``suffixes`` (case-insensitively), in
    sorted order. Links to folders are not followed (no loops, no escape); a link to a file is
    kept only when it resolves inside ``root`` to a regular file; named pipes, sockets and
    devices with a wanted suffix are refused, never opened."""
    wanted = tuple(s.lower() for s in suffixes)
    real_root = os.path.realpath(root)
    files, refused = [], []
    pending = [os.fspath(root)]
    while pending:
        folder = pending.pop()
        try:
            entries = sorted(os.scandir(folder), key=lambda e: e.name)
        except OSError:
            continue  # an unreadable sub-folder holds nothing d2gc can read
        for entry in entries:
            if _is_folder(entry):
                pending.append(entry.path)
            elif PurePath(entry.name).suffix.lower() in wanted:
                problem = _scanned_problem(entry, real_root)
                (refused if problem else files).append(problem or Path(entry.path))
    files.sort(key=lambda p: p.parts)
    refused.sort(key=lambda r: r.path)
    return Scan(tuple(files), tuple(refused))


def _is_folder(entry: os.DirEntry) -> bool:
    try:
        return entry.is_dir(follow_symlinks=False)
    except OSError:
        return False


def _scanned_problem(entry: os.DirEntry, real_root: str) -> FileRefused | None:
    if entry.is_symlink():
        target = os.path.realpath(entry.path)
        if not (target == real_root or target.startswith(real_root.rstrip("/") + "/")):
            return FileRefused("file-link-refused", f"{entry.path} is a link to {target}, outside the folder "
                               "being read; links in scanned folders must stay inside it", entry.path, target=target)
    try:
        check_regular(entry.path, os.stat(entry.path))
    except FileRefused as refusal:
        return refusal
    except OSError as exc:
        missing = isinstance(exc, FileNotFoundError)  # a dangling link, or a file gone since the listing
        return FileRefused("file-not-found" if missing else "file-unreadable",
                           f"{entry.path} is a link to a missing file" if missing and entry.is_symlink()
                           else f"cannot read {entry.path}: {exc.strerror or exc}", entry.path)
    return None
