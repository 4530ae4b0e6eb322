"""The scripted backend: canned replies keyed by request, for tests and replayed sessions.

A script is a list of entries; each has a ``reply`` (``{"text": ...}`` or ``{"value": ...}``,
a JSON value that is sent back as its text) and says which requests it answers:

* ``key``: the request's hash (:func:`request_key`), which a transcript records for every
  exchange, so that a recorded session replays exactly;
* ``contains``: a substring of the last user message;
* ``schema_name``: the answer schema's name;
* ``times`` (optional): how many requests the entry answers (default: any number).

An entry answers a request when all its matchers hold; the first such entry with uses left
answers. A request no entry answers is an error (``agent-script-unexpected-request``), never a
made-up reply. The key hashes what is asked (the messages, their images, the schema), not the
sampling settings, so one script serves every seed; nor the ``description`` and a repair
request's ``current_values``, which its words hold already, so that keys recorded before
requests carried them still replay.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from d2gc.agents.backends.base import BackendError, Reply, Request, Usage

MATCHERS = ("key", "contains", "schema_name")


def request_key(request: Request) -> str:
    """The sha256 (hex) of what the request asks: messages, images (by their hash) and schema."""
    canonical = {
        "messages": [{"role": m.role, "content": m.content,
                      "images": [hashlib.sha256(i.data).hexdigest() for i in m.images]}
                     for m in request.messages],
        "schema": request.schema, "schema_name": request.schema_name,
    }
    text = json.dumps(canonical, sort_keys=True, ensure_ascii=False, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def last_user_message(request: Request) -> str:
    users = [m.content for m in request.messages if m.role == "user"]
    return users[-1] if users else ""


@dataclass
class Entry:
    reply: Mapping[str, Any]
    key: str | None = None
    contains: str | None = None
    schema_name: str | None = None
    times: int | None = None
    used: int = 0

    def matches(self, request: Request, key: str) -> bool:
        if self.times is not None and self.used >= self.times:
            return False
        return (self.key is None or self.key == key) and \
            (self.contains is None or self.contains in last_user_message(request)) and \
            (self.schema_name is None or self.schema_name == request.schema_name)


def _entry(raw: Any, index: int) -> Entry:
    if not isinstance(raw, Mapping) or not isinstance(raw.get("reply"), Mapping) or \
            not ({"text", "value"} & set(raw["reply"])) or not any(raw.get(m) is not None for m in MATCHERS):
        raise BackendError("agent-script-malformed", f"script entry {index} needs `reply` (text or value) "
                           f"and one of {', '.join(MATCHERS)}", "see d2gc/agents/backends/scripted.py")
    times = raw.get("times")
    if times is not None and (not isinstance(times, int) or isinstance(times, bool) or times < 1):
        raise BackendError("agent-script-malformed", f"script entry {index}: `times` must be a positive integer")
    return Entry(dict(raw["reply"]), raw.get("key"), raw.get("contains"), raw.get("schema_name"), times)


def _reply_of(entry: Entry, request: Request) -> Reply:
    if "value" in entry.reply:
        value = entry.reply["value"]
        return Reply(json.dumps(value, ensure_ascii=False), value, Usage(), "scripted")
    text = str(entry.reply["text"])
    return Reply(text, _parsed(text) if request.schema is not None else None, Usage(), "scripted")


def _parsed(text: str) -> Any:
    try:
        return json.loads(text)
    except ValueError:
        return None


@dataclass
class ScriptedBackend:
    """Replays ``entries``; ``responder`` (request -> reply text or JSON value, or None for no
    reply) answers what no entry does, for tests that compute their replies."""

    entries: list[Entry]
    responder: Callable[[Request], Any] | None = None
    name: str = "scripted"
    accepts_images: bool = True
    keys_seen: list[str] = field(default_factory=list)

    def complete(self, request: Request) -> Reply:
        key = request_key(request)
        self.keys_seen.append(key)
        for entry in self.entries:
            if entry.matches(request, key):
                entry.used += 1
                return _reply_of(entry, request)
        answer = self.responder(request) if self.responder is not None else None
        if answer is not None:
            return _reply_of(Entry({"text": answer} if isinstance(answer, str) else {"value": answer}), request)
        raise BackendError("agent-script-unexpected-request",
                           f"the script has no reply for request {key} "
                           f"(last user message: {last_user_message(request)[:80]!r})",
                           f"add an entry with key {key} to the script")


def load_script(source: str | Path | Sequence[Any]) -> list[Entry]:
    """Entries from a list, or a JSON / YAML file holding one (or ``{"replies": [...]}``)."""
    raw: Any = source
    if isinstance(source, (str, Path)):
        raw = _read_script_file(Path(source))
    if isinstance(raw, Mapping):
        raw = raw.get("replies")
    if not isinstance(raw, Sequence) or isinstance(raw, (str, bytes)):
        raise BackendError("agent-script-malformed", "a script is a list of reply entries")
    return [_entry(item, index) for index, item in enumerate(raw)]


def _read_script_file(path: Path) -> Any:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise BackendError("agent-script-malformed", f"cannot read the script {path}: {exc}") from exc
    import yaml

    try:
        return json.loads(text) if path.suffix.lower() == ".json" else yaml.safe_load(text)
    except (ValueError, yaml.YAMLError) as exc:
        raise BackendError("agent-script-malformed", f"the script {path} is not JSON/YAML: {exc}") from exc


def scripted_backend(options: Mapping[str, Any]) -> ScriptedBackend:
    """``options``: ``script`` (a list of entries, or a file of them), ``responder`` (optional)."""
    script = options.get("script", [])
    return ScriptedBackend(load_script(script), options.get("responder"))
