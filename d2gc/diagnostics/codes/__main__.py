"""``python -m d2gc.diagnostics.codes [FILE]``: regenerate the codes reference (default docs/codes.md).

Exit codes: 0 written, 2 usage (an option, or more than one file: nothing is written)."""

import sys
from pathlib import Path

from d2gc.diagnostics.codes import reference_markdown


def main(argv: list[str]) -> int:
    # an option is never taken for a file name: `--help` once wrote the reference into ./--help
    if len(argv) > 1 or any(a.startswith("-") for a in argv):
        print(__doc__.strip(), file=sys.stderr if argv not in (["-h"], ["--help"]) else sys.stdout)
        return 0 if argv in (["-h"], ["--help"]) else 2
    Path(argv[0] if argv else "docs/codes.md").write_text(reference_markdown(), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
