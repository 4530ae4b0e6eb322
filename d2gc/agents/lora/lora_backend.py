"""The ``local-lora`` backend: the local model (SmolLM2 under llguidance) with the LoRA adapter.

The same decoder as ``local`` (:mod:`d2gc.agents.backends.local`): every reply is schema-valid
JSON of option names; the adapter, merged into the weights at load, only changes which options
the model prefers.

Options: ``adapter`` (an adapter folder; default: ``$D2GC_LORA_ADAPTER``, else the one the
package ships, :data:`d2gc.agents.lora.adapter.ADAPTER_DIR`), ``gguf``, ``threads`` (as for
``local``), ``device`` (``cpu``).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping

from d2gc.agents.backends.base import BackendError
from d2gc.agents.backends.local import LocalBackend, local_backend
from d2gc.agents.lora.adapter import ADAPTER_DIR, CONFIG_FILE, WEIGHTS_FILE, has_adapter

ADAPTER_ENV = "D2GC_LORA_ADAPTER"
TRAIN_HINT = (f"set {ADAPTER_ENV} to an adapter folder (python -m d2gc.agents.lora.tune writes one as OUT/adapter), "
              "or use --backend local (untuned) or projector")


def lora_backend(options: Mapping[str, Any]) -> LocalBackend:
    folder = Path(options.get("adapter") or os.environ.get(ADAPTER_ENV) or ADAPTER_DIR)
    if not has_adapter(folder):
        raise BackendError("agent-backend-unavailable",
                           f"no LoRA adapter in {folder} (it needs {WEIGHTS_FILE} and {CONFIG_FILE})", TRAIN_HINT)
    try:
        import peft  # noqa: F401 - the adapter is applied with it
    except ImportError as exc:
        raise BackendError("agent-backend-unavailable", f"the local-lora backend needs peft: {exc}",
                           'pip install -e ".[agents]"') from exc
    device = options.get("device", "cpu")
    if device not in ("cpu", "cuda"):
        raise BackendError("agent-backend-unavailable", f"device must be cpu or cuda, not {device!r}")
    base = local_backend({k: v for k, v in options.items() if k in ("gguf", "threads")})
    return LocalBackend(base.model_file, base.threads, adapter=folder, device=device, name="local-lora")
