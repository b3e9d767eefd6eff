"""Recordings for the ingest tests, written once per module where they are only read."""

from __future__ import annotations

import pytest
from lerobot.datasets.lerobot_dataset import LeRobotDataset


@pytest.fixture
def load():
    """Open a published version with lerobot itself."""

    def _load(store, ref: str) -> LeRobotDataset:
        return LeRobotDataset(f"insight/{ref.split('@')[0]}", root=store.path(ref))

    return _load
