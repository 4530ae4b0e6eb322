"""`d2gc compile --jobs N`: many designs over worker processes give a serial run's files, report
and exit code, byte for byte."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from d2gc.cli import pool

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _designs(tmp_path: Path) -> list[str]:
    """The examples, plus one that fails (a wrong value) and one that is not a design, in between."""
    folder = tmp_path / "designs"
    folder.mkdir()
    names = sorted(p.name for p in EXAMPLES.glob("*.yaml") if p.name != "mean-body.yaml")
    for name in names:
        shutil.copy(EXAMPLES / name, folder / name)
    (folder / "bad.yaml").write_text("design:\n  meta:\n    bottom: NoSuchSkirt\n", encoding="utf-8")
    (folder / "not-a-design.yaml").write_text("- 1\n- 2\n", encoding="utf-8")
    ordered = names[:3] + ["bad.yaml"] + names[3:5] + ["not-a-design.yaml"] + names[5:]
    return [str(folder / name) for name in ordered]


@pytest.mark.skipif(not pool.can_fork(), reason="worker processes are forked on Linux only")
@pytest.mark.parametrize("diagnostics", ["text", "json"])
def test_workers_write_the_same_files_and_report_as_one_process(cli, tmp_path, diagnostics):
    designs = _designs(tmp_path)
    runs = {}
    for jobs in ("1", "3"):
        out = tmp_path / f"out-{jobs}"
        result = cli("compile", *designs, "-o", str(out), "--format", "json,svg,dxf", "--diagnostics", diagnostics,
                     "--jobs", jobs)
        runs[jobs] = (result.code, result.out.replace(str(out), "OUT"), result.err, _files(out))
    assert runs["1"] == runs["3"]
    code, report, _, files = runs["3"]
    assert code == 1  # bad.yaml
    assert len([name for name in files if name.endswith("_specification.json")]) == len(designs) - 2
    assert "NoSuchSkirt" in report


def test_the_order_of_results_is_the_order_of_the_items(monkeypatch):
    results = list(pool.ordered_map(lambda n: n * n, list(range(12)), workers=3))
    assert results == [n * n for n in range(12)]
    monkeypatch.setattr(pool, "can_fork", lambda: False)  # where workers are not forked: the same, in turn
    assert list(pool.ordered_map(lambda n: n + 1, [5, 6, 7], workers=4)) == [6, 7, 8]
    assert list(pool.ordered_map(lambda n: n, [], workers=2)) == []


@pytest.mark.parametrize("value", ["0", "-2", "two"])
def test_jobs_must_be_a_whole_number_of_at_least_one(cli, tmp_path, value):
    result = cli("compile", str(EXAMPLES / "pencil-skirt.yaml"), "-o", str(tmp_path), "--jobs", value)
    assert result.code == 2
    assert "--jobs" in result.err


# --- the pool itself ---------------------------------------------------------------------------

def _slow_pid(item):
    import os
    import time

    time.sleep(0.01)
    return item, os.getpid()


fork_only = pytest.mark.skipif(not pool.can_fork(), reason="worker processes are forked on Linux only")


@fork_only
def test_this_process_shares_the_items_with_workers_beside_it():
    import os

    pids = [pid for _, pid in pool.ordered_map(_slow_pid, list(range(40)), workers=2)]
    assert pids[0] == os.getpid()
    # two processes in all: this one does a share of the items instead of waiting for one worker more
    assert len(set(pids)) == 2 and pids[1:].count(os.getpid()) >= 5


@fork_only
def test_too_few_items_for_another_process_stay_in_this_one():
    import os

    assert pool.processes_for(pool.MIN_SHARE * 2 - 1, 4) == 1
    assert pool.processes_for(pool.MIN_SHARE * 4, 3) == 3
    items = list(range(pool.MIN_SHARE * 2))  # the first, then fewer than two shares
    assert {pid for _, pid in pool.ordered_map(_slow_pid, items, workers=8)} == {os.getpid()}


def _slow_from_five(item):
    """CPU time, as a compile spends it: 1 ms for the first five items, 50 ms for the others."""
    import os
    import time

    until = time.process_time() + (0.001 if item < 5 else 0.05)
    while time.process_time() < until:
        pass
    return item, os.getpid()


@fork_only
def test_workers_start_only_once_the_items_left_would_take_long():
    import os

    me = os.getpid()
    quick = list(pool.ordered_map(_slow_pid, list(range(20)), workers=2, serial_below_s=60.0))
    assert quick == [(n, me) for n in range(20)]  # 20 x 10 ms: never worth a worker
    # quick items first: the forecast of the rest stays short until the slow ones raise the pace
    shared = list(pool.ordered_map(_slow_from_five, list(range(25)), workers=2, serial_below_s=0.4))
    assert [n for n, _ in shared] == list(range(25))
    assert {pid for _, pid in shared[:6]} == {me}
    assert len({pid for _, pid in shared}) == 2


def _fails_on_seven(item):
    if item == 7:
        raise ValueError("item seven")
    return item


@fork_only
@pytest.mark.parametrize("workers", [1, 3])
def test_an_exception_is_raised_at_its_items_turn(workers):
    got = []
    with pytest.raises(ValueError, match="item seven"):
        for result in pool.ordered_map(_fails_on_seven, list(range(30)), workers=workers):
            got.append(result)
    assert got == list(range(7))


_PARENT: dict[str, int] = {}  # the pid of the test's process, while a test kills its workers


def _dies_in_a_worker(item):
    import os
    import time

    time.sleep(0.01)
    if os.getpid() != _PARENT["pid"]:
        os._exit(9)  # as a worker the system kills ends: no answer, no exception
    return item


@fork_only
def test_a_worker_that_dies_is_an_error_not_a_hang(monkeypatch):
    import os

    monkeypatch.setitem(_PARENT, "pid", os.getpid())
    with pytest.raises(ChildProcessError, match="worker process ended"):
        list(pool.ordered_map(_dies_in_a_worker, list(range(40)), workers=2))
    with pytest.raises(ChildProcessError):  # every worker was collected: none is left to wait for
        os.waitpid(-1, os.WNOHANG)


def _big(item):
    return str(item) * (50_000 + item)


@fork_only
def test_answers_larger_than_a_pipe_come_back_whole():
    items = list(range(25))
    assert list(pool.ordered_map(_big, items, workers=3)) == [_big(n) for n in items]


def test_a_queue_of_more_items_than_its_pipe_holds_gives_chunks(monkeypatch):
    import os

    monkeypatch.setattr(pool, "_widen", lambda fd, wanted=0: 4096)
    queue, chunk = pool._queue(5000)
    try:
        taken = []
        while (ticket := pool._next_ticket(queue)) is not None:
            taken += list(pool._chunk(ticket, chunk, 5000))
    finally:
        os.close(queue)
    assert chunk == 5 and taken == list(range(5000))


@fork_only
def test_where_no_process_can_be_forked_this_one_does_every_item(monkeypatch):
    import os

    def refused():
        raise BlockingIOError(11, "Resource temporarily unavailable")

    monkeypatch.setattr(pool.os, "fork", refused)
    results = list(pool.ordered_map(_slow_pid, list(range(12)), workers=3))
    assert results == [(n, os.getpid()) for n in range(12)]


def test_an_outcome_keeps_the_design_text_only_for_its_report_excerpts(cli, tmp_path):
    import argparse

    from d2gc.cli.app import Streams
    from d2gc.cli.compile_command import Job, compile_job

    clean = tmp_path / "clean.yaml"
    shutil.copy(EXAMPLES / "pencil-skirt.yaml", clean)
    warned = tmp_path / "warned.yaml"  # a strapless Shirt: the rule's warning points into the file
    warned.write_text("design:\n  meta:\n    upper: Shirt\n  shirt:\n    strapless: true\n", encoding="utf-8")
    args = argparse.Namespace(output=str(tmp_path / "out"), formats=["json"], library=None, program=None,
                              allow_invalid=False, repair=False, seam_allowance=None, hem_allowance=None,
                              paper="a4", markings=False)
    streams = Streams(None, None)
    quiet = compile_job(Job(clean, Path("clean")), args, None, streams)
    assert quiet.diagnostics == [] and quiet.source is None and quiet.written
    loud = compile_job(Job(warned, Path("warned")), args, None, streams)
    assert loud.diagnostics and loud.source == warned.read_text(encoding="utf-8")
    report = cli("compile", str(warned), "-o", str(tmp_path / "again"), "--format", "json")
    assert "strapless: true" in report.out  # the excerpt of the line the warning points at


_BUSY: dict[str, object] = {}  # the test's pid and flag file, while a test keeps this process busy


def _busy_here_until_the_worker_sent_many(item):
    """In the test's process: its first item after the fork waits (up to a minute) until a
    worker has answered ANSWERED items, more than a pipe holds; in a worker: a large answer
    each, counted."""
    import os
    import time

    flag = _BUSY["flag"]
    if os.getpid() == _BUSY["pid"]:
        _BUSY["calls"] = _BUSY.get("calls", 0) + 1
        if _BUSY["calls"] == 2:  # the first item ran before any worker was forked
            until = time.monotonic() + 60
            while not flag.exists() and time.monotonic() < until:
                time.sleep(0.01)
            return item, flag.exists()
        return item, None
    _BUSY["count"] = _BUSY.get("count", 0) + 1  # this worker's own copy
    if _BUSY["count"] == _ANSWERED:
        flag.write_text("sent", encoding="utf-8")
    return item, "x" * 40_000


_ANSWERED = 100  # 100 answers of 40 kB: four times what the largest pipe holds


@fork_only
def test_a_worker_never_waits_for_this_process_to_read_its_answers(monkeypatch, tmp_path):
    import os

    monkeypatch.setattr(pool, "MIN_SHARE", 1)
    monkeypatch.setitem(_BUSY, "pid", os.getpid())
    monkeypatch.setitem(_BUSY, "flag", tmp_path / "flag")
    monkeypatch.setitem(_BUSY, "calls", 0)
    items = list(range(_ANSWERED + 60))
    results = list(pool.ordered_map(_busy_here_until_the_worker_sent_many, items, workers=2))
    assert [n for n, _ in results] == items
    waited = [answer for _, answer in results if answer is True or answer is False]
    assert waited == [True]  # the worker went on answering while this process was busy
    assert sum(1 for _, answer in results if answer == "x" * 40_000) >= _ANSWERED


class _TwoArguments(Exception):
    """An exception that pickles but does not unpickle: its __init__ wants other arguments than
    the ``args`` it gives its base class."""

    def __init__(self, what, item):
        super().__init__(f"{what} at item {item}")


def _fails_from_ten(item):
    if item >= 10:
        raise _TwoArguments("failed", item)
    return item


def test_an_exception_that_does_not_unpickle_reaches_the_parent_as_text():
    import pickle

    kind, payload = pool._pickled(pool._RAISED, _TwoArguments("failed", 3))
    assert kind == pool._RAISED
    answer = pickle.loads(payload)  # read back in the parent without an error of its own
    assert isinstance(answer, RuntimeError) and "failed at item 3" in str(answer)


def test_an_answer_that_cannot_be_read_back_is_raised_at_its_items_turn():
    kind, answer = pool._unpickled(pool._RESULT, b"not a pickle")
    assert kind == pool._RAISED and isinstance(answer, RuntimeError)
    assert "could not be read back" in str(answer)


@fork_only
@pytest.mark.parametrize("workers", [1, 3])
def test_the_first_failing_items_exception_comes_after_every_result_before_it(workers):
    got = []
    with pytest.raises((_TwoArguments, RuntimeError), match="failed at item 10"):
        for result in pool.ordered_map(_fails_from_ten, list(range(40)), workers=workers):
            got.append(result)
    assert got == list(range(10))


def _cleans_up_in_a_worker(item, folder):
    """In a worker: a temporary file removed on the way out (as replace_atomically removes its
    own), held while it sleeps. In this process: a Ctrl-C once a worker holds one."""
    import os
    import time

    if os.getpid() != _PARENT["pid"]:
        held = folder / f"{os.getpid()}.tmp"
        held.write_text("partial")
        try:
            time.sleep(30)
        finally:
            held.unlink()
        return item
    if item == 0:
        return item
    for _ in range(500):
        if any(folder.glob("*.tmp")):
            break
        time.sleep(0.01)
    raise KeyboardInterrupt


@fork_only
def test_ctrl_c_ends_the_workers_through_their_cleanup(monkeypatch, tmp_path):
    import functools
    import os

    monkeypatch.setitem(_PARENT, "pid", os.getpid())
    with pytest.raises(KeyboardInterrupt):
        list(pool.ordered_map(functools.partial(_cleans_up_in_a_worker, folder=tmp_path), list(range(12)), workers=3))
    assert not list(tmp_path.glob("*.tmp"))  # each worker removed its temporary file before it ended
    with pytest.raises(ChildProcessError):  # and every worker was collected
        os.waitpid(-1, os.WNOHANG)


_ORPHANED_RUN = """
import os, sys, time
from d2gc.cli import pool

log = sys.argv[1]

def slow(item):
    time.sleep(0.05)
    with open(log, "a") as out:
        out.write(f"{os.getpid()} {item}\\n")
    return item

for _ in pool.ordered_map(slow, list(range(400)), workers=3):
    pass
"""


def _running(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/status") as status:
            return not any(line.startswith("State:") and "Z" in line.split()[1] for line in status)
    except FileNotFoundError:
        return False


@fork_only
def test_workers_stop_when_the_process_that_forked_them_is_killed(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    log = tmp_path / "done.txt"
    run = subprocess.Popen([sys.executable, "-c", _ORPHANED_RUN, str(log)])
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:  # until two workers have answered
        lines = log.read_text().split("\n") if log.exists() else []
        workers = {int(line.split()[0]) for line in lines if line} - {run.pid}
        if len(workers) >= 2:
            break
        time.sleep(0.02)
    assert len(workers) >= 2
    run.send_signal(signal.SIGKILL)  # as a CI timeout or the system's out-of-memory killer ends it
    run.wait()
    deadline = time.monotonic() + 20
    while any(_running(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_running(pid) for pid in workers)  # they stopped, not compiling the rest for nobody
    assert len(log.read_text().splitlines()) < 400
