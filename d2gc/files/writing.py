"""Writing output files: inside the output folder, never over an input, never half written.

Every file d2gc writes goes through :func:`write_file` with the folder it must stay inside
(``-o``, or the folder of an output file named outright). The target is refused when its
name is not a plain file name, when it resolves outside that folder (``..``, a link to a
folder elsewhere), when it is one of the run's inputs, or when it is a device, a pipe, a
folder or a link: each is :class:`~d2gc.files.reading.FileRefused` with the code the
caller reports. Files are written to a temporary file in the target's folder, then renamed
over the target, so a reader sees the old file or the new one, never a part. By default the
bytes are also synced to disk before the rename (``durable``), so that a file the user made
survives a power cut whole; a build output that a compile makes again (``d2gc compile``'s
files, :func:`d2gc.pattern.emit.write_outputs`) skips that unless asked, as compilers do. A new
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
from typing import Any, Iterable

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
    return _within(os.path.realpath(path), os.path.realpath(folder))


def _within(real: str, root: str) -> bool:
    """``inside`` for paths resolved already."""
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
            for path in dict.fromkeys(self.paths):  # a path named twice (--body and the body beside) once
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
        return self.match_stat(st)

    def match_stat(self, st: os.stat_result) -> str | None:
        """The input that is the file ``st`` describes, or None."""
        node: Protected | None = self
        while node is not None:
            found = node._identities().get((st.st_dev, st.st_ino))
            if found is not None:
                return found
            node = node.parent
        return None


def protected(inputs: "Iterable[str | os.PathLike] | Protected") -> Protected:
    return inputs if isinstance(inputs, Protected) else Protected(inputs)


#: what :func:`_look` gives when it did not ``lstat`` the target
_NOT_LOOKED = object()


def check_target(target: str | os.PathLike, folder: str | os.PathLike,
                 inputs: Iterable[str | os.PathLike] | Protected = (), *,
                 named_by_user: bool = False, real_folder: str | None = None,
                 looked: Any = _NOT_LOOKED) -> os.stat_result | None:
    """Refuse a target outside ``folder``, over an input, through a link, or onto a non-file;
    and, unless the person running d2gc typed it (``-o FILE``), a name that is not plain.
    Returns the target's ``lstat`` (a regular file's), or None when nothing is there yet.
    A caller writing several files into one folder passes ``real_folder``, the folder's
    ``os.path.realpath``, so that it is resolved once, and ``looked``, the target's ``lstat``
    when it has just taken it (None: nothing was there; see :func:`look_at`)."""
    target = os.fspath(target)
    name = os.path.basename(target)
    if not named_by_user and name != safe_name(name, ""):
        raise FileRefused("output-path-refused", f"{target}: {name!r} is not a plain file name", target)
    if real_folder is None:
        real_folder = os.path.realpath(folder)
    st, real, folders_checked = _look(target, folder, real_folder, looked)
    if not _within(real, real_folder):
        raise FileRefused("output-path-refused", f"{target} lies outside the output folder "
                          f"{os.fspath(folder)}", target, folder=os.fspath(folder))
    if not folders_checked:
        _check_folders(target, folder)
    return _check_existing(target, real, protected(inputs), st)


def look_at(target: str | os.PathLike) -> os.stat_result | None:
    """The target's ``lstat``, None when nothing is there; OSError when it cannot be looked at."""
    try:
        return os.lstat(target)
    except (FileNotFoundError, NotADirectoryError):
        return None


