"""Fixtures for the VLM tests: the scripted HTTP server and small images."""

from __future__ import annotations

import numpy as np
import pytest

from tests.vlm.server import ScriptedServer


@pytest.fixture
def server():
    with ScriptedServer() as s:
        yield s


@pytest.fixture
def images():
    """Two distinct RGB frames (scene, wrist)."""
    rng = np.random.default_rng(0)
    return (
        rng.integers(0, 255, (48, 64, 3), dtype=np.uint8),
        rng.integers(0, 255, (32, 32, 3), dtype=np.uint8),
    )
