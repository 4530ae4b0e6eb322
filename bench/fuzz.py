"""The long fuzz run over the 122-parameter design space.

    python bench/fuzz.py                    # 100,000 designs, seed 0, 2 worker processes
    python bench/fuzz.py --n 5000 --json    # a shorter run, machine-readable

Design i is generated from (seed, i) alone, so any design of a run can be rebuilt
(``--show I`` prints design I as YAML). Every parameter is at its minimum, maximum or
default often and anywhere in its range otherwise; every select option and both bools
appear. Bodies: GarmentCode's three mean bodies and smaller and larger bodies scaled from
them (one factor in [0.75, 1.3] with a 3% jitter per measurement, clamped to the plausible
ranges, kept only when the body reads back with no error).

Each design is compiled in a worker process with a time bound: a worker whose design runs
past ``--timeout`` is killed and the design is recorded as a hang, so a hang is a row of the
table, not the end of the run; a worker that dies is recorded as a crash. Designs go through
:func:`d2gc.space.compile_checked` (the design rules, then the compiler, as ``d2gc compile``
does) and their outcomes are those of :func:`d2gc.space.classify`. Every ``--determinism-every``-th design is compiled
twice and its JSON bytes compared.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import random
import sys
import time
import traceback
from collections import Counter
from multiprocessing.connection import wait
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from d2gc.space import CRASH, HANG, INFEASIBLE, OUTCOMES, VALID  # noqa: E402

GARMENTCODE_VALID_SHARE = 0.42  # GarmentCode's own sampler (issue 5's measurement)
NONDETERMINISTIC = "nondeterministic"


# --- generation ----------------------------------------------------------------------------

def _param_value(param, rng: random.Random):
    from d2gc.spec.params import Kind

    if param.kind is Kind.BOOL:
        return rng.random() < 0.5
    if param.is_select:
        return rng.choice(param.allowed)
    roll = rng.random()
    if roll < 0.15:
        value = param.low
    elif roll < 0.30:
        value = param.high
    elif roll < 0.45:
        value = param.default
    else:
        value = rng.uniform(param.low, param.high)
    return int(round(value)) if param.kind is Kind.INT else float(value)


def design_values(seed: int, index: int) -> dict:
    from d2gc.spec.params import PARAMS

    rng = random.Random(f"design:{seed}:{index}")
    return {p.path: _param_value(p, rng) for p in PARAMS}


def _scaled_body(rng: random.Random):
    from d2gc.spec.body import BY_NAME, read_body
    from d2gc.spec.source import load_text
    from d2gc.spec.strategies import GARMENTCODE_BODIES

    base = GARMENTCODE_BODIES[rng.choice(sorted(GARMENTCODE_BODIES))]
    factor = rng.uniform(0.75, 1.3)
    values = {}
    for name, value in base.items():
        spec = BY_NAME[name]
        scale = 1.0 if spec.unit == "deg" else factor * (1 + rng.uniform(-0.03, 0.03))
        values[name] = round(min(max(value * scale, spec.low), spec.high), 4)
    doc, _ = load_text(json.dumps({"body": values}), "<fuzz body>.json")
    body, problems = read_body(doc)
    return body if body is not None and not any(d.is_error for d in problems) else None


def body_pool(seed: int, size: int = 24) -> list:
    """The three mean bodies and ``size`` scaled ones, the same for a seed in every process."""
    from d2gc.spec.body import Body
    from d2gc.spec.strategies import GARMENTCODE_BODIES

    pool = [Body(dict(values), name=name) for name, values in sorted(GARMENTCODE_BODIES.items())]
    rng = random.Random(f"bodies:{seed}")
    while len(pool) < 3 + size:
        body = _scaled_body(rng)
        if body is not None:
            pool.append(body)
    return pool


# --- one design ----------------------------------------------------------------------------

class _Context:
    def __init__(self, seed: int, library: list[str], program: str | None, determinism_every: int):
        self.seed, self.library, self.program = seed, library, program
        self.determinism_every = determinism_every
        self.bodies = body_pool(seed)


def run_one(ctx: _Context, index: int) -> dict:
    from d2gc.compiler import gcjson
    from d2gc.space import classify, compile_checked
    from d2gc.spec.design import Design

    values = design_values(ctx.seed, index)
    design = Design(values, frozenset(values))
    body = ctx.bodies[random.Random(f"body:{ctx.seed}:{index}").randrange(len(ctx.bodies))]
    started = time.perf_counter()
    try:
        result = compile_checked(design, body, library_dirs=ctx.library, program=ctx.program, name="fuzz")
        outcome, codes, params, reason = classify(result)
        record = {"i": index, "outcome": outcome, "codes": list(codes), "params": list(params), "reason": reason}
        if ctx.determinism_every and index % ctx.determinism_every == 0:
            again = compile_checked(design, body, library_dirs=ctx.library, program=ctx.program, name="fuzz")
            first = gcjson.dumps(result.pattern) if result.pattern else ""
            second = gcjson.dumps(again.pattern) if again.pattern else ""
            if first != second or [d.to_json() for d in result.diagnostics] != \
                    [d.to_json() for d in again.diagnostics]:
                record["nondeterministic"] = True
    except Exception as exc:  # the point of the run: record it, keep going
        record = {"i": index, "outcome": CRASH, "codes": [], "params": [],
                  "reason": f"{type(exc).__name__}: {exc}"[:300],
                  "where": traceback.format_exc().strip().splitlines()[-3:]}
    record["seconds"] = time.perf_counter() - started
    return record


def _worker(conn, seed, library, program, determinism_every) -> None:
    ctx = _Context(seed, library, program, determinism_every)
    conn.send(("ready", None))
    while True:
        chunk = conn.recv()
        if chunk is None:
            return
        for index in chunk:
            conn.send(("start", index))
            conn.send(("done", run_one(ctx, index)))
        conn.send(("idle", None))


# --- the pool with per-design time bounds --------------------------------------------------

class _Slot:
    def __init__(self, spawn):
        self.spawn = spawn
        self.process, self.conn = spawn()
        self.chunk: list[int] = []
        self.current: int | None = None
        self.since = 0.0
        self.ready = False

    def restart(self) -> None:
        self.process.kill()
        self.process.join()
        self.conn.close()
        self.process, self.conn = self.spawn()
        self.current, self.ready = None, False


def fuzz(n: int, seed: int = 0, workers: int = 2, timeout: float = 10.0, chunk_size: int = 50,
         library=(), program=None, determinism_every: int = 10, progress=None) -> dict:
    mp_ctx = mp.get_context("fork" if sys.platform != "win32" else "spawn")

    def spawn():
        parent, child = mp_ctx.Pipe()
        process = mp_ctx.Process(target=_worker, args=(child, seed, list(library), program, determinism_every),
                                 daemon=True)
        process.start()
        child.close()
        return process, parent

    pending = [list(range(start, min(start + chunk_size, n))) for start in range(0, n, chunk_size)]
    pending.reverse()
    slots = [_Slot(spawn) for _ in range(workers)]
    records: list[dict] = []
    started = time.perf_counter()
    while len(records) < n:
        for slot in slots:
            if slot.ready and not slot.chunk and pending:
                slot.chunk = pending.pop()
                slot.conn.send(slot.chunk)
                slot.ready = False
        for conn in wait([s.conn for s in slots], timeout=0.2):
            slot = next(s for s in slots if s.conn is conn)
            try:
                kind, payload = conn.recv()
            except (EOFError, OSError):
                _lost(slot, records, CRASH, "the worker process died")
                continue
            _handle(slot, kind, payload, records, progress)
        now = time.perf_counter()
        for slot in slots:
            if slot.current is not None and now - slot.since > timeout:
                _lost(slot, records, HANG, f"no result within {timeout:g} s")
    for slot in slots:
        slot.conn.send(None)
        slot.process.join(timeout=5)
    elapsed = time.perf_counter() - started
    return summarize(records, n, elapsed, workers, seed, timeout)


def _handle(slot: _Slot, kind: str, payload, records: list[dict], progress) -> None:
    if kind == "ready" or kind == "idle":
        slot.ready = True
        slot.chunk = []
    elif kind == "start":
        slot.current, slot.since = payload, time.perf_counter()
    elif kind == "done":
        records.append(payload)
        slot.chunk.remove(payload["i"])
        slot.current = None
        if progress:
            progress(len(records))


def _lost(slot: _Slot, records: list[dict], outcome: str, reason: str) -> None:
    """Record the design the worker was on, restart it, and hand its other designs back."""
    if slot.current is not None:
        records.append({"i": slot.current, "outcome": outcome, "codes": [], "params": [], "reason": reason,
                        "seconds": time.perf_counter() - slot.since})
        slot.chunk.remove(slot.current)
    rest = list(slot.chunk)
    slot.chunk = []
    slot.restart()
    if rest:
        # the restarted worker takes the rest of the chunk as soon as it is ready
        slot.chunk = rest
        kind, _ = slot.conn.recv()
        slot.conn.send(rest)


def summarize(records: list[dict], n: int, elapsed: float, workers: int, seed: int, timeout: float) -> dict:
    outcomes = Counter(r["outcome"] for r in records)
    infeasible = [r for r in records if r["outcome"] not in (VALID,)]
    codes = Counter(c for r in infeasible for c in r["codes"])
    params = Counter(p for r in records if r["outcome"] == INFEASIBLE for p in r["params"])
    examples = {}
    for r in sorted(records, key=lambda r: r["i"]):
        if r["outcome"] != VALID and r["outcome"] not in examples:
            examples[r["outcome"]] = {k: r[k] for k in ("i", "codes", "params", "reason") if k in r}
    slowest = max(records, key=lambda r: r["seconds"]) if records else None
    return {
        "designs": n, "seed": seed, "workers": workers, "timeout_s": timeout, "seconds": round(elapsed, 2),
        "designs_per_second": round(n / elapsed, 1) if elapsed else None,
        "outcomes": {o: outcomes.get(o, 0) for o in OUTCOMES},
        "shares": {o: round(outcomes.get(o, 0) / n, 4) if n else 0 for o in OUTCOMES},
        NONDETERMINISTIC: sum(1 for r in records if r.get("nondeterministic")),
        "nondeterministic_designs": sorted(r["i"] for r in records if r.get("nondeterministic"))[:20],
        "top_codes": codes.most_common(15),
        "top_params": params.most_common(15),
        "examples": examples,
        "slowest": {"i": slowest["i"], "seconds": round(slowest["seconds"], 3)} if slowest else None,
        "garmentcode_valid_share": GARMENTCODE_VALID_SHARE,
    }


def format_table(report: dict) -> str:
    n = report["designs"] or 1
    lines = [f"{'outcome':30} {'designs':>9} {'share':>8}"]
    for outcome, count in report["outcomes"].items():
        lines.append(f"{outcome:30} {count:9d} {100 * count / n:7.2f}%")
    lines.append(f"{NONDETERMINISTIC:30} {report[NONDETERMINISTIC]:9d}   (of the designs compiled twice)"
                 + (f": designs {report['nondeterministic_designs']}" if report[NONDETERMINISTIC] else ""))
    lines.append(f"{report['designs']} designs in {report['seconds']} s with {report['workers']} workers: "
                 f"{report['designs_per_second']} designs/s (seed {report['seed']}, "
                 f"time bound {report['timeout_s']:g} s per design)")
    lines.append(f"GarmentCode's own sampler: {100 * report['garmentcode_valid_share']:.0f}% valid")
    lines.append("codes most often in failing designs: "
                 + ", ".join(f"{c} ({k})" for c, k in report["top_codes"]) or "none")
    lines.append("parameters most often named by infeasibility: "
                 + (", ".join(f"{p} ({k})" for p, k in report["top_params"]) or "none"))
    for outcome, example in report["examples"].items():
        lines.append(f"first {outcome}: design {example['i']} {example.get('codes')} {example.get('reason') or ''}")
    return "\n".join(lines) + "\n"


def library_banner(library, program) -> str | None:
    """A warning when the library itself does not check: every design would then fail alike."""
    from d2gc.compiler import library as lib
    from d2gc.compiler.pipeline import check_programs

    entry = program or str(lib.BUILTIN_LIBRARY / lib.ENTRY_FILE)
    errors = [d for d in check_programs([entry], library_dirs=library) if d.is_error]
    if not errors:
        return None
    first = errors[0]
    return (f"warning: the garment library has {len(errors)} static error(s), e.g. {first.location.short()}: "
            f"[{first.code}] {first.message}; the table measures that state of the library")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=100_000, help="number of designs (default 100000)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--timeout", type=float, default=10.0, help="seconds per design before it counts as a hang")
    parser.add_argument("--chunk", type=int, default=50, help="designs handed to a worker at a time")
    parser.add_argument("--determinism-every", type=int, default=10,
                        help="compile every k-th design twice and compare the bytes (0: never)")
    parser.add_argument("--library", action="append", default=[], metavar="DIR")
    parser.add_argument("--program", help="entry program instead of the built-in garment.d2g")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    parser.add_argument("--show", type=int, metavar="I", help="print design I of the seed as YAML and exit")
    args = parser.parse_args(argv)
    if args.show is not None:
        import yaml
        from d2gc.spec.design import Design
        values = design_values(args.seed, args.show)
        print(yaml.safe_dump(Design(values, frozenset(values)).to_plain(sparse=True), sort_keys=False), end="")
        return 0
    banner = library_banner(args.library, args.program)
    if banner:
        print(banner, file=sys.stderr)

    def progress(done: int) -> None:
        if sys.stderr.isatty() and done % 500 == 0:
            print(f"\r{done}/{args.n}", end="", file=sys.stderr, flush=True)

    report = fuzz(args.n, args.seed, args.workers, args.timeout, args.chunk, args.library, args.program,
                  args.determinism_every, progress)
    if banner:
        report["library_warning"] = banner
    print(json.dumps(report, indent=2) if args.json else format_table(report), end="\n" if args.json else "")
    bad = sum(report["outcomes"][o] for o in OUTCOMES if o not in (VALID, INFEASIBLE)) + report[NONDETERMINISTIC]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
