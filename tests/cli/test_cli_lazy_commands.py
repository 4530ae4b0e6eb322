"""The command registry: a run imports the one command it carries out, and help, usage and errors
read exactly as when every command's parser is built up front."""

from __future__ import annotations

import argparse
import io
import json
import subprocess
import sys
from pathlib import Path

import pytest

from d2gc.cli import run
from d2gc.cli.app import EPILOG, EXIT_OK, EXIT_USAGE, _Parser, build_parser, resolve
from d2gc.cli.commands import COMMANDS

REPO = Path(__file__).resolve().parents[2]
DESIGN = REPO / "examples" / "skirt-with-waistband.yaml"
NAMES = [c.name for c in COMMANDS]


def _d2gc_modules_after(argv: list[str]) -> tuple[int, set[str]]:
    """The exit code of ``d2gc ARGV`` in a fresh interpreter and the d2gc modules it imported."""
    script = ("import io, json, sys\nfrom d2gc.cli import run\n"
              f"code = run({argv!r}, io.StringIO(), io.StringIO(), io.StringIO())\n"
              "print(json.dumps([code, sorted(m for m in sys.modules if m.startswith('d2gc'))]))")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300, check=True)
    code, modules = json.loads(done.stdout.splitlines()[-1])
    return code, set(modules)


def _command_modules_after(argv: list[str]) -> tuple[int, set[str]]:
    """The exit code of ``d2gc ARGV`` and the d2gc.cli modules it imported beside the app and the registry."""
    code, modules = _d2gc_modules_after(argv)
    return code, {m for m in modules if m.startswith("d2gc.cli.")} - {"d2gc.cli.app", "d2gc.cli.commands"}


@pytest.mark.parametrize(("argv", "imported"), [
    (["--version"], set()),
    (["--help"], set()),
    (["nope"], set()),
    (["explain", "out-of-range"], {"d2gc.cli.explain_command"}),
    (["drape", "--help"], {"d2gc.cli.drape_command"}),
    (["schema", "--bogus"], {"d2gc.cli.schema_command"}),
])
def test_a_command_line_imports_only_the_command_it_names(argv, imported):
    code, modules = _command_modules_after(argv)
    assert code == (EXIT_OK if argv[-1] in ("--version", "--help", "out-of-range") else EXIT_USAGE)
    assert modules == imported


def test_a_json_compile_imports_no_other_command_nor_the_agents_or_the_drape(tmp_path):
    code, modules = _d2gc_modules_after(["compile", str(DESIGN), "-o", str(tmp_path), "--format", "json"])
    assert code == EXIT_OK
    commands = {m for m in modules if m.startswith("d2gc.cli.") and m.endswith("_command")}
    assert commands == {"d2gc.cli.compile_command"}
    assert not {m for m in modules if m.startswith(("d2gc.agents", "d2gc.sim"))}


def test_every_reference_in_the_registry_names_a_function():
    for command in COMMANDS:
        assert callable(resolve(command.configure)), command.configure
        assert callable(resolve(command.handler)), command.handler


def _eager_parser(out: io.StringIO) -> argparse.ArgumentParser:
    """The parser with every command's arguments added up front, as argparse is usually set up."""
    parser = _Parser(prog="d2gc", description="Design concepts to sewing patterns, checked.",
                     epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter, out=out)
    parser.add_argument("--version", action="version", version="unused")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for command in COMMANDS:
        p = sub.add_parser(command.name, help=command.help, description=command.help, epilog=EPILOG,
                           formatter_class=argparse.RawDescriptionHelpFormatter, out=out)
        resolve(command.configure)(p)
    return parser


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices


def test_each_help_reads_as_when_every_parser_is_built_up_front():
    lazy, eager = build_parser(io.StringIO()), _eager_parser(io.StringIO())
    assert lazy.format_help() == eager.format_help()
    lazy_subs, eager_subs = _subparsers(lazy), _subparsers(eager)
    assert list(lazy_subs) == list(eager_subs) == NAMES
    for name in NAMES:
        assert lazy_subs[name].format_help() == eager_subs[name].format_help(), name
        assert lazy_subs[name].format_usage() == eager_subs[name].format_usage(), name


@pytest.mark.parametrize("name", NAMES)
def test_each_command_help_is_printed_with_its_usage_and_description(name):
    out, err = io.StringIO(), io.StringIO()
    assert run([name, "--help"], out, err) == EXIT_OK
    help_text = out.getvalue()
    assert help_text.startswith(f"usage: d2gc {name} [-h]")
    one_line = next(c.help for c in COMMANDS if c.name == name)
    assert " ".join(one_line.split()[:3]) in " ".join(help_text.split())
    assert err.getvalue() == ""


def test_the_top_level_help_lists_each_command_with_its_one_line_help():
    out = io.StringIO()
    assert run(["--help"], out, io.StringIO()) == EXIT_OK
    text = " ".join(out.getvalue().split())
    for command in COMMANDS:
        assert f"{command.name} {' '.join(command.help.split())}" in text, command.name


def test_an_unknown_or_abbreviated_command_is_refused_with_every_name():
    for argv in (["nope"], ["comp"], ["help", "compile"]):
        out, err = io.StringIO(), io.StringIO()
        assert run(argv, out, err) == EXIT_USAGE
        choices = ", ".join(repr(n) for n in NAMES)
        assert err.getvalue() == ("usage: d2gc [-h] [--version] COMMAND ...\n"
                                  f"d2gc: argument COMMAND: invalid choice: {argv[0]!r} (choose from {choices})\n")
        assert out.getvalue() == ""


def test_a_subcommand_usage_error_shows_that_command_usage():
    err = io.StringIO()
    assert run(["validate", "--bogus", str(DESIGN)], io.StringIO(), err) == EXIT_USAGE
    assert err.getvalue().startswith("usage: d2gc validate [-h]")
    assert err.getvalue().endswith("d2gc validate: unrecognized arguments: --bogus\n")
