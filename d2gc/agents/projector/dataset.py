"""The projector's training and evaluation pairs (description, design) from a generated design set.

Split by design: design ``i`` is held out when ``i % HELD_OUT_EVERY == 0``. Training designs get
``per_design`` descriptions in the training frames; held-out designs get one description in the
held-out frames (the acceptance set: unseen designs in unseen phrasing) and one in the training
frames. Everything is a function of (seed, index, k): the same file gives the same pairs.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

import numpy as np

from d2gc.agents.data import describe as describing
from d2gc.agents.data import sampling
from d2gc.agents.data.parallel import map_jobs
from d2gc.agents.projector import tokens
from d2gc.inputs.params import PARAMS

HELD_OUT_EVERY = 20
SPLITS = ("train", "test-held-out-frames", "test-train-frames")


@dataclass
class Pairs:
    texts: list[str]
    targets: np.ndarray  # (n, 122) int64 ids
    active: np.ndarray  # (n, 122) bool
    mentioned: np.ndarray  # (n, 122) bool
    design: np.ndarray  # (n,) design index
    body: np.ndarray  # (n,) body index into body_pool(seed)


_STATE: dict = {}


def _init(seed: int) -> None:
    from d2gc.agents.vocabulary import vocabulary

    _STATE["seed"] = seed
    _STATE["bodies"] = bodies = sampling.body_pool(seed)
    _STATE["vocab"] = [vocabulary(body) for body in bodies]


def _nearest(vocab, path: str, value):
    from d2gc.agents.vocabulary import Label

    labels = vocab[path].labels
    exact = [label for label in labels if label.value == value and type(label.value) is type(value)]
    if exact:
        return exact[0]
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        numeric = [label for label in labels if isinstance(label.value, (int, float)) and not isinstance(label.value, bool)]
        if numeric:
            return min(numeric, key=lambda label: abs(float(label.value) - float(value)))
    same = [label for label in labels if label.value == value]
    return same[0] if same else Label("unsure", value, str(value))


def _describe_job(job: tuple[int, int, str, int]) -> tuple[str, list[int], list[bool]]:
    index, body, split, k = job
    seed = _STATE["seed"]
    values = sampling.design_values(seed, index)
    vocab = _STATE["vocab"][body]
    active = _STATE["active"][index]
    frames = describing.HELD_OUT_FRAMES if split == "test-held-out-frames" else describing.TRAIN_FRAMES
    rng = random.Random(f"describe:{seed}:{index}:{split}:{k}")
    described = describing.describe(values, active, lambda p: _nearest(vocab, p, values[p]), rng, frames)
    return described.text, tokens.encode_design(values), [p.path in described.mentioned for p in PARAMS]


def jobs_for(designs: dict, split: str, per_design: int) -> list[tuple[int, int, str, int]]:
    held = designs["index"] % HELD_OUT_EVERY == 0
    chosen = ~held if split == "train" else held
    count = per_design if split == "train" else 1
    return [(int(i), int(b), split, k) for i, b in zip(designs["index"][chosen], designs["body"][chosen])
            for k in range(count)]


def build(designs: dict, split: str, per_design: int = 4, workers: int = 1, limit: int | None = None) -> Pairs:
    """The pairs of one split (see :data:`SPLITS`) of a loaded design file
    (:func:`d2gc.agents.data.generate.load`); ``limit`` keeps the first designs only."""
    if split not in SPLITS:
        raise ValueError(f"split {split!r}: choose from {SPLITS}")
    jobs = jobs_for(designs, split, per_design)
    if limit is not None:
        jobs = jobs[:limit * (per_design if split == "train" else 1)]
    active_by_index = {int(i): [p.path for p, on in zip(PARAMS, row) if on]
                       for i, row in zip(designs["index"], designs["active"])}
    position = {int(i): n for n, i in enumerate(designs["index"])}
    _STATE["active"] = active_by_index
    seed = designs["seed"]
    rows = map_jobs(_describe_job, jobs, workers, _init, (seed,), chunksize=512)
    rows_active = np.stack([designs["active"][position[j[0]]] for j in jobs]) if jobs else np.zeros((0, len(PARAMS)), bool)
    return Pairs(
        texts=[r[0] for r in rows],
        targets=np.array([r[1] for r in rows], dtype=np.int64).reshape(len(rows), len(PARAMS)),
        active=rows_active,
        mentioned=np.array([r[2] for r in rows], dtype=bool).reshape(len(rows), len(PARAMS)),
        design=np.array([j[0] for j in jobs], dtype=np.int64),
        body=np.array([j[1] for j in jobs], dtype=np.int64))
