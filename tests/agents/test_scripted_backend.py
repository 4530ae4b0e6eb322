"""The backend registry and the scripted backend: canned replies by request, an error otherwise."""

from __future__ import annotations

import json

import pytest

from d2gc.agents.backends import BACKENDS, available, get_backend
from d2gc.agents.backends.base import Backend, BackendError, Image, Message, Request
from d2gc.agents.backends.scripted import request_key
from d2gc.diagnostics.codes import registry


def ask(text: str, schema_name: str = "answer", images=()) -> Request:
    return Request((Message("system", "You design garments."), Message("user", text, tuple(images))),
                   schema={"type": "object"}, schema_name=schema_name)


def test_the_registry_builds_the_scripted_backend_lazily():
    assert "scripted" in available()
    assert all(":" in target for target in BACKENDS.values())
    backend = get_backend("scripted", {"script": []})
    assert isinstance(backend, Backend) and backend.name == "scripted"


def test_an_unknown_backend_is_a_registered_error():
    with pytest.raises(BackendError) as caught:
        get_backend("telepathy")
    assert caught.value.code == "agent-backend-unknown" and caught.value.code in registry()
    assert "scripted" in caught.value.hint


def test_replies_are_matched_by_key_substring_and_schema():
    request = ask("a red skirt", "stage1")
    backend = get_backend("scripted", {"script": [
        {"key": request_key(request), "reply": {"value": {"meta.bottom": "pencil-skirt"}}},
        {"contains": "hood", "reply": {"text": '{"collar.component.style": "hood"}'}},
        {"schema_name": "stage2", "reply": {"text": "not json"}},
    ]})
    first = backend.complete(request)
    assert first.value == {"meta.bottom": "pencil-skirt"} and json.loads(first.text) == first.value
    assert backend.complete(ask("add a hood")).value == {"collar.component.style": "hood"}
    assert backend.complete(ask("anything", "stage2")).value is None  # text that is not JSON parses to None


def test_an_unexpected_request_is_an_error_naming_its_key():
    backend = get_backend("scripted", {"script": [{"contains": "skirt", "reply": {"text": "{}"}}]})
    request = ask("a hoodie")
    with pytest.raises(BackendError) as caught:
        backend.complete(request)
    assert caught.value.code == "agent-script-unexpected-request" and caught.value.code in registry()
    assert request_key(request) in str(caught.value)


def test_times_limits_how_often_an_entry_answers():
    backend = get_backend("scripted", {"script": [
        {"contains": "skirt", "times": 1, "reply": {"value": {"round": 1}}},
        {"contains": "skirt", "reply": {"value": {"round": 2}}},
    ]})
    assert [backend.complete(ask("skirt")).value["round"] for _ in range(3)] == [1, 2, 2]


def test_the_key_hashes_what_is_asked_not_how_it_is_sampled():
    base = ask("a dress", images=[Image(b"\x89PNG one")])
    reseeded = Request(base.messages, base.schema, base.schema_name, seed=7, temperature=0.5)
    other_image = ask("a dress", images=[Image(b"\x89PNG two")])
    assert request_key(base) == request_key(reseeded)
    assert request_key(base) != request_key(other_image) != request_key(ask("a dress", "other"))


def test_a_repair_requests_current_values_leave_its_key_as_its_words_make_it():
    import dataclasses

    base = ask("The parameters involved are now:\n- pants.length: 0.2 (nearest option: shorts)", "repair1")
    repairing = dataclasses.replace(base, current_values={"pants.length": 0.2})
    # a fixed digest: scripts recorded before requests carried current values replay still
    assert request_key(repairing) == request_key(base) == \
        "25fc0fcfe20a760c087a4c335ad4b9a0f48b565ff19dd6730b7a9fd2bc21e09f"


@pytest.mark.parametrize("script", [
    [{"reply": {"text": "{}"}}],  # no matcher
    [{"contains": "x"}],  # no reply
    [{"contains": "x", "reply": {"text": "{}"}, "times": 0}],
    "not a list",
])
def test_a_malformed_script_is_refused(script, tmp_path):
    if isinstance(script, str):
        path = tmp_path / "script.yaml"
        path.write_text("- [unclosed\n", encoding="utf-8")
        script = str(path)
    with pytest.raises(BackendError) as caught:
        get_backend("scripted", {"script": script})
    assert caught.value.code == "agent-script-malformed"


def test_a_script_file_is_read(tmp_path):
    path = tmp_path / "script.json"
    path.write_text(json.dumps({"replies": [{"contains": "skirt", "reply": {"value": {"a": 1}}}]}), encoding="utf-8")
    assert get_backend("scripted", {"script": str(path)}).complete(ask("skirt")).value == {"a": 1}
