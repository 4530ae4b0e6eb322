"""The long fuzz run over the 122-parameter design space.

    python bench/fuzz.py                    # 100,000 designs, seed 0, 2 worker processes
    python bench/fuzz.py --n 5000 --json    # a shorter run, machine-readable

Design i is generated from (seed, i) alone, so any design of a run can be rebuilt
(``--show I`` prints design I as YAML). Every parameter is at its minimum, maximum or
default often and anywhere in its range otherwise; every select option and both bools
appear. Bodies: GarmentCode's three mean bodies and smaller and larger bodies scaled from
them (one factor in [0.75, 1.3] with a 3% jitter per measurement, clamped to the plausible
ranges, kept only when the body reads back with no error).

Each design is compiled in a worker process with a time bound: a worker whose design uses
more than ``--timeout`` seconds of CPU time (read from /proc; wall-clock time where there is
no /proc), or more than ``--wall-timeout`` seconds of wall-clock time (a design that sleeps or
waits), is killed and the design is recorded as a hang, so a hang is a row of the table, not
the end of the run. CPU time is what a design costs: a run niced on a busy machine does not
turn slow turns into hangs; a worker that dies is recorded as a crash. Designs go through
:func:`d2gc.tools.space.compile_checked` (the design rules, then the compiler, as ``d2gc compile``
does) and their outcomes are those of :func:`d2gc.tools.space.classify`. Every ``--determinism-every``-th design is compiled
twice and its diagnostics and JSON bytes compared (:func:`compiled_alike`).
"""

from __future__ import annotations

import argparse
import functools
import gc
import json
import multiprocessing as mp
import os
import random
import sys
import tempfile
import time
import traceback
from collections import Counter
from collections.abc import Mapping
from multiprocessing.connection import wait
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from d2gc.tools.space import CRASH, HANG, INFEASIBLE, OUTCOMES, VALID  # noqa: E402

GARMENTCODE_VALID_SHARE = 0.42  # GarmentCode's own sampler (issue 5's measurement)
NONDETERMINISTIC = "nondeterministic"
# the long run attributes errors (which parameters the failing part read) without the repair
# search, which compiles a failing design up to 40 more times; `--repair full` measures the search
DEFAULT_REPAIR = "attribute"
WALL_FACTOR = 30  # the wall-clock bound per design, in CPU time bounds (a niced run on a busy machine crawls)


# --- generation ----------------------------------------------------------------------------

def _sampler(param, kind):
    """A function rng -> a value of ``param``: every parameter at its minimum, maximum or
    default often and anywhere in its range otherwise (one roll, then a uniform draw)."""
    if param.kind is kind.BOOL:
        return lambda rng: rng.random() < 0.5
    if param.is_select:
        allowed = param.allowed
        return lambda rng: rng.choice(allowed)
    low, high, default = param.low, param.high, param.default
    whole = param.kind is kind.INT

    def value(rng: random.Random):
        roll = rng.random()
        if roll < 0.15:
            drawn = low
        elif roll < 0.30:
            drawn = high
        elif roll < 0.45:
            drawn = default
        else:
            drawn = rng.uniform(low, high)
        return int(round(drawn)) if whole else float(drawn)
    return value


@functools.lru_cache(maxsize=1)
def _samplers() -> tuple:
    """(path, sampler) of every parameter, in the table's order (made once per process)."""
    from d2gc.inputs.params import PARAMS, Kind

    return tuple((p.path, _sampler(p, Kind)) for p in PARAMS)


def design_values(seed: int, index: int) -> dict:
    rng = random.Random(f"design:{seed}:{index}")
    return {path: sample(rng) for path, sample in _samplers()}


def _scaled_body(rng: random.Random):
    from d2gc.inputs.strategies import GARMENTCODE_BODIES, scaled_body

    base = GARMENTCODE_BODIES[rng.choice(sorted(GARMENTCODE_BODIES))]
    return scaled_body(base, rng, (0.75, 1.3))


@functools.lru_cache(maxsize=4)
def body_pool(seed: int, size: int = 24) -> list:
    """The three mean bodies and ``size`` scaled ones, the same for a seed in every process
    (made once per process; workers forked after :func:`warm_parent` inherit them)."""
    from d2gc.inputs.body import Body
    from d2gc.inputs.strategies import GARMENTCODE_BODIES

    pool = [Body(dict(values), name=name) for name, values in sorted(GARMENTCODE_BODIES.items())]
    rng = random.Random(f"bodies:{seed}")
    while len(pool) < 3 + size:
        body = _scaled_body(rng)
        if body is not None:
            pool.append(body)
    return pool


