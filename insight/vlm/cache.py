"""Content-addressed store of validated VLM replies under `<store root>/vlm-cache/`.

A key hashes everything that decides the reply (backend, model, sampling, role, prompt id,
rendered text, image hashes), so a re-run with the same inputs pays for nothing. Only replies
that passed validation are written; entries hold no credentials.
"""

from __future__ import annotations

import hashlib
import json
import os
import uuid
from pathlib import Path
from typing import Any

from insight.storage.layout import StoreLayout


def cache_key(parts: dict[str, Any]) -> str:
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()


class ResponseCache:
    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    @classmethod
    def in_store(cls, store_root: Path) -> ResponseCache:
        return cls(StoreLayout(Path(store_root)).vlm_cache)

    def _path(self, key: str) -> Path:
        return self.root / key[:2] / f"{key}.json"

    def get(self, key: str) -> dict[str, Any] | None:
        try:
            return json.loads(self._path(key).read_text())
        except (FileNotFoundError, json.JSONDecodeError):
            return None

    def put(self, key: str, entry: dict[str, Any]) -> None:
        """Write atomically so concurrent readers never see half an entry."""
        path = self._path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{uuid.uuid4().hex[:8]}.tmp")
        tmp.write_text(json.dumps(entry, sort_keys=True, indent=1))
        os.replace(tmp, path)
