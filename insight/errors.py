"""Error types shared across stages: no stage imports another's module (or Prefect) to raise
them."""

from __future__ import annotations

#: errors worth retrying: I/O hiccups, timeouts, dropped connections, rate limits
TRANSIENT = (TimeoutError, ConnectionError, BrokenPipeError)


class TransientError(RuntimeError):
    """Raise (or wrap) an error as this to make an orchestrated task retry it."""


def is_transient(exc: BaseException | None) -> bool:
    return isinstance(exc, (*TRANSIENT, TransientError))
