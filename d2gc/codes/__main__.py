"""``python -m d2gc.codes [FILE]``: regenerate the codes reference (default docs/codes.md)."""

import sys
from pathlib import Path

from d2gc.codes import reference_markdown

Path(sys.argv[1] if len(sys.argv) > 1 else "docs/codes.md").write_text(reference_markdown(), encoding="utf-8")
