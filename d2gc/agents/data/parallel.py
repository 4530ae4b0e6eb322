"""One way to map a job function over the training data's jobs: in forked worker processes
(each set up once by ``initializer``), or in this process when one worker is asked for, so a
small run or a test needs no pool."""

from __future__ import annotations

import multiprocessing as mp
from typing import Any, Callable, Sequence


def map_jobs(function: Callable[[Any], Any], jobs: Sequence[Any], workers: int,
             initializer: Callable[..., None], initargs: tuple = (), chunksize: int = 64) -> list:
    """``[function(job) for job in jobs]``, in ``workers`` processes when more than one."""
    if workers > 1:
        with mp.get_context("fork").Pool(workers, initializer=initializer, initargs=initargs) as pool:
            return pool.map(function, jobs, chunksize=chunksize)
    initializer(*initargs)
    return [function(job) for job in jobs]
