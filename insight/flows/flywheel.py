"""Prefect flows of Stage 2: `acquire`, `merge`, `evaluate`, and `flywheel` (all four + retrain).

Each stage is a cached task or a flow of cached tasks keyed on its inputs and a version string,
so a failed stage re-runs alone when the flywheel is retried (`prefect flow-run retry`) or the
deployment is run again: completed trials, the merge and the training come back from cache.
A trial's gap episodes are staged and then committed or rolled back with the trial's Prefect
transaction, on the oracle's verdict.
"""

from __future__ import annotations

import json
import math
import re
import time
from pathlib import Path

from prefect import flow, get_run_logger, task
from prefect.artifacts import create_markdown_artifact
from prefect.cache_policies import INPUTS, NO_CACHE, TASK_SOURCE
from prefect.transactions import get_transaction, transaction
from pydantic import BaseModel

from insight.acquisition.buffer import TrialBuffer
from insight.acquisition.controller import ControllerConfig
from insight.acquisition.dataset import write_primitive_episodes
from insight.acquisition.evaluate import EvalReport, evaluate
from insight.acquisition.report import (
    CurvePoint,
    FlywheelSummary,
    OracleScore,
    cumulative_trials,
    embedded,
    markdown,
    plot_curve,
    plot_funnel,
    plot_time,
)
from insight.acquisition.runtime import completion_checks, runtime
from insight.acquisition.skill import SkillConfig, load_skill
from insight.acquisition.trial import TrialResult, run_trial
from insight.flows.bootstrap import require_base
from insight.flows.train import train_task
from insight.robots.operator import make_operator
from insight.schemas import DatasetRef, GapAttempt, OracleVerdict
from insight.storage import Store, StoreError
from insight.tasks.artifacts import artifact_key, publish_lineage_artifact
from insight.tasks.options import cache_version, task_options
from insight.tasks.runners import process_slots, task_runner_scope
from insight.vlm.config import load_vlm_preset

#: SkillConfig fields that change what a trial does; budgets and evaluation settings do not, so
#: changing those keeps completed trials cached
TRIAL_FIELDS = {
    "task",
    "vlm",
    "robot",
    "completion_check",
    "step_m",
    "step_rad",
    "max_primitive_steps",
    "trial_seed_offset",
    "oracle",
    "failure_aware",
}
#: rejected attempts per gap a failure-aware proposal is shown (the latest ones)
FAILED_SHOWN = 5


class AcquireManifest(BaseModel):
    skill: str
    checkpoint: str
    trials: int
    accepted: int
    acquired: str | None  # dataset ref of accepted gap episodes
    failed: str | None  # dataset ref of failed trials' gap episodes (analysis only)
    buffer: str
    vlm_s: float
    exec_s: float
    vlm_calls: int  # requests actually made (cache hits and cached trials cost none)
    vlm_cache_hits: int
    oracle: OracleScore | None = None  # the oracle against sim truth (None without ground truth)


def _trial_version(cfg: SkillConfig) -> str:
    return cache_version(
        cfg.model_dump(mode="json", include=TRIAL_FIELDS), load_vlm_preset(cfg.vlm)
    )


def _eval_version(cfg: SkillConfig) -> str:
    return cache_version(
        cfg.model_dump(mode="json", include=TRIAL_FIELDS | {"eval_seed_offset"}),
        load_vlm_preset(cfg.vlm),
    )


#: the skill config rides along for the runtime; its relevant fields key the cache via `version`
_NOT_KEYS = INPUTS - "cfg" - "store_root"


def _checkpoint(st: Store, ref: str) -> tuple[DatasetRef, Path, list[str]]:
    rec = st.lineage(ref)
    if rec.kind != "checkpoint":
        raise StoreError(f"{rec.ref} is a {rec.kind}, not a policy checkpoint")
    vocab = rec.extra.get("vocabulary")
    if not vocab:
        raise StoreError(f"checkpoint {rec.ref} records no primitive vocabulary")
    return rec.ref, st.path(rec.ref), list(vocab)


def _instruction(task_name: str) -> str:
    from insight.sim.tasks.registry import load_task_spec

    return load_task_spec(task_name).instruction


