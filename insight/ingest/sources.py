"""Which source recording each episode of an ingested version came from (for ground-truth
scoring)."""

from __future__ import annotations

from insight.schemas import DatasetRef
from insight.storage import Store


def episode_sources(store: Store, ref: str | DatasetRef) -> list[dict]:
    """Per episode: episode_index, source (MCAP path), sha256, frames, frame_offset, start_ns, task.

    Recorded frame f of the source is dataset frame f - frame_offset (ingest trims the idle head).
    """
    rec = store.lineage(ref)
    if rec.stage != "ingest" or "episodes" not in rec.extra:
        raise ValueError(f"{ref} has was not made by ingest (no episode sources)")
    return list(rec.extra["episodes"])