# --- one design ----------------------------------------------------------------------------

class _Context:
    def __init__(self, seed: int, library: list[str], program: str | None, determinism_every: int,
                 repair: str = DEFAULT_REPAIR):
        self.seed, self.library, self.program = seed, library, program
        self.determinism_every, self.repair = determinism_every, repair
        self.bodies = body_pool(seed)


def fuzz_design(seed: int, index: int):
    """Design ``index`` of ``seed``: every parameter given, as GarmentCode's sampler writes its
    designs, and so in its format (the design rules do not note each parameter the garment
    does not read, as they would for a hand-written sparse file)."""
    from d2gc.inputs.design import Design

    values = design_values(seed, index)
    return Design(values, frozenset(values), source_format="garmentcode")


def run_one(ctx: _Context, index: int) -> dict:
    from d2gc.tools.space import classify, compile_checked

    design = fuzz_design(ctx.seed, index)
    body = ctx.bodies[random.Random(f"body:{ctx.seed}:{index}").randrange(len(ctx.bodies))]
    started, cpu_started = time.perf_counter(), time.process_time()
    try:
        result = compile_checked(design, body, repair=ctx.repair, library_dirs=ctx.library,
                                 program=ctx.program, name="fuzz")
        sampled = bool(ctx.determinism_every) and index % ctx.determinism_every == 0
        # the compile validated the pattern; the sampled designs are validated again independently
        outcome, codes, params, reason = classify(result, revalidate=sampled)
        record = {"i": index, "outcome": outcome, "codes": list(codes), "params": list(params), "reason": reason}
        record.update(repair_facts(result))
        if record.get("suggestions"):
            record["verified"] = suggestion_builds(ctx, design, body, record["suggestions"][0])
        if sampled:
            again = compile_checked(design, body, repair=ctx.repair, library_dirs=ctx.library,
                                    program=ctx.program, name="fuzz")
            if not compiled_alike(result, again):
                record["nondeterministic"] = True
    except Exception as exc:  # the point of the run: record it, keep going
        record = {"i": index, "outcome": CRASH, "codes": [], "params": [],
                  "reason": f"{type(exc).__name__}: {exc}"[:300],
                  "where": traceback.format_exc().strip().splitlines()[-3:]}
    record["seconds"] = time.perf_counter() - started
    record["cpu_seconds"] = time.process_time() - cpu_started
    return record


def compiled_alike(first, second) -> bool:
    """Whether two compiles of one design gave the same diagnostics and the same JSON bytes. The
    diagnostics are compared as values, every field (their whole ctx too, so at least what their
    JSON holds), without writing them out; the patterns by the bytes written (the first's, as
    :func:`d2gc.tools.space.classify` wrote them for its round trip)."""
    from d2gc.pattern import gcjson
    from d2gc.tools.space import pattern_text

    if list(first.diagnostics) != list(second.diagnostics):
        return False
    return (pattern_text(first.pattern) if first.pattern else "") == \
        (gcjson.dumps(second.pattern) if second.pattern else "")


def repair_facts(result) -> dict:
    """What the repair did for a failing design: whether its errors were searched, and the
    suggestions (``{param, value, from}``, a pair search's carry ``with``) of its first error."""
    searched, suggestions, search = False, [], {}
    for error in (d for d in result.diagnostics if d.is_error):
        report = error.ctx.get("repair_search")  # ctx is frozen: mappings are read-only views
        if isinstance(report, Mapping):
            searched = searched or report.get("stopped") != "not-searched"
            found = [_plain(s) for s in error.ctx.get("suggestions") or () if isinstance(s, Mapping) and "param" in s]
            suggestions = suggestions or found
            search = search or _plain(report)
    return {"searched": searched, "suggestions": suggestions[:4], "search": search} if searched else {}


def _plain(value):
    """A frozen ctx value as plain dicts and lists (for the record, which goes through a pipe)."""
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def suggestion_builds(ctx: "_Context", design, body, suggestion: dict) -> bool:
    """Re-check a suggestion independently: the design with its value(s) compiles with no error."""
    from d2gc.tools.space import compile_checked

    changes = {suggestion["param"]: suggestion["value"], **{s["param"]: s["value"] for s in suggestion.get("with", ())}}
    again = compile_checked(design.with_values(changes), body, repair="off", library_dirs=ctx.library,
                            program=ctx.program, name="fuzz")
    return again.pattern is not None and not any(d.is_error for d in again.diagnostics)


