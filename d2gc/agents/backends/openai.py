"""A backend for any server that speaks OpenAI's ``/v1/chat/completions``.

OpenAI itself, vLLM, llama.cpp's ``llama-server``, Ollama (``/v1``) and LM Studio all answer the
same request; only the standard library is used (``urllib``), so the backend needs no extra.

Settings come from the options first, then the environment, then the default:

=============  ==========================================  ===============================
option         environment (first set wins)                default
=============  ==========================================  ===============================
``base_url``   ``D2GC_BASE_URL``, ``OPENAI_BASE_URL``      ``https://api.openai.com/v1``
``model``      ``D2GC_MODEL``, ``OPENAI_MODEL``            none: required
``api_key``    ``D2GC_API_KEY``, ``OPENAI_API_KEY``        none (local servers need none)
=============  ==========================================  ===============================

``base_url`` may be the server (``http://localhost:8000``), its ``/v1`` root or the full
endpoint. Other options: ``timeout_s`` (each attempt), ``retries`` (after the first attempt),
``backoff_s`` / ``max_backoff_s`` (exponential backoff, with jitter drawn from an RNG seeded by
``retry_seed``), ``max_retry_after_s`` (the longest ``Retry-After`` waited for), and what differs
between servers:

* ``token_field``: ``max_tokens`` (vLLM, llama.cpp, Ollama, LM Studio, older OpenAI models) or
  ``max_completion_tokens`` (OpenAI's reasoning models refuse ``max_tokens``);
* ``structured``: ``json_schema`` (strict structured output; OpenAI, vLLM, llama.cpp, Ollama
  0.5+, LM Studio; llama.cpp and Ollama turn the schema into a grammar and ignore ``strict``),
  ``json_object`` (JSON mode, the schema in a system message: older vLLM and llama.cpp; LM Studio
  refuses it) or ``none`` (the schema in a system message only, for a server with neither);
* ``images``: whether images are sent (as ``data:`` URLs); false for a text-only model;
* ``send_seed`` / ``send_temperature``: OpenAI's reasoning models refuse ``temperature``.

Transient failures (HTTP 408, 409, 429, 5xx, a refused or dropped connection, a timeout) are
retried; a 429 that says the quota is spent, and every other status, is not. Each failure ends
in a :class:`BackendError` with a registered code and a hint; the API key never appears in one.
"""

from __future__ import annotations

import base64
import email.utils
import http.client
import json
import os
import random
import re
import socket
import time
import urllib.error
import urllib.request
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from d2gc import __version__
from d2gc.agents.backends.base import BackendError, Message, Reply, Request, Usage
from d2gc.agents.dialects import openai_strict

DEFAULT_BASE_URL = "https://api.openai.com/v1"
ENVIRONMENT = {
    "base_url": ("D2GC_BASE_URL", "OPENAI_BASE_URL"),
    "model": ("D2GC_MODEL", "OPENAI_MODEL"),
    "api_key": ("D2GC_API_KEY", "OPENAI_API_KEY"),
}
TOKEN_FIELDS = ("max_tokens", "max_completion_tokens")
STRUCTURED_MODES = ("json_schema", "json_object", "none")
RETRIED_STATUSES = frozenset({408, 409, 429, 500, 502, 503, 504})
MAX_REPLY_BYTES = 32 * 1024 * 1024  # a reply larger than this is no chat completion
_SCHEMA_NAME = re.compile(r"[^A-Za-z0-9_-]")


@dataclass(frozen=True)
class Settings:
    """What the backend needs to talk to one server (see the module for each field)."""

    base_url: str
    model: str
    api_key: str | None = field(default=None, repr=False)
    timeout_s: float = 120.0
    retries: int = 4
    backoff_s: float = 1.0
    max_backoff_s: float = 30.0
    max_retry_after_s: float = 120.0
    retry_seed: int = 0
    token_field: str = "max_tokens"
    structured: str = "json_schema"
    images: bool = True
    send_seed: bool = True
    send_temperature: bool = True

    @property
    def endpoint(self) -> str:
        return chat_endpoint(self.base_url)


