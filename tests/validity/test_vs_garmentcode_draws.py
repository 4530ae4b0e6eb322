"""The side-by-side benchmark's draws: the warm-up designs are other designs than the timed ones."""

import importlib.util
from pathlib import Path

BENCH = Path(__file__).resolve().parents[2] / "bench" / "vs_garmentcode.py"


def _bench():
    spec = importlib.util.spec_from_file_location("vs_garmentcode_under_test", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _strata(sizes: dict[str, int]) -> dict[str, list[Path]]:
    return {name: [Path("random") / f"{name}-{i:03d}" for i in range(size)] for name, size in sizes.items()}


def test_warmup_designs_are_apart_from_the_timed_cases_and_fixed_by_the_seed():
    bench = _bench()
    strata = _strata({"skirts": 30, "pants": 12, "dresses": 5})
    plan = bench.draw(strata, 10, seed=25)
    warmup = bench.warmup_draw(strata, plan, 10, seed=25)
    for name, folders in strata.items():
        assert not set(warmup[name]) & set(plan[name])
        assert set(warmup[name]) <= set(folders)
        assert len(warmup[name]) == min(10, len(folders) - len(plan[name]))
    assert warmup == bench.warmup_draw(strata, plan, 10, seed=25)
    assert warmup["dresses"] == []  # all five timed, none left to warm up with


def test_no_warmup_when_asked_for_none():
    bench = _bench()
    strata = _strata({"skirts": 30})
    plan = bench.draw(strata, 10, seed=1)
    assert bench.warmup_draw(strata, plan, 0, seed=1) == {"skirts": []}