# ------------------------------------------------------------------------------------ acquire
@task(name="trial", task_run_name="trial seed {seed}")
def trial_task(
    cfg: SkillConfig,
    checkpoint_dir: str,
    vocabulary: list[str],
    seed: int,
    buffer_root: str,
    store_root: str,
    version: str,
    failed: dict[str, list[GapAttempt]] | None = None,
) -> TrialResult:
    """One trial; its gap episodes are staged, and land only if the transaction commits.

    `failed`: earlier rejected attempts per gap (failure-aware proposals only)."""
    from lerobot.utils.random_utils import set_seed

    set_seed(
        seed
    )  # the policy samples noise: a trial's result must not depend on its worker's history
    env, vlm, known = runtime(cfg, cfg.task, checkpoint_dir, store_root)
    out = run_trial(
        env,
        vlm,
        known,
        instruction=_instruction(cfg.task),
        vocabulary=set(vocabulary),
        seed=seed,
        controller=ControllerConfig(step_m=cfg.step_m, step_rad=cfg.step_rad),
        completion_check_for=completion_checks(vlm, cfg.completion_check),
        judge=cfg.oracle,
        failed_attempts=(failed or {}) if cfg.failure_aware else None,
    )
    if not cfg.oracle and out.result.error is None:
        out.result.verdict = OracleVerdict(
            completed=True, reasoning="no oracle (ablation): ran without error"
        )
    TrialBuffer(Path(buffer_root)).stage(out.result, out.gap_episodes)
    txn = get_transaction()
    if txn is not None:
        txn.set("buffer", buffer_root)
        txn.set("seed", seed)
    return out.result


@trial_task.on_commit
def _commit_trial(txn) -> None:
    TrialBuffer(Path(txn.get("buffer"))).commit(txn.get("seed"))


@trial_task.on_rollback
def _reject_trial(txn) -> None:
    TrialBuffer(Path(txn.get("buffer"))).reject(txn.get("seed"))


@task(name="publish-episodes")
def publish_episodes_task(
    buffer_root: str,
    where: str,
    name: str,
    base: str,
    parents: list[str],
    seeds: list[int],
    store_root: str,
    version: str,
    vlm: str = "sim",
) -> str | None:
    """Publish the buffer's accepted (or failed) gap episodes as a dataset version."""
    from insight.segmentation.writer import output_features

    st = Store(store_root)
    buf = TrialBuffer(Path(buffer_root))
    episodes = buf.episodes(where)
    if not episodes:
        return None
    base_ds = st.open_dataset(base)
    with st.publish(
        name, stage=f"acquire-{where}", parents=parents, config={"seeds": seeds, "vlm": vlm}
    ) as pub:
        pub.path.rmdir()  # LeRobot creates its root itself
        write_primitive_episodes(
            pub.path,
            episodes,
            features=output_features(base_ds),
            fps=base_ds.fps,
            robot_type=base_ds.meta.robot_type,
        )
        trials = [r.model_dump(mode="json") for r in buf.results(where)]
        (pub.path / "meta" / "insight_trials.json").write_text(json.dumps(trials, indent=1))
        pub.extra.update(
            {
                "trials": len(trials),
                "labels": sorted({e.label for e in episodes}),
                "vlm_preset": vlm,
            }
        )
    publish_lineage_artifact(st.lineage(pub.ref))
    return str(pub.ref)


def _settle(r: TrialResult, person, buf: TrialBuffer, txn) -> TrialResult:
    """The operator may override the verdict; a rejected trial rolls its transaction back."""
    override = person.override_verdict(r.verdict) if r.verdict is not None else None
    if override is not None:
        r = r.model_copy(update={"verdict": override, "operator_override": True})
        buf.restate(r)
    if not r.accepted:
        txn.rollback()
    return r


