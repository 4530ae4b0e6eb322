"""The subcommands of ``d2gc``: the COMMANDS registry.

Each entry names its command, its one-line help, and the functions that add its arguments and
run it as ``"module:function"`` references. Importing this module imports no command: a run
imports the one command it carries out, and ``d2gc --help`` lists them all from this table.

Handlers only parse arguments, call the pure core and print; they return an exit code.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from d2gc.cli.app import Command, Streams

if TYPE_CHECKING:
    from d2gc.diagnostics import Diagnostic
    from d2gc.inputs.body import Body


def load_body_option(path: str | None) -> tuple[Body | None, list[Diagnostic]]:
    """The body given with --body, or (None, []) to use the embedded default."""
    if path is None:
        return None, []
    from d2gc.inputs.body import read_body
    from d2gc.inputs.source import load_path

    doc, problems = load_path(path)
    if doc is None:
        return None, problems
    body, found = read_body(doc)
    return body, problems + found


def run_drape(args: argparse.Namespace, streams: Streams) -> int:
    """The drape's handler takes the two output streams rather than :class:`Streams`."""
    from d2gc.cli.drape_command import drape_command
    return drape_command(args, streams.stdout, streams.stderr)


COMMANDS: tuple[Command, ...] = (
    Command("compile", "compile designs to sewing patterns (GarmentCode JSON, SVG, DXF)",
            "d2gc.cli.compile_command:configure_compile", "d2gc.cli.compile_command:run_compile"),
    Command("check", "lint garment programs (syntax, names, types and units, bounds)",
            "d2gc.cli.compile_command:configure_check", "d2gc.cli.compile_command:run_check"),
    Command("drape", "drape a design or a GarmentCode pattern on a body (Newton cloth on Warp)",
            "d2gc.cli.drape_command:configure", "d2gc.cli.commands:run_drape"),
    Command("fit", "loosen a design where its drape is tight (contact pressure and strain per panel), "
            "drape again, report before and after",
            "d2gc.cli.fit_command:configure_fit", "d2gc.cli.fit_command:run_fit"),
    Command("validate", "check design and body files (exit 0 clean, 1 errors, 2 usage/I/O)",
            "d2gc.cli.validate_command:configure_validate", "d2gc.cli.validate_command:run_validate"),
    Command("normalize", "write the effective full design (plain or GarmentCode format)",
            "d2gc.cli.validate_command:configure_normalize", "d2gc.cli.validate_command:run_normalize"),
    Command("schema", "print the JSON Schema of designs or bodies",
            "d2gc.cli.schema_command:configure_schema", "d2gc.cli.schema_command:run_schema"),
    Command("body", "print a full body file: the default body (--example) or FILE's body completed from the "
            "measurements it gives (--complete)",
            "d2gc.cli.body_command:configure_body", "d2gc.cli.body_command:run_body"),
    Command("explain", "explain a diagnostic code",
            "d2gc.cli.explain_command:configure_explain", "d2gc.cli.explain_command:run_explain"),
    Command("lint", "lint garment library folders for CI: programs, parameter corners, designs "
            "(text, JSON, SARIF, GitHub annotations)",
            "d2gc.cli.lint_command:configure_lint", "d2gc.cli.lint_command:run_lint"),
    Command("stats", "diversity statistics: panels, edges and stitches per pattern, by garment type",
            "d2gc.cli.stats_command:configure_stats", "d2gc.cli.stats_command:run_stats"),
    Command("design", "a garment described in words (and pictures) becomes a checked design file, "
            "through a model's answers and the compiler's repairs",
            "d2gc.cli.design_command:configure_design", "d2gc.cli.design_command:run_design"),
    Command("edit", "change a design as an instruction says (only the parameters it names); prints the diff",
            "d2gc.cli.design_command:configure_edit", "d2gc.cli.design_command:run_edit"),
)
