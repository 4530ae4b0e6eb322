"""The OpenAI-compatible backend against a real HTTP server on 127.0.0.1, started by each test.

The server replays a list of canned HTTP responses and records every request it received, so
the tests assert what went over the wire (body and headers) and what the backend made of each
answer. Waits between retries go to a recorder instead of sleeping.
"""

from __future__ import annotations

import base64
import json
import socket
import threading
import time
from dataclasses import dataclass
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from d2gc.agents.backends import get_backend
from d2gc.agents.backends.base import Backend, BackendError, Image, Message, Request
from d2gc.agents.backends.openai import OpenAIBackend, Settings, chat_endpoint, settings_from, _retry_after
from d2gc.diagnostics.codes import registry
from d2gc.inputs.schema import design_schema

KEY = "sk-test-secret-123"
ANSWER_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema", "$id": "https://d2gc.dev/answer", "title": "Answer",
    "type": "object", "properties": {"sleeve": {"type": "string", "enum": ["short", "long", "unsure"]}},
    "required": ["sleeve"], "additionalProperties": False,
}


@dataclass
class Canned:
    status: int = 200
    body: bytes = b""
    headers: tuple[tuple[str, str], ...] = ()
    delay_s: float = 0.0


def completion(content: str, **extra) -> Canned:
    doc = {"id": "c1", "object": "chat.completion", "model": "served-model",
           "choices": [{"index": 0, "message": {"role": "assistant", "content": content, **extra},
                        "finish_reason": "stop"}],
           "usage": {"prompt_tokens": 11, "completion_tokens": 7, "total_tokens": 18}}
    return Canned(200, json.dumps(doc).encode())


def error(status: int, message: str, code: str = "", headers=()) -> Canned:
    return Canned(status, json.dumps({"error": {"message": message, "type": "error", "code": code}}).encode(),
                  tuple(headers))


class Server:
    """A chat-completions server that answers with ``script``, one canned response a request."""

    def __init__(self, script: list[Canned]):
        self.script = list(script)
        self.received: list[dict] = []
        owner = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self):
                length = int(self.headers.get("Content-Length", 0))
                owner.received.append({"path": self.path, "headers": dict(self.headers),
                                       "body": json.loads(self.rfile.read(length))})
                canned = owner.script.pop(0) if owner.script else error(500, "script exhausted")
                time.sleep(canned.delay_s)
                try:
                    self.send_response(canned.status)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(canned.body)))
                    for name, value in canned.headers:
                        self.send_header(name, value)
                    self.end_headers()
                    self.wfile.write(canned.body)
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client gave up waiting (the timeout test)

            def log_message(self, *args):
                pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.02}, daemon=True)
        self.thread.start()

    @property
    def base_url(self) -> str:
        return f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


@pytest.fixture(autouse=True)
def no_proxy(monkeypatch):
    # a proxy in the environment would carry requests for 127.0.0.1 elsewhere
    for name in ("http_proxy", "HTTP_PROXY", "https_proxy", "HTTPS_PROXY", "all_proxy", "ALL_PROXY"):
        monkeypatch.delenv(name, raising=False)
    for name in ("D2GC_BASE_URL", "OPENAI_BASE_URL", "D2GC_MODEL", "OPENAI_MODEL", "D2GC_API_KEY", "OPENAI_API_KEY"):
        monkeypatch.delenv(name, raising=False)


@pytest.fixture
def serve():
    servers = []

    def start(*script: Canned) -> Server:
        servers.append(Server(list(script)))
        return servers[-1]

    yield start
    for server in servers:
        server.close()


def backend(server: Server, **options) -> tuple[OpenAIBackend, list[float]]:
    waits: list[float] = []
    settings = settings_from({"base_url": server.base_url, "model": "test-model", "api_key": KEY,
                              "backoff_s": 0.01, **options}, environ={})
    return OpenAIBackend(settings, sleep=waits.append), waits


def ask(schema=ANSWER_SCHEMA, images=(), seed=7, max_tokens=300) -> Request:
    return Request(messages=(Message("system", "You answer questions about garments."),
                             Message("user", "How long are the sleeves?", tuple(images))),
                   schema=schema, schema_name="sleeve answer", seed=seed, max_tokens=max_tokens)


def failure(b: OpenAIBackend, request: Request) -> BackendError:
    with pytest.raises(BackendError) as caught:
        b.complete(request)
    err = caught.value
    assert err.code in registry(), f"{err.code} is not a registered code"
    assert err.hint, "every backend error says what to do"
    assert KEY not in err.message and KEY not in err.hint
    return err


# --- success and what is sent -------------------------------------------------------------------

