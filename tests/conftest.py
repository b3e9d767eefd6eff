"""Shared fixtures. One Prefect test harness per session (it costs ~15 s to start)."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("MUJOCO_GL", "egl")


@pytest.fixture
def tmp_store(tmp_path, monkeypatch):
    """An empty store in a temp dir, also exported as INSIGHT_HOME for CLI calls."""
    from insight.storage import open_store

    root = tmp_path / "store"
    monkeypatch.setenv("INSIGHT_HOME", str(root))
    return open_store(root)


@pytest.fixture(scope="session")
def prefect_harness():
    """A temporary Prefect server + database for tests that run flows."""
    from prefect.testing.utilities import prefect_test_harness

    with prefect_test_harness(server_startup_timeout=120):
        yield
