"""API keys come from environment variables only and are scrubbed from every message we emit."""

from __future__ import annotations

import os

from insight.vlm.errors import VLMError

_KNOWN: set[str] = set()


def api_key(env_var: str, *, role: str = "config", required: bool = True) -> str | None:
    """Read a key from `env_var`; remember it so `redact` can scrub it later."""
    key = os.environ.get(env_var, "").strip()
    if not key:
        if required:
            raise VLMError(role, f"no API key: set the environment variable {env_var}")
        return None
    if len(key) >= 6:
        _KNOWN.add(key)
    return key


def redact(text: str) -> str:
    """Replace every key read so far with a marker (server error bodies often echo the key)."""
    for key in _KNOWN:
        text = text.replace(key, "[redacted]")
    return text
