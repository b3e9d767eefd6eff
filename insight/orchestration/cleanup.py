"""Crash cleanup. A killed process leaves its runs `Running`: `insight up`'s heartbeat automation
marks such flow runs Crashed (insight.orchestration.server), and this marks the task runs they
left behind, so the run graph of a crashed attempt shows no task "Running" forever. `insight up`
runs it at start, the flywheel flow before its own work."""

from __future__ import annotations

from prefect.client.orchestration import get_client
from prefect.client.schemas.filters import (
    FlowRunFilter,
    FlowRunFilterState,
    FlowRunFilterStateType,
    TaskRunFilter,
    TaskRunFilterState,
    TaskRunFilterStateType,
)
from prefect.client.schemas.objects import StateType
from prefect.states import Crashed

#: a flow run in one of these states runs no task any more
ENDED = [StateType.CRASHED, StateType.FAILED, StateType.CANCELLED, StateType.COMPLETED]


def crash_orphaned_task_runs() -> int:
    """Mark Crashed every task run still Running or Pending whose flow run has ended; how many."""
    with get_client(sync_client=True) as client:
        orphans = client.read_task_runs(
            task_run_filter=TaskRunFilter(
                state=TaskRunFilterState(
                    type=TaskRunFilterStateType(any_=[StateType.RUNNING, StateType.PENDING])
                )
            ),
            flow_run_filter=FlowRunFilter(
                state=FlowRunFilterState(type=FlowRunFilterStateType(any_=ENDED))
            ),
        )
        for run in orphans:
            client.set_task_run_state(
                run.id,
                Crashed(message="its flow run ended while it ran (the process was killed)"),
                force=True,
            )
    return len(orphans)
