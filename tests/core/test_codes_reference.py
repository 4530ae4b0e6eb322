"""``python -m d2gc.diagnostics.codes``: docs/codes.md is the registry's reference, and an option is never a file."""

from __future__ import annotations

from pathlib import Path

from d2gc.diagnostics.codes import reference_markdown
from d2gc.diagnostics.codes.__main__ import main

DOCS = Path(__file__).resolve().parents[2] / "docs" / "codes.md"


def test_the_committed_reference_is_the_registrys():
    assert DOCS.read_text(encoding="utf-8") == reference_markdown()


def test_it_writes_the_reference_to_the_file_named(tmp_path):
    target = tmp_path / "codes.md"
    assert main([str(target)]) == 0
    assert target.read_text(encoding="utf-8") == reference_markdown()


def test_an_option_is_usage_and_writes_no_file(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["--help"]) == 0 and "regenerate the codes reference" in capsys.readouterr().out
    assert main(["-x"]) == 2 and main(["a.md", "b.md"]) == 2
    assert list(tmp_path.iterdir()) == []