def _worker(conn, progress, seed, library, program, determinism_every, repair) -> None:
    """Compile the chunks the parent sends; the records go back a batch at a time (at the end of
    a chunk, or sooner when a chunk runs long), and the design in progress is posted in
    ``progress`` (a :class:`_Progress`) for the parent's time bounds, instead of a message per design."""
    ctx = _Context(seed, library, program, determinism_every, repair)
    collector = ChunkCollector()
    conn.send(("idle", []))
    while True:
        chunk = conn.recv()
        if chunk is None:
            return
        batch, flushed = [], time.monotonic()
        for index in chunk:
            progress.post(index)
            batch.append(run_one(ctx, index))
            if time.monotonic() - flushed > FLUSH_S:
                conn.send(("done", batch))
                batch, flushed = [], time.monotonic()
        progress.post(None)
        conn.send(("idle", batch))
        collector.chunk_done()  # while the parent answers


class ChunkCollector:
    """The cyclic collector of a worker, run once a chunk instead of after every compile.

    A compile pauses the collector and frees what it allocates by reference counting (a fuzz run
    makes no cyclic garbage), yet the automatic passes after each compile walk the objects that
    survived it (0.07 ms a design, 0.6% of a worker's time). The worker collects at the end of each chunk
    instead (a chunk is at most ``--chunk`` designs, so cycles a design does leave stay bounded),
    and after the first chunk it freezes what survived it (the generated code and the caches its
    designs filled), which the passes then never walk again."""

    def __init__(self):
        gc.disable()
        self.chunks = 0

    def chunk_done(self) -> int:
        """Collect; returns the unreachable objects found."""
        found = gc.collect()
        self.chunks += 1
        if self.chunks == 1:
            gc.freeze()
        return found


# --- the pool with per-design time bounds --------------------------------------------------

FLUSH_S = 1.0  # a worker sends its records at least this often (seconds), whatever the chunk size


def cpu_seconds(pid: int) -> float | None:
    """CPU time (user + system) the process has used, from /proc/PID/stat; None without /proc."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return None


def own_cpu_seconds() -> float:
    """This process's CPU time (user + system), by the kernel's accounting that /proc reports."""
    times = os.times()
    return times.user + times.system


class _Progress:
    """The design a worker is on, when it started it (monotonic wall clock) and its CPU time
    then, in memory shared with the parent. The worker writes the index last and clears it
    first, so the parent, reading the index before and after the times, never pairs a design
    with another design's start."""

    IDLE = -1.0

    def __init__(self, mp_ctx):
        self.cells = mp_ctx.RawArray("d", [self.IDLE, 0.0, 0.0])

    def post(self, index: int | None) -> None:
        self.cells[0] = self.IDLE
        if index is not None:
            self.cells[1], self.cells[2] = time.monotonic(), own_cpu_seconds()
            self.cells[0] = float(index)

    def read(self) -> tuple[int, float, float] | None:
        """(index, wall-clock start, CPU time at the start) of the design in progress, or None."""
        index, since, cpu_since = self.cells[0], self.cells[1], self.cells[2]
        if index == self.IDLE or self.cells[0] != index:
            return None
        return int(index), since, cpu_since


class _Slot:
    def __init__(self, spawn):
        self.spawn = spawn
        self.process, self.conn, self.progress = spawn()
        self.chunk: list[int] = []
        self.ready = False

    def current(self) -> tuple[int, float, float] | None:
        return self.progress.read()

    def overrun(self, timeout: float, wall_timeout: float) -> str | None:
        """Why the current design counts as a hang, or None."""
        current = self.current()
        if current is None:
            return None
        _, since, cpu_since = current
        wall = time.monotonic() - since
        cpu = cpu_seconds(self.process.pid)
        if cpu is None:
            return f"no result within {timeout:g} s" if wall > timeout else None
        if cpu - cpu_since > timeout:
            return f"no result within {timeout:g} s of CPU time"
        return f"no result within {wall_timeout:g} s of wall-clock time" if wall > wall_timeout else None

    def stop(self) -> None:
        self.process.kill()
        self.process.join()
        self.conn.close()

    def start(self) -> None:
        self.process, self.conn, self.progress = self.spawn()
        self.ready = False


