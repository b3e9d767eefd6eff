"""Errors raised by the VLM layer: always name the role and a one-line reason."""

from __future__ import annotations

from insight.errors import TransientError


class VLMError(RuntimeError):
    """A VLM call failed for a reason worth reporting (bad reply, refused request, misconfig)."""

    def __init__(self, role: str, reason: str) -> None:
        self.role, self.reason = role, reason
        super().__init__(f"VLM {role}: {reason}")


def after_repairs(n: int) -> str:
    """How a rejected reply's re-asks are named in errors ("after 2 repair attempts")."""
    return {0: "no repair attempt", 1: "one repair attempt"}.get(n, f"{n} repair attempts")


class VLMUnavailable(VLMError, TransientError):
    """Retries on 429/5xx/timeouts were exhausted; a Prefect task may retry it later."""