@flow(name="acquire", log_prints=True)
def acquire(
    skill: str,
    checkpoint: str | None = None,
    base: str | None = None,
    max_trials: int | None = None,
    target_successes: int | None = None,
    store: str | None = None,
    operator: str = "auto",
    runner: str = "default",
    vlm: str | None = None,
    oracle: bool | None = None,
    failure_aware: bool | None = None,
) -> AcquireManifest:
    """Run trials of `skill` until `target_successes` accepted or `max_trials`, then publish.

    On process workers (Dask) trials run in waves of one per worker and are settled in seed order,
    so N workers commit exactly the trials one would (failure-aware proposals then see the
    rejections settled before their wave).

    Args:
        skill: Skill preset (configs/skills) or a skill YAML path.
        checkpoint: Policy that runs known primitives, NAME[@vN] (default: the skill's base).
        base: Base primitive dataset, NAME[@vN] (default: the skill's base).
        max_trials: Trial budget (default: the preset's).
        target_successes: Stop after this many accepted trials (default: the preset's).
        store: Store root or s3:// URL (default: $INSIGHT_HOME or .insight/store).
        operator: auto (the sim resets itself, the oracle decides) or cli (a person confirms each
            reset and may override the oracle's verdict; overrides are kept in the trial records).
        runner: Task runner preset (configs/runner, e.g. dask-2).
        vlm: VLM preset (configs/vlm; default: the preset's).
        oracle: False: the no-oracle ablation, every trial that ran without error is accepted.
        failure_aware: Rejected attempts at a gap feed its next proposal.
    """
    log = get_run_logger()
    st = Store(store)
    cfg = load_skill(
        skill,
        max_trials=max_trials,
        target_successes=target_successes,
        vlm=vlm,
        oracle=oracle,
        failure_aware=failure_aware,
    )
    ck, base_ref = require_base(st, cfg, checkpoint, base)
    ck_ref, ck_dir, vocab = _checkpoint(st, ck)
    version = _trial_version(cfg)
    # keyed by code version too: a rerun of the same code resumes this buffer (its trials are cached),
    # a changed controller or policy runner starts a fresh one instead of mixing in trials it did not run
    buffer_root = (
        st.root
        / "acquisition"
        / cfg.name
        / f"{ck_ref.name}-v{ck_ref.version}"
        / re.sub(r"[^A-Za-z0-9._-]+", "-", version)
    )
    buf = TrialBuffer(buffer_root)
    buf.discard_staged()
    run = trial_task.with_options(
        **task_options(
            st.root,
            retries=1,
            cache_policy=(_NOT_KEYS - "buffer_root" - "checkpoint_dir") + TASK_SOURCE,
        )
    )
    # a worker process cannot join this process's transaction: remote trials only run and stage
    # (uncached, hook-free), and the flow settles them below with the same commit/rollback hooks
    remote = run.with_options(cache_policy=NO_CACHE, persist_result=False)
    remote.on_commit_hooks, remote.on_rollback_hooks = [], []
    results: list[TrialResult] = []
    failed: dict[str, list[GapAttempt]] = {}  # label -> rejected attempts (failure-aware only)
    person = make_operator(operator)
    common = dict(
        cfg=cfg,
        checkpoint_dir=str(ck_dir),
        vocabulary=vocab,
        buffer_root=str(buffer_root),
        store_root=str(st.root),
        version=f"{version}|{ck_ref}",
    )

    def enough() -> bool:
        return sum(r.accepted for r in results) >= cfg.target_successes

    t0 = time.perf_counter()
    with task_runner_scope(runner) as tr:
        slots, i = process_slots(tr), 0
        while i < cfg.max_trials and not enough():
            wave: list[tuple[int, int]] = []
            while i < cfg.max_trials and len(wave) < slots:
                seed = cfg.trial_seed_offset + i
                if person.confirm_reset(i):
                    wave.append((i, seed))
                else:
                    log.info("trial %d (seed %d) marked invalid by the operator; not run", i, seed)
                i += 1
            shown = {k: v[-FAILED_SHOWN:] for k, v in failed.items()} if cfg.failure_aware else None
            futures = (
                [remote.submit(seed=seed, failed=shown, **common) for _, seed in wave]
                if slots > 1
                else [None] * len(wave)
            )
            for (k, seed), fut in zip(wave, futures):
                if enough():
                    if fut is not None:
                        fut.wait()  # let it finish staging, so the discard below removes it
                    log.info("trial %d (seed %d) ran past the target; discarded", k, seed)
                    continue
                with transaction() as txn:
                    if fut is None:
                        r = run(seed=seed, failed=shown, **common)
                    else:
                        r = fut.result()
                        txn.set("buffer", str(buffer_root))
                        txn.set("seed", seed)
                        txn.stage(
                            r, on_commit_hooks=[_commit_trial], on_rollback_hooks=[_reject_trial]
                        )
                    r = _settle(r, person, buf, txn)
                results.append(r)
                if cfg.failure_aware and not r.accepted:
                    for label, attempts in r.gap_attempts().items():
                        failed.setdefault(label, []).extend(attempts)
                log.info(
                    "trial %d/%d (seed %d): %s%s; %s",
                    k + 1,
                    cfg.max_trials,
                    seed,
                    "accepted" if r.accepted else "rejected",
                    "" if r.accepted else f" ({r.failure_cause()})",
                    _progress(
                        results, cfg.target_successes, cfg.max_trials - i, time.perf_counter() - t0
                    ),
                )
    buf.discard_staged()  # trials that ran past the target
    accepted = sorted(r.seed for r in results if r.accepted)
    rejected = sorted(r.seed for r in results if not r.accepted)
    pub = publish_episodes_task.with_options(
        **task_options(st.root, cache_policy=(INPUTS - "buffer_root" - "store_root") + TASK_SOURCE)
    )
    parents = [str(ck_ref)]
    acquired_ref = (
        pub(
            str(buffer_root),
            "accepted",
            f"{cfg.name}-acquired",
            str(base_ref),
            parents,
            accepted,
            str(st.root),
            version,
            cfg.vlm,
        )
        if accepted
        else None
    )
    failed_ref = (
        pub(
            str(buffer_root),
            "failed",
            f"{cfg.name}-failed",
            str(base_ref),
            parents,
            rejected,
            str(st.root),
            version,
            cfg.vlm,
        )
        if rejected
        else None
    )
    from insight.vlm import Ledger, publish_ledger_artifact
    from insight.vlm.ledger import current_flow_run_id

    ledger = Ledger.in_store(st.root)
    calls = ledger.for_run(current_flow_run_id())
    publish_ledger_artifact(ledger)
    return AcquireManifest(
        skill=cfg.name,
        checkpoint=str(ck_ref),
        trials=len(results),
        accepted=len(accepted),
        acquired=acquired_ref,
        failed=failed_ref,
        buffer=str(buffer_root),
        vlm_s=sum(r.vlm_s for r in results),
        exec_s=sum(r.exec_s for r in results),
        vlm_calls=sum(not c.cached for c in calls),
        vlm_cache_hits=sum(c.cached for c in calls),
        oracle=OracleScore.of(results),
    )


