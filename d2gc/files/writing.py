"""Writing output files: inside the output folder, never over an input, never half written.

Every file d2gc writes goes through :func:`write_file` with the folder it must stay inside
(``-o``, or the folder of an output file named outright). The target is refused when its
name is not a plain file name, when it resolves outside that folder (``..``, a link to a
folder elsewhere), when it is one of the run's inputs, or when it is a device, a pipe, a
folder or a link: each is :class:`~d2gc.files.reading.FileRefused` with the code the
caller reports. Files are written to a temporary file in the target's folder, flushed, then
renamed over the target, so a reader sees the old file or the new one, never a part. A new
file gets mode 0644 less the umask (not 0666 less it: under a umask of 0 that would let every
user of a shared CI machine rewrite a pattern between its writing and its use); a replaced
file keeps its read and write bits (see :func:`output_mode`).
"""

from __future__ import annotations

import os
import secrets
import stat
import unicodedata
from pathlib import Path
from typing import Iterable

from d2gc.files.reading import FileRefused, is_pseudo_file

#: the mode of a new output file, less what the umask removes
OUTPUT_MODE = 0o644
#: the longest output file or folder name, in UTF-8 bytes (file systems allow 255)
NAME_MAX = 200
#: characters Windows refuses in file names, beside the separators
_RESERVED = set('<>:"|?*\\/')
_RESERVED_TO_UNDERSCORE = str.maketrans({ch: "_" for ch in _RESERVED})


def safe_name(text: str, fallback: str = "pattern") -> str:
    """``text`` as one file name: separators, control and reserved characters replaced by
    ``_``, no leading dots or spaces (no ``..``, no hidden files), at most NAME_MAX bytes;
    ``fallback`` when nothing is left."""
    if text.isascii() and text.isprintable():  # no control characters: only the reserved ones to replace
        cleaned = text.translate(_RESERVED_TO_UNDERSCORE) if not _RESERVED.isdisjoint(text) else text
    else:
        cleaned = "".join("_" if ch in _RESERVED or unicodedata.category(ch)[0] == "C" else ch for ch in text)
    cleaned = cleaned.lstrip(". ").rstrip(". ")
    while len(cleaned.encode("utf-8")) > NAME_MAX:
        cleaned = cleaned[:-1]
    return cleaned or fallback


def inside(path: str | os.PathLike, folder: str | os.PathLike) -> bool:
    """True when ``path`` resolves (links followed) to ``folder`` or below it."""
    real, root = os.path.realpath(path), os.path.realpath(folder)
    return real == root or real.startswith(root.rstrip(os.sep) + os.sep)


class Protected:
    """Input files no output may replace, known by inode, so that a hard link or another
    spelling of an input's path is that input too. Built once for a run (its files are stat'ed
    on the first lookup, once); :meth:`plus` adds a design's own files without copying the
    run's, so a batch of n designs costs n lookups, not n squared comparisons."""

    def __init__(self, paths: Iterable[str | os.PathLike] = (), parent: "Protected | None" = None):
        self.paths = tuple(os.fspath(p) for p in paths)
        self.parent = parent
        self._by_identity: dict[tuple[int, int], str] | None = None

    def plus(self, paths: Iterable[str | os.PathLike]) -> "Protected":
        return Protected(paths, self)

    def __iter__(self):
        if self.parent is not None:
            yield from self.parent
        yield from self.paths

    def _identities(self) -> dict[tuple[int, int], str]:
        if self._by_identity is None:
            self._by_identity = {}
            for path in self.paths:
                try:
                    st = os.stat(path)
                except (OSError, ValueError):
                    continue  # an input that is not there cannot be replaced
                self._by_identity.setdefault((st.st_dev, st.st_ino), path)
        return self._by_identity

    def match(self, target: str | os.PathLike) -> str | None:
        """The input ``target`` is (links followed), or None; a missing target is none."""
        try:
            st = os.stat(target)
        except (OSError, ValueError):
            return None
        node: Protected | None = self
        while node is not None:
            found = node._identities().get((st.st_dev, st.st_ino))
            if found is not None:
                return found
            node = node.parent
        return None


def protected(inputs: "Iterable[str | os.PathLike] | Protected") -> Protected:
    return inputs if isinstance(inputs, Protected) else Protected(inputs)