def test_a_reply_gives_text_value_usage_and_model(serve):
    server = serve(completion('{"sleeve": "long"}'))
    b, waits = backend(server)
    reply = b.complete(ask())
    assert isinstance(b, Backend) and b.name == "openai" and b.accepts_images
    assert reply.text == '{"sleeve": "long"}' and reply.value == {"sleeve": "long"}
    assert (reply.usage.prompt_tokens, reply.usage.completion_tokens) == (11, 7)
    assert reply.model == "served-model"
    assert waits == [] and len(server.received) == 1


def test_the_request_on_the_wire(serve):
    server = serve(completion('{"sleeve": "short"}'))
    b, _ = backend(server)
    png, jpeg = Image(b"\x89PNG fake", "image/png"), Image(b"\xff\xd8 fake", "image/jpeg")
    b.complete(ask(images=(png, jpeg), seed=42, max_tokens=321))
    [got] = server.received
    assert got["path"] == "/v1/chat/completions"
    assert got["headers"]["Authorization"] == f"Bearer {KEY}"
    assert got["headers"]["Content-Type"] == "application/json"
    body = got["body"]
    assert body["model"] == "test-model"
    assert body["seed"] == 42 and body["max_tokens"] == 321 and body["temperature"] == 0.0
    assert "max_completion_tokens" not in body
    assert body["messages"][0] == {"role": "system", "content": "You answer questions about garments."}
    text, first, second = body["messages"][1]["content"]
    assert text == {"type": "text", "text": "How long are the sleeves?"}
    assert first == {"type": "image_url",
                     "image_url": {"url": "data:image/png;base64," + base64.b64encode(png.data).decode()}}
    assert second["image_url"]["url"] == "data:image/jpeg;base64," + base64.b64encode(jpeg.data).decode()
    fmt = body["response_format"]
    assert fmt["type"] == "json_schema"
    assert fmt["json_schema"]["name"] == "sleeve_answer" and fmt["json_schema"]["strict"] is True
    schema = fmt["json_schema"]["schema"]
    assert not {"$schema", "$id", "title"} & set(schema)
    assert schema["required"] == ["sleeve"] and schema["additionalProperties"] is False


def test_the_design_schema_goes_out_strict(serve):
    server = serve(completion("{}"))
    b, _ = backend(server)
    b.complete(ask(schema=design_schema("llm")))
    schema = server.received[0]["body"]["response_format"]["json_schema"]["schema"]

    def objects(node):
        if isinstance(node, dict):
            if node.get("type") == "object":
                yield node
            for child in node.values():
                yield from objects(child)

    found = list(objects(schema))
    assert len(found) > 10
    assert all(o["additionalProperties"] is False and o["required"] == list(o["properties"]) for o in found)
    assert "$schema" not in json.dumps(schema) and '"title"' not in json.dumps(schema)


def test_json_mode_and_the_other_token_field(serve):
    server = serve(completion('```json\n{"sleeve": "long"}\n```'))
    b, _ = backend(server, structured="json_object", token_field="max_completion_tokens", send_temperature=False,
                   send_seed=False)
    reply = b.complete(ask())
    body = server.received[0]["body"]
    assert body["response_format"] == {"type": "json_object"}
    assert body["max_completion_tokens"] == 300 and "max_tokens" not in body
    assert "temperature" not in body and "seed" not in body
    assert body["messages"][0]["role"] == "system" and '"sleeve"' in body["messages"][0]["content"]
    assert reply.value == {"sleeve": "long"}  # the fence some servers add in JSON mode is read through


def test_no_key_no_authorization_header_and_no_schema_no_format(serve):
    server = serve(completion("plain words"))
    settings = settings_from({"base_url": server.base_url, "model": "m"}, environ={})
    reply = OpenAIBackend(settings).complete(ask(schema=None))
    got = server.received[0]
    assert "Authorization" not in got["headers"] and "response_format" not in got["body"]
    assert reply.text == "plain words" and reply.value is None


def test_text_that_is_not_json_is_an_answer_without_value(serve):
    server = serve(completion("The sleeves are long."))
    b, _ = backend(server)
    reply = b.complete(ask())
    assert reply.text == "The sleeves are long." and reply.value is None


def test_the_registry_builds_it_from_options_and_environment(serve, monkeypatch):
    server = serve(completion('{"sleeve": "long"}'))
    monkeypatch.setenv("OPENAI_BASE_URL", "http://127.0.0.1:1/v1")  # the D2GC_ variable wins
    monkeypatch.setenv("D2GC_BASE_URL", server.base_url)
    monkeypatch.setenv("OPENAI_MODEL", "env-model")
    monkeypatch.setenv("OPENAI_API_KEY", KEY)
    b = get_backend("openai", {"model": "option-model"})
    assert b.complete(ask()).value == {"sleeve": "long"}
    got = server.received[0]
    assert got["body"]["model"] == "option-model" and got["headers"]["Authorization"] == f"Bearer {KEY}"


