"""The one protocol every language-model backend of the design agents speaks.

A backend turns a request (chat messages, optionally with images, optionally an answer
schema) into a reply: the text, the parsed value where a schema was given, and token usage.
Backends never run what a model writes: the value is data, checked by the caller against
the schema and then by the compiler.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Protocol, runtime_checkable


@dataclass(frozen=True)
class Image:
    """An image attached to a message: its bytes and media type (``image/png``, ``image/jpeg``)."""

    data: bytes
    media_type: str = "image/png"


@dataclass(frozen=True)
class Message:
    """One chat message; ``role`` is ``system``, ``user`` or ``assistant``."""

    role: str
    content: str
    images: tuple[Image, ...] = ()


@dataclass(frozen=True)
class Request:
    """What is asked of a model. ``schema``: a JSON Schema the reply must follow (structured
    output); ``schema_name``: its name on the wire. ``seed`` makes sampling repeatable where the
    backend can; ``temperature`` 0 asks for the most likely answer.

    ``description``: the designer's words about the garment (whitespace collapsed, '' when they
    gave none), which the messages hold among the questions, for a backend that reads the words
    alone (the lookup, the projector); ``None`` in a request that has none.
    ``current_values``: in a repair request, the values the failing parameters have now
    (``{path: value}``), the data the prompt's words describe them from; ``None`` in any other
    request. A backend that answers from its own prediction of the design (the projector)
    needs it to move those parameters elsewhere; a backend that reads the messages ignores it."""

    messages: tuple[Message, ...]
    schema: Mapping[str, Any] | None = None
    schema_name: str = "answer"
    seed: int | None = None
    max_tokens: int = 1024
    temperature: float = 0.0
    description: str | None = None
    current_values: Mapping[str, Any] | None = None


@dataclass(frozen=True)
class Usage:
    prompt_tokens: int = 0
    completion_tokens: int = 0


@dataclass(frozen=True)
class Reply:
    """What came back: ``text`` as the model wrote it, ``value`` the parsed JSON (``None`` when no
    schema was asked for or the text is not JSON), ``model`` the model that answered."""

    text: str
    value: Any = None
    usage: Usage = field(default_factory=Usage)
    model: str = ""


class BackendError(Exception):
    """A backend could not answer (no service, refused key, rate limit, timeout, a model that
    will not load). ``code`` is a registered diagnostic code; ``hint`` says what to do."""

    def __init__(self, code: str, message: str, hint: str = ""):
        super().__init__(message)
        self.code = code
        self.message = message
        self.hint = hint


@runtime_checkable
class Backend(Protocol):
    """A model that answers requests. ``accepts_images``: whether images in messages reach it."""

    name: str
    accepts_images: bool

    def complete(self, request: Request) -> Reply:
        """Answer one request, or raise :class:`BackendError`."""
        ...
