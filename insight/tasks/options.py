"""Shared Prefect task options: retries for transient errors, content-keyed caching, manifests.

Tasks return small pydantic manifests (refs, paths, hashes), never arrays, so persisted results
stay tiny and JSON-readable. Prefect's TASK_SOURCE hashes only the task's own body, so every
cached task must take a `version` input (code version + config hash) — `cache_version()` builds it.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from prefect.cache_policies import INPUTS, TASK_SOURCE
from prefect.tasks import exponential_backoff

from insight.config import config_hash
from insight.storage.hashing import code_version

log = logging.getLogger(__name__)

#: errors worth retrying: I/O hiccups, timeouts, dropped connections, rate limits
TRANSIENT = (TimeoutError, ConnectionError, BrokenPipeError)


class TransientError(RuntimeError):
    """Raise (or wrap) an error as this to make a task retry it."""


def _is_transient(exc: BaseException | None) -> bool:
    return isinstance(exc, (*TRANSIENT, TransientError))


def retry_transient(task, task_run, state) -> bool:
    """Prefect retry_condition_fn: retry only transient failures, never bad input."""
    try:
        state.result()
    except Exception as e:  # noqa: BLE001 - the state's own exception, inspected here
        return _is_transient(e)
    return False


def result_storage(store_root: Path) -> Path:
    path = Path(store_root) / "prefect-results"
    path.mkdir(parents=True, exist_ok=True)
    return path


def task_options(store_root: Path, *, retries: int = 3, cache: bool = True, **extra: Any) -> dict:
    """Keyword arguments for `@task(...)` / `task.with_options(...)` used across the project."""
    opts: dict[str, Any] = dict(
        retries=retries,
        retry_delay_seconds=exponential_backoff(backoff_factor=2),
        retry_jitter_factor=0.5,
        retry_condition_fn=retry_transient,
        persist_result=True,
        result_storage=result_storage(store_root),
        result_serializer="json",
    )
    if cache:
        opts["cache_policy"] = INPUTS + TASK_SOURCE
    else:
        opts["cache_policy"] = None
    opts.update(extra)
    return opts


def cache_version(*configs: Any) -> str:
    """A cache-key input that changes with the code and the configs a task depends on."""
    return f"{code_version()}|{'|'.join(config_hash(c) for c in configs)}"