def _look(target: str, folder: str | os.PathLike, real_folder: str, looked: Any = _NOT_LOOKED
          ) -> tuple[Any, str, bool]:
    """The target's ``lstat`` (None when nothing is there, _NOT_LOOKED when not taken), its
    resolved path, and whether the folders between ``folder`` and the target are known to be no
    links. A target below the folder (no ``..`` on the way) whose folders on the way are no links
    and which is no link itself resolves to the folder's resolved path and the names on the way:
    the folder need not be resolved again (``os.path.realpath`` looks at each folder above it)."""
    name = os.path.basename(target)
    if name in ("", ".", ".."):
        return _NOT_LOOKED, os.path.realpath(target), False
    between = _folders_between(target, os.fspath(folder))
    if between is None:
        return _NOT_LOOKED, os.path.realpath(target), False
    if between and any(map(_is_link, between)):  # the slow way, for its messages
        return _NOT_LOOKED, os.path.realpath(target), False
    try:
        st = os.lstat(target) if looked is _NOT_LOOKED else looked
    except (FileNotFoundError, NotADirectoryError):
        st = None
    except (OSError, ValueError):  # _check_existing looks again and reports it
        return _NOT_LOOKED, os.path.realpath(target), True
    if st is not None and stat.S_ISLNK(st.st_mode):
        return st, os.path.realpath(target), True
    # the names from the folder down: the last folder on the way, then the target's name
    tail = os.path.join(between[-1][len(os.fspath(folder).rstrip(os.sep)) + 1:], name) if between else name
    return st, os.path.join(real_folder, tail), True


def _folders_between(target: str, folder: str) -> list[str] | None:
    """The folders from ``folder`` (excluded) down to the target's own folder, outermost first,
    when the target's path is ``folder`` followed by plain names; None when it is not (``..``,
    ``.``, another spelling of the folder): its real path is then looked up."""
    parent = os.path.dirname(target)
    if parent == folder:
        return []
    prefix = folder.rstrip(os.sep) + os.sep if folder not in ("", ".") else ""
    if not prefix or not parent.startswith(prefix):
        return None
    names = parent[len(prefix):].split(os.sep)
    if any(part in ("", ".", "..") for part in names):
        return None
    return [prefix + os.sep.join(names[:k + 1]) for k in range(len(names))]


def _is_link(path: str) -> bool:
    """``Path(path).is_symlink()``: False for what cannot be looked at."""
    try:
        return stat.S_ISLNK(os.lstat(path).st_mode)
    except (OSError, ValueError):
        return False


def _check_folders(target: str, folder: str | os.PathLike) -> None:
    """No folder between the output folder and the target may be a link: a link swapped in
    would carry the file elsewhere."""
    if os.path.dirname(target) == os.fspath(folder):  # the target sits in the folder: none between
        return
    folder = Path(folder)
    current = Path(target).parent
    while current != folder and current.is_relative_to(folder):
        if current.is_symlink():
            raise FileRefused("output-path-refused", f"{current} is a link; outputs are not written through "
                              "linked folders", current)
        current = current.parent


def _check_existing(target: str, real: str, inputs: Protected, st: Any = _NOT_LOOKED) -> os.stat_result | None:
    """What is at ``target`` (``real``: its resolved path; ``st``: its ``lstat`` when taken
    already) may be replaced: nothing, or a regular file that is none of the ``inputs``. One
    ``lstat`` tells both for a file (not a link, its identity is what ``os.stat`` gives); a link
    is followed to tell whether it is an input."""
    if st is _NOT_LOOKED:
        try:
            st = os.lstat(target)
        except (FileNotFoundError, NotADirectoryError):
            return None  # nothing there (no input either)
        except (OSError, ValueError) as exc:
            raise FileRefused("output-write-failed", f"cannot write {target}: "
                              f"{getattr(exc, 'strerror', None) or exc}", target) from None
    if st is None:
        return None
    linked = stat.S_ISLNK(st.st_mode)
    given = inputs.match(target) if linked else inputs.match_stat(st)
    if given is not None:
        raise FileRefused("output-overwrites-input", f"refusing to overwrite the input file {given}",
                          target, input=given)
    if linked:
        raise FileRefused("output-path-refused", f"{target} is a link; d2gc does not write through it", target)
    if stat.S_ISDIR(st.st_mode):
        raise FileRefused("output-path-refused", f"{target} is a folder, not a file", target)
    if not stat.S_ISREG(st.st_mode) or is_pseudo_file(target, st, real=real):
        raise FileRefused("output-path-refused", f"{target} is not a regular file (a device, pipe or socket); "
                          "d2gc replaces regular files only", target)
    return st


