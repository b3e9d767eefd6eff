"""Prefect flow `flywheel`: acquire a skill's gaps, merge, retrain, evaluate, and publish a report.

Each stage is a cached task or a flow of cached tasks keyed on its inputs and a version string,
so a failed stage re-runs alone when the flywheel is retried (`prefect flow-run retry`) or the
deployment is run again: completed trials, the merge and the training come back from cache.
The stages run alone too: `insight.flows.acquire`, `.merge`, `.evaluate`, `.train`.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from prefect import flow, get_run_logger
from prefect.artifacts import create_markdown_artifact
from prefect.cache_policies import INPUTS, TASK_SOURCE

from insight.acquisition.buffer import TrialBuffer
from insight.acquisition.report import (
    CurvePoint,
    FlywheelSummary,
    cumulative_trials,
    embedded,
    markdown,
    plot_curve,
    plot_funnel,
    plot_time,
)
from insight.acquisition.skill import load_skill
from insight.acquisition.trial import TrialResult
from insight.flows.acquire import acquire
from insight.flows.bootstrap import require_base
from insight.flows.common import NOT_KEYS, eval_version
from insight.flows.evaluate import evaluate_task
from insight.flows.merge import merge_task
from insight.flows.train import train_task
from insight.orchestration.artifacts import (
    artifact_key,
    publish_ledger_artifact,
    publish_lineage_artifact,
)
from insight.orchestration.cleanup import crash_orphaned_task_runs
from insight.orchestration.options import task_options
from insight.orchestration.runs import current_flow_run_id, earlier_attempts_s
from insight.schemas import DatasetRef
from insight.storage import Store, StoreError, open_store
from insight.storage.hashing import cache_version
from insight.vlm import Ledger


def _curve_history(st: Store, name: str) -> list[CurvePoint]:
    try:
        path = st.path(name)
    except StoreError:
        return []
    return FlywheelSummary.model_validate_json((path / "summary.json").read_text()).curve


def publish_report(
    st: Store, summary: FlywheelSummary, trials: list[TrialResult], parents: list[str]
) -> DatasetRef:
    """Markdown + PNG plots + summary.json as a `report` version, and a Prefect markdown
    artifact."""
    name = f"{summary.skill}-report"
    with st.publish(
        name, kind="report", stage="flywheel", parents=parents, config={"skill": summary.skill}
    ) as pub:
        plots = {
            "success vs acquisition trials": plot_curve(
                summary.curve, pub.path / "success_curve.png", summary.skill
            )
        }
        if summary.evaluation and summary.evaluation.funnel:
            plots["per-primitive funnel"] = plot_funnel(summary.evaluation, pub.path / "funnel.png")
        if trials:
            plots["time decomposition"] = plot_time(trials, pub.path / "time.png")
        text = markdown(summary, {k: p.name for k, p in plots.items()})
        (pub.path / "report.md").write_text(text)
        (pub.path / "summary.json").write_text(summary.model_dump_json(indent=2))
        artifact = markdown(summary, {k: embedded(p) for k, p in plots.items()})
    final = st.path(pub.ref)
    publish_lineage_artifact(st.lineage(pub.ref))
    create_markdown_artifact(
        key=artifact_key("flywheel", summary.skill),
        markdown=artifact.replace("`", "") + f"\nFiles: {final}\n",
        description=f"flywheel report {pub.ref}",
    )
    return pub.ref


@flow(name="flywheel", log_prints=True)
def flywheel(
    skill: str,
    checkpoint: str | None = None,
    base: str | None = None,
    max_trials: int | None = None,
    target_successes: int | None = None,
    retrain_steps: int | None = None,
    eval_episodes: int | None = None,
    retention_episodes: int | None = None,
    store: str | None = None,
    operator: str = "auto",
    runner: str = "default",
    vlm: str | None = None,
    oracle: bool | None = None,
    failure_aware: bool | None = None,
    eval_seed_offset: int | None = None,
    keeps_checked: bool | None = None,
    axis_locked: bool | None = None,
    train_seed: int | None = None,
    retrain_lr: float | None = None,
) -> FlywheelSummary:
    """Acquire the skill's gaps, merge, retrain and evaluate; publish a report.

    Args:
        skill: Skill preset (configs/skills) or a skill YAML path.
        checkpoint: Policy that runs known primitives, NAME[@vN] (default: the skill's base).
        base: Base primitive dataset to merge into, NAME[@vN] (default: the skill's base).
        max_trials: Trial budget (default: the preset's).
        target_successes: Stop after this many accepted trials (default: the preset's).
        retrain_steps: Training steps after the merge (default: the preset's).
        eval_episodes: Held-out evaluation episodes (default: the preset's).
        retention_episodes: Episodes per base task for the retention check (default: the preset's).
        store: Store root or s3:// URL (default: $INSIGHT_HOME or .insight/store).
        operator: auto (sim) or cli (a person confirms resets and may override the oracle).
        runner: Task runner preset (configs/runner, e.g. dask-2).
        vlm: VLM preset (configs/vlm; default: the preset's).
        oracle: False: the no-oracle ablation, every trial that ran without error is accepted.
        failure_aware: Rejected attempts at a gap feed its next proposal.
        eval_seed_offset: First held-out evaluation seed (default: the preset's).
        keeps_checked: Train on the checked known runs of accepted trials too (default: the
            preset's `completion_check.keeps_checked`).
        axis_locked: Run acquired gaps on their axis, no further than their training episodes
            went (default: the preset's, on).
        train_seed: Seed of the retrain (default: the train preset's). Trials do not depend
            on it: a run at another seed reuses them and trains and evaluates anew.
        retrain_lr: Peak learning rate of the retrain (default: the preset's, else the
            policy's own); like `train_seed`, finished trials are reused.
    """
    t0 = time.perf_counter() - earlier_attempts_s()  # wall time over every attempt of this run
    st = open_store(store, flow_run_id=current_flow_run_id())
    cfg = load_skill(
        skill,
        max_trials=max_trials,
        target_successes=target_successes,
        retrain_steps=retrain_steps,
        eval_episodes=eval_episodes,
        retention_episodes=retention_episodes,
        vlm=vlm,
        oracle=oracle,
        failure_aware=failure_aware,
        eval_seed_offset=eval_seed_offset,
        keeps_checked=keeps_checked,
        axis_locked=axis_locked,
        train_seed=train_seed,
        retrain_lr=retrain_lr,
    )
    ck, _ = require_base(st, cfg, checkpoint, base)
    if crashed := crash_orphaned_task_runs():  # left Running by an earlier, killed attempt
        get_run_logger().info("marked %d task run(s) of ended flow runs Crashed", crashed)
    opts = task_options(st.root, cache_policy=(INPUTS - "store_root") + TASK_SOURCE)
    ev = evaluate_task.with_options(**task_options(st.root, cache_policy=NOT_KEYS + TASK_SOURCE))
    common: dict[str, Any] = dict(
        cfg=cfg,
        store_root=str(st.root),
        version=eval_version(cfg),
        operator=operator,
    )
    history = _curve_history(st, f"{cfg.name}-report")
    before = None
    if not history:  # the curve starts at the base policy, before anything is acquired
        before = ev.with_options(task_run_name=f"baseline {cfg.task}")(
            checkpoint=ck,
            task_name=cfg.task,
            episodes=cfg.eval_episodes,
            unknown_on_policy=True,
            **common,
        )
        history = [
            CurvePoint(
                acquired_episodes=0,
                acquired_primitives=0,
                trials=0,
                success_rate=before.success_rate,
            )
        ]
    manifest, trials, acquired_labels, acquired_eps, kept_known, unchecked = None, [], [], 0, 0, 0
    if cfg.acquire:
        manifest = acquire(
            skill,
            checkpoint=ck,
            base=base,
            max_trials=cfg.max_trials,
            target_successes=cfg.target_successes,
            store=str(st.root),
            operator=operator,
            runner=runner,
            vlm=cfg.vlm,
            oracle=cfg.oracle,
            failure_aware=cfg.failure_aware,
            keeps_checked=cfg.completion_check.keeps_checked,
            axis_locked=cfg.axis_locked,
        )
        buffer = TrialBuffer(Path(manifest.buffer))
        accepted = buffer.results("accepted")
        trials = accepted + buffer.results("failed")
        unchecked = sum(r.gaps_left_out(cfg.checked_gaps) for r in accepted)
        if manifest.acquired is None:  # evaluate and report the base policy; nothing to merge
            get_run_logger().warning(
                "no accepted trial in %d: no retraining (see %s-failed)", manifest.trials, cfg.name
            )
        else:
            rec = st.lineage(manifest.acquired)
            acquired_labels = rec.extra.get("labels", [])
            acquired_eps = rec.extra.get("gap_episodes", rec.num_episodes)
            kept_known = rec.extra.get("known_episodes", 0)
            base_ref = str(st.resolve(base or cfg.base_dataset_name))
            merged = merge_task.with_options(**opts)(
                base=base_ref,
                acquired=[manifest.acquired],
                out=f"{cfg.name}-train",
                store_root=str(st.root),
                version=cache_version(),
            )
            init = ck if cfg.retrain_from_previous else None
            ck = train_task.with_options(**opts)(
                merged,
                cfg.train_preset,
                cfg.retrain_steps,
                resume=False,
                init_from=init,
                out=f"{cfg.name}-policy",
                store_root=str(st.root),
                version=cache_version(),
                seed=cfg.train_seed,
                lr=cfg.retrain_lr,
            ).checkpoint
    common["checkpoint"] = ck  # the retrained policy from here on
    evaluation = ev(task_name=cfg.task, episodes=cfg.eval_episodes, **common)
    retention = [ev(task_name=t, episodes=cfg.retention_episodes, **common) for t in cfg.base_tasks]
    ledger = Ledger.in_store(st.root)
    records = ledger.for_run(st.flow_run_id)  # planner calls of evaluation
    publish_ledger_artifact(ledger, st.flow_run_id)
    n_trials = manifest.trials if manifest else 0
    buffer_dir = manifest.buffer if manifest else None
    curve = history + [
        CurvePoint(
            acquired_episodes=acquired_eps,
            acquired_primitives=len(acquired_labels),
            trials=cumulative_trials(history, buffer_dir, n_trials),
            buffer=buffer_dir,
            buffer_trials=n_trials,
            success_rate=evaluation.success_rate,
        )
    ]
    summary = FlywheelSummary(
        skill=cfg.name,
        vlm=cfg.vlm,
        oracle_used=cfg.oracle,
        failure_aware=cfg.failure_aware,
        axis_locked=cfg.axis_locked,
        median_gaps=cfg.median_gaps,
        train_seed=st.lineage(ck).extra.get("seed"),
        trials=n_trials,
        accepted=manifest.accepted if manifest else 0,
        acquired_episodes=acquired_eps,
        acquired_primitives=acquired_labels,
        kept_known_episodes=kept_known,
        checks_gaps=bool(cfg.checked_gaps),
        unchecked_gap_episodes=unchecked,
        vlm_calls=sum(not r.cached for r in records) + (manifest.vlm_calls if manifest else 0),
        vlm_cache_hits=sum(r.cached for r in records)
        + (manifest.vlm_cache_hits if manifest else 0),
        wall_s=time.perf_counter() - t0,
        oracle=manifest.oracle if manifest else None,
        before=before,
        evaluation=evaluation,
        retention=retention,
        curve=curve,
    )
    parents = [ck] + ([manifest.acquired] if manifest and manifest.acquired else [])
    report = publish_report(st, summary, trials, parents)
    print(f"report: {st.path(report) / 'report.md'}")
    return summary