# --- retries ----------------------------------------------------------------------------------

def test_transient_failures_are_retried_with_seeded_backoff(serve):
    server = serve(error(503, "loading"), error(502, "bad gateway"), Canned(500, b""),
                   completion('{"sleeve": "short"}'))
    b, waits = backend(server, retries=4, backoff_s=0.1, max_backoff_s=0.3)
    assert b.complete(ask()).value == {"sleeve": "short"}
    assert len(server.received) == 4 and len(waits) == 3
    for attempt, wait in enumerate(waits):  # equal jitter: between half the ceiling and the ceiling
        ceiling = min(0.3, 0.1 * 2 ** attempt)
        assert ceiling / 2 <= wait <= ceiling
    assert all(r["body"] == server.received[0]["body"] for r in server.received)  # the same request each time

    again = serve(error(503, "loading"), error(502, "bad gateway"), Canned(500, b""), completion("{}"))
    replay, replay_waits = backend(again, retries=4, backoff_s=0.1, max_backoff_s=0.3)
    replay.complete(ask())
    assert replay_waits == waits  # the jitter comes from a seeded RNG


def test_retry_after_is_honoured(serve):
    server = serve(error(429, "slow down", headers=[("Retry-After", "2")]),
                   error(429, "slow down", headers=[("retry-after-ms", "250")]), completion('{"sleeve": "long"}'))
    b, waits = backend(server, retries=3)
    assert b.complete(ask()).value == {"sleeve": "long"}
    assert waits == [2.0, 0.25]


def test_429_exhausted_and_a_retry_after_too_long(serve):
    server = serve(*[error(429, "rate limit reached", headers=[("Retry-After", "0")])] * 3)
    b, waits = backend(server, retries=2)
    err = failure(b, ask())
    assert err.code == "agent-backend-rate-limited" and "3 attempts" in err.message
    assert waits == [0.0, 0.0] and len(server.received) == 3

    patient = serve(error(429, "rate limit reached", headers=[("Retry-After", "3600")]))
    b, waits = backend(patient, retries=5, max_retry_after_s=60)
    err = failure(b, ask())
    assert err.code == "agent-backend-rate-limited" and "3600" in err.message
    assert waits == [] and len(patient.received) == 1


def test_a_spent_quota_is_not_retried(serve):
    server = serve(error(429, "You exceeded your current quota", code="insufficient_quota"))
    b, waits = backend(server, retries=3)
    err = failure(b, ask())
    assert err.code == "agent-backend-rate-limited" and "quota" in err.hint
    assert waits == [] and len(server.received) == 1


def test_500_exhausted(serve):
    server = serve(*[error(500, "internal")] * 3)
    b, waits = backend(server, retries=2)
    err = failure(b, ask())
    assert err.code == "agent-backend-server-error"
    assert "HTTP 500" in err.message and "internal" in err.message and "after 3 attempts" in err.message
    assert len(server.received) == 3 and len(waits) == 2


# --- the other failures -------------------------------------------------------------------------

def test_401_is_not_retried_and_never_shows_the_key(serve):
    server = serve(error(401, f"Incorrect API key provided: {KEY[:6]}***"))
    b, waits = backend(server, retries=3)
    err = failure(b, ask())
    assert err.code == "agent-backend-unauthorized" and "401" in err.message and "OPENAI_API_KEY" in err.hint
    assert waits == [] and len(server.received) == 1


def test_403_and_404(serve):
    server = serve(error(403, "not allowed"), error(404, "The model `nope` does not exist"))
    b, _ = backend(server)
    assert failure(b, ask()).code == "agent-backend-unauthorized"
    err = failure(b, ask())
    assert err.code == "agent-backend-not-found" and "'test-model'" in err.message and "/v1/models" in err.hint


def test_400_names_the_option_that_adapts_the_request(serve):
    server = serve(error(400, "Unsupported parameter: 'max_tokens' is not supported with this model."),
                   error(400, "response_format json_schema is not supported"))
    b, _ = backend(server)
    err = failure(b, ask())
    assert err.code == "agent-backend-bad-request" and "max_completion_tokens" in err.hint
    assert "structured" in failure(b, ask()).hint


