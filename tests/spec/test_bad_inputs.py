"""The broken-input corpus: every file in tests/cases/inputs/ against its golden diagnostics.

Each case ``NAME`` has a golden ``NAME.expected.json``: the exit code, the document kind and
every diagnostic (code, severity, message, hint, line, column, pointer, and the repair fields
ctx.params and ctx.suggestions), in output order.
Run with ``D2GC_UPDATE_GOLDEN=1`` to rewrite the goldens after a deliberate change, then
read the diff: a golden is what we want, not whatever the code happens to print.

Cases named ``warn_*`` exercise the cross-parameter rules, which only warn: they exit 0.
Every other case is broken and must exit 1. The big inputs (alias bomb, deep nesting, a
50 MB file) are generated at run time below rather than committed.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from d2gc.diagnostics.codes import registry

CASES = Path(__file__).resolve().parents[1] / "cases" / "inputs"
GOLDEN_SUFFIX = ".expected.json"
UPDATE = os.environ.get("D2GC_UPDATE_GOLDEN") == "1"
TIME_LIMIT_S = 2.0


def case_names() -> list[str]:
    return sorted(p.name for p in CASES.iterdir() if p.is_file() and not p.name.endswith(GOLDEN_SUFFIX))


def observed(result, path: Path) -> dict:
    """The golden form of one run: what is stable and what matters to a reader."""
    files = result.report["files"] if result.report else []
    assert len(files) == 1, f"expected one file entry, got {len(files)}"
    entry = files[0]
    diagnostics = []
    for d in entry["diagnostics"]:
        loc = d["location"]
        assert loc["file"] == str(path), "every diagnostic names the file it is about"
        diagnostics.append({
            "code": d["code"], "severity": d["severity"], "message": d["message"].replace(str(path), "<case>"),
            "hint": d["hint"], "line": loc["line"], "column": loc["column"], "pointer": loc["pointer"],
            "params": d["ctx"]["params"], "suggestions": d["ctx"]["suggestions"],
        })
    return {"exit_code": result.exit_code, "kind": entry["kind"], "diagnostics": diagnostics}


def assert_well_formed(result) -> None:
    """What holds for every run, golden or not: no traceback, registered and documented codes, fast."""
    assert "Traceback" not in result.stderr
    assert "internal error" not in result.stderr
    assert result.exit_code in (0, 1, 2), result.stderr
    assert result.seconds < TIME_LIMIT_S, f"took {result.seconds:.2f} s"
    table = registry()
    for d in result.diagnostics:
        assert d["code"] in table, f"unregistered code {d['code']}"
        assert table[d["code"]].explanation.strip(), f"code {d['code']} has no explanation"
        assert d["severity"] == table[d["code"]].severity.value, f"{d['code']} emitted as {d['severity']}"
        assert d["message"].strip()


def test_corpus_is_large_enough():
    names = case_names()
    broken = [n for n in names if not n.startswith("warn_")]
    assert len(broken) >= 40
    missing = [n for n in names if not (CASES / (n + GOLDEN_SUFFIX)).exists() and not UPDATE]
    assert not missing, f"cases without a golden: {missing}"


@pytest.mark.parametrize("name", case_names())
def test_case_matches_golden(name, validate_json):
    path = CASES / name
    result = validate_json(path)
    assert_well_formed(result)
    got = observed(result, path)
    golden = CASES / (name + GOLDEN_SUFFIX)
    if UPDATE:
        golden.write_text(json.dumps(got, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    expected = json.loads(golden.read_text(encoding="utf-8"))
    assert got == expected
    if name.startswith("warn_"):
        assert got["exit_code"] == 0
        assert any(d["severity"] == "warning" or d["severity"] == "info" for d in got["diagnostics"])
        assert not any(d["severity"] == "error" for d in got["diagnostics"])
    else:
        assert got["exit_code"] == 1
        errors = [d for d in got["diagnostics"] if d["severity"] == "error"]
        assert errors, "a broken input reports at least one error"
        assert all(d["hint"] for d in errors), "every error comes with a hint"


# --- generated at run time: big or unusual inputs ------------------------------------------

def _only(result, code: str) -> dict:
    assert_well_formed(result)
    codes = [d["code"] for d in result.diagnostics]
    assert codes == [code], codes
    return result.diagnostics[0]


def test_alias_bomb_stops_fast(tmp_path, validate_json):
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for level in range(1, 10):
        prev = f"*a{level - 1}"
        lines.append(f"a{level}: &a{level} [{', '.join([prev] * 9)}]")
    path = tmp_path / "billion_laughs.yaml"
    path.write_text("design:\n" + "\n".join("  " + line for line in lines) + "\n")
    result = validate_json(path)
    d = _only(result, "input-too-many-nodes")
    assert result.exit_code == 1
    assert d["ctx"]["max"] > 0 and d["hint"]
    assert d["location"]["line"] is not None


def test_alias_bomb_in_value_position(tmp_path, validate_json):
    # The aliases fan out under a real parameter: the loader must stop before the design reader runs.
    text = "x: &x [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n"
    for level in range(1, 8):
        text += f"x{level}: &x{level} [{', '.join(['*x' if level == 1 else f'*x{level - 1}'] * 10)}]\n"
    text += "design:\n  shirt:\n    length: *x7\n"
    path = tmp_path / "bomb_value.yaml"
    path.write_text(text)
    result = validate_json(path)
    _only(result, "input-too-many-nodes")
    assert result.exit_code == 1


@pytest.mark.parametrize("style", ["block", "flow"])
def test_deep_yaml_nesting(tmp_path, validate_json, style):
    depth = 5000
    if style == "flow":
        text = "design: " + "[" * depth + "]" * depth + "\n"
    else:
        text = "design:\n" + "".join(" " * (i + 1) + f"k{i}:\n" for i in range(200)) + " " * 201 + "v: 1\n"
    path = tmp_path / f"deep_{style}.yaml"
    path.write_text(text)
    result = validate_json(path)
    d = _only(result, "input-too-deep")
    assert result.exit_code == 1
    assert d["hint"]


def test_deep_json_nesting(tmp_path, validate_json):
    depth = 100_000
    path = tmp_path / "deep.json"
    path.write_text('{"design": ' + "[" * depth + "]" * depth + "}")
    result = validate_json(path)
    _only(result, "input-too-deep")
    assert result.exit_code == 1


def test_fifty_megabyte_file(tmp_path, validate_json):
    path = tmp_path / "huge.yaml"
    chunk = ("design:\n" + "  # padding padding padding padding padding padding padding\n" * 1000).encode()
    with path.open("wb") as f:
        while f.tell() < 50 * 1024 * 1024:
            f.write(chunk)
    result = validate_json(path)
    d = _only(result, "file-too-large")
    assert result.exit_code == 1
    assert d["ctx"]["value"] >= 50 * 1024 * 1024 and d["ctx"]["unit"] == "bytes"


def test_missing_file_is_a_usage_error(tmp_path, validate_json):
    result = validate_json(tmp_path / "no_such_design.yaml")
    assert_well_formed(result)
    assert result.exit_code == 2
    assert "no_such_design.yaml" in result.stderr


def test_missing_file_next_to_a_good_one(tmp_path, validate_json):
    good = tmp_path / "good.yaml"
    good.write_text("design:\n  meta:\n    upper: Shirt\n")
    result = validate_json(good, tmp_path / "missing.yaml")
    assert_well_formed(result)
    assert result.exit_code == 2
    assert [f["path"] for f in result.report["files"]] == [str(good)]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="named pipes need a POSIX system")
def test_named_pipe_is_unreadable_not_a_hang(tmp_path, validate_json):
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    result = validate_json(fifo)
    assert_well_formed(result)
    assert result.exit_code == 2
    assert [d["code"] for d in result.diagnostics] == ["file-unreadable"]


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root reads any file")
def test_permission_denied(tmp_path, validate_json):
    path = tmp_path / "secret.yaml"
    path.write_text("design:\n  meta:\n    upper: Shirt\n")
    path.chmod(0)
    result = validate_json(path)
    assert_well_formed(result)
    assert result.exit_code == 2
    assert [d["code"] for d in result.diagnostics] == ["file-unreadable"]


def test_all_cases_in_one_run(validate_json):
    # One invocation over the whole folder: every file reported, one exit code for the lot.
    result = validate_json(CASES)
    assert_well_formed_batch(result)
    assert result.exit_code == 1
    reported = {Path(f["path"]).name for f in result.report["files"]}
    expected = {n for n in case_names() if Path(n).suffix in (".yaml", ".yml", ".json")}
    # Files that are neither design nor body are skipped in a folder search; everything else is reported.
    skipped = {n for n in expected - reported
               if json.loads((CASES / (n + GOLDEN_SUFFIX)).read_text())["kind"] is None}
    assert expected - reported == skipped


def assert_well_formed_batch(result) -> None:
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr
    assert result.seconds < 10 * TIME_LIMIT_S
    table = registry()
    assert all(d["code"] in table for d in result.diagnostics)


def test_all_cases_as_text():
    # The text renderer (source line and caret) copes with every case too.
    import io

    from d2gc.cli import run
    out, err = io.StringIO(), io.StringIO()
    code = run(["validate", str(CASES)], out, err)
    assert code == 1
    assert "Traceback" not in err.getvalue() and "internal error" not in err.getvalue()
    text = out.getvalue()
    assert "error[yaml-syntax]" in text and "error[file-not-text]" in text
    assert text.rstrip().splitlines()[-1].endswith(("warnings", "warning"))
