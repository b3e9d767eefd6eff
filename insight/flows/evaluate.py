"""Prefect flow `evaluate`: end-to-end success of a checkpoint on a skill's task and retention on
its base tasks, one cached task per task."""

from __future__ import annotations

from prefect import flow, task
from prefect.cache_policies import TASK_SOURCE

from insight.acquisition.evaluate import EvalReport, evaluate
from insight.acquisition.runtime import completion_checks, runtime
from insight.acquisition.skill import SkillConfig, load_skill
from insight.flows.common import (
    NOT_KEYS,
    eval_version,
    instruction,
    plan_grammar,
    policy_checkpoint,
    release_at_home,
)
from insight.orchestration.options import task_options
from insight.orchestration.runs import current_flow_run_id
from insight.robots.operator import make_operator
from insight.storage import open_store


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
    st = open_store(store_root, flow_run_id=current_flow_run_id())
    ck_ref, ck_dir, vocab = policy_checkpoint(st, checkpoint)
    env, vlm, known = runtime(cfg, task_name, str(ck_dir), store_root, st.flow_run_id)
    seeds = [cfg.eval_seed_offset + i for i in range(episodes)]
    report = evaluate(
        env,
        vlm,
        known,
        task=task_name,
        instruction=instruction(task_name),
        vocabulary=set(vocab),
        seeds=seeds,
        completion_check_for=evaluation_checks(cfg, vlm, task_name),
        operator=None if operator == "auto" else make_operator(operator),
        unknown_on_policy=unknown_on_policy,
        release_at_home=release_at_home(task_name),
        plan_grammar=plan_grammar(store_root, str(ck_ref)) if cfg.checks_plans else None,
    )
    if _checks_in_evaluation(cfg, task_name):
        report.completion_checked = list(cfg.completion_check.labels)
        report.check_confirms_progress = cfg.completion_check.confirms_progress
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
    retention_episodes: int | None = None,
    axis_locked: bool | None = None,
) -> list[EvalReport]:
    """Evaluate a checkpoint on the skill's task and on its base tasks (retention).

    Args:
        skill: Skill preset (configs/skills) or a skill YAML path.
        checkpoint: Policy checkpoint, NAME[@vN].
        episodes: Episodes per task (default: the preset's eval and retention episodes).
        store: Store root or s3:// URL (default: $INSIGHT_HOME or .insight/store).
        vlm: VLM preset (configs/vlm; default: the preset's).
        eval_seed_offset: First held-out seed (default: the preset's).
        retention_episodes: Episodes per base task (default: `episodes`, else the preset's).
        axis_locked: Run acquired gaps on their axis (default: the preset's, on).
    """
    st = open_store(store, flow_run_id=current_flow_run_id())
    cfg = load_skill(skill, vlm=vlm, eval_seed_offset=eval_seed_offset, axis_locked=axis_locked)
    ck = str(st.resolve(checkpoint))
    run = evaluate_task.with_options(**task_options(st.root, cache_policy=NOT_KEYS + TASK_SOURCE))
    version = eval_version(cfg)
    tasks = [(cfg.task, episodes or cfg.eval_episodes)]
    retained = retention_episodes or episodes or cfg.retention_episodes
    tasks += [(t, retained) for t in cfg.base_tasks]
    reports = [
        run(
            cfg=cfg,
            checkpoint=ck,
            task_name=t,
            episodes=n,
            store_root=str(st.root),
            version=version,
        )
        for t, n in tasks
    ]
    for r in reports:
        print(
            f"{r.task}: {r.successes}/{r.episodes} end-to-end "
            f"(judged by {r.judged_by}; VLM {cfg.vlm})"
        )
    return reports
