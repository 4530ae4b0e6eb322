"""The model backends, by name: a registry of lazily imported factories.

Each entry maps a backend name to ``"module:factory"``; ``factory(options)`` returns a
:class:`~d2gc.agents.backends.base.Backend`. Modules are imported only when their backend is
asked for, so a backend's heavy dependencies (torch, an HTTP client) load only when it is used.
"""

from __future__ import annotations

import importlib
from typing import Any, Mapping

from d2gc.agents.backends.base import Backend, BackendError

BACKENDS: dict[str, str] = {
    "scripted": "d2gc.agents.backends.scripted:scripted_backend",
    "lookup": "d2gc.agents.backends.lookup:lookup_backend",
    "local": "d2gc.agents.backends.local:local_backend",
    "local-lora": "d2gc.agents.lora.lora_backend:lora_backend",
    "openai": "d2gc.agents.backends.openai:openai_backend",
    "projector": "d2gc.agents.projector.backend:projector_backend",
}


def available() -> tuple[str, ...]:
    """The registered backend names, sorted."""
    return tuple(sorted(BACKENDS))


def get_backend(name: str, options: Mapping[str, Any] | None = None) -> Backend:
    """The backend ``name`` built with ``options``; :class:`BackendError` when the name is not
    registered or its module or dependencies cannot be imported."""
    target = BACKENDS.get(name)
    if target is None:
        raise BackendError("agent-backend-unknown", f"unknown backend {name!r}",
                           f"choose one of: {', '.join(available())}")
    module_name, _, factory_name = target.partition(":")
    try:
        factory = getattr(importlib.import_module(module_name), factory_name)
    except ImportError as exc:
        raise BackendError("agent-backend-unavailable", f"backend {name!r} cannot be loaded: {exc}",
                           "install the optional extra this backend needs (see docs/agents.md)") from exc
    return factory(dict(options or {}))
