"""Prefect flow `acquire`: trials of a skill until enough are accepted, then publish their episodes.

A trial's gap episodes are staged and then committed or rolled back with the trial's Prefect
transaction, on the oracle's verdict (and the operator's override). Which trial runs next and
how one is settled: `insight.acquisition.waves` (plain functions).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from lerobot.utils.random_utils import set_seed
from prefect import flow, get_run_logger, task
from prefect.cache_policies import INPUTS, NO_CACHE, TASK_SOURCE
from prefect.tasks import Task
from prefect.transactions import get_transaction, transaction
from pydantic import BaseModel

from insight.acquisition.buffer import TrialBuffer
from insight.acquisition.controller import ControllerConfig
from insight.acquisition.dataset import write_primitive_episodes
from insight.acquisition.report import OracleScore
from insight.acquisition.runtime import completion_checks, runtime
from insight.acquisition.skill import SkillConfig, load_skill
from insight.acquisition.trial import TrialResult, run_trial
from insight.acquisition.waves import TrialSchedule, settle
from insight.flows.bootstrap import require_base
from insight.flows.common import (
    NOT_KEYS,
    instruction,
    plan_grammar,
    policy_checkpoint,
    release_at_home,
    trial_version,
)
from insight.orchestration.artifacts import publish_ledger_artifact, publish_lineage_artifact
from insight.orchestration.options import task_options
from insight.orchestration.runs import current_flow_run_id
from insight.orchestration.task_runners import process_slots, task_runner_scope
from insight.robots.operator import make_operator
from insight.schemas import GapAttempt, OracleVerdict
from insight.schemas.dataset import slug
from insight.segmentation.writer import output_features
from insight.storage import open_store
from insight.vlm import Ledger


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


def _trial(
    cfg: SkillConfig,
    checkpoint_dir: str,
    vocabulary: list[str],
    seed: int,
    buffer_root: str,
    store_root: str,
    version: str,
    failed: dict[str, list[GapAttempt]] | None = None,
    checkpoint: str = "",
) -> TrialResult:
    """One trial; its gap episodes are staged, and land only if the transaction commits.

    `failed`: earlier rejected attempts per gap (failure-aware proposals only); `checkpoint`
    (the policy's ref) names the demos whose grammar checks the plan (`checks_plans`)."""
    set_seed(seed)  # the policy samples noise: a result must not depend on its worker's history
    env, vlm, known = runtime(
        cfg,
        cfg.task,
        checkpoint_dir,
        store_root,
        current_flow_run_id(),
        keeps_checked=cfg.completion_check.keeps_checked,
    )
    out = run_trial(
        env,
        vlm,
        known,
        instruction=instruction(cfg.task),
        vocabulary=set(vocabulary),
        seed=seed,
        controller=ControllerConfig(step_m=cfg.step_m, step_rad=cfg.step_rad),
        completion_check_for=completion_checks(vlm, cfg.completion_check),
        judge=cfg.oracle,
        failed_attempts=(failed or {}) if cfg.failure_aware else None,
        release_at_home=release_at_home(cfg.task),
        checked_gaps=cfg.checked_gaps,
        plan_grammar=plan_grammar(store_root, checkpoint) if cfg.checks_plans else None,
    )
    if not cfg.oracle and out.result.error is None:
        out.result.verdict = OracleVerdict(
            completed=True, reasoning="no oracle (ablation): ran without error"
        )
    TrialBuffer(Path(buffer_root)).stage(out.result, out.episodes)
    txn = get_transaction()
    if txn is not None:
        txn.set("buffer", buffer_root)
        txn.set("seed", seed)
    return out.result


def _commit_trial(txn) -> None:
    TrialBuffer(Path(txn.get("buffer"))).commit(txn.get("seed"))


def _reject_trial(txn) -> None:
    TrialBuffer(Path(txn.get("buffer"))).reject(txn.get("seed"))


#: in this process: inside the flow's transaction, cached, committed or rolled back by the hooks
trial_task = Task(
    _trial,
    name="trial",
    task_run_name="trial seed {seed}",
    on_commit=[_commit_trial],
    on_rollback=[_reject_trial],
)
#: on a worker process, which cannot join this process's transaction: it only runs and stages
#: (uncached, no hooks); the flow settles it with the same hooks (`_settled`)
staged_trial_task = Task(_trial, name="trial", task_run_name="trial seed {seed}")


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
    st = open_store(store_root, flow_run_id=current_flow_run_id())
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
                "labels": sorted({e.label for e in episodes if not e.known}),  # the gaps
                "gap_episodes": sum(not e.known for e in episodes),
                "known_episodes": sum(e.known for e in episodes),  # `keeps_checked`
                "vlm_preset": vlm,
            }
        )
    publish_lineage_artifact(st.lineage(pub.ref))
    return str(pub.ref)


