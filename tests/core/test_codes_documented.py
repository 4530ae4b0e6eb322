"""Every code the source can emit is registered and documented."""

import re
from pathlib import Path

from d2gc.diagnostics.codes import explain, registry

REPO = Path(__file__).resolve().parents[2]

_EMIT = re.compile(r"""(?:make|Diagnostic)\(\s*\n?\s*["']([a-z][a-z0-9-]+)["']""")


def _codes_in_source() -> set[str]:
    found = set()
    for path in (REPO / "d2gc").rglob("*.py"):
        if path.parent.name == "codes":
            continue
        found |= set(_EMIT.findall(path.read_text(encoding="utf-8")))
    return found


def test_every_emitted_code_is_registered():
    emitted = _codes_in_source()
    assert emitted, "the scan found no codes at all: the pattern is wrong"
    assert emitted - set(registry()) == set()


def test_every_code_is_documented():
    for name, entry in registry().items():
        assert re.fullmatch(r"[a-z][a-z0-9]*(-[a-z0-9]+)+", name)
        assert len(entry.title) > 5, name
        assert len(entry.explanation) > 60, name
        assert explain(name).startswith(name)
