"""Evaluation: end-to-end success over held-out seeds with the VLM as planner only.

Success here is the simulator's task predicate (ground truth), not the oracle: evaluation
measures the policy, and the oracle's own accuracy is reported separately from trials.
"""

from __future__ import annotations

from collections.abc import Callable

from pydantic import BaseModel, Field

from insight.acquisition.trial import KnownRunner, TrialResult, run_trial
from insight.robots.base import Observation, RobotEnv


class FunnelStep(BaseModel):
    label: str
    attempted: int
    succeeded: int  # primitive achieved (privileged check) with every earlier step achieved too


class EvalReport(BaseModel):
    task: str
    seeds: list[int]
    successes: int
    episodes: int
    funnel: list[FunnelStep] = Field(default_factory=list)
    errors: list[str] = Field(default_factory=list)
    completion_checked: list[str] = Field(default_factory=list)  # label prefixes a VLM check could end

    @property
    def success_rate(self) -> float:
        return self.successes / self.episodes if self.episodes else 0.0


def funnel(results: list[TrialResult]) -> list[FunnelStep]:
    """Per-primitive funnel over the plans' step positions (plans may differ in length)."""
    steps: list[FunnelStep] = []
    length = max((len(r.plan.primitive_sequence) for r in results), default=0)
    for i in range(length):
        label = next(r.plan.primitive_sequence[i] for r in results if len(r.plan.primitive_sequence) > i)
        attempted = succeeded = 0
        for r in results:
            if len(r.primitives) > i:
                attempted += 1
                if all(p.truth_done for p in r.primitives[: i + 1]):
                    succeeded += 1
        steps.append(FunnelStep(label=label, attempted=attempted, succeeded=succeeded))
    return steps


def evaluate(env: RobotEnv, vlm, known: KnownRunner, *, task: str, instruction: str,
             vocabulary: set[str], seeds: list[int], on_episode=None,
             completion_check_for: Callable[[str], Callable[[Observation], bool] | None] = lambda label: None,
             ) -> EvalReport:
    """`completion_check_for` (label -> check or None) ends known primitives early as in trials."""
    results = []
    for seed in seeds:
        out = run_trial(env, vlm, known, instruction=instruction, vocabulary=vocabulary, seed=seed,
                        allow_gaps=False, judge=False, completion_check_for=completion_check_for)
        results.append(out.result)
        if on_episode:
            on_episode(out.result)
    return EvalReport(
        task=task, seeds=list(seeds), episodes=len(results),
        successes=sum(bool(r.truth_success) and r.error is None for r in results),
        funnel=funnel(results), errors=sorted({r.error for r in results if r.error}),
    )
