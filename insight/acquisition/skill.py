"""Skill presets (`configs/skills/<name>.yaml`): what to acquire, from which base, with what
budget."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from insight.config import PresetError, first_error, load_preset
from insight.vlm.config import CompletionConfig


class CompletionCheckConfig(CompletionConfig):
    """VLM completion check with temporal voting, used for primitives whose label starts with
    one of `labels` (the paper uses it for OOD "move to" primitives, in trials and in the final
    evaluation of the skill's task; `in_evaluation: false` leaves evaluation to learned
    termination). Retention on the base tasks never uses it: there the primitives run in
    distribution. The paper's check only ends a primitive early; `confirms_progress: true`
    (beyond the paper) also makes learned progress at its threshold need the VLM's agreement
    (one question, repeated at most every `check_every` steps), so an approach whose progress
    head reads "done" short of the object runs on until the VLM agrees, the voted check fires,
    the arm stalls or the step limit. `keeps_checked: true` (beyond the paper, which adds only
    gap segments) keeps, from every accepted trial, each checked known primitive that ended
    where the VLM said it was done (its check fired, or it confirmed learned progress) as a
    training episode of its own label: the retrained policy then learns that approach from the
    out-of-distribution start it ran from, with progress reaching 1 where the VLM judged it
    done, instead of only from the base demos' starts."""

    labels: list[str] = Field(default_factory=list)
    in_evaluation: bool = True
    confirms_progress: bool = False
    keeps_checked: bool = False


class SkillConfig(BaseModel):
    model_config = ConfigDict(frozen=True)

    name: str
    task: str  # the sim task that poses the novel skill
    base_tasks: list[str]  # tasks with human demos the base policy learned from
    base_dataset: str | None = (
        None  # primitive dataset to merge into (default <base_task>-primitives)
    )
    base_checkpoint: str | None = (
        None  # policy that runs known primitives (default <base_dataset>-policy)
    )
    acquire: bool = True  # False: compose already-acquired primitives, no new trials
    target_successes: int = 20
    max_trials: int = 60
    trial_seed_offset: int = 10_000
    eval_episodes: int = 25
    eval_seed_offset: int = 900_000
    retention_episodes: int = 10
    completion_check: CompletionCheckConfig = CompletionCheckConfig()
    train_preset: str = "cpu-small"
    retrain_steps: int = 2000
    train_seed: int | None = Field(default=None, ge=0)  # the retrain's (None: the preset's)
    # peak learning rate of the retrain from the previous policy (None: the policy's own, as
    # when it was trained from scratch)
    retrain_lr: float | None = Field(default=None, gt=0)
    vlm: str = (
        "sim"  # configs/vlm preset (sim = the fallible offline VLM; sim_exact = its upper bound)
    )
    oracle: bool = True  # False: ablation, every trial that ran without error is accepted
    failure_aware: bool = (
        False  # rejected attempts at a gap feed its next proposal (beyond the paper)
    )
    # gaps (label prefixes) whose episode is kept only if the VLM says the step looks done
    # right after it (beyond the paper, whose oracle judges only the whole task)
    checked_gaps: list[str] = Field(default_factory=list)
    # a plan whose known primitives follow each other as no segmented demo shows is asked again
    # (insight/acquisition/plan_grammar.py; beyond the paper)
    checks_plans: bool = True
    # the policy runs a primitive whose training actions all move on one axis (an acquired gap,
    # executed by the single-axis controller) on that axis only: its other motion dims are
    # zeroed, and it ends once it has gone as far along the axis as its training episodes
    # reached (beyond the paper; insight/acquisition/runtime.py, MotionEnvelope)
    axis_locked: bool = True
    # locked gaps (label prefixes) that end at their episodes' median net travel instead of the
    # farthest episode's: for magnitudes that belong to the object (a pour's tilt), not to the
    # scene (a drawer's opening); beyond the paper; MotionEnvelope
    median_gaps: list[str] = Field(default_factory=list)
    robot: str = "sim"  # configs/robot preset (robot.type sim | xarm)
    retrain_from_previous: bool = True
    step_m: float = 0.01
    step_rad: float = 0.08
    max_primitive_steps: int = 120

    @property
    def base_dataset_name(self) -> str:
        return self.base_dataset or f"{self.base_tasks[0]}-primitives"

    @property
    def base_checkpoint_name(self) -> str:
        return self.base_checkpoint or f"{self.base_dataset_name}-policy"


def load_skill(name: str, *, keeps_checked: bool | None = None, **overrides) -> SkillConfig:
    """A preset from configs/skills by name, or a skill YAML file path; None overrides are
    ignored (`keeps_checked` sets `completion_check.keeps_checked`)."""
    data = load_preset("skills", name)
    data.update({k: v for k, v in overrides.items() if v is not None})
    if keeps_checked is not None:
        data["completion_check"] = {
            **data.get("completion_check", {}),
            "keeps_checked": keeps_checked,
        }
    try:
        cfg = SkillConfig.model_validate(data)
    except ValidationError as e:
        raise PresetError(f"skill preset {name!r}: {first_error(e, 'skill')}") from None
    for field in ("checked_gaps", "median_gaps"):  # a misspelt prefix would silently do nothing
        if prefixes := getattr(cfg, field):
            from insight.sim.tasks.registry import load_task_spec

            steps = load_task_spec(cfg.task).labels()
            if bad := [p for p in prefixes if not any(s.startswith(p) for s in steps)]:
                raise ValueError(
                    f"skill {name!r}: {field} {bad} start no step of task {cfg.task!r} "
                    f"(its steps: {steps})"
                )
    return cfg
