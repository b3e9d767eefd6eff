"""Prefect flow `train`: one training task (tag "gpu", for a concurrency limit) and a publish."""

from __future__ import annotations

from typing import TYPE_CHECKING

from prefect import flow, get_run_logger, task
from pydantic import BaseModel

from insight.orchestration.artifacts import publish_lineage_artifact
from insight.orchestration.options import task_options
from insight.orchestration.runs import current_flow_run_id
from insight.storage import open_store
from insight.storage.hashing import cache_version

if TYPE_CHECKING:  # the training stack loads only when a run starts
    from insight.policy.training import StepStatus


class TrainManifest(BaseModel):
    checkpoint: str  # NAME@vN of the published checkpoint
    path: str
    steps: int
    final_loss: float


def _log_progress(status: StepStatus) -> None:
    if status.step % 50 == 0 or status.step == status.steps:
        get_run_logger().info(status.line())


@task(name="train-policy", tags=["gpu"])
def train_task(
    dataset: str,
    preset: str,
    steps: int | None,
    resume: bool,
    init_from: str | None,
    out: str | None,
    store_root: str,
    version: str,
    seed: int | None = None,
    lr: float | None = None,
) -> TrainManifest:
    """Train and publish (`version` only keys the cache; `seed`, `lr`: None is the preset's)."""
    from insight.policy.training import train

    st = open_store(store_root, flow_run_id=current_flow_run_id())
    path = train(
        dataset,
        preset,
        steps=steps,
        resume=resume,
        init_from=init_from,
        out=out,
        store=st,
        on_step=_log_progress,
        seed=seed,
        lr=lr,
    )
    rec = st.lineage(f"{path.parent.name}@{path.name}")
    publish_lineage_artifact(rec)
    return TrainManifest(
        checkpoint=str(rec.ref),
        path=str(path),
        steps=rec.extra["steps"],
        final_loss=rec.extra["final_loss"],
    )


@flow(name="train", log_prints=True)
def train_flow(
    dataset: str,
    preset: str = "cpu-small",
    steps: int | None = None,
    resume: bool = True,
    init_from: str | None = None,
    out: str | None = None,
    store: str | None = None,
) -> str:
    """Train `preset` on a segmented dataset and publish the checkpoint.

    Args:
        dataset: Segmented dataset NAME or NAME@vN (or a LeRobot dataset directory).
        preset: Policy preset (configs/policy; `insight train --list`).
        steps: Training steps (default: the preset's).
        resume: Continue this configuration's unfinished run.
        init_from: Start from this checkpoint (NAME@vN or directory).
        out: Checkpoint name (default: <dataset>-policy).
        store: Store root or s3:// URL (default: $INSIGHT_HOME or .insight/store).
    """
    from insight.policy.presets import load_policy_preset

    st = open_store(store, flow_run_id=current_flow_run_id())
    ref = str(st.resolve(dataset)) if "/" not in dataset else dataset
    cfg = load_policy_preset(preset)
    run = train_task.with_options(**task_options(st.root, retries=1))
    m = run(
        ref,
        preset,
        steps,
        resume,
        init_from,
        out,
        str(st.root),
        cache_version(cfg.model_dump(mode="json")),
    )
    get_run_logger().info(
        "published %s (%d steps, final loss %.4f)", m.checkpoint, m.steps, m.final_loss
    )
    return m.checkpoint
