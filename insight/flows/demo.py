"""Prefect flow `demo`: the whole system on embedded defaults, end to end.

Scripted pick-and-place demos are recorded as MCAP, ingested, segmented into primitives, a
cpu-small policy is trained on them, and the `flip` flywheel acquires the missing rotation
primitive, retrains and evaluates. Everything runs offline (sim robot, `sim` VLM).
"""

from __future__ import annotations

from prefect import flow
from pydantic import BaseModel

from insight.acquisition.report import FlywheelSummary
from insight.flows.bootstrap import bootstrap
from insight.flows.flywheel import flywheel
from insight.storage import Store


class DemoSize(BaseModel):
    demos: int
    train_steps: int
    max_trials: int
    target_successes: int
    retrain_steps: int
    eval_episodes: int
    retention_episodes: int


#: `--quick` is sized to finish in about ten minutes on 2 CPU cores; the full size follows the
#: skill preset's budgets with enough demos and steps for the policy to learn something.
QUICK = DemoSize(demos=20, train_steps=1500, max_trials=6, target_successes=3, retrain_steps=300,
                 eval_episodes=5, retention_episodes=3)
FULL = DemoSize(demos=50, train_steps=8000, max_trials=60, target_successes=20, retrain_steps=2000,
                eval_episodes=25, retention_episodes=10)


@flow(name="demo", log_prints=True)
def demo(skill: str = "flip", quick: bool = False, store: str | None = None, workdir: str | None = None,
         size: dict | None = None) -> FlywheelSummary:
    """bootstrap(skill) (record -> ingest -> segment -> train), then flywheel(skill), on embedded defaults.

    Args:
        skill: Skill preset to acquire (configs/skills).
        quick: Small sizes that finish in about ten minutes on 2 CPU cores.
        store: Store root or s3:// URL (default: $INSIGHT_HOME or .insight/store).
        workdir: Directory for the recorded MCAP demos (default: a new temporary one).
        size: DemoSize fields (demos, train_steps, max_trials, ...) overriding the quick/full sizes.
    """
    st = Store(store)
    size = DemoSize.model_validate(size) if size else (QUICK if quick else FULL)
    base = bootstrap(skill, demos=size.demos, train_steps=size.train_steps, store=str(st.root), workdir=workdir)
    return flywheel(skill, checkpoint=base.checkpoint, base=base.dataset, max_trials=size.max_trials,
                    target_successes=size.target_successes, retrain_steps=size.retrain_steps,
                    eval_episodes=size.eval_episodes, retention_episodes=size.retention_episodes,
                    store=str(st.root))
