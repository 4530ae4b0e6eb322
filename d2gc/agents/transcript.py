"""The transcript: every model exchange (and what the loops decided), saved as JSON lines.

One line per record, keys sorted, no time stamps: the same input, seed and replies give the
same bytes. Images are recorded by their sha256 and media type (the files are the user's), and
each request by the key the scripted backend replays it with
(:func:`d2gc.agents.backends.scripted.request_key`), so that a transcript can be turned into a
script that replays the session.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import Any

from d2gc.agents.backends.base import BackendError, Reply, Request
from d2gc.agents.backends.scripted import request_key


def request_record(request: Request) -> dict:
    """The request as recorded; ``description`` and ``current_values`` only in the requests
    that carry them (``current_values``: a repair's)."""
    record = {
        "key": request_key(request),
        "messages": [{"role": m.role, "content": m.content,
                      "images": [{"sha256": hashlib.sha256(i.data).hexdigest(), "media_type": i.media_type}
                                 for i in m.images]} for m in request.messages],
        "schema_name": request.schema_name, "schema": request.schema, "seed": request.seed,
        "max_tokens": request.max_tokens, "temperature": request.temperature,
    }
    if request.description is not None:
        record["description"] = request.description
    if request.current_values is not None:
        record["current_values"] = dict(request.current_values)
    return record


def reply_record(reply: Reply) -> dict:
    return {"text": reply.text, "value": reply.value, "model": reply.model,
            "usage": {"prompt_tokens": reply.usage.prompt_tokens, "completion_tokens": reply.usage.completion_tokens}}


@dataclass
class Transcript:
    """The records of one session, in order."""

    records: list[dict] = field(default_factory=list)

    def exchange(self, step: str, request: Request, reply: Reply | None = None,
                 error: BackendError | None = None, **extra: Any) -> None:
        record = {"kind": "exchange", "step": step, "request": request_record(request), **extra}
        if reply is not None:
            record["reply"] = reply_record(reply)
        if error is not None:
            record["error"] = {"code": error.code, "message": error.message, "hint": error.hint}
        self._add(record)

    def event(self, step: str, **data: Any) -> None:
        """Something the loops decided (answers re-asked, defaults used, a compile, a repair)."""
        self._add({"kind": "event", "step": step, **data})

    def _add(self, record: dict) -> None:
        self.records.append({"seq": len(self.records), **record})

    def exchanges(self) -> list[dict]:
        return [r for r in self.records if r["kind"] == "exchange"]

    def to_jsonl(self) -> bytes:
        lines = [json.dumps(r, sort_keys=True, ensure_ascii=False, allow_nan=False, default=str)
                 for r in self.records]
        return ("\n".join(lines) + "\n").encode("utf-8") if lines else b""

    def to_script(self) -> list[dict]:
        """A scripted-backend script that replays the replies of this transcript."""
        return [{"key": r["request"]["key"], "reply": {"text": r["reply"]["text"]}}
                for r in self.exchanges() if "reply" in r]
