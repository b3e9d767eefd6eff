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

from insight.errors import is_transient
from insight.storage.layout import StoreLayout

log = logging.getLogger(__name__)


def retry_transient(task, task_run, state) -> bool:
    """Prefect retry_condition_fn: retry only transient failures, never bad input."""
    try:
        state.result()
    except Exception as e:  # noqa: BLE001 - the state's own exception, inspected here
        return is_transient(e)
    return False


def result_storage(store_root: Path) -> Path:
    path = StoreLayout(Path(store_root)).prefect_results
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