def chat_endpoint(base_url: str) -> str:
    """``http://host:8000``, ``http://host:8000/v1`` or the full endpoint -> the endpoint."""
    base = base_url.rstrip("/")
    if base.endswith("/chat/completions"):
        return base
    if re.search(r"/v\d+$", base):
        return base + "/chat/completions"
    return base + "/v1/chat/completions"


# --- settings from options and the environment ------------------------------------------------

_NUMBERS = {"timeout_s": float, "retries": int, "backoff_s": float, "max_backoff_s": float,
            "max_retry_after_s": float, "retry_seed": int}
_FLAGS = ("images", "send_seed", "send_temperature")
_CHOICES = {"token_field": TOKEN_FIELDS, "structured": STRUCTURED_MODES}


def _bad_option(message: str, hint: str) -> BackendError:
    return BackendError("agent-backend-unavailable", f"openai backend: {message}", hint)


def _from_environment(key: str, options: Mapping[str, Any], environ: Mapping[str, str]) -> str | None:
    if options.get(key) not in (None, ""):
        return str(options[key])
    for name in ENVIRONMENT[key]:
        if environ.get(name):
            return environ[name]
    return None


def _typed(key: str, value: Any) -> Any:
    if key in _NUMBERS:
        try:
            number = _NUMBERS[key](value)
        except (TypeError, ValueError):
            raise _bad_option(f"{key} must be a number, not {value!r}", f"give {key} as a number") from None
        if number < 0 or number != number or (key == "timeout_s" and number == 0):
            raise _bad_option(f"{key} must not be negative" + (" or 0" if key == "timeout_s" else ""),
                              f"give {key} as a number above 0" if key == "timeout_s" else f"give {key} as 0 or more")
        return number
    if key in _FLAGS:
        if isinstance(value, str) and value.lower() in ("true", "false", "1", "0", "yes", "no"):
            return value.lower() in ("true", "1", "yes")
        if isinstance(value, bool):
            return value
        raise _bad_option(f"{key} must be true or false, not {value!r}", f"give {key} as true or false")
    if value not in _CHOICES[key]:
        raise _bad_option(f"{key} must be one of {', '.join(_CHOICES[key])}, not {value!r}",
                          f"choose {key} from: {', '.join(_CHOICES[key])}")
    return value


def settings_from(options: Mapping[str, Any], environ: Mapping[str, str] | None = None) -> Settings:
    """The settings ``options`` ask for, with the environment's base URL, model and key where the
    options give none; :class:`BackendError` for an unknown option or a missing model."""
    environ = os.environ if environ is None else environ
    known = set(ENVIRONMENT) | set(_NUMBERS) | set(_FLAGS) | set(_CHOICES)
    unknown = sorted(set(options) - known)
    if unknown:
        raise _bad_option(f"unknown option {', '.join(map(repr, unknown))}",
                          f"the options are: {', '.join(sorted(known))}")
    model = _from_environment("model", options, environ)
    if not model:
        raise _bad_option("no model named", "pass --model (or the option `model`), or set D2GC_MODEL")
    typed = {key: _typed(key, value) for key, value in options.items() if key not in ENVIRONMENT}
    return Settings(base_url=_from_environment("base_url", options, environ) or DEFAULT_BASE_URL, model=model,
                    api_key=_from_environment("api_key", options, environ), **typed)


# --- the request on the wire -----------------------------------------------------------------

def _data_url(image) -> str:
    return f"data:{image.media_type};base64,{base64.b64encode(image.data).decode('ascii')}"


def _message(message: Message, images: bool) -> dict[str, Any]:
    if not message.images:
        return {"role": message.role, "content": message.content}
    if not images:
        raise BackendError("agent-backend-bad-request", "this request has images, and the openai backend was "
                           "configured without images (images: false)",
                           "use a vision model and leave images on, or send the request without images")
    parts = [{"type": "text", "text": message.content}]
    parts += [{"type": "image_url", "image_url": {"url": _data_url(image)}} for image in message.images]
    return {"role": message.role, "content": parts}


def _schema_instruction(request: Request) -> dict[str, Any]:
    schema = json.dumps(openai_strict(request.schema), ensure_ascii=False, separators=(",", ":"))
    return {"role": "system", "content": "Answer with one JSON object, and nothing else, that follows this "
                                         f"JSON Schema:\n{schema}"}


