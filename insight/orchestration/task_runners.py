"""Task runners chosen by config: Prefect's thread pool, or Dask through prefect-dask.

A preset (`configs/runner/<name>.yaml`, a YAML path, or a `tcp://host:port` scheduler address)
names the runner; flows take it as a `runner` parameter and enter it with `task_runner_scope`, so
the choice is a run-time parameter (deployments, CLI) rather than fixed at decoration time.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Literal

from prefect.client.orchestration import get_client
from prefect.context import FlowRunContext
from prefect.settings import PREFECT_API_URL, temporary_settings
from prefect.task_runners import TaskRunner, ThreadPoolTaskRunner
from pydantic import BaseModel, ConfigDict, Field

from insight.config import load_preset

GPU_TAG = "gpu"


class RunnerConfig(BaseModel):
    model_config = ConfigDict(extra="forbid")

    type: Literal["default", "dask"] = "default"
    max_workers: int | None = Field(default=None, ge=1, description="threads of the default runner")
    n_workers: int = Field(default=2, ge=1, description="LocalCluster worker processes")
    address: str | None = Field(
        default=None, description="an existing dask scheduler; no LocalCluster"
    )


def load_runner(runner: str | RunnerConfig) -> RunnerConfig:
    if isinstance(runner, RunnerConfig):
        return runner
    if runner.startswith(("tcp://", "tls://", "inproc://")):
        return RunnerConfig(type="dask", address=runner)
    return RunnerConfig.model_validate(load_preset("runner", runner))


def make_task_runner(config: str | RunnerConfig) -> TaskRunner:
    """A fresh (not yet started) Prefect task runner for the config."""
    cfg = load_runner(config)
    if cfg.type == "default":
        return ThreadPoolTaskRunner(max_workers=cfg.max_workers)
    from prefect_dask import DaskTaskRunner  # heavy: dask + distributed (~1 s), dask runners only

    if cfg.address:
        return DaskTaskRunner(address=cfg.address)
    # processes + one thread each: every worker owns its sim, VLM and loaded policy (runtime.py)
    return DaskTaskRunner(
        cluster_class="distributed.LocalCluster",
        cluster_kwargs=dict(
            n_workers=cfg.n_workers, threads_per_worker=1, processes=True, dashboard_address=None
        ),
    )


@contextmanager
def task_runner_scope(runner: str | RunnerConfig) -> Iterator[TaskRunner]:
    """Inside a flow: `task.submit(...)` in the block goes to the chosen runner (started here)."""
    ctx = FlowRunContext.get()
    if ctx is None:
        raise RuntimeError("task_runner_scope is for use inside a flow run")
    with make_task_runner(runner) as tr, ctx.model_copy(update={"task_runner": tr}):
        yield tr


def process_slots(tr: TaskRunner) -> int:
    """How many tasks may run at once in separate processes (1 for in-process thread pools).

    Trials share per-process sim/policy state, so only process workers may run them side by side.
    """
    from prefect_dask import DaskTaskRunner  # heavy: dask (~1 s); a Dask runner has loaded it

    if isinstance(tr, DaskTaskRunner):
        return max(1, sum(tr.client.nthreads().values()))
    return 1


def ensure_gpu_limit(api_url: str | None = None, limit: int = 1) -> None:
    """Create (or reset) the tag concurrency limit that keeps one GPU task at a time.

    Same as `prefect concurrency-limit create gpu 1`; training tasks carry the `gpu` tag.
    """
    settings = {PREFECT_API_URL: api_url} if api_url else {}
    with temporary_settings(settings), get_client(sync_client=True) as client:
        client.create_concurrency_limit(tag=GPU_TAG, concurrency_limit=limit)