def write_file(target: str | os.PathLike, data: bytes, *, folder: str | os.PathLike,
               inputs: Iterable[str | os.PathLike] | Protected = (), named_by_user: bool = False,
               durable: bool = True, real_folder: str | None = None, looked: Any = _NOT_LOOKED) -> Path:
    """Write ``data`` to ``target`` inside ``folder`` (created as needed), atomically, mode
    0644; :class:`FileRefused` when :func:`check_target` refuses it or the system fails.
    ``durable``: synced to disk before it replaces the target (see :func:`replace_atomically`);
    ``real_folder`` and ``looked``: what the caller knows already (see :func:`check_target`)."""
    # as a Path spells them (the messages and the returned path do); strings from here on
    path, folder, inputs = _as_path(target), _as_path(folder), protected(inputs)
    target = os.fspath(path)
    existing = check_target(target, folder, inputs, named_by_user=named_by_user, real_folder=real_folder,
                            looked=looked)
    try:
        try:
            replace_atomically(target, data, mode=_mode_for(existing), durable=durable)
        except (FileNotFoundError, NotADirectoryError):  # no folder there yet (or a file in its place)
            os.makedirs(os.path.dirname(target) or ".", exist_ok=True)
            existing = check_target(target, folder, inputs, named_by_user=named_by_user,  # a link may have raced
                                    real_folder=real_folder)
            replace_atomically(target, data, mode=_mode_for(existing), durable=durable)
    except OSError as exc:
        raise FileRefused("output-write-failed", f"cannot write {target}: {exc.strerror or exc}", target) from None
    return path


#: the concrete Path class here (PosixPath or WindowsPath)
_PATH_TYPE = type(Path())


def _as_path(path: str | os.PathLike) -> Path:
    """``Path(path)``, without making a new one of a Path already."""
    return path if type(path) is _PATH_TYPE else Path(path)


def output_mode(target: str | os.PathLike) -> int:
    """A new file's mode: 0644 less the umask. A file replaced keeps its read and write bits
    (a report kept private stays 0600), never execute or set-id bits."""
    try:
        return _mode_for(os.lstat(target))
    except OSError:
        return _mode_for(None)


def _mode_for(existing: os.stat_result | None) -> int:
    """:func:`output_mode` of a target whose ``lstat`` is ``existing`` (None: no file there)."""
    if existing is None:
        return OUTPUT_MODE & ~_umask()
    return stat.S_IMODE(existing.st_mode) & 0o666


def replace_atomically(target: str | os.PathLike, data: bytes, *, mode: int, durable: bool = True) -> None:
    """Write ``data`` beside ``target`` under a name no other writer picks, then rename it over
    ``target``: a reader sees the old file or the new one, never a part. ``durable`` syncs the
    bytes to disk before the rename, so that after a crash the target holds the old bytes or the
    new ones, never an empty or partial file (files the user made: designs, bodies, reports);
    what can be made again skips it (the library cache; compile outputs unless asked). No
    checks of the target: callers check first (:func:`write_file`)."""
    target = os.fspath(target)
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
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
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


_TEMPORARY_FLAGS = (os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
                    | getattr(os, "O_CLOEXEC", 0))


def _create_temporary(target: str) -> tuple[int, str]:
    folder, name = os.path.split(target)
    while True:
        tmp = os.path.join(folder, f".{name[:NAME_MAX]}.{secrets.token_hex(4)}.tmp")
        try:
            return os.open(tmp, _TEMPORARY_FLAGS, 0o600), tmp
        except FileExistsError:
            continue
