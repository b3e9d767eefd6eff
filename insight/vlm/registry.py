"""`vlm.type` → backend class. Backends register on import; `make_vlm` imports them lazily so
an offline run never needs the hosted SDKs."""

from __future__ import annotations

import difflib
import importlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from insight.storage import Store
from insight.vlm.config import VLMConfig
from insight.vlm.errors import VLMError

_BACKENDS: dict[str, type] = {}
_MODULES = {
    "gemini": "insight.vlm.backends.gemini",
    "openai": "insight.vlm.backends.openai_chat",
    "sim": "insight.vlm.backends.sim",
    "replay": "insight.vlm.backends.replay",
}


def register_backend(name: str) -> Callable[[type], type]:
    def deco(cls: type) -> type:
        _BACKENDS[name] = cls
        return cls

    return deco


def backend_names() -> list[str]:
    return sorted(set(_MODULES) | set(_BACKENDS))


def make_vlm(
    config: VLMConfig | dict[str, Any] | None,
    *,
    store=None,
    flow_run_id: str | None = None,
    **backend_kwargs: Any,
):
    """Build the configured VLM. `store` (a Store or a root path) enables the response cache
    and the persisted ledger, `flow_run_id` files its calls under that run; backend_kwargs go
    to the backend (e.g. `grounding=` for sim)."""
    cfg = VLMConfig.coerce(config)
    if cfg.type not in _BACKENDS and cfg.type in _MODULES:
        importlib.import_module(_MODULES[cfg.type])
    if cfg.type not in _BACKENDS:
        close = difflib.get_close_matches(cfg.type, backend_names(), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise VLMError(
            "config", f"unknown vlm.type {cfg.type!r} (known: {', '.join(backend_names())}){hint}"
        )
    root = store.root if isinstance(store, Store) else store  # (a Path's own .root is "/")
    vlm = _BACKENDS[cfg.type](cfg, store_root=Path(root) if root else None, **backend_kwargs)
    vlm.ledger.flow_run_id = flow_run_id
    return vlm
