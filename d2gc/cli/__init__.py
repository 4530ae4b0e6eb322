"""The command line, a thin layer over the pure core: the app (:mod:`.app`: parsing, streams,
exit codes, atomic writes) and one module per command, registered in :mod:`.commands`."""

from d2gc.cli.app import main, run

__all__ = ["main", "run"]