def _settled(run, fut, seed: int, shown, common: dict, person, buf: TrialBuffer) -> TrialResult:
    """Run (or collect) one trial inside its transaction; a rejected trial rolls it back."""
    with transaction() as txn:
        if fut is None:
            r = run(seed=seed, failed=shown, **common)
        else:  # a worker ran and staged it: join it to this transaction with the same hooks
            r = fut.result()
            txn.set("buffer", common["buffer_root"])
            txn.set("seed", seed)
            txn.stage(r, on_commit_hooks=[_commit_trial], on_rollback_hooks=[_reject_trial])
        r = settle(r, person, buf)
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
    keeps_checked: bool | None = None,
    axis_locked: bool | None = None,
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
        keeps_checked: Keep accepted trials' checked known runs as episodes (default: the
            preset's `completion_check.keeps_checked`).
        axis_locked: Run acquired gaps on their axis (default: the preset's, on).
    """
    log = get_run_logger()
    st = open_store(store, flow_run_id=current_flow_run_id())
    cfg = load_skill(
        skill,
        max_trials=max_trials,
        target_successes=target_successes,
        vlm=vlm,
        oracle=oracle,
        failure_aware=failure_aware,
        keeps_checked=keeps_checked,
        axis_locked=axis_locked,
    )
    ck, base_ref = require_base(st, cfg, checkpoint, base)
    ck_ref, ck_dir, vocab = policy_checkpoint(st, ck)
    version = trial_version(cfg)
    # keyed by code version too: a rerun of the same code resumes this buffer (its trials are
    # cached), a changed controller or policy runner starts a fresh one instead of mixing in
    # trials it did not run
    buffer_root = (
        st.layout.acquisition
        / cfg.name
        / f"{ck_ref.name}-v{ck_ref.version}"
        / slug(version, keep="A-Za-z0-9._-", lower=False, strip=False)
    )
    buf = TrialBuffer(buffer_root)
    buf.discard_staged()
    halted_before = buf.forget_halted()  # an earlier run's robot fault: those trials run again
    opts = task_options(
        st.root,
        retries=1,
        cache_policy=(NOT_KEYS - "buffer_root" - "checkpoint_dir") + TASK_SOURCE,
    )
    run = trial_task.with_options(**opts)
    rerun = run.with_options(refresh_cache=True)  # past its cached (faulted) result
    remote = staged_trial_task.with_options(
        **{**opts, "cache_policy": NO_CACHE, "persist_result": False}
    )
    person = make_operator(operator)
    common: dict[str, Any] = dict(
        cfg=cfg,
        checkpoint_dir=str(ck_dir),
        vocabulary=vocab,
        buffer_root=str(buffer_root),
        store_root=str(st.root),
        version=f"{version}|{ck_ref}",
        checkpoint=str(ck_ref),
    )
    sched = TrialSchedule(
        cfg.max_trials, cfg.target_successes, cfg.trial_seed_offset, cfg.failure_aware
    )

    def invalid(i: int, seed: int) -> None:
        log.info("trial %d (seed %d) marked invalid by the operator; not run", i, seed)

    t0 = time.perf_counter()
    with task_runner_scope(runner) as tr:
        slots = process_slots(tr)
        while sched.more():
            wave = sched.next_wave(slots, person.confirm_reset, invalid)
            shown = sched.shown_failures()
            futures = (
                [remote.submit(seed=seed, failed=shown, **common) for _, seed in wave]
                if slots > 1
                else [None] * len(wave)
            )
            for (k, seed), fut in zip(wave, futures, strict=True):
                if sched.enough() or sched.halted:
                    if fut is not None:
                        fut.wait()  # let it finish staging, so the discard below removes it
                    why = "the robot faulted" if sched.halted else "it ran past the target"
                    log.info("trial %d (seed %d) discarded: %s", k, seed, why)
                    continue
                again = seed in halted_before
                r = _settled(rerun if again else run, fut, seed, shown, common, person, buf)
                sched.add(r)
                log.info(
                    "trial %d/%d (seed %d): %s%s; %s",
                    k + 1,
                    cfg.max_trials,
                    seed,
                    "accepted" if r.accepted else "rejected",
                    "" if r.accepted else f" ({r.failure_cause()})",
                    sched.progress(time.perf_counter() - t0),
                )
    if sched.halted:
        log.error(
            "acquisition stopped after %d trials: the robot faulted (%s); clear the fault and "
            "run again (settled trials are kept)",
            len(sched.results),
            sched.results[-1].error,
        )
    buf.discard_staged()  # trials that ran past the target
    results = sched.results
    accepted = sorted(r.seed for r in results if r.accepted)
    rejected = sorted(r.seed for r in results if not r.accepted)
    pub = publish_episodes_task.with_options(
        **task_options(st.root, cache_policy=(INPUTS - "buffer_root" - "store_root") + TASK_SOURCE)
    )
    published = {
        where: pub(
            buffer_root=str(buffer_root),
            where=where,
            name=f"{cfg.name}-{name}",
            base=str(base_ref),
            parents=[str(ck_ref)],
            seeds=seeds,
            store_root=str(st.root),
            version=version,
            vlm=cfg.vlm,
        )
        if seeds
        else None
        for where, name, seeds in (
            ("accepted", "acquired", accepted),
            ("failed", "failed", rejected),
        )
    }
    ledger = Ledger.in_store(st.root)
    calls = ledger.for_run(st.flow_run_id)
    publish_ledger_artifact(ledger, st.flow_run_id)
    return AcquireManifest(
        skill=cfg.name,
        checkpoint=str(ck_ref),
        trials=len(results),
        accepted=len(accepted),
        acquired=published["accepted"],
        failed=published["failed"],
        buffer=str(buffer_root),
        vlm_s=sum(r.vlm_s for r in results),
        exec_s=sum(r.exec_s for r in results),
        vlm_calls=sum(not c.cached for c in calls),
        vlm_cache_hits=sum(c.cached for c in calls),
        oracle=OracleScore.of(results),
    )
