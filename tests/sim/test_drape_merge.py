"""bench/drape_merge.py's summary: SSR, failures and the throughput per garment."""

from __future__ import annotations

import json
from pathlib import Path

import drape_merge  # bench/, on sys.path through tests/conftest.py


def _rows(path: Path, rows: list[dict]) -> Path:
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    return path


def _row(case: str, elapsed: float, success: bool = True, **extra) -> dict:
    return {"case": case, "success": success, "reason": None if success else "slid-off",
            "reasons": [] if success else ["slid-off"], "wall_s": 1.0, "elapsed_s": elapsed, **extra}


def test_garments_side_by_side_count_from_the_first_end_to_the_last(tmp_path, capsys):
    # four garments in two slots end at 10, 12, 20 and 26 s: three ended in the 16 s after the first
    rows = [_row("a", 10.0, slots=2, first_batch=True), _row("b", 12.0, slots=2, first_batch=True),
            _row("c", 20.0, slots=2), _row("d", 26.0, False, slots=2)]
    summary = drape_merge.merge(tmp_path / "out", [_rows(tmp_path / "rows.jsonl", rows)])
    assert summary["throughput_s_per_garment"] == 16.0 / 3
    assert (summary["cases"], summary["succeeded"]) == (4, 3)
    assert summary["failures"] == {"d": ["slid-off"]}
    assert "after the warm-up" in capsys.readouterr().out


def test_batches_count_from_the_end_of_the_first_batch(tmp_path):
    # without slots the garments of a batch end together: the first batch's end is the warm-up
    rows = [_row("a", 10.0, first_batch=True), _row("b", 10.0, first_batch=True),
            _row("c", 18.0), _row("d", 18.0)]
    summary = drape_merge.merge(tmp_path / "out", [_rows(tmp_path / "rows.jsonl", rows)])
    assert summary["throughput_s_per_garment"] == 4.0


def test_a_case_draped_again_counts_once_by_its_last_row(tmp_path):
    first = _rows(tmp_path / "first.jsonl", [_row("a", 1.0), _row("b", 2.0, False)])
    again = _rows(tmp_path / "again.jsonl", [_row("b", 1.0), _row("c", 2.0)])
    summary = drape_merge.merge(tmp_path / "out", [first, again])
    assert (summary["cases"], summary["succeeded"], summary["rows_replaced_by_reruns"]) == (3, 3, 1)
    assert summary["failures"] == {}


def test_recheck_judges_old_rows_by_the_current_checks(tmp_path):
    """A gown whose hem hung to the floor failed by the floor rule of its day; by today's checks
    (the waist line's drop) it succeeds, and a waist that dropped 12 cm fails."""
    gown = _row("gown", 1.0, False, frames=200,
                measures={"on_floor_fraction": 0.02, "median_drop_m": -0.02, "held_drop_m": 0.06})
    slid = _row("slid", 2.0, True, frames=200, measures={"median_drop_m": 0.05, "held_drop_m": 0.12})
    old = _row("old", 3.0, True, frames=100, measures={"median_drop_m": 0.0})  # no held_drop_m: passes
    summary = drape_merge.merge(tmp_path / "out", [_rows(tmp_path / "rows.jsonl", [gown, slid, old])], recheck=True)
    assert summary["failures"] == {"slid": ["slid-off"]}
    assert summary["rows_lacking_a_measure"] == 3  # none has every measure decide() reads
    rows = [json.loads(line) for line in (tmp_path / "out" / "rows.jsonl").read_text().splitlines()]
    assert rows[0]["judged_before"] == {"success": False, "reasons": ["slid-off"]}


def test_the_cases_a_list_names_go_first_in_its_order_and_the_others_keep_theirs():
    import drape_gpu

    cases = [Path("/c/random/a"), Path("/c/random/b"), Path("/c/sweep/c"), Path("/c/random/d")]
    ordered = drape_gpu.first_listed(cases, ["sweep/c", "random/b", "random/not_there"])
    assert [f"{p.parent.name}/{p.name}" for p in ordered] == ["sweep/c", "random/b", "random/a", "random/d"]
