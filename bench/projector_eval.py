"""The projector against the label-lookup baseline, on held-out designs in held-out phrasing and
on the hand-written prompt set.

    python bench/projector_eval.py --n 1000 --out bench/results/projector-eval.json

Held-out set: designs ``i`` with ``i % 20 == 0`` of the training seed (never trained on),
sampled and compiled here exactly as the training data was
(:mod:`d2gc.agents.data.sampling`), each described once in the *held-out* frames
(:data:`d2gc.agents.data.describe.HELD_OUT_FRAMES`, never trained on). For each description:

* **projector**: :class:`d2gc.agents.projector.infer.TextProjector` (CPU, one thread), timed;
* **lookup**: the label lookup with defaults -- d2gc's question flow answered by the ``lookup``
  backend (each question's label found by its words in the description; ``unsure`` and
  unanswered questions keep the default, never a random value);

scored by :func:`d2gc.agents.projector.metrics.evaluate` (type = the meta triple all right;
bools and selects exact; ints and floats within one label step; over the mentioned and over
all active parameters; per garment type), and compiled on the design's body: the first compile,
and after the repair loop as ``d2gc design`` runs it (:func:`d2gc.agents.repair_loop.repair`: the
model's own repair rounds -- the projector decodes again off the failing parameters' current
options, the lookup reads the description again -- then the verified suggestions). The prompt set (bench/prompts/agents.yaml): the projector's values
against each prompt's predicates; "type right" = every meta.* predicate of the prompt holds.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from d2gc.agents.data import sampling  # noqa: E402
from d2gc.agents.projector import dataset, metrics, tokens  # noqa: E402
from d2gc.inputs.params import PARAMS  # noqa: E402

HERE = Path(__file__).resolve().parent
PROMPTS = HERE / "prompts" / "agents.yaml"


def held_out_designs(seed: int, n: int, bodies: list) -> dict:
    """The first ``n`` valid held-out designs of ``seed``, as a design file would hold them."""
    index, body, active = [], [], []
    i = 0
    while len(index) < n:
        found = sampling.sample(seed, i, bodies)
        if found is not None:
            index.append(i)
            body.append(found.body)
            active.append([p.path in found.active for p in PARAMS])
        i += dataset.HELD_OUT_EVERY
    return {"seed": seed, "start": 0, "tried": i, "index": np.array(index), "body": np.array(body),
            "active": np.array(active, dtype=bool).reshape(len(index), len(PARAMS))}


def lookup_ids(text: str, body, vocab) -> list[int]:
    from d2gc.agents.backends import get_backend
    from d2gc.agents.flow import Brief, Session, run_flow

    flow = run_flow(Session(get_backend("lookup", {})), Brief(text), vocab)
    return tokens.encode_design(flow.values)


def compiled(values: dict, body, backend, text: str) -> tuple[bool, bool]:
    """(the first compile builds with no error, it does after the repair loop as ``d2gc design``
    runs it: ``backend`` answers the repair rounds about the failing parameters, then the
    verified suggestions; a backend's name or the backend itself)."""
    from d2gc.agents.backends import get_backend
    from d2gc.agents.flow import Brief, Session
    from d2gc.agents.repair_loop import repair
    from d2gc.agents.vocabulary import vocabulary

    session = Session(get_backend(backend, {}) if isinstance(backend, str) else backend)
    outcome = repair(session, Brief(text), values, vocabulary(body), body)
    first = next(r for r in session.transcript.records if r.get("step") == "compile")
    return bool(first["ok"]), outcome.ok


def held_out(args, projector) -> dict:
    from d2gc.agents.vocabulary import vocabulary

    bodies = sampling.body_pool(args.seed)
    vocabularies = [vocabulary(body) for body in bodies]
    designs = held_out_designs(args.seed, args.n, bodies)
    pairs = dataset.build(designs, "test-held-out-frames")
    rows = {"projector": [], "lookup": []}
    seconds = []
    for text, body in zip(pairs.texts, pairs.body):
        started = time.perf_counter()
        rows["projector"].append(projector.ids(text))
        seconds.append(time.perf_counter() - started)
        rows["lookup"].append(lookup_ids(text, bodies[body], vocabularies[body]))
    report = {"designs": len(pairs.texts), "tried": int(designs["tried"]), "examples": pairs.texts[:8],
              "cpu_ms_per_design": {"mean": round(1000 * float(np.mean(seconds)), 2),
                                    "p95": round(1000 * float(np.percentile(seconds, 95)), 2)}}
    for name, ids in rows.items():
        predicted = np.array(ids)
        figures = metrics.evaluate(predicted, pairs.targets, pairs.active, pairs.mentioned, pairs.body, vocabularies)
        limit = min(args.compile_n, len(predicted))
        results = [compiled(_values(predicted[k]), bodies[pairs.body[k]], name, pairs.texts[k])
                   for k in range(limit)]
        figures["compile"] = {"n": limit, "first": round(sum(r[0] for r in results) / max(limit, 1), 4),
                              "after_repair": round(sum(r[1] for r in results) / max(limit, 1), 4)}
        report[name] = figures
    return report


def _values(ids) -> dict:
    return tokens.tidy(tokens.decode_design([int(t) for t in ids]))


def hand_prompts(path: Path, projector) -> dict:
    import yaml

    from bench.agents_eval import holds

    prompts = yaml.safe_load(path.read_text())["prompts"]
    rows = []
    for prompt in prompts:
        values = projector.values(prompt["text"])
        checks = {p: holds(pred, values.get(p)) for p, pred in prompt["expect"].items()}
        meta = [ok for p, ok in checks.items() if p.startswith("meta.")]
        rows.append({"id": prompt["id"], "kind": prompt["kind"], "type_right": all(meta) if meta else None,
                     "attributes": checks,
                     "garment": "+".join(str(values[p]) for p in ("meta.upper", "meta.wb", "meta.bottom"))})
    typed = [r for r in rows if r["type_right"] is not None]
    checks = [ok for r in rows for ok in r["attributes"].values()]
    return {"prompts": len(rows), "type_right": sum(r["type_right"] for r in typed), "type_judged": len(typed),
            "attribute_accuracy": round(sum(checks) / max(len(checks), 1), 4), "rows": rows}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--weights", help="projector weights (default: the shipped ones)")
    parser.add_argument("--seed", type=int, default=0, help="the training data's seed")
    parser.add_argument("--n", type=int, default=1000, help="held-out designs")
    parser.add_argument("--compile-n", type=int, default=300, help="of which compiled, per model")
    parser.add_argument("--prompts", type=Path, default=PROMPTS)
    parser.add_argument("--out", type=Path)
    args = parser.parse_args(argv)
    from d2gc.agents.projector.infer import WEIGHTS, TextProjector

    started = time.perf_counter()
    projector = TextProjector(args.weights or WEIGHTS)
    load_s = time.perf_counter() - started
    report = {"weights": str(args.weights or WEIGHTS.name), "metadata": projector.metadata,
              "load_s": round(load_s, 3), "machine": f"{platform.machine()} {platform.python_version()}",
              "held_out": held_out(args, projector)}
    if args.prompts.is_file():
        report["prompts"] = hand_prompts(args.prompts, projector)
    text = json.dumps(report, indent=1)
    if args.out:
        args.out.write_text(text + "\n")
    summary = {k: report["held_out"][k]["overall"] | {"compile": report["held_out"][k]["compile"]}
               for k in ("projector", "lookup")}
    print(json.dumps({"load_s": report["load_s"], "cpu_ms": report["held_out"]["cpu_ms_per_design"], **summary,
                      "prompts_type_right": report.get("prompts", {}).get("type_right")}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
