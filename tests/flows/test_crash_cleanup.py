"""Task runs a killed process left Running are marked Crashed once their flow run has ended."""

from __future__ import annotations

from prefect import flow, task
from prefect.client.orchestration import get_client
from prefect.client.schemas.objects import StateType
from prefect.states import Completed, Crashed, Running

from insight.orchestration.cleanup import crash_orphaned_task_runs


@flow
def killed() -> None: ...


@task
def step() -> None: ...


def test_task_runs_of_an_ended_flow_run_are_crashed_and_live_ones_kept(prefect_harness):
    with get_client(sync_client=True) as client:
        dead = client.create_flow_run(killed, state=Running())
        live = client.create_flow_run(killed, state=Running())
        left = client.create_task_run(step, dead.id, "a", state=Running())
        done = client.create_task_run(step, dead.id, "b", state=Completed())
        busy = client.create_task_run(step, live.id, "c", state=Running())
        client.set_flow_run_state(dead.id, Crashed(message="no heartbeat"), force=True)

        assert crash_orphaned_task_runs() == 1
        states = [client.read_task_run(r.id).state.type for r in (left, done, busy)]
    assert states == [StateType.CRASHED, StateType.COMPLETED, StateType.RUNNING]
    assert crash_orphaned_task_runs() == 0  # nothing left to clean