def _progress(results: list[TrialResult], target: int, left: int, elapsed_s: float) -> str:
    """'accepted a/target, ETA ...' from the yield and pace so far (the budget caps the estimate)."""
    accepted = sum(r.accepted for r in results)
    per_trial = elapsed_s / len(results)
    to_go = (
        left
        if accepted == 0
        else min(left, math.ceil((target - accepted) * len(results) / accepted))
    )
    return f"accepted {accepted}/{target}, ETA {to_go * per_trial / 60:.0f} min (at most {left} more trials)"


# -------------------------------------------------------------------------------------- merge
def merge_into(st: Store, base: str, acquired: list[str], out: str) -> DatasetRef:
    """LeRobot merge of base + acquired datasets, stats recomputed, labels linted."""
    from lerobot.datasets.dataset_tools import merge_datasets, recompute_stats
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from insight.segmentation.config import load_config
    from insight.segmentation.lint import lint_labels

    refs = [st.resolve(base), *(st.resolve(a) for a in acquired)]
    sources = [st.open_dataset(r) for r in refs]
    with st.publish(
        out, stage="merge", parents=refs, config={"merge": [str(r) for r in refs]}
    ) as pub:
        pub.path.rmdir()  # LeRobot creates its root itself
        merge_datasets(sources, output_repo_id=f"insight/{out}", output_dir=pub.path)
        merged = LeRobotDataset(repo_id=f"insight/{out}", root=pub.path)
        recompute_stats(merged)
        labels = sorted(set(merged.meta.tasks.index))
        findings = lint_labels(labels, load_config().lint)
        pub.extra.update({"labels": labels, "lint": [f.model_dump() for f in findings]})
    publish_lineage_artifact(st.lineage(pub.ref))
    return pub.ref


