"""Error types shared across stages: no stage imports another's module (or Prefect) to raise
them."""

from __future__ import annotations

#: errors worth retrying: I/O hiccups, timeouts, dropped connections, rate limits
TRANSIENT = (TimeoutError, ConnectionError, BrokenPipeError)


class TransientError(RuntimeError):
    """Raise (or wrap) an error as this to make an orchestrated task retry it."""


class RobotFault(RuntimeError):
    """The robot stopped for a reason a person must clear (a controller error, a lost connection,
    a safety stop, a camera that stopped): nothing more can run on it, so a run ends here."""


def is_transient(exc: BaseException | None) -> bool:
    return isinstance(exc, (*TRANSIENT, TransientError))
