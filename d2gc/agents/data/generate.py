"""Sample and compile designs in parallel; keep the valid ones.

    python -m d2gc.agents.data.generate --seed 0 --count 250000 --workers 16 --deadline-s 420 \
        -o designs.npz

Designs are tried in index order, in chunks, by ``--workers`` processes; the file holds the
contiguous prefix of indices tried before the deadline (``tried``) and, for each valid design,
its index, its body (index into :func:`~d2gc.agents.data.sampling.body_pool`) and its active
parameters as a bit mask over the parameter table. A design's values are not stored: they are
``design_values(seed, index)`` again. So the data set is fixed by (seed, tried).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import signal
import sys
import time
from collections import Counter

import numpy as np

from d2gc.agents.data import sampling
from d2gc.inputs.params import PARAMS

CHUNK = 250
# wall-clock bound per design: the fuzzer (bench/fuzz.py) measures the rare slow designs; here one
# is skipped, so a generation run always ends near its deadline
DESIGN_TIMEOUT_S = 20.0
_BODIES: list = []


def _init(seed: int) -> None:
    _BODIES[:] = sampling.body_pool(seed)


class DesignTimeout(Exception):
    """A design's compile ran past :data:`DESIGN_TIMEOUT_S` (it is left out, as one that fails)."""


def _alarm(signum, frame):
    raise DesignTimeout()


def _bounded_sample(seed: int, index: int):
    signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, DESIGN_TIMEOUT_S)
    try:
        return sampling.sample(seed, index, _BODIES)
    except DesignTimeout:
        return None
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)


def _chunk(job: tuple[int, int, int]) -> tuple[list[tuple[int, int, list[bool]]], Counter]:
    seed, start, stop = job
    kept, tried = [], Counter()
    for index in range(start, stop):
        found = _bounded_sample(seed, index)
        garment = "+".join(str(v) for v in (sampling.design_values(seed, index)[p] for p in sampling.TYPE_PARAMS))
        tried[(garment, found is not None)] += 1
        if found is not None:
            kept.append((index, found.body, [p.path in found.active for p in PARAMS]))
    return kept, tried


def generate(seed: int, count: int, workers: int, deadline_s: float, start: int = 0) -> dict:
    started = time.monotonic()
    jobs = [(seed, s, min(s + CHUNK, start + count)) for s in range(start, start + count, CHUNK)]
    kept, tried, reached = [], Counter(), start
    with mp.get_context("fork").Pool(workers, initializer=_init, initargs=(seed,)) as pool:
        for (_, _, stop), (rows, counts) in zip(jobs, pool.imap(_chunk, jobs)):
            kept.extend(rows)
            tried.update(counts)
            reached = stop
            if time.monotonic() - started > deadline_s:
                pool.terminate()
                break
    return {"seed": seed, "start": start, "tried": reached - start, "rows": kept, "counts": tried,
            "seconds": time.monotonic() - started}


def save(result: dict, path: str) -> None:
    rows = result["rows"]
    active = np.array([r[2] for r in rows], dtype=bool).reshape(len(rows), len(PARAMS))
    np.savez_compressed(
        path, seed=result["seed"], start=result["start"], tried=result["tried"],
        index=np.array([r[0] for r in rows], dtype=np.int64), body=np.array([r[1] for r in rows], dtype=np.int16),
        active=np.packbits(active, axis=1), params=np.array([p.path for p in PARAMS]))


def load(path: str) -> dict:
    data = np.load(path)
    active = np.unpackbits(data["active"], axis=1, count=len(PARAMS)).astype(bool)
    if list(data["params"]) != [p.path for p in PARAMS]:
        raise ValueError(f"{path}: written for another parameter table")
    return {"seed": int(data["seed"]), "start": int(data["start"]), "tried": int(data["tried"]),
            "index": data["index"], "body": data["body"], "active": active}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--start", type=int, default=0)
    parser.add_argument("--count", type=int, default=250_000)
    parser.add_argument("--workers", type=int, default=max(1, mp.cpu_count()))
    parser.add_argument("--deadline-s", type=float, default=600.0)
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args(argv)
    result = generate(args.seed, args.count, args.workers, args.deadline_s, args.start)
    save(result, args.output)
    valid = len(result["rows"])
    print(f"seed {args.seed}: tried {result['tried']}, valid {valid} "
          f"({valid / max(result['tried'], 1):.1%}) in {result['seconds']:.0f} s", file=sys.stderr)
    per_type: dict[str, list[int]] = {}
    for (garment, ok), n in result["counts"].items():
        per_type.setdefault(garment, [0, 0])[int(ok)] += n
    for garment, (bad, good) in sorted(per_type.items(), key=lambda kv: kv[1][1] / sum(kv[1])):
        print(f"  {garment:40s} valid {good:6d} of {good + bad:6d}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
