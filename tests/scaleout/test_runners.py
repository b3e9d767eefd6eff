"""Runner presets and the GPU concurrency limit."""

from __future__ import annotations

import pytest

from insight.config import PresetError
from insight.orchestration.task_runners import (
    RunnerConfig,
    ensure_gpu_limit,
    load_runner,
    make_task_runner,
)


def test_presets_build_the_configured_runners():
    from prefect.task_runners import ThreadPoolTaskRunner
    from prefect_dask import DaskTaskRunner

    assert isinstance(make_task_runner("default"), ThreadPoolTaskRunner)
    local = make_task_runner("dask-2")
    assert isinstance(local, DaskTaskRunner) and local.address is None
    assert local.cluster_kwargs == {
        "n_workers": 2,
        "threads_per_worker": 1,
        "processes": True,
        "dashboard_address": None,
    }
    remote = make_task_runner("tcp://10.0.0.5:8786")
    assert isinstance(remote, DaskTaskRunner) and remote.address == "tcp://10.0.0.5:8786"
    assert load_runner("dask-scheduler") == RunnerConfig(
        type="dask", address="tcp://127.0.0.1:8786"
    )


def test_unknown_preset_suggests_the_closest():
    with pytest.raises(PresetError, match="did you mean 'dask-2'"):
        load_runner("dask2")


def test_gpu_limit_is_created_once_per_tag(prefect_harness):
    from prefect.client.orchestration import get_client

    from insight.flows.train import train_task

    assert "gpu" in train_task.tags
    ensure_gpu_limit()
    ensure_gpu_limit()  # idempotent: `insight up` calls it on every start
    with get_client(sync_client=True) as client:
        try:
            assert client.read_concurrency_limit_by_tag("gpu").concurrency_limit == 1
            assert [lim.tag for lim in client.read_concurrency_limits(limit=50, offset=0)].count(
                "gpu"
            ) == 1
        finally:
            client.delete_concurrency_limit_by_tag("gpu")
