"""The fuzz entry points: bench/fuzz.py (the long run's machinery) and bench/fuzz_parsers.py."""

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from d2gc.tools.space import CRASH, HANG, INFEASIBLE, OUTCOMES, VALID

REPO = Path(__file__).resolve().parents[2]
TUBE_PROGRAM = str(Path(__file__).resolve().parent / "fixtures" / "tube_library" / "garment.d2g")


@pytest.fixture(scope="module")
def fuzz():
    import fuzz  # bench/, on sys.path through tests/conftest.py
    return fuzz


@pytest.fixture(scope="module")
def fuzz_parsers():
    import fuzz_parsers
    return fuzz_parsers


def test_generated_designs_are_valid_and_reproducible(fuzz):
    from d2gc.inputs.params import BY_PATH
    from d2gc.inputs.value_checks import check_param

    first = fuzz.design_values(7, 123)
    assert first == fuzz.design_values(7, 123) and first != fuzz.design_values(7, 124)
    assert set(first) == set(BY_PATH)
    for path, value in first.items():
        _, problems = check_param(BY_PATH[path], value, None)
        assert not problems, (path, value, problems)
    pool = fuzz.body_pool(0, size=6)
    assert len(pool) == 9 and pool[0].name == "mean_all"
    heights = [b["height"] for b in pool]
    assert min(heights) < 150 < 190 < max(heights)  # small and large bodies, not just the means


def _reference_design_values(seed: int, index: int) -> dict:
    """The sampling rule as the module states it, written plainly: one roll per parameter
    (minimum, maximum, default, else uniform), a coin for a bool, a choice for a select."""
    import random

    from d2gc.inputs.params import PARAMS, Kind

    rng = random.Random(f"design:{seed}:{index}")
    values = {}
    for param in PARAMS:
        if param.kind is Kind.BOOL:
            values[param.path] = rng.random() < 0.5
            continue
        if param.is_select:
            values[param.path] = rng.choice(param.allowed)
            continue
        roll = rng.random()
        value = param.low if roll < 0.15 else param.high if roll < 0.30 else param.default if roll < 0.45 \
            else rng.uniform(param.low, param.high)
        values[param.path] = int(round(value)) if param.kind is Kind.INT else float(value)
    return values


def test_the_sampler_draws_what_the_plain_rule_draws(fuzz):
    """A design of an earlier run's table (``--show I``) is rebuilt value for value."""
    for seed, index in [(0, 0), (0, 1), (0, 977), (3, 5), (11, 12345)]:
        drawn, reference = fuzz.design_values(seed, index), _reference_design_values(seed, index)
        assert list(drawn) == list(reference)
        assert all(drawn[p] == reference[p] and type(drawn[p]) is type(reference[p]) for p in drawn)


def _recording_summaries(fuzz, monkeypatch) -> list:
    """The records each fuzz run summarises (fuzz.summarize sees every design's record)."""
    kept = []
    real = fuzz.summarize

    def capture(records, *args, **kwargs):
        kept.append(list(records))
        return real(records, *args, **kwargs)

    monkeypatch.setattr(fuzz, "summarize", capture)
    return kept


def _rows(records) -> dict:
    return {r["i"]: (r["outcome"], r["codes"], r["params"]) for r in records}


def test_fuzz_run_counts_every_design(fuzz):
    report = fuzz.fuzz(60, seed=3, workers=2, timeout=20, chunk_size=7, program=TUBE_PROGRAM,
                       determinism_every=5)
    assert sum(report["outcomes"].values()) == 60
    assert set(report["outcomes"]) == set(OUTCOMES)
    assert report["outcomes"][CRASH] == report["outcomes"][HANG] == 0
    assert report["outcomes"][VALID] + report["outcomes"][INFEASIBLE] >= 55
    assert report["nondeterministic"] == 0 and report["designs_per_second"] > 0
    table = fuzz.format_table(report)
    assert "designs/s" in table and "GarmentCode's own sampler: 42% valid" in table


def test_a_hang_and_a_dying_worker_are_rows_of_the_table(fuzz, monkeypatch):
    real = fuzz.run_one

    def flaky(ctx, index):
        if index == 5:
            time.sleep(60)  # a hang: the parent must kill this worker and go on
        if index == 8:
            while True:  # a hang that burns CPU: caught by the CPU-time bound
                pass
        if index == 11:
            os._exit(3)  # a worker that dies (a segfault in a C extension looks like this)
        return real(ctx, index)

    monkeypatch.setattr(fuzz, "run_one", flaky)  # the workers are forked: they inherit it
    started = time.perf_counter()
    # the sleeping design uses no CPU time: the wall-clock bound catches it
    report = fuzz.fuzz(20, seed=1, workers=2, timeout=1.5, wall_timeout=6, chunk_size=4, program=TUBE_PROGRAM)
    assert time.perf_counter() - started < 40
    assert report["outcomes"][HANG] == 2 and report["outcomes"][CRASH] == 1
    assert sum(report["outcomes"].values()) == 20
    assert report["examples"][HANG]["i"] == 5 and report["examples"][CRASH]["i"] == 11


