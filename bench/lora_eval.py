"""The LoRA-tuned local model against the untuned one, the projector and the label lookup, on
the projector's held-out set (unseen designs described in unseen phrasing frames).

    python bench/lora_eval.py --n 20 --models local,local-lora,lookup,projector \
        --adapter build/lora/adapter --out bench/results/lora-eval.json

The held-out designs and their descriptions are exactly :mod:`bench.projector_eval`'s
(:func:`bench.projector_eval.held_out_designs`, then :func:`d2gc.agents.projector.dataset.build`
with the held-out frames), and so are the figures (:func:`d2gc.agents.projector.metrics.evaluate`:
type, discrete, within one label step, mentioned and all active; per garment type) and the
compile check (the first compile, and after the repair loop's verified suggestions). A flow
model (``local``, ``local-lora``, ``lookup``) answers d2gc's question flow on the design's body;
the projector maps the description to values directly. ``--prompts FILE`` also runs the
hand-written prompt set (bench/prompts/agents.yaml) through each model: "type right" = every
meta.* predicate of the prompt holds.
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

from bench.projector_eval import compiled, held_out_designs  # noqa: E402
from d2gc.agents.data import sampling  # noqa: E402
from d2gc.agents.projector import dataset, metrics, tokens  # noqa: E402

#: "+projector": the flow's label answers made exact values by the projector, as ``d2gc design`` does
#: for a language model's answers (the paper's pipeline: LLM answers -> Ψ)
MODELS = ("local", "local-lora", "lookup", "projector", "local+projector", "local-lora+projector", "lookup+projector")


class FlowModel:
    """A backend answering the question flow: design values per description."""

    def __init__(self, name: str, options: dict, projector=None):
        from d2gc.agents.backends import get_backend

        self.name, self.projector = name, projector
        self.backend = get_backend(name.removesuffix("+projector"), options)

    def values(self, text: str, vocab, body=None) -> dict:
        from d2gc.agents.flow import Brief, Session, run_flow

        flow = run_flow(Session(self.backend), Brief(text), vocab)
        if self.projector is None:
            return dict(flow.values)
        answers = {p: label for p, label in flow.labels.items() if flow.sources.get(p) == "answer"}
        return self.projector.values_from_answers(text, answers, body)


class ProjectorModel:
    name = "projector"

    def __init__(self, weights):
        from d2gc.agents.projector.infer import WEIGHTS, TextProjector

        self.projector = TextProjector(weights or WEIGHTS)

    def values(self, text: str, vocab, body=None) -> dict:
        return self.projector.values(text)


def build(name: str, args):
    if name == "projector":
        return ProjectorModel(args.projector_weights)
    backend = name.removesuffix("+projector")
    options = {"threads": args.threads} if backend in ("local", "local-lora") else {}
    if backend == "local-lora":
        options.update({"device": args.device, **({"adapter": str(args.adapter)} if args.adapter else {})})
    refine = ProjectorModel(args.projector_weights).projector if name.endswith("+projector") else None
    return FlowModel(name, options, refine)


def _compiled_values(ids) -> dict:
    return tokens.tidy(tokens.decode_design([int(t) for t in ids]))


def held_out(args, models: list) -> dict:
    from d2gc.agents.vocabulary import vocabulary

    bodies = sampling.body_pool(args.seed)
    vocabularies = [vocabulary(body) for body in bodies]
    designs = held_out_designs(args.seed, args.n, bodies)
    pairs = dataset.build(designs, "test-held-out-frames")
    report = {"designs": len(pairs.texts), "tried": int(designs["tried"]), "examples": pairs.texts[:8]}
    for model in models:
        rows, seconds = [], []
        for text, body in zip(pairs.texts, pairs.body):
            started = time.perf_counter()
            rows.append(tokens.encode_design(model.values(text, vocabularies[int(body)], bodies[int(body)])))
            seconds.append(time.perf_counter() - started)
        predicted = np.array(rows, dtype=np.int64)
        figures = metrics.evaluate(predicted, pairs.targets, pairs.active, pairs.mentioned, pairs.body, vocabularies)
        limit = min(args.compile_n, len(predicted))
        backend = getattr(model, "backend", None) or model.name
        results = [compiled(_compiled_values(predicted[k]), bodies[pairs.body[k]], backend, pairs.texts[k])
                   for k in range(limit)]
        figures["compile"] = {"n": limit, "first": round(sum(r[0] for r in results) / max(limit, 1), 4),
                              "after_repair": round(sum(r[1] for r in results) / max(limit, 1), 4)}
        figures["s_per_design"] = {"mean": round(float(np.mean(seconds)), 3),
                                   "p95": round(float(np.percentile(seconds, 95)), 3)}
        report[model.name] = figures
        print(f"{model.name}: {json.dumps(figures['overall'])} {figures['compile']}", file=sys.stderr, flush=True)
    return report


def hand_prompts(path: Path, models: list) -> dict:
    import yaml

    from bench.agents_eval import holds
    from d2gc.agents.vocabulary import vocabulary

    prompts = yaml.safe_load(path.read_text())["prompts"]
    vocab = vocabulary()
    out = {}
    for model in models:
        rows = []
        for prompt in prompts:
            values = model.values(prompt["text"], vocab)
            checks = {p: holds(pred, values.get(p)) for p, pred in prompt["expect"].items()}
            meta = [ok for p, ok in checks.items() if p.startswith("meta.")]
            rows.append({"id": prompt["id"], "type_right": all(meta) if meta else None, "attributes": checks})
        typed = [r for r in rows if r["type_right"] is not None]
        checks = [ok for r in rows for ok in r["attributes"].values()]
        out[model.name] = {"prompts": len(rows), "type_right": sum(r["type_right"] for r in typed),
                           "type_judged": len(typed), "attribute_accuracy": round(sum(checks) / max(len(checks), 1), 4),
                           "rows": rows}
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--models", default="local,local-lora,lookup", help=f"comma-separated, of {', '.join(MODELS)}")
    parser.add_argument("--adapter", type=Path, help="the LoRA adapter folder (default: the shipped one)")
    parser.add_argument("--projector-weights", help="projector weights (default: the shipped ones)")
    parser.add_argument("--seed", type=int, default=0, help="the training data's seed")
    parser.add_argument("--n", type=int, default=20, help="held-out designs")
    parser.add_argument("--compile-n", type=int, default=20, help="of which compiled, per model")
    parser.add_argument("--prompts", type=Path, help="also run this prompt set (bench/prompts/agents.yaml)")
    parser.add_argument("--threads", type=int, default=1, help="CPU threads of the local models")
    parser.add_argument("--device", default="cpu", choices=("cpu", "cuda"), help="where local-lora runs")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args(argv)
    names = [name for name in args.models.split(",") if name]
    unknown = [name for name in names if name not in MODELS]
    if unknown:
        parser.error(f"unknown models {', '.join(unknown)}: choose from {', '.join(MODELS)}")
    models = [build(name, args) for name in names]
    report = {"models": names, "adapter": str(args.adapter) if args.adapter else "shipped",
              "machine": f"{platform.machine()} {platform.python_version()}", "threads": args.threads,
              "held_out": held_out(args, models)}
    if args.prompts:
        report["prompts"] = hand_prompts(args.prompts, models)
    text = json.dumps(report, indent=1)
    if args.out:
        args.out.write_text(text + "\n")
    summary = {name: report["held_out"][name]["overall"] | {"compile": report["held_out"][name]["compile"],
                                                            "s_per_design": report["held_out"][name]["s_per_design"]}
               for name in names}
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
