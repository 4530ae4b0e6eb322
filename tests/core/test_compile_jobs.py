"""`d2gc compile --jobs N`: many designs over worker processes give a serial run's files, report
and exit code, byte for byte."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from d2gc.cli import pool

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _designs(tmp_path: Path) -> list[str]:
    """The examples, plus one that fails (a wrong value) and one that is not a design, in between."""
    folder = tmp_path / "designs"
    folder.mkdir()
    names = sorted(p.name for p in EXAMPLES.glob("*.yaml") if p.name != "mean-body.yaml")
    for name in names:
        shutil.copy(EXAMPLES / name, folder / name)
    (folder / "bad.yaml").write_text("design:\n  meta:\n    bottom: NoSuchSkirt\n", encoding="utf-8")
    (folder / "not-a-design.yaml").write_text("- 1\n- 2\n", encoding="utf-8")
    ordered = names[:3] + ["bad.yaml"] + names[3:5] + ["not-a-design.yaml"] + names[5:]
    return [str(folder / name) for name in ordered]


@pytest.mark.skipif(not pool.can_fork(), reason="worker processes are forked on Linux only")
@pytest.mark.parametrize("diagnostics", ["text", "json"])
def test_workers_write_the_same_files_and_report_as_one_process(cli, tmp_path, diagnostics):
    designs = _designs(tmp_path)
    runs = {}
    for jobs in ("1", "3"):
        out = tmp_path / f"out-{jobs}"
        result = cli("compile", *designs, "-o", str(out), "--format", "json,svg,dxf", "--diagnostics", diagnostics,
                     "--jobs", jobs)
        runs[jobs] = (result.code, result.out.replace(str(out), "OUT"), result.err, _files(out))
    assert runs["1"] == runs["3"]
    code, report, _, files = runs["3"]
    assert code == 1  # bad.yaml
    assert len([name for name in files if name.endswith("_specification.json")]) == len(designs) - 2
    assert "NoSuchSkirt" in report


def test_the_order_of_results_is_the_order_of_the_items(monkeypatch):
    results = list(pool.ordered_map(lambda n: n * n, list(range(12)), workers=3))
    assert results == [n * n for n in range(12)]
    monkeypatch.setattr(pool, "can_fork", lambda: False)  # where workers are not forked: the same, in turn
    assert list(pool.ordered_map(lambda n: n + 1, [5, 6, 7], workers=4)) == [6, 7, 8]
    assert list(pool.ordered_map(lambda n: n, [], workers=2)) == []


@pytest.mark.parametrize("value", ["0", "-2", "two"])
def test_jobs_must_be_a_whole_number_of_at_least_one(cli, tmp_path, value):
    result = cli("compile", str(EXAMPLES / "pencil-skirt.yaml"), "-o", str(tmp_path), "--jobs", value)
    assert result.code == 2
    assert "--jobs" in result.err
