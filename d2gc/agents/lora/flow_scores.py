"""A flow backend scored on described designs with the projector's figures.

Each description goes through :func:`d2gc.agents.flow.run_flow` with the backend, on the
vocabulary of the design's body; the values the answers give (defaults where ``unsure`` or
unanswered) are quantised like the projector's predictions (:func:`d2gc.agents.projector.tokens.encode_design`)
and scored by :func:`d2gc.agents.projector.metrics.evaluate`, so the numbers compare with the
projector's and the lookup baseline's on the same held-out pairs.
"""

from __future__ import annotations

import time
from typing import Mapping, Sequence

import numpy as np

from d2gc.agents.backends.base import Backend
from d2gc.agents.projector import metrics, tokens
from d2gc.inputs.params import PARAMS


def flow_ids(backend: Backend, text: str, vocab: Mapping) -> tuple[list[int], dict]:
    """The ids of the values the flow's answers give for ``text``, and what the flow spent."""
    from d2gc.agents.flow import Brief, Session, run_flow

    flow = run_flow(Session(backend), Brief(text), vocab)
    answered = sum(source == "answer" for source in flow.sources.values())
    return tokens.encode_design(flow.values), {"stages": len(flow.stages), "reasks": flow.reasks,
                                               "asked": len(flow.sources), "answered": answered}


def evaluate_backend(backend: Backend, pairs, vocabularies: Sequence[Mapping], log=None) -> tuple[dict, np.ndarray]:
    """The figures of ``backend`` on ``pairs`` and its predicted ids (n, 122)."""
    rows, spent, seconds = [], [], []
    for n, (text, body) in enumerate(zip(pairs.texts, pairs.body)):
        started = time.perf_counter()
        ids, cost = flow_ids(backend, text, vocabularies[int(body)])
        seconds.append(time.perf_counter() - started)
        rows.append(ids)
        spent.append(cost)
        if log and (n + 1) % 25 == 0:
            log(f"{backend.name}: {n + 1} of {len(pairs.texts)} designs, {np.mean(seconds):.2f} s each")
    predicted = np.array(rows, dtype=np.int64).reshape(len(rows), len(PARAMS))
    figures = metrics.evaluate(predicted, pairs.targets, pairs.active, pairs.mentioned, pairs.body, vocabularies)
    asked = sum(c["asked"] for c in spent)
    figures["flow"] = {"s_per_design": round(float(np.mean(seconds)), 3) if seconds else 0.0,
                       "reasks": int(sum(c["reasks"] for c in spent)),
                       "answered_share": round(sum(c["answered"] for c in spent) / max(asked, 1), 4)}
    return figures, predicted

