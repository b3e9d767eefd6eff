"""One acquisition trial: plan, execute known primitives and gaps, home, oracle verdict.

A plan may also home the robot between steps (`HOME_STEP`): the robot's own routine runs it,
recorded like a primitive (`ended_by="home"`), never the policy and never the gap controller.

The trial never decides success from privileged state: the VLM oracle does. Where the robot is
simulated, the true outcome is recorded beside the verdict only to measure the oracle. (With the
`sim_exact` VLM preset the oracle *is* the privileged predicate: an upper bound, not a VLM.)
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol

from pydantic import BaseModel, ConfigDict, Field

from insight.acquisition.controller import ControllerConfig, GapOutcome, execute_gap
from insight.acquisition.episode import PrimitiveEpisode
from insight.acquisition.plan_grammar import PlanGrammar, checked_plan
from insight.errors import RobotFault
from insight.robots.base import Observation, RobotEnv, world_of
from insight.robots.safety import SafetyLimits
from insight.schemas import HOME_STEP, GapAttempt, GapProposal, OracleVerdict, Plan

#: the gap controller's settings when `run_trial` is given none
DEFAULT_CONTROLLER = ControllerConfig()


class KnownOutcome(BaseModel):
    model_config = ConfigDict(arbitrary_types_allowed=True)

    ended_by: str
    steps: int
    final_progress: float | None = None  # the policy's last predicted progress, if it predicts one
    # the run's frames, where the runner keeps them (a checked primitive the VLM said was done)
    episode: PrimitiveEpisode | None = Field(default=None, exclude=True)


class KnownRunner(Protocol):
    """Runs a vocabulary primitive (the steerable policy, normally) from `obs`."""

    def __call__(
        self,
        env: RobotEnv,
        label: str,
        obs: Observation,
        completion_check: Callable[[Observation], bool] | None,
    ) -> tuple[KnownOutcome, Observation]: ...


#: `PrimitiveRecord.ended_by` of a `HOME_STEP`: the robot's homing routine ran it
ENDED_BY_HOME = "home"


class PrimitiveRecord(BaseModel):
    label: str
    known: bool
    ended_by: (
        str  # a known step: the runner's reason; a gap: the controller's; HOME_STEP: ENDED_BY_HOME
    )
    steps: int  # control steps (0 for HOME_STEP: the robot's routine does not report its own)
    final_progress: float | None = None
    proposal: GapProposal | None = None
    gap: GapOutcome | None = None
    # a gap's VLM completion check right after it (failure-aware proposals, `checked_gaps`)
    looked_done: bool | None = None
    truth_done: bool | None = None  # privileged check after the primitive (sim only; analysis only)


class TrialResult(BaseModel):
    seed: int
    plan: Plan | None = None  # None: the VLM gave no usable plan (the trial failed with that error)
    plan_asks: int = 1  # plans the VLM was asked for (more when the demo grammar doubted one)
    primitives: list[PrimitiveRecord] = Field(default_factory=list)
    verdict: OracleVerdict | None = None
    operator_override: bool = False  # a person replaced the oracle's verdict (real robot)
    truth_success: bool | None = None  # sim only: what actually happened, to score the oracle
    truth_before_home: bool | None = (
        None  # sim only: the task predicate after the last step, before the retreat
    )
    error: str | None = None
    halted: bool = False  # the error is a RobotFault: the robot stopped, nothing more can run
    vlm_s: float = 0.0
    exec_s: float = 0.0

    @property
    def accepted(self) -> bool:
        return self.error is None and self.verdict is not None and self.verdict.completed

    def gaps_left_out(self, checked_gaps: Sequence[str]) -> int:
        """Gaps of this trial whose episode `run_trial(checked_gaps=...)` did not keep."""
        return sum(
            not p.known and p.looked_done is False and _is_checked(p.label, checked_gaps)
            for p in self.primitives
        )

    def gap_attempts(self) -> dict[str, list[GapAttempt]]:
        """This trial's gap proposals as attempts to learn from (meant for a rejected trial)."""
        why = self.verdict.reasoning if self.verdict else (self.error or "")
        out: dict[str, list[GapAttempt]] = {}
        for p in self.primitives:
            if p.proposal is not None and not p.proposal.already_complete:
                out.setdefault(p.label, []).append(GapAttempt.of(p.proposal, p.looked_done, why))
        return out

    def failure_cause(self) -> str:
        if self.error:
            return f"error: {self.error}"
        if self.accepted:
            return ""
        bad = [p for p in self.primitives if p.truth_done is False]
        if bad:
            p = bad[0]
            extra = (
                f" axis={p.proposal.axis} magnitude={p.proposal.magnitude:+.3f}"
                if p.proposal
                else ""
            )
            return f"primitive '{p.label}' not achieved{extra}"
        return "oracle rejected"


