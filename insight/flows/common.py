"""What the flywheel's flows share: the policy checkpoint they run, a task's instruction, and
the cache-key rule for tasks that take a skill config."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from prefect.cache_policies import INPUTS

from insight.acquisition.plan_grammar import PlanGrammar, demo_grammar
from insight.acquisition.skill import SkillConfig
from insight.schemas import DatasetRef
from insight.sim.tasks.registry import load_task_spec
from insight.storage import Store, StoreError, open_store
from insight.storage.hashing import cache_version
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
    "checked_gaps",
    "checks_plans",
    "axis_locked",
    "median_gaps",
}

#: the skill config rides along for the runtime; its relevant fields key the cache via `version`
NOT_KEYS = INPUTS - "cfg" - "store_root"


def trial_version(cfg: SkillConfig) -> str:
    return cache_version(
        cfg.model_dump(mode="json", include=TRIAL_FIELDS), load_vlm_preset(cfg.vlm)
    )


def eval_version(cfg: SkillConfig) -> str:
    return cache_version(
        cfg.model_dump(mode="json", include=TRIAL_FIELDS | {"eval_seed_offset"}),
        load_vlm_preset(cfg.vlm),
    )


def policy_checkpoint(st: Store, ref: str) -> tuple[DatasetRef, Path, list[str]]:
    """(pinned ref, files, primitive vocabulary) of a policy checkpoint."""
    rec = st.require(ref, "checkpoint", "policy checkpoint")
    vocab = rec.extra.get("vocabulary")
    if not vocab:
        raise StoreError(f"checkpoint {rec.ref} records no primitive vocabulary")
    return rec.ref, st.path(rec.ref), list(vocab)


@lru_cache(maxsize=8)
def plan_grammar(store_root: str, checkpoint: str) -> PlanGrammar | None:
    """The demo grammar behind a policy checkpoint (once per process and checkpoint)."""
    return demo_grammar(open_store(store_root), checkpoint) if checkpoint else None


def instruction(task_name: str) -> str:
    return load_task_spec(task_name).instruction


def release_at_home(task_name: str) -> bool:
    return load_task_spec(task_name).release_at_home