def check_target(target: str | os.PathLike, folder: str | os.PathLike,
                 inputs: Iterable[str | os.PathLike] | Protected = (), *, named_by_user: bool = False) -> None:
    """Refuse a target outside ``folder``, over an input, through a link, or onto a non-file;
    and, unless the person running d2gc typed it (``-o FILE``), a name that is not plain."""
    target = os.fspath(target)
    if not named_by_user and os.path.basename(target) != safe_name(os.path.basename(target), ""):
        raise FileRefused("output-path-refused", f"{target}: {os.path.basename(target)!r} is not a plain "
                          "file name", target)
    if not inside(target, folder):
        raise FileRefused("output-path-refused", f"{target} lies outside the output folder "
                          f"{os.fspath(folder)}", target, folder=os.fspath(folder))
    _check_folders(Path(target).parent, Path(folder))
    given = protected(inputs).match(target)
    if given is not None:
        raise FileRefused("output-overwrites-input", f"refusing to overwrite the input file {given}",
                          target, input=given)
    _check_existing(target)


def _check_folders(parent: Path, folder: Path) -> None:
    """No folder between the output folder and the target may be a link: a link swapped in
    would carry the file elsewhere."""
    current = parent
    while current != folder and current.is_relative_to(folder):
        if current.is_symlink():
            raise FileRefused("output-path-refused", f"{current} is a link; outputs are not written through "
                              "linked folders", current)
        current = current.parent


def _check_existing(target: str) -> None:
    try:
        st = os.lstat(target)
    except (FileNotFoundError, NotADirectoryError):
        return
    except (OSError, ValueError) as exc:
        raise FileRefused("output-write-failed", f"cannot write {target}: {getattr(exc, 'strerror', None) or exc}",
                          target) from None
    if stat.S_ISLNK(st.st_mode):
        raise FileRefused("output-path-refused", f"{target} is a link; d2gc does not write through it", target)
    if stat.S_ISDIR(st.st_mode):
        raise FileRefused("output-path-refused", f"{target} is a folder, not a file", target)
    if not stat.S_ISREG(st.st_mode) or is_pseudo_file(target, st):
        raise FileRefused("output-path-refused", f"{target} is not a regular file (a device, pipe or socket); "
                          "d2gc replaces regular files only", target)


def write_file(target: str | os.PathLike, data: bytes, *, folder: str | os.PathLike,
               inputs: Iterable[str | os.PathLike] | Protected = (), named_by_user: bool = False) -> Path:
    """Write ``data`` to ``target`` inside ``folder`` (created as needed), atomically, mode
    0644; :class:`FileRefused` when :func:`check_target` refuses it or the system fails."""
    target, folder, inputs = Path(target), Path(folder), protected(inputs)
    check_target(target, folder, inputs, named_by_user=named_by_user)
    try:
        if not target.parent.is_dir():
            target.parent.mkdir(parents=True, exist_ok=True)
            check_target(target, folder, inputs, named_by_user=named_by_user)  # a link may have raced the mkdir
        replace_atomically(target, data, mode=output_mode(target))
    except OSError as exc:
        raise FileRefused("output-write-failed", f"cannot write {target}: {exc.strerror or exc}", target) from None
    return target


def output_mode(target: Path) -> int:
    """A new file's mode: 0644 less the umask. A file replaced keeps its read and write bits
    (a report kept private stays 0600), never execute or set-id bits."""
    try:
        return stat.S_IMODE(os.lstat(target).st_mode) & 0o666
    except OSError:
        return OUTPUT_MODE & ~_umask()


def replace_atomically(target: Path, data: bytes, *, mode: int, durable: bool = True) -> None:
    """Write ``data`` beside ``target`` under a name no other writer picks, then rename it over
    ``target``: a reader sees the old file or the new one, never a part. ``durable`` syncs the
    bytes to disk before the rename (outputs); a cache that can be rebuilt skips it. No checks
    of the target: callers check first (:func:`write_file`)."""
    fd, tmp = _create_temporary(target)
    try:
        try:
            os.fchmod(fd, mode)
            _write_all(fd, data)
            if durable:
                os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _write_all(fd: int, data: bytes) -> None:
    """All of ``data`` to ``fd`` (a write may take only part of it), unbuffered: one system call
    for a pattern's file."""
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _create_temporary(target: Path) -> tuple[int, Path]:
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
    while True:
        tmp = target.parent / f".{target.name[:NAME_MAX]}.{secrets.token_hex(4)}.tmp"
        try:
            return os.open(tmp, flags, 0o600), tmp
        except FileExistsError:
            continue