def wire_name(name: str) -> str:
    """A schema name as OpenAI accepts it: letters, digits, ``_`` and ``-``, at most 64."""
    return (_SCHEMA_NAME.sub("_", name) or "answer")[:64]


def request_body(request: Request, settings: Settings) -> dict[str, Any]:
    """The JSON body of the chat-completions call for ``request``."""
    messages = [_message(m, settings.images) for m in request.messages]
    body: dict[str, Any] = {"model": settings.model}
    if request.schema is not None and settings.structured != "json_schema":
        messages.insert(0, _schema_instruction(request))
    body["messages"] = messages
    body[settings.token_field] = request.max_tokens
    if settings.send_temperature:
        body["temperature"] = request.temperature
    if settings.send_seed and request.seed is not None:
        body["seed"] = request.seed
    if request.schema is not None and settings.structured == "json_schema":
        body["response_format"] = {"type": "json_schema", "json_schema": {
            "name": wire_name(request.schema_name), "strict": True, "schema": openai_strict(request.schema)}}
    elif request.schema is not None and settings.structured == "json_object":
        body["response_format"] = {"type": "json_object"}
    return body


# --- one exchange, and what its failures mean ------------------------------------------------

@dataclass(frozen=True)
class _Failure:
    """One failed attempt: whether to try again, how long the server asked to wait, the error."""

    retry: bool
    error: BackendError
    retry_after_s: float | None = None


def _error_detail(raw: bytes) -> tuple[str, str]:
    """(message, machine code) from an error body as OpenAI, vLLM, llama.cpp or Ollama write it."""
    try:
        doc = json.loads(raw.decode("utf-8", "replace"))
    except ValueError:
        return raw.decode("utf-8", "replace").strip()[:300], ""
    error = doc.get("error", doc) if isinstance(doc, dict) else doc
    if isinstance(error, str):
        return error[:300], ""
    if isinstance(error, dict):
        return str(error.get("message", ""))[:300], str(error.get("code") or error.get("type") or "")
    return str(doc)[:300], ""


def _retry_after(headers) -> float | None:
    """The wait a ``Retry-After`` (seconds or an HTTP date) or ``retry-after-ms`` header asks for."""
    milliseconds = headers.get("retry-after-ms") if headers else None
    if milliseconds:
        try:
            return max(float(milliseconds) / 1000.0, 0.0)
        except ValueError:
            pass
    value = headers.get("Retry-After") if headers else None
    if not value:
        return None
    try:
        return max(float(value), 0.0)
    except ValueError:
        pass
    try:
        when = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    return max(when.timestamp() - time.time(), 0.0)


def _status_failure(status: int, raw: bytes, headers, settings: Settings) -> _Failure:
    detail, machine = _error_detail(raw)
    if settings.api_key:  # a proxy may echo the request's headers into its error page
        detail = detail.replace(settings.api_key, "***")
    said = f": {detail}" if detail else ""
    where = settings.endpoint
    if status in (401, 403):
        hint = ("set the API key: D2GC_API_KEY or OPENAI_API_KEY, or the option `api_key`" if status == 401 else
                "the key is valid but may not use this model or endpoint: check the project's permissions")
        return _Failure(False, BackendError("agent-backend-unauthorized", f"{where} refused the request "
                                            f"(HTTP {status}){said}", hint))
    if status == 404:
        return _Failure(False, BackendError("agent-backend-not-found", f"{where} has no model {settings.model!r} "
                                            f"or no such endpoint (HTTP 404){said}",
                                            "check --model against the server's /v1/models and --base-url "
                                            "(it ends in /v1 for every OpenAI-compatible server)"))
    if status == 429:
        quota = "quota" in machine or "quota" in detail.lower()
        hint = ("the account's quota is spent: check its plan and billing" if quota else
                "the server is rate-limiting: wait and try again, or raise `retries` / `max_retry_after_s`")
        return _Failure(not quota, BackendError("agent-backend-rate-limited", f"{where} is rate-limiting "
                                                f"(HTTP 429){said}", hint), _retry_after(headers))
    if status >= 500 or status in RETRIED_STATUSES:
        return _Failure(status in RETRIED_STATUSES, BackendError(
            "agent-backend-server-error", f"{where} failed (HTTP {status}){said}",
            "the server failed: try again later, or check its log"), _retry_after(headers))
    return _Failure(False, BackendError("agent-backend-bad-request", f"{where} refused the request as malformed "
                                        f"(HTTP {status}){said}", _bad_request_hint(detail, settings)))