@task(name="merge-datasets")
def merge_task(base: str, acquired: list[str], out: str, store_root: str, version: str) -> str:
    return str(merge_into(Store(store_root), base, acquired, out))


@flow(name="merge", log_prints=True)
def merge(base: str, acquired: list[str], out: str, store: str | None = None) -> str:
    """Merge acquired primitive datasets into a base primitive dataset as a new version of `out`.

    Args:
        base: Base primitive dataset, NAME[@vN].
        acquired: Acquired primitive datasets, NAME[@vN] each.
        out: Name of the merged dataset to publish.
        store: Store root or s3:// URL (default: $INSIGHT_HOME or .insight/store).
    """
    st = Store(store)
    refs = [str(st.resolve(r)) for r in (base, *acquired)]  # pin versions: they key the cache
    return merge_task.with_options(
        **task_options(st.root, cache_policy=(INPUTS - "store_root") + TASK_SOURCE)
    )(refs[0], refs[1:], out, str(st.root), cache_version())


# ----------------------------------------------------------------------------------- evaluate
@task(name="evaluate-task", task_run_name="evaluate {task_name}")
def evaluate_task(
    cfg: SkillConfig,
    checkpoint: str,
    task_name: str,
    episodes: int,
    store_root: str,
    version: str,
    operator: str = "auto",
    unknown_on_policy: bool = False,
) -> EvalReport:
    """End-to-end success on held-out seeds (disjoint from trial and demo seeds); with
    `unknown_on_policy`, plan steps the policy never learned are still prompted to it."""
    st = Store(store_root)
    ck_ref, ck_dir, vocab = _checkpoint(st, checkpoint)
    env, vlm, known = runtime(cfg, task_name, str(ck_dir), store_root)
    seeds = [cfg.eval_seed_offset + i for i in range(episodes)]
    report = evaluate(
        env,
        vlm,
        known,
        task=task_name,
        instruction=_instruction(task_name),
        vocabulary=set(vocab),
        seeds=seeds,
        completion_check_for=evaluation_checks(cfg, vlm, task_name),
        operator=None if operator == "auto" else make_operator(operator),
        unknown_on_policy=unknown_on_policy,
    )
    if _checks_in_evaluation(cfg, task_name):
        report.completion_checked = list(cfg.completion_check.labels)
    return report


def _checks_in_evaluation(cfg: SkillConfig, task_name: str) -> bool:
    return (
        cfg.completion_check.in_evaluation
        and task_name == cfg.task
        and bool(cfg.completion_check.labels)
    )


def evaluation_checks(cfg: SkillConfig, vlm, task_name: str):
    """The skill's completion checks on its own task (if `in_evaluation`); none for retention."""
    if _checks_in_evaluation(cfg, task_name):
        return completion_checks(vlm, cfg.completion_check)
    return lambda _label: None


@flow(name="evaluate", log_prints=True)
def evaluate_flow(
    skill: str,
    checkpoint: str,
    episodes: int | None = None,
    store: str | None = None,
    vlm: str | None = None,
    eval_seed_offset: int | None = None,
) -> list[EvalReport]:
    """Evaluate a checkpoint on the skill's task and on its base tasks (retention).

    Args:
        skill: Skill preset (configs/skills) or a skill YAML path.
        checkpoint: Policy checkpoint, NAME[@vN].
        episodes: Episodes per task (default: the preset's eval and retention episodes).
        store: Store root or s3:// URL (default: $INSIGHT_HOME or .insight/store).
        vlm: VLM preset (configs/vlm; default: the preset's).
        eval_seed_offset: First held-out seed (default: the preset's).
    """
    st = Store(store)
    cfg = load_skill(skill, vlm=vlm, eval_seed_offset=eval_seed_offset)
    ck = str(st.resolve(checkpoint))
    run = evaluate_task.with_options(**task_options(st.root, cache_policy=_NOT_KEYS + TASK_SOURCE))
    version = _eval_version(cfg)
    reports = [run(cfg, ck, cfg.task, episodes or cfg.eval_episodes, str(st.root), version)]
    reports += [
        run(cfg, ck, t, episodes or cfg.retention_episodes, str(st.root), version)
        for t in cfg.base_tasks
    ]
    for r in reports:
        print(
            f"{r.task}: {r.successes}/{r.episodes} end-to-end (judged by {r.judged_by}; VLM {cfg.vlm})"
        )
    return reports


