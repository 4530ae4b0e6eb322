"""Many designs over the cores (``d2gc compile --jobs N``), with a serial run's output.

The first design is compiled in this process: that loads the compiler, the library (parsed or
read from its cache) and the writers. The other designs then go, one at a time, to worker
processes forked from this one, which start with all of that loaded and cost no start-up of
their own. Their outcomes come back in the order of the command line and are reported only
once all are in, so the report, the files and the exit code are those of a serial run: each
design writes its own subfolder, and a compile keeps nothing between designs that changes an
output (its caches are keyed by what they hold).

Workers are forked where fork is the platform's own default and safe (Linux); elsewhere, and
for a design read from standard input, the designs run one after another in this process.
"""

from __future__ import annotations

import gc
import os
import signal
import sys
from typing import Callable, Iterator, Sequence, TypeVar

Item = TypeVar("Item")
Result = TypeVar("Result")

#: (function, items) of the map in progress: the forked workers inherit it with the process
_TASK: tuple[Callable, Sequence] | None = None


def available_cores() -> int:
    """The cores this process may run on (its CPU affinity, where the system tells it)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def can_fork() -> bool:
    import multiprocessing

    return sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods()


def ordered_map(function: Callable[[Item], Result], items: Sequence[Item], workers: int) -> Iterator[Result]:
    """``function(item)`` of every item, in the items' order: the first in this process, the
    others on up to ``workers`` forked processes (in this process when ``workers`` is 1, when
    fewer than two remain, or where fork is not used)."""
    if not items:
        return
    yield function(items[0])
    rest = items[1:]
    if len(rest) >= 2:
        # What the first item loaded (the compiler, the library) lives as long as the process:
        # frozen (after a collection, so that no garbage is kept), the cyclic collector never
        # walks it again, and forked workers leave its memory pages shared instead of touching them.
        gc.collect()
        gc.freeze()
    if workers <= 1 or len(rest) < 2 or not can_fork():
        for item in rest:
            yield function(item)
        return
    import multiprocessing

    global _TASK
    _TASK = (function, rest)
    try:
        with multiprocessing.get_context("fork").Pool(min(workers, len(rest)), initializer=_quiet_worker) as pool:
            yield from pool.imap(_run_one, range(len(rest)))
    finally:
        _TASK = None


def _quiet_worker() -> None:
    """Ctrl-C is this process's to handle: it stops the pool, whose workers then end without a
    traceback each."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_one(index: int):
    function, items = _TASK
    return function(items[index])
