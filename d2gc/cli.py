"""The command line: a thin layer over the pure core.

``run(argv, stdout, stderr) -> int`` takes its streams as arguments, so tests call it
directly. Exit codes (documented in README.md and ``d2gc --help``):

  0  success (warnings may have been reported)
  1  the input has errors (diagnostics were printed)
  2  usage error, or a file could not be read or written
  3  internal error: a bug in d2gc (please report it); set D2GC_DEBUG=1 for the traceback
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence, TextIO

from d2gc import __version__

EXIT_OK, EXIT_ERRORS, EXIT_USAGE, EXIT_INTERNAL = 0, 1, 2, 3

EPILOG = """exit codes: 0 success (warnings allowed), 1 errors in the input, 2 usage or I/O error,
3 internal error (a bug; D2GC_DEBUG=1 shows the traceback)"""


class UsageError(Exception):
    """A command line that cannot be carried out (bad arguments, unwritable output)."""


class _Parser(argparse.ArgumentParser):
    """argparse that reports through exceptions and prints to the given stream, not sys.stdout."""

    def __init__(self, *args, out: TextIO | None = None, **kwargs):
        super().__init__(*args, **kwargs)
        self._out = out

    def _print_message(self, message: str, file=None) -> None:
        if message:
            (self._out or sys.stdout).write(message)

    def error(self, message: str):  # noqa: D401 - argparse's name
        raise UsageError(f"{self.prog}: {message}")

    def exit(self, status: int = 0, message: str | None = None):
        raise _ParserExit(status, message)


class _ParserExit(Exception):
    def __init__(self, status: int, message: str | None):
        self.status, self.message = status, message


@dataclass(frozen=True)
class Streams:
    stdout: TextIO
    stderr: TextIO


Handler = Callable[[argparse.Namespace, Streams], int]


@dataclass(frozen=True)
class Command:
    name: str
    help: str
    configure: Callable[[argparse.ArgumentParser], None]
    handler: Handler


def write_atomic(path: Path, data: bytes, *, protect: Sequence[Path] = ()) -> None:
    """Write via a temporary file and rename, so a failure never leaves a half-written file.

    ``protect`` lists input files that must never be overwritten.
    """
    target = path.resolve()
    for p in protect:
        if p.exists() and target == p.resolve():
            raise UsageError(f"refusing to overwrite the input file {p}")
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _commands() -> tuple[Command, ...]:
    from d2gc.commands import COMMANDS
    return COMMANDS


def build_parser(out: TextIO | None = None) -> argparse.ArgumentParser:
    parser = _Parser(prog="d2gc", description="Design concepts to sewing patterns, checked.",
                     epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter, out=out)
    parser.add_argument("--version", action="version", version=f"d2gc {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for command in _commands():
        p = sub.add_parser(command.name, help=command.help, description=command.help, epilog=EPILOG,
                           formatter_class=argparse.RawDescriptionHelpFormatter, out=out)
        command.configure(p)
        p.set_defaults(_handler=command.handler)
    return parser


def run(argv: Sequence[str], stdout: TextIO, stderr: TextIO) -> int:
    streams = Streams(stdout, stderr)
    parser = build_parser(stdout)
    try:
        args = parser.parse_args(list(argv))
    except UsageError as exc:
        stderr.write(f"{parser.format_usage()}{exc}\n")
        return EXIT_USAGE
    except _ParserExit as exc:  # --help / --version
        if exc.message:
            stdout.write(exc.message)
        return exc.status
    handler = getattr(args, "_handler", None)
    if handler is None:
        stdout.write(parser.format_help())
        return EXIT_USAGE
    return _run_handler(handler, args, streams)


def _run_handler(handler: Handler, args: argparse.Namespace, streams: Streams) -> int:
    try:
        return handler(args, streams)
    except UsageError as exc:
        streams.stderr.write(f"d2gc: {exc}\n")
        return EXIT_USAGE
    except KeyboardInterrupt:
        streams.stderr.write("d2gc: interrupted\n")
        return 130
    except Exception as exc:  # a bug in d2gc, not bad input: say so instead of a traceback
        if os.environ.get("D2GC_DEBUG"):
            raise
        streams.stderr.write(f"d2gc: internal error: {type(exc).__name__}: {exc}\n"
                             "This is a bug in d2gc; rerun with D2GC_DEBUG=1 for the traceback.\n")
        return EXIT_INTERNAL


def main() -> None:
    # The argparse help formatter and printers use sys.argv[0]; the streams are the process's.
    sys.exit(run(sys.argv[1:], sys.stdout, sys.stderr))


if __name__ == "__main__":
    main()
