"""The command line: a thin layer over the pure core.

``run(argv, stdout, stderr, stdin=None) -> int`` takes its streams as arguments, so tests call
it directly (``stdin`` defaults to the process's). Exit codes (documented in README.md and
``d2gc --help``):

  0  success (warnings may have been reported)
  1  the input has errors (diagnostics were printed)
  2  usage error, or a file could not be read or written
  3  internal error: a bug in d2gc (please report it); set D2GC_DEBUG=1 for the traceback
  141  standard output was closed by its reader (``d2gc ... | head``), as for SIGPIPE
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Callable, Sequence, TextIO

from d2gc import __version__

EXIT_OK, EXIT_ERRORS, EXIT_USAGE, EXIT_INTERNAL = 0, 1, 2, 3
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE, what a shell reports for a writer whose reader closed

EPILOG = """exit codes: 0 success (warnings allowed), 1 errors in the input, 2 usage or I/O error,
3 internal error (a bug; D2GC_DEBUG=1 shows the traceback)"""

#: the argument that names standard input instead of a file
STDIN_ARG = "-"
#: how a document read from standard input is named in diagnostics
STDIN_NAME = "<stdin>"


class UsageError(Exception):
    """A command line that cannot be carried out (bad arguments, unwritable output).

    ``usage`` is the usage line of the (sub)command whose arguments were wrong, when known.
    """

    def __init__(self, message: str, usage: str | None = None):
        super().__init__(message)
        self.usage = usage


class _Parser(argparse.ArgumentParser):
    """argparse that reports through exceptions and prints to the given stream, not sys.stdout."""

    def __init__(self, *args, out: TextIO | None = None, **kwargs):
        super().__init__(*args, **kwargs)
        self._out = out

    def _print_message(self, message: str, file=None) -> None:
        if message:
            (self._out or sys.stdout).write(message)

    def error(self, message: str):  # noqa: D401 - argparse's name
        raise UsageError(f"{self.prog}: {message}", usage=self.format_usage())

    def exit(self, status: int = 0, message: str | None = None):
        raise _ParserExit(status, message)


class _CommandParser(_Parser):
    """A subcommand's parser whose arguments are added the first time it parses or formats its usage
    or help: every command is a choice of the top-level parser (its errors name them all), but only
    the one invoked imports its module."""

    def __init__(self, *args, command: Command, **kwargs):
        super().__init__(*args, **kwargs)
        self._pending: Command | None = command

    def _configured(self) -> None:
        if self._pending is not None:
            command, self._pending = self._pending, None
            command.add_arguments(self)

    def parse_known_args(self, args=None, namespace=None):
        self._configured()
        return super().parse_known_args(args, namespace)

    def format_usage(self) -> str:
        self._configured()
        return super().format_usage()

    def format_help(self) -> str:
        self._configured()
        return super().format_help()


class _ParserExit(Exception):
    def __init__(self, status: int, message: str | None):
        self.status, self.message = status, message


@dataclass(frozen=True)
class Streams:
    stdout: TextIO
    stderr: TextIO
    stdin: IO | None = None

    def read_stdin(self, limit: int) -> bytes:
        """At most ``limit`` bytes of standard input (a text stream's characters as UTF-8)."""
        if self.stdin is None:
            raise UsageError("standard input is not available")
        source = getattr(self.stdin, "buffer", self.stdin)
        data = source.read(limit)
        return data.encode("utf-8") if isinstance(data, str) else data


Handler = Callable[[argparse.Namespace, Streams], int]


def resolve(reference: str) -> Callable:
    """The function a ``"package.module:function"`` reference names, its module imported now."""
    module, _, name = reference.partition(":")
    # the import statement's own machinery (not importlib.import_module), so that `python -X importtime`
    # shows the command module above what it imports
    return getattr(__import__(module, fromlist=(name,)), name)


@dataclass(frozen=True)
class Command:
    """A subcommand: its name and one-line help (all that ``d2gc --help`` shows) and ``"module:function"``
    references to the function that adds its arguments and to its handler, imported when first used,
    so a run imports only the command it carries out."""
    name: str
    help: str
    configure: str
    handler: str

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        resolve(self.configure)(parser)

    def run(self, args: argparse.Namespace, streams: Streams) -> int:
        return resolve(self.handler)(args, streams)


def stdin_once(args: Sequence[str]) -> None:
    """Standard input can be read once: refuse a command line that names it twice."""
    if sum(1 for a in args if a == STDIN_ARG) > 1:
        raise UsageError(f"{STDIN_ARG!r} (standard input) may be given only once")


def check_input(name: str, streams: Streams, default_body=None, *, beside: bool = False):
    """The checked document of a file, or of standard input when ``name`` is ``-``
    (:func:`d2gc.inputs.documents.check_path`, with the same size limit; ``beside``: a file's
    body.yaml beside it counts, as for ``d2gc compile``)."""
    from d2gc.inputs.documents import check_bytes, check_path
    from d2gc.inputs.source import MAX_BYTES

    if name != STDIN_ARG:
        return check_path(name, default_body, beside=beside)
    return check_bytes(streams.read_stdin(MAX_BYTES + 1), STDIN_NAME, default_body)


def write_atomic(path: Path, data: bytes, *, protect: Sequence[Path] = ()) -> None:
    """Write an output file named outright (``-o FILE``) through the safe-output layer
    (:func:`d2gc.files.writing.write_file`): atomic, never over one of the ``protect``ed
    input files, a folder, a device or a link, mode 0644 for a new file (a replaced file
    keeps its read and write bits). A refusal or an operating-system failure is an I/O error
    (exit code 2), reported with the path."""
    from d2gc.files.reading import FileRefused
    from d2gc.files.writing import write_file

    folder = Path(path).parent
    try:
        write_file(path, data, folder=folder, inputs=protect, named_by_user=True)
    except FileRefused as refusal:
        hint = " (leave -o out to print to standard output)" if refusal.code == "output-path-refused" else ""
        raise UsageError(refusal.message + hint) from None


def _commands() -> tuple[Command, ...]:
    from d2gc.cli.commands import COMMANDS
    return COMMANDS


def build_parser(out: TextIO | None = None) -> argparse.ArgumentParser:
    parser = _Parser(prog="d2gc", description="Design concepts to sewing patterns, checked.",
                     epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter, out=out)
    parser.add_argument("--version", action="version", version=f"d2gc {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_CommandParser)
    for command in _commands():
        p = sub.add_parser(command.name, help=command.help, description=command.help, epilog=EPILOG,
                           formatter_class=argparse.RawDescriptionHelpFormatter, out=out, command=command)
        p.set_defaults(_handler=command.run, _parser=p)
    return parser


def _parse(parser: argparse.ArgumentParser, argv: list[str]) -> argparse.Namespace:
    # argparse reports a subcommand's leftover arguments from the top-level parser, with the
    # top-level usage; they are the subcommand's mistake, so its usage is the one to show.
    args, extras = parser.parse_known_args(argv)
    if extras:
        own = getattr(args, "_parser", parser)
        own.error(f"unrecognized arguments: {' '.join(extras)}")
    return args


def run(argv: Sequence[str], stdout: TextIO, stderr: TextIO, stdin: IO | None = None) -> int:
    streams = Streams(stdout, stderr, sys.stdin if stdin is None else stdin)
    parser = build_parser(stdout)
    try:
        args = _parse(parser, list(argv))
    except UsageError as exc:
        stderr.write(f"{exc.usage or parser.format_usage()}{exc}\n")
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
    except BrokenPipeError:  # the reader went away (`d2gc ... | head`): stop quietly, as SIGPIPE would
        return EXIT_BROKEN_PIPE
    except Exception as exc:  # a bug in d2gc, not bad input: say so instead of a traceback
        if os.environ.get("D2GC_DEBUG"):
            raise
        streams.stderr.write(f"d2gc: internal error: {type(exc).__name__}: {exc}\n"
                             "This is a bug in d2gc; rerun with D2GC_DEBUG=1 for the traceback.\n")
        return EXIT_INTERNAL


def _printable_streams() -> None:
    """Text that the output encoding cannot carry (a lone surrogate from a JSON ``"\\ud800"``, a file
    name's undecodable bytes) is printed as a backslash escape rather than failing the command:
    d2gc quotes its inputs, and its inputs may be anything."""
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None:
            reconfigure(errors="backslashreplace")


def main() -> None:
    # The argparse help formatter and printers use sys.argv[0]; the streams are the process's.
    _printable_streams()
    code = run(sys.argv[1:], sys.stdout, sys.stderr)
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        code = EXIT_BROKEN_PIPE
    if code == EXIT_BROKEN_PIPE:
        # what is still buffered cannot reach the closed pipe; flushing it again at exit would fail
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    sys.exit(code)


if __name__ == "__main__":
    main()