@dataclass
class TrialOutput:
    result: TrialResult
    gap_episodes: list[PrimitiveEpisode] = field(default_factory=list)
    known_episodes: list[PrimitiveEpisode] = field(default_factory=list)  # kept by the runner

    @property
    def episodes(self) -> list[PrimitiveEpisode]:
        """What the trial stages: its gap episodes, then the known runs its runner kept."""
        return self.gap_episodes + self.known_episodes


def _is_checked(label: str, checked_gaps: Sequence[str]) -> bool:
    return label.startswith(tuple(checked_gaps))


def _images(obs: Observation) -> list:
    return [obs.images["scene"], obs.images["wrist"]]


def run_trial(
    env: RobotEnv,
    vlm,
    known: KnownRunner,
    *,
    instruction: str,
    vocabulary: set[str],
    seed: int,
    limits: SafetyLimits | None = None,
    controller: ControllerConfig = DEFAULT_CONTROLLER,
    completion_check_for: Callable[[str], Callable[[Observation], bool] | None] = lambda label: (
        None
    ),
    plan: Plan | None = None,
    allow_gaps: bool = True,
    judge: bool = True,
    failed_attempts: Mapping[str, Sequence[GapAttempt]] | None = None,
    unknown_on_policy: bool = False,
    release_at_home: bool = True,
    checked_gaps: Sequence[str] = (),
    plan_grammar: PlanGrammar | None = None,
) -> TrialOutput:
    """Execute one trial from `env.reset(seed)`; gap episodes are returned, not committed.

    With `allow_gaps=False` (evaluation) a plan step outside the vocabulary fails the trial:
    the VLM is then a planner only and every primitive must be run by the policy. With
    `judge=False` no oracle call is made. A `HOME_STEP` in the plan runs `env.home()` (in every
    mode: it is neither in the policy's vocabulary nor a gap). `previous` reaches a gap's proposal
    only from the gap right before it (a known primitive or a home step in between resets it).
    A known primitive's frames are kept (`TrialOutput.known_episodes`) where the runner returns
    them (`PolicyRunner.keeps_checked`).
    `failed_attempts` (label -> earlier rejected attempts; failure-aware proposals) goes to each
    gap's proposal, and the VLM is then also asked whether the step looks done right after it
    (recorded as `looked_done`).
    `checked_gaps` (label prefixes): that question is asked after those gaps as well, and their
    episode is kept only if the step looked done: the oracle judges the task, not each gap, so a
    gap whose effect it cannot see (a bottle tilted back only half way, then set down) would
    otherwise be trained on.
    `plan_grammar` (the segmented demos' transitions) has the VLM asked again for a plan in which
    known primitives follow each other as no demo shows (`checked_plan`).
    `unknown_on_policy` runs steps outside the vocabulary on the policy too, prompted with a label
    it never learned: the base policy's baseline before acquisition.
    `release_at_home=False` (the task's `TaskSpec.release_at_home`) keeps the gripper closed on the
    final retreat home, for a task that ends holding what it took.
    """
    limits = limits or env.limits
    vlm_s = exec_s = 0.0
    t = time.perf_counter()
    env.reset(seed)
    obs = env.home()
    exec_s += time.perf_counter() - t
    before = obs.images["scene"]
    grounding = world_of(env)  # the sim, or the xArm twin's scene: truth recorded, never decided on
    result = TrialResult(seed=seed, plan=plan)
    out = TrialOutput(result=result)
    previous: GapProposal | None = None
    try:
        if (
            plan is None
        ):  # a plan the VLM cannot give even after its repair turns fails this trial only
            t = time.perf_counter()
            plan, result.plan_asks = checked_plan(
                vlm.plan(instruction, sorted(vocabulary), _images(obs)),
                plan_grammar,
                lambda context: vlm.plan(instruction, sorted(vocabulary), _images(obs), context),
            )
            result.plan = plan
            vlm_s += time.perf_counter() - t
        for label in plan.primitive_sequence:
            check = None if label == HOME_STEP else completion_check_for(label)
            if label == HOME_STEP:  # the robot's own routine, whatever the vocabulary says
                t = time.perf_counter()
                obs = env.home()
                exec_s += time.perf_counter() - t
                rec = PrimitiveRecord(label=label, known=True, ended_by=ENDED_BY_HOME, steps=0)
                previous = None  # as at a known primitive: the next gap starts a new chain
            elif label in vocabulary or unknown_on_policy:
                t = time.perf_counter()
                outcome, obs = known(env, label, obs, check)
                exec_s += time.perf_counter() - t
                rec = PrimitiveRecord(
                    label=label, known=label in vocabulary, **outcome.model_dump()
                )
                previous = None  # a chain of gaps ends at a known primitive
                if outcome.episode is not None:
                    out.known_episodes.append(outcome.episode)
            elif not allow_gaps:
                raise RuntimeError(f"plan step '{label}' is not in the policy's vocabulary")
            else:
                t = time.perf_counter()
                failed = (failed_attempts or {}).get(label, ())
                proposal = vlm.propose_gap(label, _images(obs), previous, failed)
                vlm_s += time.perf_counter() - t
                previous = proposal
                t = time.perf_counter()
                episode, gap, obs = execute_gap(
                    env,
                    label,
                    proposal,
                    obs,
                    limits=limits,
                    config=controller,
                    completion_check=check,
                )
                exec_s += time.perf_counter() - t
                rec = PrimitiveRecord(
                    label=label,
                    known=False,
                    ended_by=gap.ended_by,
                    steps=gap.steps,
                    proposal=proposal,
                    gap=gap,
                )
                checked = _is_checked(label, checked_gaps)
                if failed_attempts is not None or checked:
                    t = time.perf_counter()
                    rec.looked_done = vlm.primitive_done(label, *_images(obs)).done
                    vlm_s += time.perf_counter() - t
                if rec.looked_done is not False or not checked:
                    out.gap_episodes.append(episode)
            if grounding is not None:
                rec.truth_done = bool(grounding.is_primitive_done(label))
            result.primitives.append(rec)
        if grounding is not None:
            result.truth_before_home = bool(grounding.is_success())
        t = time.perf_counter()
        obs = env.home(release=release_at_home)
        exec_s += time.perf_counter() - t
        if grounding is not None:
            result.truth_success = bool(grounding.is_success())
        if judge:
            t = time.perf_counter()
            result.verdict = vlm.oracle(instruction, before, obs.images["scene"])
            vlm_s += time.perf_counter() - t
    except Exception as e:  # noqa: BLE001 - a failed trial is data (kept with its cause), not a crash
        result.error = f"{type(e).__name__}: {e}"
        result.halted = isinstance(e, RobotFault)
        out.gap_episodes.clear()
        out.known_episodes.clear()
    result.vlm_s, result.exec_s = vlm_s, exec_s
    return out