# ----------------------------------------------------------------------------------- flywheel
def _curve_history(st: Store, name: str) -> list[CurvePoint]:
    try:
        path = st.path(name)
    except StoreError:
        return []
    return FlywheelSummary.model_validate_json((path / "summary.json").read_text()).curve


def publish_report(
    st: Store, summary: FlywheelSummary, trials: list[TrialResult], parents: list[str]
) -> DatasetRef:
    """Markdown + PNG plots + summary.json as a `report` version, and a Prefect markdown artifact."""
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
    """
    from insight.vlm import Ledger, publish_ledger_artifact
    from insight.vlm.ledger import current_flow_run_id

    t0 = time.perf_counter()
    st = Store(store)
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
    )
    ck, _ = require_base(st, cfg, checkpoint, base)
    opts = task_options(st.root, cache_policy=(INPUTS - "store_root") + TASK_SOURCE)
    version = _eval_version(cfg)
    ev = evaluate_task.with_options(**task_options(st.root, cache_policy=_NOT_KEYS + TASK_SOURCE))
    history = _curve_history(st, f"{cfg.name}-report")
    before = None
    if not history:  # the curve starts at the base policy, before anything is acquired
        before = ev.with_options(task_run_name=f"baseline {cfg.task}")(
            cfg,
            ck,
            cfg.task,
            cfg.eval_episodes,
            str(st.root),
            version,
            operator,
            unknown_on_policy=True,
        )
        history = [
            CurvePoint(
                acquired_episodes=0,
                acquired_primitives=0,
                trials=0,
                success_rate=before.success_rate,
            )
        ]
    manifest, trials, acquired_labels, acquired_eps = None, [], [], 0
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
        )
        buffer = TrialBuffer(Path(manifest.buffer))
        trials = buffer.results("accepted") + buffer.results("failed")
        if manifest.acquired is None:  # evaluate and report the base policy; nothing to merge
            get_run_logger().warning(
                "no accepted trial in %d: no retraining (see %s-failed)", manifest.trials, cfg.name
            )
        else:
            rec = st.lineage(manifest.acquired)
            acquired_labels, acquired_eps = rec.extra.get("labels", []), rec.num_episodes
            base_ref = str(st.resolve(base or cfg.base_dataset_name))
            merged = merge_task.with_options(**opts)(
                base_ref, [manifest.acquired], f"{cfg.name}-train", str(st.root), cache_version()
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
            ).checkpoint
    evaluation = ev(cfg, ck, cfg.task, cfg.eval_episodes, str(st.root), version, operator)
    retention = [
        ev(cfg, ck, t, cfg.retention_episodes, str(st.root), version, operator)
        for t in cfg.base_tasks
    ]
    ledger = Ledger.in_store(st.root)
    records = ledger.for_run(current_flow_run_id())  # planner calls of evaluation
    publish_ledger_artifact(ledger)
    n_trials = manifest.trials if manifest else 0
    buffer = manifest.buffer if manifest else None
    curve = history + [
        CurvePoint(
            acquired_episodes=acquired_eps,
            acquired_primitives=len(acquired_labels),
            trials=cumulative_trials(history, buffer, n_trials),
            buffer=buffer,
            buffer_trials=n_trials,
            success_rate=evaluation.success_rate,
        )
    ]
    summary = FlywheelSummary(
        skill=cfg.name,
        vlm=cfg.vlm,
        oracle_used=cfg.oracle,
        failure_aware=cfg.failure_aware,
        trials=n_trials,
        accepted=manifest.accepted if manifest else 0,
        acquired_episodes=acquired_eps,
        acquired_primitives=acquired_labels,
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