def _bad_request_hint(detail: str, settings: Settings) -> str:
    text = detail.lower()
    if "max_tokens" in text or "max_completion_tokens" in text:
        other = next(f for f in TOKEN_FIELDS if f != settings.token_field)
        return f"this model names the token limit differently: set token_field to {other}"
    if "response_format" in text or "json_schema" in text or "schema" in text:
        return "this server does not take strict structured output: set structured to json_object (or none)"
    if "temperature" in text:
        return "this model takes no temperature: set send_temperature to false"
    if "image" in text:
        return "this model takes no images: use a vision model, or set images to false"
    return "the server refused what d2gc sent: check --model and the server's OpenAI compatibility"


def _connection_failure(reason: object, settings: Settings) -> _Failure:
    if isinstance(reason, (TimeoutError, socket.timeout)):
        return _timeout_failure(settings)
    return _Failure(True, BackendError("agent-backend-unreachable", f"cannot reach {settings.endpoint}: {reason}",
                                       "check that the server runs and --base-url (or D2GC_BASE_URL / "
                                       "OPENAI_BASE_URL) points at it"))


def _timeout_failure(settings: Settings) -> _Failure:
    return _Failure(True, BackendError("agent-backend-timeout", f"{settings.endpoint} did not answer within "
                                       f"{settings.timeout_s:g} s", "raise timeout_s, ask for fewer tokens, or use "
                                       "a faster model"))


def _read_limited(response) -> bytes:
    raw = response.read(MAX_REPLY_BYTES + 1)
    if len(raw) > MAX_REPLY_BYTES:
        raise BackendError("agent-backend-bad-reply", f"the reply is larger than {MAX_REPLY_BYTES} bytes",
                           "check that --base-url points at a chat-completions server")
    return raw


def _post(url: str, body: bytes, settings: Settings, opener) -> bytes | _Failure:
    headers = {"Content-Type": "application/json", "Accept": "application/json", "User-Agent": f"d2gc/{__version__}"}
    if settings.api_key:
        headers["Authorization"] = f"Bearer {settings.api_key}"
    request = urllib.request.Request(url, data=body, headers=headers, method="POST")
    try:
        with opener.open(request, timeout=settings.timeout_s) as response:
            return _read_limited(response)
    except urllib.error.HTTPError as error:
        with error:
            raw = _read_error_body(error)
        return _status_failure(error.code, raw, error.headers, settings)
    except urllib.error.URLError as error:
        return _connection_failure(error.reason, settings)
    except (TimeoutError, socket.timeout):
        return _timeout_failure(settings)
    except (ConnectionError, http.client.HTTPException, OSError) as error:
        return _connection_failure(error, settings)


def _read_error_body(error: urllib.error.HTTPError) -> bytes:
    try:
        return error.read(64 * 1024)
    except (OSError, http.client.HTTPException):
        return b""


# --- the reply --------------------------------------------------------------------------------

def _bad_reply(message: str) -> BackendError:
    return BackendError("agent-backend-bad-reply", message,
                        "check that --base-url points at an OpenAI-compatible chat-completions server")


def parse_reply(raw: bytes, request: Request, settings: Settings) -> Reply:
    """The :class:`Reply` in a chat-completions response body, or :class:`BackendError`."""
    try:
        doc = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        raise _bad_reply(f"the reply of {settings.endpoint} is not JSON: {raw[:80]!r}") from None
    choices = doc.get("choices") if isinstance(doc, dict) else None
    if not isinstance(choices, list) or not choices or not isinstance(choices[0], dict) \
            or not isinstance(choices[0].get("message"), dict):
        raise _bad_reply(f"the reply of {settings.endpoint} has no choices[0].message")
    message = choices[0]["message"]
    if message.get("refusal"):
        raise BackendError("agent-backend-refused", f"the model refused: {str(message['refusal'])[:300]}",
                           "rephrase the request; a refusal is not retried")
    text = message.get("content")
    if not isinstance(text, str):
        raise _bad_reply(f"the reply of {settings.endpoint} has no text content")
    return Reply(text=text, value=_value(text, request), usage=_usage(doc.get("usage")),
                 model=str(doc.get("model") or settings.model))


