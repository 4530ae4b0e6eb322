"""How well predicted designs match the designs described (the figures of issue 27).

* **type**: meta.upper, meta.wb and meta.bottom all right;
* **discrete**: bools and selects (the meta triple aside), predicted value equal to the true one;
* **within one label step**: ints and floats, the prediction no farther from the true value than
  the spacing of the two vocabulary labels around the true value (on the design's body; the end
  spacing outside the labels' span);

each over the *mentioned* active parameters (what the description says) and over all active
parameters (the rest can only be guessed); and per garment type.
"""

from __future__ import annotations

import bisect
from collections import defaultdict
from typing import Mapping, Sequence

import numpy as np

from d2gc.agents.projector import tokens
from d2gc.inputs.params import PARAMS, Kind, Param

TYPE_INDEX = tuple(i for i, p in enumerate(PARAMS) if p.path in ("meta.upper", "meta.wb", "meta.bottom"))


def is_discrete(param: Param) -> bool:
    return param.kind is Kind.BOOL or param.is_select


def label_values(vocab: Mapping, param: Param) -> list[float]:
    return sorted({float(label.value) for label in vocab[param.path].labels
                   if isinstance(label.value, (int, float)) and not isinstance(label.value, bool)})


def label_step(marks: Sequence[float], value: float, param: Param) -> float:
    """The spacing of the labels around ``value`` (the whole range when there are fewer than two)."""
    if len(marks) < 2:
        return float(param.high - param.low)
    j = bisect.bisect_right(marks, value)
    j = min(max(j, 1), len(marks) - 1)
    return marks[j] - marks[j - 1]


def garment_label(row: Sequence[int]) -> str:
    return "+".join("-" if tokens.decode(PARAMS[i], row[i]) is None else str(tokens.decode(PARAMS[i], row[i]))
                    for i in TYPE_INDEX)


class Tally:
    def __init__(self) -> None:
        self.hits: dict[str, int] = defaultdict(int)
        self.counts: dict[str, int] = defaultdict(int)

    def add(self, name: str, hit: bool) -> None:
        self.hits[name] += int(hit)
        self.counts[name] += 1

    def rates(self) -> dict[str, dict]:
        return {name: {"rate": round(self.hits[name] / self.counts[name], 4), "n": self.counts[name]}
                for name in sorted(self.counts)}


def evaluate(predicted: np.ndarray, targets: np.ndarray, active: np.ndarray, mentioned: np.ndarray,
             body: np.ndarray, vocabularies: Sequence[Mapping]) -> dict:
    """The figures for predicted ids against true ids (all (n, 122)); ``body`` indexes ``vocabularies``."""
    marks = [{p.path: label_values(v, p) for p in PARAMS if not is_discrete(p)} for v in vocabularies]
    overall, per_type = Tally(), defaultdict(Tally)
    for row in range(len(targets)):
        garment = garment_label(targets[row])
        tallies = (overall, per_type[garment])
        type_right = all(predicted[row, i] == targets[row, i] for i in TYPE_INDEX)
        for tally in tallies:
            tally.add("type", type_right)
        for i, param in enumerate(PARAMS):
            if not active[row, i] or i in TYPE_INDEX:
                continue
            scope = "mentioned" if mentioned[row, i] else "unmentioned"
            if is_discrete(param):
                name, hit = "discrete", predicted[row, i] == targets[row, i]
            else:
                true = float(tokens.decode(param, targets[row, i]))
                guess = float(tokens.decode(param, predicted[row, i]))
                step = label_step(marks[body[row]][param.path], true, param)
                name, hit = "within_step", abs(guess - true) <= step + 1e-9
            for tally in tallies:
                tally.add(f"{name}_{scope}", bool(hit))
                tally.add(f"{name}_active", bool(hit))
    return {"n": int(len(targets)), "overall": overall.rates(),
            "per_type": {garment: tally.rates() for garment, tally in sorted(per_type.items())}}
