"""The flow run the current code belongs to: its id (passed down to the store and the VLM ledger)
and the run time of its earlier attempts."""

from __future__ import annotations

from prefect.client.orchestration import get_client
from prefect.context import FlowRunContext
from prefect.runtime import flow_run


def current_flow_run_id() -> str | None:
    """The flow run this code runs in (from a task: its flow's run); None outside Prefect."""
    try:
        rid = flow_run.get_id()
        return str(rid) if rid else None
    except Exception:  # noqa: BLE001 - outside Prefect there is no run id
        return None


def earlier_attempts_s() -> float:
    """Run time of this flow run's earlier attempts (a retried run), 0.0 on its first attempt or
    outside Prefect: Prefect sums each finished attempt into `total_run_time`."""
    ctx = FlowRunContext.get()
    if ctx is None or ctx.flow_run is None or (ctx.flow_run.run_count or 1) <= 1:
        return 0.0
    with get_client(sync_client=True) as client:
        run = client.read_flow_run(ctx.flow_run.id)
    return run.total_run_time.total_seconds()