def test_a_lost_worker_s_unsent_records_are_compiled_again_once(fuzz, monkeypatch):
    """A worker sends its records a chunk at a time: when it dies (or hangs), the designs it
    compiled but had not sent go to its replacement, and every design is one row, with the
    row a run without failures gives."""
    real = fuzz.run_one

    def flaky(ctx, index):
        if index in (6, 13):  # late in their chunks: designs before them were compiled, not yet sent
            os._exit(3)
        return real(ctx, index)

    kept = _recording_summaries(fuzz, monkeypatch)
    fuzz.fuzz(16, seed=2, workers=2, timeout=20, chunk_size=8, program=TUBE_PROGRAM, determinism_every=0)
    monkeypatch.setattr(fuzz, "run_one", flaky)
    fuzz.fuzz(16, seed=2, workers=2, timeout=20, chunk_size=8, program=TUBE_PROGRAM, determinism_every=0)
    clean, lost = kept
    assert sorted(r["i"] for r in lost) == list(range(16))  # each design once
    assert {i for i, row in _rows(lost).items() if row[0] == CRASH} == {6, 13}
    assert {i: row for i, row in _rows(lost).items() if i not in (6, 13)} == \
        {i: row for i, row in _rows(clean).items() if i not in (6, 13)}


def test_the_posted_progress_reads_back_and_clears(fuzz):
    import multiprocessing

    progress = fuzz._Progress(multiprocessing.get_context("fork"))
    assert progress.read() is None
    before = time.monotonic()
    progress.post(41)
    index, since, cpu_since = progress.read()
    assert index == 41 and before <= since <= time.monotonic() and 0 <= cpu_since <= fuzz.own_cpu_seconds()
    progress.post(None)
    assert progress.read() is None


def test_parser_targets_take_every_seed_and_hostile_input(fuzz_parsers):
    seeds = fuzz_parsers.seeds()
    assert len(seeds) > 20
    hostile = [b"\x00" + b"[" * 50_000, b"\x01" + b"{" * 50_000, b"\x04" + b"(" * 20_000,
               b"\x02a: &a [1]\nb: &b [*a, *a, *a, *a]\nc: &c [*b, *b, *b, *b]\nd: [*c, *c, *c, *c]\n",
               b"\x03\xff\xfe\x00garbage",
               b"\x02design: !!python/object:os.system ls\n", b"\x01{\"design\": NaN}", b"\x04" + b"\x00" * 100]
    for data in seeds + hostile:
        fuzz_parsers.one_input(data)  # raises for a finding


# Found by this target: the garment parser's string unescaping once went through Python's
# unicode_escape codec and raised on a malformed escape. Unknown escapes now stay as written.
@pytest.mark.parametrize("program", [b'const A = "\\u"', b'const A = "\\x4"', b'const A = "\\N{nope}"'])
def test_bad_string_escapes_are_syntax_errors(fuzz_parsers, program):
    fuzz_parsers.one_input(b"\x04" + program)


@pytest.mark.slow
def test_atheris_fuzzes_the_parsers_for_20_seconds(tmp_path):
    pytest.importorskip("atheris")
    done = subprocess.run([sys.executable, str(REPO / "bench" / "fuzz_parsers.py"), "--seconds", "20",
                           "--artifacts", str(tmp_path)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "Done" in done.stderr and "stat::number_of_executed_units" in done.stderr
    assert not list(tmp_path.glob("crash-*")) and not list(tmp_path.glob("timeout-*"))


def test_the_chunks_shrink_towards_the_end_and_hold_every_design_once(fuzz):
    chunks = fuzz.plan_chunks(2000, 50, 2)
    assert [i for chunk in chunks for i in chunk] == list(range(2000))
    sizes = [len(chunk) for chunk in chunks]
    assert max(sizes) == 50 and sizes[0] == 50
    assert sizes == sorted(sizes, reverse=True)  # never a larger chunk after a smaller one
    assert sizes[-1] <= fuzz.MIN_CHUNK  # the last chunks are a few designs: the workers end together
    assert fuzz.plan_chunks(3, 50, 2) == [[0, 1, 2]]
    assert fuzz.plan_chunks(10, 3, 2) == [[0, 1, 2], [3, 4, 5], [6, 7, 8], [9]]
