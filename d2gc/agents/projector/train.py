"""Train the projector: generate (or load) valid designs, describe them, encode the descriptions
with the frozen sentence encoder, train each conditioning variant for a time budget, evaluate on
the held-out designs, and write the weights and the figures.

    python -m d2gc.agents.projector.train --seed 0 --generate-s 200 --workers 16 \
        --encoder ENCODER_DIR --out OUT --variants cross,prefix --train-s 150,150

(``--designs FILE`` continues a design file written before: the new designs start where its
indices stopped.) It writes ``designs-seed{S}.npz`` (the valid designs: indices, bodies, active
masks), ``projector-{variant}.safetensors`` and ``report.json`` (the held-out figures of each
variant). The better variant's file is shipped as ``weights/projector.safetensors``; its
``MODEL_CARD.md`` (data, seed, commands, figures, the encoder's Apache-2.0 licence) is written
by hand from ``report.json`` and ``bench/projector_eval.py``'s results, and
``tests/agents/test_projector.py`` checks it against the weights' header.

On the GPU machine (no network there): d2gc's compile needs lark and shapely, carried as wheels,
and the encoder is carried as an fp16 copy of the package's weights (45 MB), e.g. in
``build/projector_device/{wheels,encoder}``; ``--workers 16`` samples and compiles on all its
cores (one design is left out after ``DESIGN_TIMEOUT_S``).
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import sys
import time
from pathlib import Path

import numpy as np
import torch

from d2gc.agents.data import generate as generating
from d2gc.agents.projector import dataset, metrics, tokens
from d2gc.agents.projector.encoder import SentenceEncoder
from d2gc.agents.projector.model import Projector, ProjectorConfig, loss, save_projector


def log(message: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {message}", file=sys.stderr, flush=True)


def designs_for(args) -> dict:
    """The design file: loaded, extended by ``--generate-s`` seconds of generation, or generated."""
    old = generating.load(args.designs) if args.designs else None
    if args.generate_s <= 0:
        return old
    start = old["start"] + old["tried"] if old else 0
    result = generating.generate(args.seed, args.count, args.workers, args.generate_s, start)
    log(f"generated: tried {result['tried']} from {start}, valid {len(result['rows'])} in {result['seconds']:.0f} s")
    path = Path(args.out) / f"designs-seed{args.seed}.npz"
    if old is not None:
        previous = [(int(i), int(b), list(a)) for i, b, a in zip(old["index"], old["body"], old["active"])]
        result = {**result, "rows": previous + result["rows"], "start": old["start"],
                  "tried": old["tried"] + result["tried"]}
    generating.save(result, str(path))
    return generating.load(str(path))


class Encoded:
    """The description features on the GPU: token states (bf16), masks and pooled vectors."""

    def __init__(self, encoder: SentenceEncoder, texts: list[str], batch: int = 4096):
        states, masks, pooled = [], [], []
        for start in range(0, len(texts), batch):
            s, m, p = encoder.encode(texts[start:start + batch])
            pad = 64 - s.shape[1]
            states.append(torch.nn.functional.pad(s, (0, 0, 0, pad)))
            masks.append(torch.nn.functional.pad(m, (0, pad)))
            pooled.append(p)
        self.states, self.masks, self.pooled = torch.cat(states), torch.cat(masks), torch.cat(pooled)

    def take(self, rows: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        mask = self.masks[rows]
        longest = int(mask.sum(1).max())
        return self.states[rows, :longest].float(), mask[:, :longest], self.pooled[rows]


def train_variant(name: str, switches: tuple[str, ...], features: Encoded, pairs: dataset.Pairs,
                  seconds: float, args) -> Projector:
    torch.manual_seed(args.seed)
    config = ProjectorConfig(conditioning=name, switches=switches, width=args.width, layers=args.layers)
    model = Projector(config).to(args.device).train()
    optimiser = torch.optim.AdamW(model.parameters(), lr=args.lr, weight_decay=0.01)
    targets = torch.from_numpy(pairs.targets).to(args.device)
    active = torch.from_numpy(pairs.active).to(args.device)
    generator = torch.Generator(device=args.device).manual_seed(args.seed)
    started, step = time.monotonic(), 0
    while (elapsed := time.monotonic() - started) < seconds:
        share = elapsed / seconds
        lr = args.lr * min(1.0, (step + 1) / 300) * 0.5 * (1 + math.cos(math.pi * share))
        for group in optimiser.param_groups:
            group["lr"] = lr
        rows = torch.randint(0, len(targets), (args.batch,), device=args.device, generator=generator)
        text, mask, pooled = features.take(rows)
        with torch.autocast(args.device, dtype=torch.bfloat16, enabled=args.device == "cuda"):
            value, parts = loss(model, targets[rows], active[rows], text, mask, pooled)
        optimiser.zero_grad(set_to_none=True)
        value.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        optimiser.step()
        if step % 500 == 0:
            log(f"{name} step {step} loss {float(value.detach()):.4f} {parts} lr {lr:.2e}")
        step += 1
    log(f"{name}: {step} steps in {time.monotonic() - started:.0f} s ({step * args.batch / len(targets):.1f} epochs)")
    return model.eval()


def predict(model: Projector, features: Encoded, batch: int = 4096) -> np.ndarray:
    out = []
    for start in range(0, len(features.masks), batch):
        rows = torch.arange(start, min(start + batch, len(features.masks)), device=features.masks.device)
        out.append(model.predict(*features.take(rows)).cpu())
    return torch.cat(out).numpy()


_COMPILE: dict = {}


def _compile_init(seed: int) -> None:
    from d2gc.agents.data import sampling

    _COMPILE["bodies"] = sampling.body_pool(seed)


def _compiles(job: tuple[list[int], int]) -> bool:
    from d2gc.agents.data import sampling

    ids, body = job
    return sampling.compiles(tokens.decode_design(ids), _COMPILE["bodies"][body]) is not None


def compile_rate(predicted: np.ndarray, bodies: np.ndarray, seed: int, workers: int, limit: int) -> dict:
    jobs = [(list(map(int, row)), int(b)) for row, b in zip(predicted[:limit], bodies[:limit])]
    with mp.get_context("fork").Pool(workers, initializer=_compile_init, initargs=(seed,)) as pool:
        ok = pool.map(_compiles, jobs, chunksize=16)
    return {"rate": round(sum(ok) / max(len(ok), 1), 4), "n": len(ok), "repair": "none"}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--designs", help="a design file to load (and extend with --generate-s)")
    parser.add_argument("--generate-s", type=float, default=0.0)
    parser.add_argument("--count", type=int, default=1_000_000, help="designs to try at most in this run")
    parser.add_argument("--workers", type=int, default=max(1, mp.cpu_count()))
    parser.add_argument("--encoder", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--variants", default="cross,prefix")
    parser.add_argument("--train-s", default="150,150")
    parser.add_argument("--per-design", type=int, default=4)
    parser.add_argument("--batch", type=int, default=1024)
    parser.add_argument("--lr", type=float, default=1e-3)
    parser.add_argument("--width", type=int, default=256)
    parser.add_argument("--layers", type=int, default=4)
    parser.add_argument("--compile-limit", type=int, default=2000)
    parser.add_argument("--limit-designs", type=int, help="train on the first N training designs only")
    parser.add_argument("--limit-held-out", type=int, help="evaluate on the first N held-out designs only")
    parser.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu")
    args = parser.parse_args(argv)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    from d2gc.agents.vocabulary import switches, vocabulary

    designs = designs_for(args)
    log(f"designs: {len(designs['index'])} valid of {designs['tried']} tried")
    limits = {"train": args.limit_designs, **{split: args.limit_held_out for split in dataset.SPLITS[1:]}}
    splits = {split: dataset.build(designs, split, args.per_design, args.workers, limits[split])
              for split in dataset.SPLITS}
    log("pairs: " + ", ".join(f"{k} {len(v.texts)}" for k, v in splits.items()))
    dtype = torch.bfloat16 if args.device == "cuda" else torch.float32
    encoder = SentenceEncoder(args.encoder, device=args.device, dtype=dtype)
    features = {split: Encoded(encoder, pairs.texts) for split, pairs in splits.items()}
    log("encoded")
    from d2gc.agents.data import sampling

    vocabularies = [vocabulary(body) for body in sampling.body_pool(args.seed)]
    report = {"seed": args.seed, "designs_valid": int(len(designs["index"])), "designs_tried": designs["tried"],
              "pairs": {k: len(v.texts) for k, v in splits.items()}, "variants": {},
              "args": {k: v for k, v in vars(args).items() if k not in ("designs", "encoder", "out")}}
    budgets = [float(s) for s in args.train_s.split(",")]
    for name, seconds in zip(args.variants.split(","), budgets):
        model = train_variant(name, switches(), features["train"], splits["train"], seconds, args)
        # Saved before the evaluation so that a run stopped during it still leaves the weights.
        save_projector(model, str(Path(args.out) / f"projector-{name}.safetensors"),
                       {"seed": args.seed, "designs_valid": report["designs_valid"], "variant": name})
        figures = {}
        for split in dataset.SPLITS[1:]:
            pairs = splits[split]
            predicted = predict(model, features[split])
            figures[split] = metrics.evaluate(predicted, pairs.targets, pairs.active, pairs.mentioned,
                                              pairs.body, vocabularies)
            if split == "test-held-out-frames":
                figures[split]["compile"] = compile_rate(predicted, pairs.body, args.seed, args.workers,
                                                         args.compile_limit)
            log(f"{name} {split}: {json.dumps(figures[split]['overall'])} {figures[split].get('compile', '')}")
        report["variants"][name] = figures
        (Path(args.out) / "report.json").write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