MIN_CHUNK = 4  # the smallest chunk near the end of a run (a message per chunk each way)


def plan_chunks(n: int, chunk_size: int, workers: int) -> list[list[int]]:
    """Designs 0..n-1 in the chunks handed out in turn: ``chunk_size`` designs, fewer towards the
    end (a share of what is left), so that the workers finish together instead of one of them
    compiling a whole last chunk while the others wait."""
    chunks, start = [], 0
    while start < n:
        size = min(chunk_size, max(MIN_CHUNK, -(-(n - start) // (2 * max(1, workers)))))
        chunks.append(list(range(start, min(start + size, n))))
        start += size
    return chunks


def warm_parent(seed: int, library, program) -> None:
    """Load the compiler, the checked library and the body pool in this process, before the
    workers fork from it: each one starts with them instead of loading (a fresh library
    snapshot: parsing) its own, and a worker restarted after a hang starts as fast."""
    from d2gc.lang import modules as lib
    from d2gc.pipeline import load_checked

    entry = Path(program) if program is not None else lib.BUILTIN_LIBRARY / lib.ENTRY_FILE
    load_checked(entry, lib.library_roots(list(library), entry if program is not None else None))
    body_pool(seed)
    gc.collect()
    gc.freeze()  # kept for the whole run: the collector never walks it again, in any worker


def fuzz(n: int, seed: int = 0, workers: int = 2, timeout: float = 10.0, chunk_size: int = 50,
         library=(), program=None, determinism_every: int = 10, progress=None,
         repair: str = DEFAULT_REPAIR, wall_timeout: float | None = None) -> dict:
    wall_timeout = wall_timeout if wall_timeout is not None else WALL_FACTOR * timeout
    mp_ctx = mp.get_context("fork" if sys.platform != "win32" else "spawn")
    if mp_ctx.get_start_method() == "fork":
        warm_parent(seed, library, program)

    def spawn():
        parent, child = mp_ctx.Pipe()
        posted = _Progress(mp_ctx)
        process = mp_ctx.Process(target=_worker, daemon=True,
                                 args=(child, posted, seed, list(library), program, determinism_every, repair))
        process.start()
        child.close()
        return process, parent, posted

    pending = plan_chunks(n, chunk_size, workers)
    pending.reverse()
    cpu_before = ProcessesCpu.now()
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
                kind, batch = conn.recv()
            except (EOFError, OSError):
                _lost(slot, records, CRASH, "the worker process died")
                continue
            _handle(slot, kind, batch, records, progress)
        for slot in slots:
            reason = slot.overrun(timeout, wall_timeout)
            if reason:
                _lost(slot, records, HANG, reason)
    for slot in slots:
        slot.conn.send(None)
        slot.process.join(timeout=5)
    elapsed = time.perf_counter() - started
    report = summarize(records, n, elapsed, workers, seed, timeout, repair)
    report["wall_timeout_s"] = wall_timeout
    report.update(ProcessesCpu.now().since(cpu_before).per_design(n, workers))
    return report


class ProcessesCpu(tuple):
    """(this process's CPU time, its ended children's) in seconds, by the kernel's accounting.

    The workers' per-design figure counts the designs' own time; this counts everything the run
    costs: the workers' whole processes (their start, the collector's passes, the messages) and
    the parent's loop, once the workers have ended and been joined."""

    @classmethod
    def now(cls) -> "ProcessesCpu":
        times = os.times()
        return cls((times.user + times.system, times.children_user + times.children_system))

    def since(self, before: "ProcessesCpu") -> "ProcessesCpu":
        return ProcessesCpu((self[0] - before[0], self[1] - before[1]))

    def per_design(self, n: int, workers: int) -> dict:
        parent, children = self
        if not n or parent + children <= 0:
            return {}
        total_ms = 1e3 * (parent + children) / n
        return {"parent_cpu_ms_per_design": round(1e3 * parent / n, 3),
                "run_cpu_ms_per_design": round(total_ms, 2),
                "designs_per_second_idle_cores_whole_run": round(1e3 * workers / total_ms, 1)}


def _handle(slot: _Slot, kind: str, batch: list[dict], records: list[dict], progress) -> None:
    done = {record["i"] for record in batch}
    slot.chunk = [index for index in slot.chunk if index not in done]
    for record in batch:
        records.append(record)
        if progress:
            progress(len(records))
    if kind == "idle":
        slot.ready = True


def _lost(slot: _Slot, records: list[dict], outcome: str, reason: str) -> None:
    """Record the design the worker was on, restart it, and hand the rest of its chunk back
    (the designs it compiled but had not yet sent again too: a design's record depends on
    the design alone)."""
    slot.stop()  # first: what it posted no longer changes
    current = slot.current()
    if current is not None and current[0] in slot.chunk:
        index, since, _ = current
        records.append({"i": index, "outcome": outcome, "codes": [], "params": [], "reason": reason,
                        "seconds": time.monotonic() - since})
        slot.chunk.remove(index)
    rest = list(slot.chunk)
    slot.chunk = []
    slot.start()
    if rest:
        # the restarted worker takes the rest of the chunk as soon as it is ready
        slot.chunk = rest
        slot.conn.recv()
        slot.conn.send(rest)


def repair_quality(records: list[dict]) -> dict:
    """Of the infeasible designs: how many the search ran for, how many got a suggestion, how
    many of those the fuzz run re-compiled and found building (``verified``), single or pair."""
    infeasible = [r for r in records if r["outcome"] == INFEASIBLE]
    searched = [r for r in infeasible if r.get("searched")]
    suggested = [r for r in searched if r.get("suggestions")]
    verified = [r for r in suggested if r.get("verified")]
    pairs = [r for r in verified if r["suggestions"][0].get("with")]
    count = len(infeasible) or 1
    unrepaired = [r["search"] for r in searched if not r.get("suggestions")]
    return {"infeasible": len(infeasible), "searched": len(searched), "suggested": len(suggested),
            "verified": len(verified), "verified_pairs": len(pairs),
            "unrepaired_stopped": dict(Counter(s.get("stopped") for s in unrepaired).most_common()),
            "unrepaired_pairs": dict(Counter(s.get("pairs", "not-run") for s in unrepaired).most_common()),
            "compiles_mean": round(sum(r["search"].get("compiles", 0) for r in searched) / (len(searched) or 1), 1),
            "verified_share_of_infeasible": round(len(verified) / count, 4),
            "verified_share_of_searched": round(len(verified) / (len(searched) or 1), 4)}


def summarize(records: list[dict], n: int, elapsed: float, workers: int, seed: int, timeout: float,
              repair: str = DEFAULT_REPAIR) -> dict:
    outcomes = Counter(r["outcome"] for r in records)
    infeasible = [r for r in records if r["outcome"] not in (VALID,)]
    codes = Counter(c for r in infeasible for c in r["codes"])
    params = Counter(p for r in records if r["outcome"] == INFEASIBLE for p in r["params"])
    # the most relevant parameter of each infeasible design (attribution lists many per design)
    first_params = Counter(r["params"][0] for r in records if r["outcome"] == INFEASIBLE and r["params"])
    examples = {}
    for r in sorted(records, key=lambda r: r["i"]):
        if r["outcome"] != VALID and r["outcome"] not in examples:
            examples[r["outcome"]] = {k: r[k] for k in ("i", "codes", "params", "reason") if k in r}
    slowest = max(records, key=lambda r: r.get("cpu_seconds", r["seconds"])) if records else None
    timed = [r["cpu_seconds"] for r in records if "cpu_seconds" in r]
    cpu_per_design = sum(timed) / len(timed) if timed else None
    return {
        "designs": n, "seed": seed, "workers": workers, "timeout_s": timeout, "repair": repair,
        "seconds": round(elapsed, 2),
        "designs_per_second": round(n / elapsed, 1) if elapsed else None,
        # the workers' own CPU time per design (the compile, its checks, the determinism re-compiles):
        # what a design costs whatever else loads the machine; workers / it is the rate on idle cores
        "cpu_ms_per_design": round(1e3 * cpu_per_design, 2) if cpu_per_design else None,
        "designs_per_second_idle_cores": round(workers / cpu_per_design, 1) if cpu_per_design else None,
        "outcomes": {o: outcomes.get(o, 0) for o in OUTCOMES},
        "shares": {o: round(outcomes.get(o, 0) / n, 4) if n else 0 for o in OUTCOMES},
        NONDETERMINISTIC: sum(1 for r in records if r.get("nondeterministic")),
        "nondeterministic_designs": sorted(r["i"] for r in records if r.get("nondeterministic"))[:20],
        "top_codes": codes.most_common(15),
        "top_params": params.most_common(15),
        "top_first_params": first_params.most_common(15),
        "examples": examples,
        "slowest": {"i": slowest["i"], "seconds": round(slowest["seconds"], 3),
                    "cpu_seconds": round(slowest.get("cpu_seconds", slowest["seconds"]), 3)} if slowest else None,
        "garmentcode_valid_share": GARMENTCODE_VALID_SHARE,
        **({"repair_quality": repair_quality(records)} if repair == "full" else {}),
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
                 f"time bound per design {report['timeout_s']:g} s CPU / {report.get('wall_timeout_s', 0):g} s wall, "
                 f"repair {report.get('repair')})")
    if report.get("cpu_ms_per_design"):
        lines.append(f"CPU time per design in the workers: {report['cpu_ms_per_design']} ms, so "
                     f"{report['designs_per_second_idle_cores']} designs/s on {report['workers']} idle cores")
    if report.get("run_cpu_ms_per_design"):
        lines.append(f"CPU time per design of the whole run (the workers' processes and the parent's "
                     f"{report['parent_cpu_ms_per_design']} ms): {report['run_cpu_ms_per_design']} ms, so "
                     f"{report['designs_per_second_idle_cores_whole_run']} designs/s on {report['workers']} idle cores")
    lines.append(f"GarmentCode's own sampler: {100 * report['garmentcode_valid_share']:.0f}% valid")
    lines.append("codes most often in failing designs: "
                 + ", ".join(f"{c} ({k})" for c, k in report["top_codes"]) or "none")
    lines.append("parameters most often named by infeasibility: "
                 + (", ".join(f"{p} ({k})" for p, k in report["top_params"]) or "none"))
    quality = report.get("repair_quality")
    if quality:
        lines.append(f"repair search: {quality['searched']} of {quality['infeasible']} infeasible designs searched, "
                     f"{quality['verified']} with a verified suggestion ({quality['verified_pairs']} pairs): "
                     f"{100 * quality['verified_share_of_infeasible']:.1f}% of infeasible, "
                     f"{100 * quality['verified_share_of_searched']:.1f}% of searched")
    lines.append("most relevant parameter of each infeasible design: "
                 + (", ".join(f"{p} ({k})" for p, k in report.get("top_first_params", ())) or "none"))
    for outcome, example in report["examples"].items():
        lines.append(f"first {outcome}: design {example['i']} {example.get('codes')} {example.get('reason') or ''}")
    if report.get("machine"):
        lines.append(f"machine: {report['machine']}")
        lines.append(f"command: {report['command']}")
    return "\n".join(lines) + "\n"


def library_banner(library, program) -> str | None:
    """A warning when the library itself does not check: every design would then fail alike."""
    from d2gc.lang import modules as lib
    from d2gc.pipeline import check_programs

    entry = program or str(lib.BUILTIN_LIBRARY / lib.ENTRY_FILE)
    errors = [d for d in check_programs([entry], library_dirs=library) if d.is_error]
    if not errors:
        return None
    first = errors[0]
    return (f"warning: the garment library has {len(errors)} static error(s), e.g. {first.location.short()}: "
            f"[{first.code}] {first.message}; the table measures that state of the library")


def snapshot_library(folder: Path) -> tuple[str, str]:
    """Copy the built-in library's programs into ``folder``: (its entry program, a digest of
    the files). The run then measures one state of the library, whatever is edited meanwhile."""
    import hashlib
    import shutil

    from d2gc.lang import modules as lib

    digest = hashlib.sha256()
    for source in sorted(lib.BUILTIN_LIBRARY.rglob("*.d2g")):
        target = folder / source.relative_to(lib.BUILTIN_LIBRARY)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, target)
        digest.update(str(source.relative_to(lib.BUILTIN_LIBRARY)).encode() + b"\0" + target.read_bytes())
    return str(folder / lib.ENTRY_FILE), digest.hexdigest()


def machine() -> str:
    import os
    import platform

    return f"{platform.node()}: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, " \
           f"Python {platform.python_version()}, {platform.system()} {platform.release()}"


def profile(args, top: int = 35) -> int:
    """Designs 0..n-1 in this process under cProfile, in chunks as a worker runs them (its
    collector too): the outcome counts and the costliest functions."""
    import cProfile
    import pstats

    ctx = _Context(args.seed, args.library, args.program, args.determinism_every, args.repair)
    profiler = cProfile.Profile()
    collector, records = ChunkCollector(), []
    started = time.perf_counter()
    profiler.enable()
    for chunk in plan_chunks(args.n, args.chunk, 1):
        records += [run_one(ctx, index) for index in chunk]
        collector.chunk_done()
    profiler.disable()
    gc.enable()
    elapsed = time.perf_counter() - started
    print(f"{args.n} designs in {elapsed:.1f} s under the profiler ({args.n / elapsed:.1f} designs/s, one process, "
          f"repair {args.repair}): {dict(Counter(r['outcome'] for r in records))}")
    stats = pstats.Stats(profiler, stream=sys.stdout).strip_dirs()
    stats.sort_stats("cumulative").print_stats(top)
    stats.sort_stats("tottime").print_stats(top)
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=100_000, help="number of designs (default 100000)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--timeout", type=float, default=10.0,
                        help="CPU seconds per design before it counts as a hang (default 10)")
    parser.add_argument("--wall-timeout", type=float, default=None,
                        help=f"wall-clock seconds per design before it counts as a hang (default {WALL_FACTOR} x timeout)")
    parser.add_argument("--chunk", type=int, default=50,
                        help="designs handed to a worker at a time (fewer towards the end of the run)")
    parser.add_argument("--determinism-every", type=int, default=10,
                        help="compile every k-th design twice and compare the bytes (0: never)")
    parser.add_argument("--library", action="append", default=[], metavar="DIR")
    parser.add_argument("--program", help="entry program instead of the built-in garment.d2g")
    parser.add_argument("--no-snapshot", dest="snapshot", action="store_false",
                        help="compile with the built-in library as it is on disk during the run, instead of a "
                             "copy taken at the start (a library edited mid-run then changes the results)")
    parser.add_argument("--repair", choices=("full", "attribute", "off"), default=DEFAULT_REPAIR,
                        help="what happens to errors that name no parameter: full (the repair search), "
                             f"attribute (the parameters involved, no search) or off (default {DEFAULT_REPAIR})")
    parser.add_argument("--profile", action="store_true",
                        help="run the designs in this process under cProfile and print where the time goes")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    parser.add_argument("--table", metavar="FILE", help="also write the text table to FILE")
    parser.add_argument("--progress-every", type=int, default=0, metavar="K",
                        help="print a progress line to stderr every K designs (default: a counter on a terminal)")
    parser.add_argument("--show", type=int, metavar="I", help="print design I of the seed as YAML and exit")
    args = parser.parse_args(argv)
    if args.show is not None:
        import yaml
        from d2gc.inputs.design import Design
        values = design_values(args.seed, args.show)
        print(yaml.safe_dump(Design(values, frozenset(values)).to_plain(sparse=True), sort_keys=False), end="")
        return 0
    if args.profile:
        return profile(args)
    snapshot = None
    if args.snapshot and args.program is None:
        snapshot = tempfile.TemporaryDirectory(prefix="d2gc-fuzz-library-")
        args.program, library_digest = snapshot_library(Path(snapshot.name))
    banner = library_banner(args.library, args.program)
    if banner:
        print(banner, file=sys.stderr)

    started = time.perf_counter()

    def progress(done: int) -> None:
        if args.progress_every and done % args.progress_every == 0:
            elapsed = time.perf_counter() - started
            print(f"{done}/{args.n} designs in {elapsed:.0f} s ({done / elapsed:.1f}/s)", file=sys.stderr, flush=True)
        elif sys.stderr.isatty() and done % 500 == 0:
            print(f"\r{done}/{args.n}", end="", file=sys.stderr, flush=True)

    report = fuzz(args.n, args.seed, args.workers, args.timeout, args.chunk, args.library, args.program,
                  args.determinism_every, progress, args.repair, args.wall_timeout)
    if banner:
        report["library_warning"] = banner
    if snapshot is not None:
        report["library_snapshot_sha256"] = library_digest
        snapshot.cleanup()
    report["machine"] = machine()
    report["command"] = " ".join(["python", "bench/fuzz.py", *(argv if argv is not None else sys.argv[1:])])
    print(json.dumps(report, indent=2) if args.json else format_table(report), end="\n" if args.json else "")
    if args.table:
        Path(args.table).write_text(format_table(report), encoding="utf-8")
    bad = sum(report["outcomes"][o] for o in OUTCOMES if o not in (VALID, INFEASIBLE)) + report[NONDETERMINISTIC]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
