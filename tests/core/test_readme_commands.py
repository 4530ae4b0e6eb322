"""README.md's claims about the command line, checked against the parser and by running them.

The Commands table gives, per command, its synopsis and the switch that prints its diagnostics
as JSON; each option of a synopsis (with each value it lists) must parse, each JSON switch must
set an option to ``json``, and every registered command must have a row. The README's first
command (the newcomer's first compile) must run without a single diagnostic.
"""

import io
import json
import re
import shlex
from pathlib import Path

import pytest

from d2gc.cli.app import UsageError, build_parser
from d2gc.cli.commands import COMMANDS

REPO = Path(__file__).resolve().parents[2]
README = (REPO / "README.md").read_text(encoding="utf-8")
CELL_SPLIT = re.compile(r"(?<!\\)\|")
CODE_SPAN = re.compile(r"`([^`]+)`")
OPTION_GROUP = re.compile(r"\[([^\]]+)\]")
PLACEHOLDER = "1"  # parses as a path, a name and a number alike


def _table_rows() -> list[tuple[list[str], str]]:
    """(synopses, JSON-switch cell) of each row of the Commands table."""
    section = README[README.index("## Commands"):]
    section = section[:section.index("\n## ", 1)]
    rows = []
    for line in section.splitlines():
        cells = [c.strip().replace("\\|", "|") for c in CELL_SPLIT.split(line.strip())[1:-1]]
        if len(cells) == 3 and cells[0].startswith("`d2gc "):
            rows.append(([s for s in CODE_SPAN.findall(cells[0]) if s.startswith("d2gc ")], cells[1]))
    return rows


ROWS = _table_rows()


def _parse(argv: list[str]) -> dict:
    """The parsed options (the CLI's own bookkeeping, names with a leading _, left out)."""
    parsed = vars(build_parser(io.StringIO()).parse_args(argv))
    return {k: v for k, v in parsed.items() if not k.startswith("_")}


def _required(synopsis: str) -> list[str]:
    """The command line the synopsis requires: the command, its options outside brackets, and
    placeholders for its positional arguments (the first of listed choices)."""
    words = OPTION_GROUP.sub("", synopsis).split()[1:]
    return [w if w.startswith("-") or k == 0 else w.split("|")[0] if "|" in w else PLACEHOLDER
            for k, w in enumerate(words)]


def _option_variants(group: str) -> list[list[str]]:
    """``--to plain|garmentcode`` -> [[--to, plain], [--to, garmentcode]]; a metavar -> a placeholder."""
    option, *value = group.split(maxsplit=1)
    if not value:
        return [[option]]
    if "|" in value[0]:
        return [[option, v] for v in value[0].split("|")]
    return [[option, PLACEHOLDER if value[0].isupper() else value[0]]]


def test_the_table_has_a_row_for_every_command():
    documented = {synopsis.split()[1] for synopses, _ in ROWS for synopsis in synopses}
    assert documented == {c.name for c in COMMANDS}, "README.md's Commands table and the COMMANDS registry differ"


@pytest.mark.parametrize("synopsis", [s for synopses, _ in ROWS for s in synopses])
def test_every_documented_option_parses(synopsis):
    base = _required(synopsis)
    _parse(base)
    for group in OPTION_GROUP.findall(synopsis):
        for variant in _option_variants(group):
            try:
                _parse(base + variant)
            except UsageError as exc:
                pytest.fail(f"README's `{synopsis}`: {' '.join(variant)} does not parse: {exc}")


@pytest.mark.parametrize("synopses,switch", ROWS, ids=[s[0].split()[1] for s, _ in ROWS])
def test_the_json_switch_of_each_command(synopses, switch):
    base = _required(synopses[0])
    if switch.startswith("none"):  # the README says the command prints no diagnostics as JSON
        options = _parse(base)
        assert not {"format", "diagnostics"} & set(options), f"{base[0]} has a JSON switch the README omits"
        return
    (span,) = CODE_SPAN.findall(switch)
    without, with_switch = _parse(base), _parse(base + span.split())
    changed = {k: v for k, v in with_switch.items() if without.get(k) != v}
    assert list(changed.values()) == ["json"], f"README says `{span}` gives {base[0]}'s diagnostics as JSON"


def test_the_readme_no_longer_claims_one_switch_for_all():
    assert "All take `--format json`" not in README


def _first_compile_command() -> list[str]:
    block = README[README.index("```sh"):]
    first_line = block.splitlines()[1].split("#")[0]
    (command,) = [part for part in first_line.split("&&") if part.strip().startswith("d2gc compile")]
    return shlex.split(command)[1:]


def test_the_first_command_compiles_without_a_diagnostic(cli, tmp_path, monkeypatch):
    argv = _first_compile_command()
    out = argv.index("-o")
    argv[out + 1] = str(tmp_path / "out")
    monkeypatch.chdir(REPO)  # the README's paths are relative to the repository
    result = cli(*argv, "--diagnostics", "json")
    assert result.code == 0, result.out + result.err
    report = json.loads(result.out)
    assert [d for f in report["files"] for d in f["diagnostics"]] == []
    assert all(Path(p).is_file() for f in report["files"] for p in f["written"]) and report["files"][0]["written"]
