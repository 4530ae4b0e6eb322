"""The design agents on the prompt set (bench/prompts/agents.yaml), per backend.

For each prompt and backend, the whole ``d2gc design`` session runs in process (the question
flow, the compile, the repair loop) and is measured:

* schema-valid rate: the share of the model's replies that follow the answer schema exactly (a
  JSON object with every question answered by one of its labels or ``unsure``, nothing else);
* compile rate: the share of prompts whose final design builds with no error (and, before any
  repair, whose first design does);
* repair rounds: the model rounds and the verified-suggestion rounds the repair loop spent;
* re-asks: the rounds of re-asking missing or invalid answers;
* attribute accuracy: the share of the prompt set's predicates the final design satisfies.

    python bench/agents_eval.py --backend lookup --out bench/results/agents-lookup.json
    python bench/agents_eval.py --backend local --seed 0 --out bench/results/agents-local.json

``--backend unsure`` is the floor: a scripted model that answers ``unsure`` to everything.
"""

from __future__ import annotations

import argparse
import json
import platform
import re
import sys
import time
from pathlib import Path
from typing import Any, Mapping

import yaml

from d2gc.agents.backends import get_backend
from d2gc.agents.backends.base import BackendError
from d2gc.agents.backends.scripted import ScriptedBackend
from d2gc.agents.designer import design_from_brief
from d2gc.agents.flow import Brief
from d2gc.agents.transcript import Transcript
from d2gc.inputs.params import defaults

PROMPTS = Path(__file__).resolve().parent / "prompts" / "agents.yaml"
PREDICATE = re.compile(r"^\s*(==|!=|<=|>=|<|>|in)\s+(.*)$")


def load_prompts(path: Path = PROMPTS) -> list[dict]:
    return yaml.safe_load(path.read_text(encoding="utf-8"))["prompts"]


def holds(predicate: str, value: Any) -> bool:
    """Whether ``value`` satisfies ``"OP VALUE"`` (numbers compared within 1e-9)."""
    match = PREDICATE.match(predicate)
    if match is None:
        raise ValueError(f"not a predicate: {predicate!r}")
    op, expected = match.group(1), yaml.safe_load(match.group(2))
    if op == "in":
        return any(_equal(value, e) for e in expected)
    if op in ("==", "!="):
        return _equal(value, expected) == (op == "==")
    if not _number(value) or not _number(expected):
        return False
    return {"<": value < expected - 1e-9, "<=": value <= expected + 1e-9,
            ">": value > expected + 1e-9, ">=": value >= expected - 1e-9}[op]


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _equal(a: Any, b: Any) -> bool:
    if _number(a) and _number(b):
        return abs(a - b) <= 1e-9
    return a == b and type(a) is type(b)


def effective_values(document: Mapping) -> dict:
    from d2gc.inputs.design import iter_leaves

    return {**defaults(), **dict(iter_leaves(document["design"]))}


def schema_valid(exchange: dict) -> bool:
    """The reply follows the request's schema exactly."""
    schema, value = exchange["request"]["schema"], exchange.get("reply", {}).get("value")
    if not isinstance(value, dict) or schema is None:
        return False
    properties = schema["properties"]
    return set(value) == set(properties) and all(
        isinstance(v, str) and v in properties[k]["enum"] for k, v in value.items())


def unsure_backend(options: Mapping) -> ScriptedBackend:
    return ScriptedBackend([], lambda request: {p: "unsure" for p in request.schema["properties"]})


def make_backend(name: str, options: Mapping):
    return unsure_backend(options) if name == "unsure" else get_backend(name, options)