def test_the_other_token_field_is_named_and_an_echoed_key_is_masked(serve):
    server = serve(error(400, "Unrecognized request argument supplied: max_completion_tokens"),
                   error(502, f"upstream refused: Authorization: Bearer {KEY}"))
    b, _ = backend(server, token_field="max_completion_tokens", retries=0)
    assert "set token_field to max_tokens" in failure(b, ask()).hint
    err = failure(b, ask())  # failure() asserts the key is nowhere in the error
    assert err.code == "agent-backend-server-error" and "Bearer ***" in err.message


def test_timeout(serve):
    server = serve(Canned(200, b"{}", delay_s=1.5), Canned(200, b"{}", delay_s=1.5))
    b, waits = backend(server, timeout_s=0.2, retries=1)
    err = failure(b, ask())
    assert err.code == "agent-backend-timeout" and "0.2 s" in err.message and "timeout_s" in err.hint
    assert len(waits) == 1


def test_unreachable_host():
    with socket.socket() as probe:  # a port nobody listens on: bound, then closed
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    waits: list[float] = []
    settings = settings_from({"base_url": f"http://127.0.0.1:{port}", "model": "m", "retries": 1,
                              "backoff_s": 0.01}, environ={})
    with pytest.raises(BackendError) as caught:
        OpenAIBackend(settings, sleep=waits.append).complete(ask())
    assert caught.value.code == "agent-backend-unreachable" and "D2GC_BASE_URL" in caught.value.hint
    assert len(waits) == 1


@pytest.mark.parametrize("body", [b"<html>Bad Gateway</html>", b"\xff\xfe garbage", b'{"object": "list"}',
                                  b'{"choices": []}', b'{"choices": [{"message": {"content": null}}]}'],
                         ids=["html", "binary", "no-choices", "empty-choices", "no-content"])
def test_a_reply_that_is_no_chat_completion(serve, body):
    server = serve(Canned(200, body))
    b, waits = backend(server, retries=2)
    err = failure(b, ask())
    assert err.code == "agent-backend-bad-reply" and waits == []


def test_a_refusal(serve):
    server = serve(completion(None, refusal="I can't help with that."))
    b, _ = backend(server)
    err = failure(b, ask())
    assert err.code == "agent-backend-refused" and "can't help" in err.message


def test_images_refused_when_switched_off(serve):
    server = serve(completion("{}"))
    b, _ = backend(server, images=False)
    assert not b.accepts_images
    err = failure(b, ask(images=(Image(b"x"),)))
    assert err.code == "agent-backend-bad-request" and server.received == []


# --- settings -----------------------------------------------------------------------------------

def test_settings_order_options_then_d2gc_then_openai_variables():
    environ = {"D2GC_MODEL": "d2gc-model", "OPENAI_MODEL": "openai-model", "OPENAI_BASE_URL": "http://o:1/v1",
               "OPENAI_API_KEY": "k-openai"}
    s = settings_from({}, environ=environ)
    assert (s.model, s.base_url, s.api_key) == ("d2gc-model", "http://o:1/v1", "k-openai")
    s = settings_from({"model": "mine", "api_key": "k-mine"}, environ=environ)
    assert (s.model, s.api_key) == ("mine", "k-mine")
    assert settings_from({"model": "m"}, environ={}).base_url == "https://api.openai.com/v1"
    assert "k-openai" not in repr(settings_from({}, environ=environ))


@pytest.mark.parametrize("options, words", [({}, "no model"), ({"model": "m", "colour": 1}, "unknown option"),
                                            ({"model": "m", "retries": "many"}, "retries"),
                                            ({"model": "m", "structured": "xml"}, "structured"),
                                            ({"model": "m", "timeout_s": -1}, "negative"),
                                            ({"model": "m", "timeout_s": 0}, "or 0"),
                                            ({"model": "m", "images": "maybe"}, "true or false")])
def test_bad_settings(options, words):
    with pytest.raises(BackendError) as caught:
        settings_from(options, environ={})
    assert caught.value.code == "agent-backend-unavailable" and words in caught.value.message


def test_endpoints_of_the_usual_servers():
    assert chat_endpoint("https://api.openai.com/v1") == "https://api.openai.com/v1/chat/completions"
    assert chat_endpoint("http://localhost:11434") == "http://localhost:11434/v1/chat/completions"  # Ollama
    assert chat_endpoint("http://localhost:8080/v1/") == "http://localhost:8080/v1/chat/completions"  # llama.cpp
    assert chat_endpoint("http://h:1234/v1/chat/completions") == "http://h:1234/v1/chat/completions"


def test_retry_after_as_a_date():
    assert _retry_after({"Retry-After": "Wed, 21 Oct 2015 07:28:00 GMT"}) == 0.0  # in the past: at once
    assert _retry_after({"Retry-After": "soon"}) is None
    assert _retry_after({}) is None
    assert Settings("u", "m").endpoint == "u/v1/chat/completions"
