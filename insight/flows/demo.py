"""Prefect flow `demo`: the whole system on embedded defaults, end to end.

Scripted pick-and-place demos are recorded as MCAP, ingested, segmented into primitives, a
cpu-small policy is trained on them, and the `flip` flywheel acquires the missing rotation
primitive, retrains and evaluates. Everything runs offline (sim robot, `sim` VLM).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from prefect import flow, get_run_logger, task
from pydantic import BaseModel

from insight.acquisition.report import FlywheelSummary
from insight.acquisition.skill import load_skill
from insight.flows.flywheel import flywheel
from insight.flows.ingest import ingest
from insight.flows.segment import segment
from insight.flows.train import train_flow
from insight.sim.recording import RecordingSummary, record_demos
from insight.storage import Store
from insight.tasks.options import cache_version, task_options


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


@task(name="record-demos", task_run_name="record {episodes} {task_name} demos")
def record_task(task_name: str, episodes: int, out: str, seed: int, version: str) -> RecordingSummary:
    return record_demos(task_name, episodes, Path(out), seed=seed)


@flow(name="demo", log_prints=True)
def demo(skill: str = "flip", quick: bool = False, store: str | None = None, workdir: str | None = None,
         size: dict | None = None) -> FlywheelSummary:
    """Record -> ingest -> segment -> train -> flywheel(skill), on embedded defaults.

    `size` (DemoSize fields) overrides the quick/full presets, e.g. for benchmarks.
    """
    log = get_run_logger()
    st = Store(store)
    size = DemoSize.model_validate(size) if size else (QUICK if quick else FULL)
    cfg = load_skill(skill)
    work = Path(workdir or tempfile.mkdtemp(prefix="insight-demo-"))
    record = record_task.with_options(**task_options(st.root))
    dirs = []
    for base_task in cfg.base_tasks:  # e.g. top and side bottle grasps: one demo set each
        rec = record(base_task, size.demos, str(work / f"{base_task}-mcap"), 0, cache_version())
        log.info("recorded %d %s demos (%d scripted failures dropped) in %s", rec.kept, base_task,
                 rec.failed, rec.out)
        dirs.append(rec.out)
    demos = cfg.base_dataset_name.removesuffix("-primitives") + "-demos"
    ingest(dirs, demos, store=str(st.root))
    prims = segment(demos, cfg.base_dataset_name, store=str(st.root))
    ckpt = train_flow(prims, steps=size.train_steps, out=cfg.base_checkpoint_name, store=str(st.root))
    return flywheel(skill, checkpoint=ckpt, base=prims, max_trials=size.max_trials,
                    target_successes=size.target_successes, retrain_steps=size.retrain_steps,
                    eval_episodes=size.eval_episodes, retention_episodes=size.retention_episodes,
                    store=str(st.root))