def run_prompt(backend, prompt: dict, seed: int | None, transcripts: Path | None = None) -> dict:
    """One prompt's measures; with ``transcripts``, its transcript is written there as ID.jsonl."""
    started = time.perf_counter()
    transcript = Transcript()
    try:
        run = design_from_brief(backend, Brief(prompt["text"]), seed=seed, transcript=transcript)
    except BackendError as error:
        _save(transcripts, prompt, transcript)
        return {"id": prompt["id"], "kind": prompt["kind"], "error": f"{error.code}: {error.message}",
                "seconds": round(time.perf_counter() - started, 3)}
    _save(transcripts, prompt, transcript)
    records = run.transcript.records
    exchanges = [r for r in records if r["kind"] == "exchange"]
    first_compile = next(r for r in records if r.get("step") == "compile")
    values = effective_values(run.document)
    checks = {path: holds(predicate, values.get(path)) for path, predicate in prompt["expect"].items()}
    return {
        "id": prompt["id"], "kind": prompt["kind"], "ok": run.ok, "first_compile_ok": first_compile["ok"],
        "replies": len(exchanges), "schema_valid_replies": sum(schema_valid(e) for e in exchanges),
        "reasks": run.flow.reasks, "model_repair_rounds": run.repair.model_rounds,
        "verified_repairs": len(run.repair.applied), "errors": sorted({d.code for d in run.result.errors}),
        "attributes": checks, "seconds": round(time.perf_counter() - started, 3),
    }


def _save(folder: Path | None, prompt: dict, transcript: Transcript) -> None:
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        (folder / f"{prompt['id']}.jsonl").write_bytes(transcript.to_jsonl())


def summary(backend: str, rows: list[dict], seed: int | None) -> dict:
    done = [r for r in rows if "error" not in r]
    replies = sum(r["replies"] for r in done)
    checks = [ok for r in done for ok in r["attributes"].values()]
    by_kind: dict[str, list[bool]] = {}
    for r in done:
        by_kind.setdefault(r["kind"], []).extend(r["attributes"].values())
    return {
        "backend": backend, "seed": seed, "prompts": len(rows), "backend_errors": len(rows) - len(done),
        "schema_valid_rate": _rate(sum(r["schema_valid_replies"] for r in done), replies),
        "compile_rate": _rate(sum(r["ok"] for r in done), len(rows)),
        "first_compile_rate": _rate(sum(r["first_compile_ok"] for r in done), len(rows)),
        "mean_reasks": _mean([r["reasks"] for r in done]),
        "mean_model_repair_rounds": _mean([r["model_repair_rounds"] for r in done]),
        "mean_verified_repairs": _mean([r["verified_repairs"] for r in done]),
        "attribute_accuracy": _rate(sum(checks), len(checks)),
        "attribute_accuracy_by_kind": {k: _rate(sum(v), len(v)) for k, v in sorted(by_kind.items())},
        "mean_seconds": _mean([r["seconds"] for r in rows]),
        "machine": f"{platform.machine()} {platform.python_version()}",
        "rows": rows,
    }


def _rate(n: int, d: int) -> float | None:
    return round(n / d, 4) if d else None


def _mean(values: list[float]) -> float | None:
    return round(sum(values) / len(values), 3) if values else None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--backend", default="lookup", help="a registered backend, or `unsure` (the floor)")
    parser.add_argument("--model", help="model option for the backend")
    parser.add_argument("--base-url", help="base_url option for the backend")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--prompts", type=Path, default=PROMPTS)
    parser.add_argument("--limit", type=int, help="only the first N prompts")
    parser.add_argument("--out", type=Path, help="write the summary (JSON) here; default: standard output")
    parser.add_argument("--transcripts", type=Path, metavar="DIR", help="write each prompt's transcript to DIR/ID.jsonl")
    args = parser.parse_args(argv)
    options = {k: v for k, v in {"model": args.model, "base_url": args.base_url}.items() if v is not None}
    try:
        backend = make_backend(args.backend, options)
    except BackendError as error:
        print(f"backend {args.backend}: {error.code}: {error.message}", file=sys.stderr)
        return 2
    prompts = load_prompts(args.prompts)[:args.limit]
    rows = []
    for prompt in prompts:
        rows.append(run_prompt(backend, prompt, args.seed, args.transcripts))
        row = rows[-1]
        print(f"{row['id']:22} ok={row.get('ok')} attrs={sum(row.get('attributes', {}).values())}/"
              f"{len(row.get('attributes', {}))} {row['seconds']}s", file=sys.stderr)
    text = json.dumps(summary(args.backend, rows, args.seed), indent=1, sort_keys=False) + "\n"
    if args.out:
        args.out.write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
