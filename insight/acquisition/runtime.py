"""Per-process runtime for trials: one sim env, one VLM and one loaded policy per worker.

Trials are Prefect tasks that take only small, serializable inputs; each worker process builds
its own env and loads the checkpoint once (cached here), as a Dask worker would.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from insight.acquisition.episode import PrimitiveEpisode
from insight.acquisition.skill import CompletionCheckConfig, SkillConfig
from insight.acquisition.trial import KnownOutcome
from insight.robots.base import Observation, RobotEnv, world_of
from insight.vlm import CompletionVoter, load_vlm_preset, make_vlm

if TYPE_CHECKING:
    from insight.policy.data import MotionEnvelope
    from insight.policy.runner import LoadedPolicy

log = logging.getLogger(__name__)


@dataclass
class PolicyRunner:
    """Runs vocabulary primitives with the steerable policy (learned termination).
    `keeps_checked`: a primitive run with a VLM completion check that ended where the VLM said
    it was done comes back with its frames (`KnownOutcome.episode`)."""

    policy: LoadedPolicy
    max_steps: int = 120
    progress_threshold: float = 0.95
    on_rollout: Callable | None = None  # gets each Rollout with its observations (e.g. a recorder)
    keeps_checked: bool = False
    envelopes: Mapping[str, MotionEnvelope] = field(default_factory=dict)  # acquired gaps

    def __call__(
        self,
        env: RobotEnv,
        label: str,
        obs: Observation,
        completion_check: Callable[[Observation], bool] | None,
    ):
        from insight.policy.runner import run_primitive  # heavy: torch + LeRobot (several s)

        check = (lambda _label, o: completion_check(o)) if completion_check else None
        confirm = (
            completion_check.agrees
            if isinstance(completion_check, VlmCompletionCheck)
            and completion_check.confirms_progress
            else None
        )
        keep = self.keeps_checked and isinstance(completion_check, VlmCompletionCheck)
        rollout = run_primitive(
            self.policy,
            env,
            label,
            completion_check=check,
            confirm_progress=confirm,
            max_steps=self.max_steps,
            progress_threshold=self.progress_threshold,
            keep_observations=self.on_rollout is not None or keep,
            envelope=self.envelopes.get(label),
        )
        if self.on_rollout is not None:
            self.on_rollout(rollout)
        out = rollout.outcome
        if out.ended_by == "error":
            raise RuntimeError(f"primitive '{label}' failed: {out.error}")
        said_done = out.ended_by == "completion_check" or (
            confirm is not None and out.ended_by == "progress"
        )
        episode = (
            PrimitiveEpisode.of_rollout(label, rollout.observations, rollout.actions)
            if keep and said_done and out.steps > 0
            else None
        )
        return KnownOutcome(
            ended_by=out.ended_by,
            steps=out.steps,
            final_progress=out.final_progress,
            episode=episode,
        ), env.observe()


@dataclass
class VlmCompletionCheck:
    """One primitive's VLM completion check: called every control step, it asks the VLM when
    the voter's schedule says so and fires after its consecutive "done" votes. `agrees` (for
    `confirms_progress`) is one unvoted question, asked at most every `check_every` steps while
    learned progress stays at its threshold; in between, the last answer stands."""

    label: str
    vlm: Any
    voter: CompletionVoter
    confirms_progress: bool = False
    steps: int = 0
    _agreed_at: tuple[int, bool] | None = None  # (step asked, answer)

    def __call__(self, obs: Observation) -> bool:
        self.steps += 1
        return self.voter.step(self.steps, lambda: self._ask(obs))

    def agrees(self, obs: Observation) -> bool:
        last = self._agreed_at
        if last is None or self.steps - last[0] >= self.voter.config.check_every:
            self._agreed_at = last = (self.steps, self._ask(obs).done)
        return last[1]

    def _ask(self, obs: Observation):
        return self.vlm.primitive_done(self.label, obs.images["scene"], obs.images["wrist"])


def completion_checks(
    vlm, config: CompletionCheckConfig
) -> Callable[[str], Callable[[Observation], bool] | None]:
    """For labels the skill names, a VLM completion check with temporal voting; else None."""

    def for_label(label: str) -> VlmCompletionCheck | None:
        if not any(label.startswith(prefix) for prefix in config.labels):
            return None
        return VlmCompletionCheck(
            label, vlm, CompletionVoter(config), confirms_progress=config.confirms_progress
        )

    return for_label


@lru_cache(maxsize=4)
def _env(task: str, robot: str) -> RobotEnv:
    """The skill's robot: the sim builds the task's scene; a real robot's scene is physical."""
    # heavy: insight.sim loads MuJoCo (~0.5 s); only a worker that runs trials builds an env
    from insight.robot_factory import make_robot
    from insight.robots.config import builds_scene, load_robot_config

    cfg = load_robot_config(robot)
    return make_robot(cfg, task=task) if builds_scene(cfg) else make_robot(cfg)


