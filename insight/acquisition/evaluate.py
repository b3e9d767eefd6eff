"""Evaluation: end-to-end success over held-out seeds with the VLM as planner only.

On a simulator, success is the task predicate (ground truth) and the oracle's count is reported
beside it. On a robot without ground truth, success is the oracle's verdict, with the operator's
confirmation when a person is present; `judged_by` says which.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable

from pydantic import BaseModel, Field

from insight.acquisition.plan_grammar import PlanGrammar
from insight.acquisition.trial import KnownRunner, TrialResult, run_trial
from insight.errors import RobotFault
from insight.robots.base import GroundingSource, Observation, RobotEnv, world_of
from insight.robots.operator import Operator

TRUTH = "task predicate (sim ground truth)"
ORACLE = "VLM oracle"
ORACLE_OPERATOR = "VLM oracle, confirmed by the operator"


class FunnelStep(BaseModel):
    label: str
    attempted: int
    succeeded: int  # primitive achieved (privileged check) with every earlier step achieved too
    # achieved right after it, whatever the earlier steps did: a step whose check reads too early
    # (pour's forward tilt while beans still fall) does not hide how the later ones did
    achieved: int = 0
    # how the step's runs ended (runner reasons: progress, stall, gripper_settled, travel_limit,
    # completion_check, step_limit; a gap's controller reason; home): a learned step that runs
    # to its limit shows here
    ended_by: dict[str, int] = Field(default_factory=dict)

    def ends_text(self) -> str:
        return ", ".join(f"{k} {v}" for k, v in Counter(self.ended_by).most_common())


class EvalReport(BaseModel):
    task: str
    seeds: list[int]
    successes: int
    episodes: int
    # the seeds whose episode did not count as a success (by `judged_by`): which scenes to replay
    failed_seeds: list[int] = Field(default_factory=list)
    funnel: list[FunnelStep] = Field(default_factory=list)
    errors: list[str] = Field(default_factory=list)
    completion_checked: list[str] = Field(
        default_factory=list
    )  # label prefixes a VLM check could end
    check_confirms_progress: bool = False  # ... and whose learned end needed the check's agreement
    judged_by: str = TRUTH  # what `successes` counts: TRUTH, ORACLE or ORACLE_OPERATOR
    oracle_successes: int | None = None  # the oracle's verdicts (beside the truth, in sim)
    undone_by_home: int = (
        0  # sim: failures whose task was done after the last step, undone by the retreat home
    )
    # the xArm twin: what its simulated scene says happened, beside the oracle's score (never the
    # score: through XArmEnv the oracle judges); None on the sim (it is `successes`) and real arms
    twin_truth_successes: int | None = None

    @property
    def success_rate(self) -> float:
        return self.successes / self.episodes if self.episodes else 0.0

    def interval(self, z: float = 1.96) -> tuple[float, float]:
        """Wilson score interval of the success rate (95% by default): 25 episodes resolve about
        +-10 points, so two runs a few episodes apart are not told apart."""
        n = self.episodes
        if not n:
            return 0.0, 1.0
        p, z2 = self.success_rate, z * z
        centre, half = (p + z2 / (2 * n)), z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
        return max(0.0, (centre - half) / (1 + z2 / n)), min(1.0, (centre + half) / (1 + z2 / n))

    def interval_text(self) -> str:
        lo, hi = self.interval()
        return f"95% CI {100 * lo:.0f}-{100 * hi:.0f}%"


def funnel(results: list[TrialResult]) -> list[FunnelStep]:
    """Per-primitive funnel over the plans' step positions (plans may differ in length)."""
    steps: list[FunnelStep] = []
    plans = [r.plan.primitive_sequence for r in results if r.plan is not None]
    length = max((len(p) for p in plans), default=0)
    for i in range(length):
        label = next(p[i] for p in plans if len(p) > i)
        attempted = succeeded = achieved = 0
        ends: Counter[str] = Counter()
        for r in results:
            if len(r.primitives) > i:
                attempted += 1
                ends[r.primitives[i].ended_by] += 1
                achieved += bool(r.primitives[i].truth_done)
                if all(p.truth_done for p in r.primitives[: i + 1]):
                    succeeded += 1
        steps.append(
            FunnelStep(
                label=label,
                attempted=attempted,
                succeeded=succeeded,
                achieved=achieved,
                ended_by=dict(ends),
            )
        )
    return steps


def evaluate(
    env: RobotEnv,
    vlm,
    known: KnownRunner,
    *,
    task: str,
    instruction: str,
    vocabulary: set[str],
    seeds: list[int],
    on_episode=None,
    completion_check_for: Callable[[str], Callable[[Observation], bool] | None] = lambda label: (
        None
    ),
    operator: Operator | None = None,
    unknown_on_policy: bool = False,
    release_at_home: bool = True,
    plan_grammar: PlanGrammar | None = None,
) -> EvalReport:
    """`completion_check_for` (label -> check or None) ends known primitives early as in trials;
    `operator` (a person at a real robot) may override each oracle verdict; `unknown_on_policy`
    prompts the policy with steps outside its vocabulary instead of failing (the base baseline);
    `release_at_home` and `plan_grammar` as in `run_trial`."""
    results = []
    for seed in seeds:
        out = run_trial(
            env,
            vlm,
            known,
            instruction=instruction,
            vocabulary=vocabulary,
            seed=seed,
            allow_gaps=False,
            completion_check_for=completion_check_for,
            unknown_on_policy=unknown_on_policy,
            release_at_home=release_at_home,
            plan_grammar=plan_grammar,
        )
        r = out.result
        if r.halted:  # later episodes could not run: no score rather than a wrong one
            raise RobotFault(f"evaluation of {task} stopped at seed {seed}: {r.error}")
        if operator is not None and r.verdict is not None:
            if (override := operator.override_verdict(r.verdict)) is not None:
                r = r.model_copy(update={"verdict": override, "operator_override": True})
        results.append(r)
        if on_episode:
            on_episode(r)
    grounded = isinstance(env, GroundingSource)
    twin = not grounded and world_of(env) is not None
    oracle_said = [r.error is None and bool(r.verdict and r.verdict.completed) for r in results]
    truth = [r.error is None and bool(r.truth_success) for r in results]
    scored = truth if grounded else oracle_said
    return EvalReport(
        task=task,
        seeds=list(seeds),
        episodes=len(results),
        successes=sum(scored),
        failed_seeds=[seed for seed, ok in zip(seeds, scored, strict=True) if not ok],
        judged_by=TRUTH if grounded else (ORACLE_OPERATOR if operator is not None else ORACLE),
        oracle_successes=sum(oracle_said),
        funnel=funnel(results) if grounded else [],
        errors=sorted({r.error for r in results if r.error}),
        undone_by_home=sum(bool(r.truth_before_home) and not r.truth_success for r in results)
        if grounded
        else 0,
        twin_truth_successes=sum(truth) if twin else None,
    )
