"""Many designs over the cores (``d2gc compile --jobs N``), with a serial run's output.

The first design is compiled in this process: that loads the compiler, the library (parsed or
read from its cache) and the writers. For the others this process forks up to N - 1 workers,
which start with all of that loaded, and goes on compiling designs itself beside them instead
of waiting: each process takes the next design from one shared queue (a pipe of item numbers,
read four bytes at a time), so a slow design holds up one process only. A worker writes each
outcome (pickled, framed by its item number) into an in-memory file of its own as soon as it
has it, so it never waits for this process to read; this process takes them between its own
designs and hands the outcomes on in the order of the command line. The report is made only
once all are in, so the report, the files and the exit code are those of a serial run: each
design writes its own subfolder, and a compile keeps nothing between designs that changes an
output (its caches are keyed by what they hold).

A worker costs CPU time of its own: the memory pages it writes are copied at the fork, and it
fills its memoised caches again (about 40 ms over a batch of the corpus's designs). So a batch
too short to give each process :data:`MIN_SHARE` designs runs on fewer processes, and without
``--jobs`` a batch runs in this process until what is left would take
:data:`SERIAL_BELOW_S` or more at the pace so far: the workers start then, for the rest. Workers
are forked on Linux only (where fork is the default and safe); elsewhere, and for a design read
from standard input, the designs run one after another in this process.
"""

from __future__ import annotations

import gc
import os
import pickle
import select
import signal
import struct
import sys
import time
import traceback
from typing import Callable, Iterator, Sequence, TypeVar

Item = TypeVar("Item")
Result = TypeVar("Result")

#: a worker is forked only where every process gets at least this many of the items left
MIN_SHARE = 3
#: without --jobs, the items run in this process while those left would take less than this
#: (seconds of CPU time, at the pace so far): a worker would save less than half of it
SERIAL_BELOW_S = 1.0
_TICKET = struct.Struct("=I")  # one entry of the queue: the number of a chunk of items
_FRAME = struct.Struct("=IIB")  # a worker's answer: item number, payload length, 1 = result / 0 = exception
_NOTE = struct.Struct("=Q")  # where a worker's file of answers ends, after an answer
_RESULT, _RAISED = 1, 0
_READ_SIZE = 1 << 16
_PIPE_MINIMUM = 4096  # a pipe holds at least a page (Linux gives a user past its pipe quota no more)