@lru_cache(maxsize=4)
def _policy(checkpoint_dir: str):
    from insight.policy.runner import load_policy  # heavy: torch + LeRobot (several s)

    return load_policy(Path(checkpoint_dir))


@lru_cache(maxsize=4)
def gap_envelopes(checkpoint_dir: str, store_root: str) -> dict[str, MotionEnvelope]:
    """The labels a checkpoint's training data moves on fewer than all six motion axes (its
    acquired gaps), with where their episodes went (`MotionEnvelope`): read from the datasets it
    was trained on. None is bounded if one of them is not here (a checkpoint imported without its
    data)."""
    from insight.policy.data import motion_envelopes  # heavy: LeRobot
    from insight.policy.training import META_FILE
    from insight.storage import StoreError, open_store

    meta = Path(checkpoint_dir) / META_FILE
    trained_on = json.loads(meta.read_text()).get("dataset", []) if meta.is_file() else []
    st = open_store(store_root)
    try:  # store versions, or (trained on a dataset directory) its path
        roots = (
            [Path(trained_on)] if isinstance(trained_on, str) else [st.path(r) for r in trained_on]
        )
    except StoreError:
        roots = []
    if not roots or not all((root / "meta").is_dir() for root in roots):
        log.warning(
            "%s: its training data is not in %s: no primitive locked to its axis",
            checkpoint_dir,
            store_root,
        )
        return {}
    found: dict[str, MotionEnvelope] = {}
    for root in roots:
        for label, env in motion_envelopes(root).items():
            found[label] = found[label].merged(env) if label in found else env
    return {label: env for label, env in found.items() if 0 < len(env.axes) < 6}


def skill_envelopes(
    skill: SkillConfig, checkpoint_dir: str, store_root: str
) -> dict[str, MotionEnvelope]:
    """The acquired gaps a skill's runs lock to their axis (none without `axis_locked`), those
    `skill.median_gaps` names ending at their median travel."""
    if not skill.axis_locked:
        return {}
    return {
        label: e.ending("median" if label.startswith(tuple(skill.median_gaps)) else "farthest")
        for label, e in gap_envelopes(checkpoint_dir, store_root).items()
    }


def checkpoint_runner(
    store_root: str, checkpoint: str, skill: SkillConfig | None = None, **opts: Any
) -> PolicyRunner:
    """A runner for a checkpoint (NAME[@vN] in the store, or a directory) whose acquired gaps run
    as `skill`'s trials run them (`skill_envelopes`); without a skill, each on its axis within its
    farthest accepted travel, a skill's defaults. `opts` go to `PolicyRunner`. For `insight
    run-plan` and the probe scripts, so that they run a policy as trials and evaluation do."""
    from insight.policy.training import resolve_checkpoint
    from insight.storage import open_store

    ck = str(resolve_checkpoint(open_store(store_root), checkpoint).parent)
    envelopes = skill_envelopes(skill, ck, store_root) if skill else gap_envelopes(ck, store_root)
    return PolicyRunner(_policy(ck), envelopes=envelopes, **opts)


def runtime(
    skill: SkillConfig,
    task: str,
    checkpoint_dir: str,
    store_root: str,
    flow_run_id: str | None = None,
    keeps_checked: bool = False,
):
    """(env, vlm, known-runner) for this worker; env and policy are built once per process.
    The VLM's calls are filed under `flow_run_id` (the flow run the caller works for);
    `keeps_checked` (acquisition trials only) makes the runner return checked runs' frames."""
    env = _env(task, skill.robot)
    vlm = make_vlm(
        load_vlm_preset(skill.vlm),
        store=Path(store_root),
        flow_run_id=flow_run_id,
        grounding=world_of(env),  # the sim, the xArm twin's scene, or None on a real arm
    )
    known = PolicyRunner(
        _policy(checkpoint_dir),
        max_steps=skill.max_primitive_steps,
        keeps_checked=keeps_checked,
        envelopes=skill_envelopes(skill, checkpoint_dir, store_root),
    )
    return env, vlm, known
