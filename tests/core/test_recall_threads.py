"""The bytes read are remembered for excerpts (d2gc.files.reading.remember) by every thread
that reads files (the compile pool's workers, an application's threads): the record of them
and its byte count stay in step, within the budget, and no reader fails because another
thread was remembering at the same time."""

from __future__ import annotations

import builtins
import sys
import threading
import time

from d2gc.files import reading


def test_threads_remembering_at_once_keep_the_record_and_its_count_in_step(monkeypatch):
    monkeypatch.setattr(reading, "_RECALLED", type(reading._RECALLED)())
    monkeypatch.setattr(reading, "_recalled_bytes", 0)
    monkeypatch.setattr(reading, "RECALL_BUDGET", 64)
    # a thread switch inside every length taken (as a busy process may switch there), so that the
    # threads meet in the middle of each other's updates
    monkeypatch.setattr(reading, "len", lambda value: time.sleep(0) or builtins.len(value), raising=False)
    failures: list[BaseException] = []
    start = threading.Barrier(8)

    def remember_many(worker: int) -> None:
        start.wait()
        try:
            for index in range(1000):
                name = f"/nowhere/{worker}/{index % 7}"
                reading.remember(name, b"x" * (index % 13), name)
        except BaseException as exc:  # a KeyError of an emptied record, in the unsafe version
            failures.append(exc)

    switching = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)  # switch threads as often as possible, to meet every interleaving
    try:
        threads = [threading.Thread(target=remember_many, args=(worker,)) for worker in range(8)]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
    finally:
        sys.setswitchinterval(switching)
    assert failures == []
    kept = sum(len(data) for data in reading._RECALLED.values())
    assert reading._recalled_bytes == kept <= reading.RECALL_BUDGET