def available_cores() -> int:
    """The cores this process may run on (its CPU affinity, where the system tells it)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def can_fork() -> bool:
    return sys.platform.startswith("linux") and hasattr(os, "fork") and hasattr(os, "memfd_create")


def processes_for(count: int, workers: int) -> int:
    """How many processes share ``count`` items (this one included): at most ``workers``, and
    only as many as get :data:`MIN_SHARE` items each."""
    return max(1, min(workers, count // MIN_SHARE))


def ordered_map(function: Callable[[Item], Result], items: Sequence[Item], workers: int, *,
                serial_below_s: float = 0.0) -> Iterator[Result]:
    """``function(item)`` of every item, in the items' order: the first in this process, the
    others shared between this process and up to ``workers - 1`` forked ones (all in this
    process when ``workers`` is 1, when the items are too few to share, or where fork is not
    used). An exception raised for an item is raised here when that item's turn comes.

    ``serial_below_s``: the items go on in this process, one after another, as long as those
    left would take less than this many seconds at the pace of those done so far (the first
    item, which loads everything, not counted); the workers start once more is left."""
    if not items:
        return
    yield function(items[0])
    if len(items) > 2:
        _freeze_survivors()
    done = 1
    if serial_below_s > 0 and workers > 1:
        pace = _Pace()
        while done < len(items) and not pace.predicts(len(items) - done, serial_below_s):
            yield pace.timed(function, items[done])
            done += 1
        if pace.count and done < len(items):
            _freeze_survivors()  # what the serial items left cached, shared with the workers too
    rest = items[done:]
    processes = processes_for(len(rest), workers) if can_fork() else 1
    if processes <= 1:
        for item in rest:
            yield function(item)
        return
    yield from _Shared(function, rest, processes - 1).results()


class _Pace:
    """The CPU time the items run in this process took, for a forecast of the rest (CPU time:
    the work itself, which a busy machine does not make look longer)."""

    def __init__(self):
        self.count, self.spent = 0, 0.0

    def timed(self, function: Callable, item):
        started = time.process_time()
        try:
            return function(item)
        finally:
            self.count += 1
            self.spent += time.process_time() - started

    def predicts(self, left: int, seconds: float) -> bool:
        """Whether ``left`` more items would take at least ``seconds`` at this pace."""
        return self.count > 0 and self.spent / self.count * left >= seconds


def _freeze_survivors() -> None:
    """What the first items loaded (the compiler, the library) lives as long as the process:
    frozen (after a collection, so that no garbage is kept), the cyclic collector never walks it
    again, and forked workers leave its memory pages shared instead of touching them."""
    gc.collect()
    gc.freeze()


class _Answers:
    """One worker's answers: appended to an in-memory file (as many as it has, so a worker never
    waits for this process, busy with a design of its own, to read them), each followed by a
    note on a pipe of where the file ends now (which wakes this process when it waits, and
    reads as closed once the worker has ended)."""

    def __init__(self):
        self.file = os.memfd_create("d2gc-answers", os.MFD_CLOEXEC)
        try:
            self.notes, self.noting = os.pipe()
        except OSError:
            os.close(self.file)
            raise
        self.read_to = 0  # the answers before this offset were taken

    def close_for_worker(self) -> None:
        os.close(self.notes)

    def close_for_parent(self) -> None:
        os.close(self.noting)
        os.set_blocking(self.notes, False)

    def send(self, frame: bytes) -> None:  # in the worker
        _write_all(self.file, frame)
        _write_all(self.noting, _NOTE.pack(os.lseek(self.file, 0, os.SEEK_CUR)))

    def take(self) -> tuple[list[tuple[int, int, bytes]], bool]:
        """(the answers written since the last take, whether the worker has ended)."""
        written, ended = self.read_to, False
        while True:
            try:
                data = os.read(self.notes, _READ_SIZE)
            except BlockingIOError:
                break
            if not data:
                ended = True
                break
            written = _NOTE.unpack_from(data, len(data) - _NOTE.size)[0]  # notes are whole: 8-byte writes
        answers = []
        if written > self.read_to:
            block = os.pread(self.file, written - self.read_to, self.read_to)
            self.read_to = written
            answers = list(_frames(block))
        return answers, ended

    def close(self) -> None:
        os.close(self.file)
        os.close(self.notes)


def _frames(block: bytes) -> Iterator[tuple[int, int, bytes]]:
    """(item number, kind, pickled answer) of each whole frame of ``block``."""
    at = 0
    while at < len(block):
        index, length, kind = _FRAME.unpack_from(block, at)
        at += _FRAME.size
        yield index, kind, block[at:at + length]
        at += length


class _Shared:
    """One map over this process and ``forks`` forked workers (see the module's docstring)."""

    def __init__(self, function: Callable, items: Sequence, forks: int):
        self.function, self.items = function, items
        self.done: dict[int, tuple[int, object]] = {}  # item number -> (kind, result or exception)
        self.next_out = 0  # the item whose answer is handed on next
        self.queue, self.chunk = _queue(len(items))
        self.running: dict[int, _Answers] = {}  # the workers still running, by their note pipes
        self.pids: list[int] = []
        try:
            for _ in range(forks):
                if not self._fork():
                    break  # no more processes to be had: this process and those forked do it all
        except BaseException:
            self._stop()
            raise

    def results(self) -> Iterator:
        try:
            for index in self._own_items():
                self.done[index] = _answer(self.function, self.items[index])
                self._collect(wait=False)
                yield from self._ready()
            while self.running:
                self._collect(wait=True)
                yield from self._ready()
            if self.next_out < len(self.items):
                raise ChildProcessError("a worker process ended before it sent back every outcome "
                                        "(it was killed, or ran out of memory)")
        finally:
            self._stop()

    def _own_items(self) -> Iterator[int]:
        while (ticket := _next_ticket(self.queue)) is not None:
            yield from _chunk(ticket, self.chunk, len(self.items))

    def _fork(self) -> bool:
        """Start one worker; False where the system gives no process (or file) now."""
        try:
            answers = _Answers()
        except OSError:
            return False
        try:
            pid = os.fork()
        except OSError:
            answers.close_for_parent()
            answers.close()
            return False
        if pid == 0:  # the worker: never returns into the caller's code
            answers.close_for_worker()
            _work(self.function, self.items, self.queue, self.chunk, answers)
        answers.close_for_parent()
        self.pids.append(pid)
        self.running[answers.notes] = answers
        return True

    def _collect(self, wait: bool) -> None:
        """Take what the workers answered (first waiting for a note when ``wait``); a worker
        whose note pipe reads as closed has ended."""
        if wait:
            waiting = select.poll()
            for fd in self.running:
                waiting.register(fd, select.POLLIN)
            waiting.poll()
        for fd, answers in list(self.running.items()):
            taken, ended = answers.take()
            for index, kind, payload in taken:
                self.done[index] = _unpickled(kind, payload)
            if ended:
                answers.close()
                del self.running[fd]

    def _ready(self) -> Iterator:
        """The answers next in the items' order: results yielded, an exception raised."""
        while self.next_out in self.done:
            kind, answer = self.done.pop(self.next_out)
            self.next_out += 1
            if kind == _RAISED:
                raise answer
            yield answer

    def _stop(self) -> None:
        """Collect every worker; those still running when the map did not finish (an exception,
        Ctrl-C, a worker lost) are ended first."""
        if self.queue is not None:
            os.close(self.queue)
            self.queue = None
        finished = self.next_out == len(self.items)
        for answers in self.running.values():
            answers.close()
        self.running.clear()
        for pid in self.pids:
            if not finished:
                try:
                    os.kill(pid, signal.SIGTERM)
                except ProcessLookupError:
                    pass
            try:
                os.waitpid(pid, 0)
            except ChildProcessError:  # collected already (SIGCHLD ignored)
                pass
        self.pids.clear()


def _chunk(ticket: int, size: int, count: int) -> range:
    return range(ticket * size, min((ticket + 1) * size, count))


def _queue(count: int) -> tuple[int, int]:
    """A pipe holding every chunk's number, its writing end closed (so that an empty pipe reads
    as the end), and the chunk size: one item per chunk unless the pipe holds fewer tickets."""
    read_end, write_end = os.pipe()
    try:
        capacity = _widen(write_end, count * _TICKET.size)
        chunk = max(1, -(-count * _TICKET.size // capacity))
        tickets = b"".join(_TICKET.pack(n) for n in range(-(-count // chunk)))
        _write_all(write_end, tickets)
    finally:
        os.close(write_end)
    return read_end, chunk


def _widen(fd: int, wanted: int = 1 << 20) -> int:
    """Make the pipe hold ``wanted`` bytes where the system lets it (Linux, up to its per-pipe
    limit); the bytes it holds."""
    if wanted <= _PIPE_MINIMUM:
        return _PIPE_MINIMUM
    import fcntl

    try:
        return fcntl.fcntl(fd, fcntl.F_SETPIPE_SZ, min(wanted, 1 << 20))
    except (AttributeError, OSError):
        pass
    try:
        return fcntl.fcntl(fd, fcntl.F_GETPIPE_SZ)
    except (AttributeError, OSError):
        return _PIPE_MINIMUM


def _next_ticket(queue: int) -> int | None:
    """The next chunk's number, or None when the queue is empty. Every read takes one whole
    ticket: a pipe read of a few bytes is atomic among the processes sharing it."""
    data = os.read(queue, _TICKET.size)
    return _TICKET.unpack(data)[0] if data else None


def _answer(function: Callable, item) -> tuple[int, object]:
    """(kind, value) for one item: its result, or the exception it raised (raised again in
    this process when the item's turn comes, where a serial run would have raised it)."""
    try:
        return _RESULT, function(item)
    except Exception as exc:  # noqa: BLE001 -- handed on, not swallowed
        return _RAISED, exc


def _pickled(kind: int, value) -> tuple[int, bytes]:
    try:
        payload = pickle.dumps(value, pickle.HIGHEST_PROTOCOL)
        if kind == _RAISED:
            # an exception whose __init__ takes other arguments than its args pickles but does not
            # unpickle: read back here, so that the parent never fails on it out of the items' turn
            pickle.loads(payload)
        return kind, payload
    except Exception:  # noqa: BLE001 -- what does not pickle still reaches the parent, as text
        text = "".join(traceback.format_exception(value)) if kind == _RAISED else repr(value)
        return _RAISED, pickle.dumps(RuntimeError(f"a worker's answer could not be sent back: {text}"))


def _end_worker(signum, frame) -> None:
    raise SystemExit(1)


def _unpickled(kind: int, payload: bytes) -> tuple[int, object]:
    """A worker's answer as it was sent; one that cannot be read back is an error raised at its
    item's turn (not here, before the answers of the items ahead of it are handed on)."""
    try:
        return kind, pickle.loads(payload)
    except Exception as exc:  # noqa: BLE001 -- handed on at the item's turn
        return _RAISED, RuntimeError(f"a worker's answer could not be read back: {type(exc).__name__}: {exc}")


def _work(function: Callable, items: Sequence, queue: int, chunk: int, answers: _Answers) -> None:
    """A forked worker: items from the queue until it is empty, each answer sent as a frame."""
    code = 0
    try:
        # Ctrl-C is the parent's to handle: it ends the workers, which then stop without a traceback each
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        # the parent ends a worker with SIGTERM: it unwinds as a serial run does on Ctrl-C, so that
        # what it was writing (a temporary file beside an output) is removed
        signal.signal(signal.SIGTERM, _end_worker)
        while (ticket := _next_ticket(queue)) is not None:
            for index in _chunk(ticket, chunk, len(items)):
                kind, payload = _pickled(*_answer(function, items[index]))
                answers.send(_FRAME.pack(index, len(payload), kind) + payload)
    except BaseException:  # noqa: BLE001 -- nothing may unwind into the caller's code in a forked copy
        code = 1
    finally:
        os._exit(code)  # no atexit handlers, no flushing of the buffers copied from the parent


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]
