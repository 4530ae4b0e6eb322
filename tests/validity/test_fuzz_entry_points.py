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
