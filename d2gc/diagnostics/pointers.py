"""JSON pointers (RFC 6901), which locate a diagnostic inside a YAML or JSON document."""

from __future__ import annotations


def pointer_join(parent: str, key: str | int) -> str:
    """RFC 6901: append one reference token to a JSON pointer."""
    token = str(key).replace("~", "~0").replace("/", "~1")
    return f"{parent}/{token}"


def pointer_to_path(pointer: str, *, skip: int = 0) -> str:
    """``/design/sleeve/cuff/type`` -> ``sleeve.cuff.type`` (with skip=1)."""
    tokens = [t.replace("~1", "/").replace("~0", "~") for t in pointer.split("/")[1:]]
    return ".".join(tokens[skip:])
