"""API keys come from environment variables only (read by insight.settings) and are scrubbed
from every message we emit."""

from __future__ import annotations

from insight.settings import secret
from insight.vlm.errors import VLMError

_KNOWN: set[str] = set()


def api_key(env_var: str, *, role: str = "config", required: bool = True) -> str | None:
    """Read a key from `env_var`; remember it so `redact` can scrub it later."""
    value = secret(env_var)
    if value is None:
        if required:
            raise VLMError(role, f"no API key: set the environment variable {env_var}")
        return None
    key = value.get_secret_value()
    if len(key) >= 6:
        _KNOWN.add(key)
    return key


def redact(text: str) -> str:
    """Replace every key read so far with a marker (server error bodies often echo the key)."""
    for key in _KNOWN:
        text = text.replace(key, "[redacted]")
    return text