def _value(text: str, request: Request) -> Any:
    """The parsed JSON where a schema was asked for; None when the text is no JSON (a cut-off
    answer, a server that ignored the schema): the caller asks again."""
    if request.schema is None:
        return None
    try:
        return json.loads(_unfenced(text))
    except ValueError:
        return None


def _unfenced(text: str) -> str:
    """JSON mode on some servers still wraps the object in a Markdown code fence."""
    stripped = text.strip()
    fenced = re.fullmatch(r"```(?:json)?\s*(.*?)\s*```", stripped, flags=re.DOTALL)
    return fenced.group(1) if fenced else stripped


def _usage(usage: Any) -> Usage:
    if not isinstance(usage, dict):
        return Usage()
    counts = [usage.get("prompt_tokens"), usage.get("completion_tokens")]
    return Usage(*(int(c) if isinstance(c, (int, float)) and not isinstance(c, bool) else 0 for c in counts))


# --- the backend ------------------------------------------------------------------------------

class OpenAIBackend:
    """An OpenAI-compatible chat-completions server as a :class:`~d2gc.agents.backends.base.Backend`.

    ``sleep`` waits between attempts (``time.sleep``; a test passes a recorder); the jitter of the
    backoff comes from ``random.Random(settings.retry_seed)``, so a run's waits are repeatable."""

    name = "openai"
    projector_refines = True  # its label answers become exact values through the projector (designer)

    def __init__(self, settings: Settings, *, sleep: Callable[[float], None] = time.sleep, opener=None):
        self.settings = settings
        self.accepts_images = settings.images
        self._sleep = sleep
        self._random = random.Random(settings.retry_seed)
        self._opener = opener or urllib.request.build_opener()
        self.waits: list[float] = []  # every wait between attempts, in order (for the transcript)

    def complete(self, request: Request) -> Reply:
        body = json.dumps(request_body(request, self.settings), ensure_ascii=False, allow_nan=False).encode("utf-8")
        attempts = self.settings.retries + 1
        for attempt in range(attempts):
            outcome = _post(self.settings.endpoint, body, self.settings, self._opener)
            if not isinstance(outcome, _Failure):
                return parse_reply(outcome, request, self.settings)
            if not outcome.retry or attempt == attempts - 1:
                raise _final(outcome.error, attempt + 1)
            wait = self._wait(attempt, outcome.retry_after_s)
            if wait is None:
                raise _final(outcome.error, attempt + 1, f"the server asked to wait {outcome.retry_after_s:g} s, "
                             f"more than max_retry_after_s ({self.settings.max_retry_after_s:g} s)")
            self.waits.append(wait)
            self._sleep(wait)
        raise AssertionError("unreachable: the last attempt returns or raises")

    def _wait(self, attempt: int, retry_after_s: float | None) -> float | None:
        """Exponential backoff with equal jitter, or the wait the server's Retry-After names (it
        knows when it will take requests again); None when that is longer than
        ``max_retry_after_s``. The jitter is drawn either way, so the waits stay repeatable."""
        s = self.settings
        ceiling = min(s.max_backoff_s, s.backoff_s * 2 ** attempt)
        backoff = ceiling / 2 + self._random.uniform(0, ceiling / 2)
        if retry_after_s is None:
            return backoff
        return retry_after_s if retry_after_s <= s.max_retry_after_s else None


def _final(error: BackendError, attempts: int, why: str = "") -> BackendError:
    tried = f" (after {attempts} attempts)" if attempts > 1 else ""
    return BackendError(error.code, f"{error.message}{tried}" + (f"; {why}" if why else ""), error.hint)


def openai_backend(options: Mapping[str, Any]) -> OpenAIBackend:
    """The registry's factory: an :class:`OpenAIBackend` from ``options`` and the environment."""
    return OpenAIBackend(settings_from(options))
