"""Versioned dataset/checkpoint/report store with lineage: `open_store(root)` opens one."""

from __future__ import annotations

from pathlib import Path

from insight.settings import settings
from insight.storage.layout import KINDS, StoreLayout
from insight.storage.local import LocalStore
from insight.storage.s3 import S3Store, is_remote
from insight.storage.store import Publication, Store, StoreError


def open_store(root: str | Path | None = None, *, flow_run_id: str | None = None) -> Store:
    """The store at `root` (else INSIGHT_HOME, else the project's .insight/store): an `s3://` URL
    (or the local cache dir of one) opens an `S3Store`, anything else a `LocalStore`.
    `flow_run_id` is recorded in the lineage of what this handle publishes."""
    if isinstance(root, Store):
        raise TypeError("open_store takes a root path or URL, not a Store")
    where = settings().store_root(root)
    cls = S3Store if is_remote(where) else LocalStore
    return cls(where, flow_run_id=flow_run_id)


__all__ = [
    "KINDS",
    "LocalStore",
    "Publication",
    "S3Store",
    "Store",
    "StoreError",
    "StoreLayout",
    "open_store",
]
