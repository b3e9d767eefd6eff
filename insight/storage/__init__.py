"""Versioned dataset/checkpoint store with lineage."""

from insight.storage.store import Publication, Store, StoreError

__all__ = ["Publication", "Store", "StoreError"]
