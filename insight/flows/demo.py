"""Prefect flow `demo`: the whole system on embedded defaults, end to end.

By default the flywheel starts from the base the project ships for the skill (`assets/bases/`:
a pick-and-place policy and its primitive dataset, built by `scripts/ship_base.sh`), so the main
job shows acquisition itself within minutes: the base policy's success on the new task before,
success after acquiring and retraining, retention. `from_scratch` first builds the base here
(scripted demos -> MCAP -> ingest -> segment -> train, about an hour on 2 cores). Everything runs
offline (sim robot, the fallible `sim` VLM).
"""

from __future__ import annotations

from prefect import flow, get_run_logger
from pydantic import BaseModel

from insight.acquisition.report import FlywheelSummary
from insight.flows.bootstrap import bootstrap, import_shipped_base, shipped_base
from insight.flows.flywheel import flywheel
from insight.orchestration.runs import current_flow_run_id
from insight.storage import open_store


class DemoSize(BaseModel):
    demos: int
    train_steps: int
    max_trials: int
    target_successes: int
    retrain_steps: int
    eval_episodes: int
    retention_episodes: int


#: from the shipped base, sized by `benchmarks/flywheel.py --curve` (README): the flywheel only
SHIPPED = DemoSize(
    demos=0,
    train_steps=0,
    max_trials=250,
    target_successes=120,
    retrain_steps=2000,
    eval_episodes=25,
    retention_episodes=10,
)
#: `--quick`: the same path at smoke size (a few minutes; too little data to expect success)
QUICK = DemoSize(
    demos=0,
    train_steps=0,
    max_trials=12,
    target_successes=6,
    retrain_steps=300,
    eval_episodes=5,
    retention_episodes=3,
)
#: `--from-scratch`: the base built here first, then the skill preset's budgets (and at smoke size)
SCRATCH = DemoSize(
    demos=50,
    train_steps=8000,
    max_trials=60,
    target_successes=20,
    retrain_steps=2000,
    eval_episodes=25,
    retention_episodes=10,
)
SCRATCH_QUICK = DemoSize(
    demos=20,
    train_steps=1500,
    max_trials=6,
    target_successes=3,
    retrain_steps=300,
    eval_episodes=5,
    retention_episodes=3,
)


@flow(name="demo", log_prints=True)
def demo(
    skill: str = "flip",
    quick: bool = False,
    from_scratch: bool = False,
    store: str | None = None,
    workdir: str | None = None,
    size: dict | None = None,
) -> FlywheelSummary:
    """The skill's base (shipped, or built by bootstrap), then flywheel(skill), embedded defaults.

    Args:
        skill: Skill preset to acquire (configs/skills).
        quick: Smoke sizes that finish in a few minutes on 2 CPU cores.
        from_scratch: Build the base here (record -> ingest -> segment -> train) instead of
            importing the shipped one (always so for a skill the project ships no base for).
        store: Store root or s3:// URL (default: $INSIGHT_HOME or .insight/store).
        workdir: Directory for the recorded MCAP demos (default: the store's `recordings/<skill>/`).
        size: DemoSize fields (demos, train_steps, max_trials, ...) overriding the preset sizes.
    """
    st = open_store(store, flow_run_id=current_flow_run_id())
    scratch = from_scratch or shipped_base(skill) is None
    preset = {
        (True, False): SCRATCH,
        (True, True): SCRATCH_QUICK,
        (False, False): SHIPPED,
        (False, True): QUICK,
    }
    sizes = DemoSize.model_validate(size) if size else preset[scratch, quick]
    if scratch:
        base = bootstrap(
            skill,
            demos=sizes.demos,
            train_steps=sizes.train_steps,
            store=str(st.root),
            workdir=workdir,
        )
    else:
        base = import_shipped_base(st, skill)
        get_run_logger().info(
            "base from %s: %s, %s", shipped_base(skill), base.dataset, base.checkpoint
        )
    return flywheel(
        skill,
        checkpoint=base.checkpoint,
        base=base.dataset,
        max_trials=sizes.max_trials,
        target_successes=sizes.target_successes,
        retrain_steps=sizes.retrain_steps,
        eval_episodes=sizes.eval_episodes,
        retention_episodes=sizes.retention_episodes,
        store=str(st.root),
    )
