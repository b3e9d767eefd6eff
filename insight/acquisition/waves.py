"""Which trials run next and how a finished one is settled: plain functions the acquire flow drives.

Trials run in waves of one per process worker and are settled in seed order, so N workers accept
exactly the trials one worker would, and failure-aware proposals see every rejection settled
before their wave starts. Orchestration (tasks, transactions) stays in `insight.flows.acquire`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from insight.acquisition.buffer import TrialBuffer
from insight.acquisition.trial import TrialResult
from insight.robots.operator import Operator
from insight.schemas import GapAttempt

#: rejected attempts per gap a failure-aware proposal is shown (the latest ones)
FAILED_SHOWN = 5


@dataclass
class TrialSchedule:
    """Trial `i` runs seed `seed_offset + i`; the schedule stops at `target` accepted or the
    budget."""

    max_trials: int
    target: int
    seed_offset: int
    failure_aware: bool = False
    next_index: int = 0
    results: list[TrialResult] = field(default_factory=list)
    failed: dict[str, list[GapAttempt]] = field(default_factory=dict)  # label -> rejected attempts

    @property
    def accepted(self) -> int:
        return sum(r.accepted for r in self.results)

    def enough(self) -> bool:
        return self.accepted >= self.target

    @property
    def halted(self) -> bool:
        """A trial ended in a robot fault: the run stops (its settled trials stay)."""
        return any(r.halted for r in self.results)

    def more(self) -> bool:
        return self.next_index < self.max_trials and not self.enough() and not self.halted

    def next_wave(
        self,
        slots: int,
        confirm_reset: Callable[[int], bool],
        on_invalid: Callable[[int, int], None] = lambda i, seed: None,
    ) -> list[tuple[int, int]]:
        """Up to `slots` (index, seed) pairs whose reset the operator confirmed; a trial marked
        invalid uses its index and seed but does not run."""
        wave: list[tuple[int, int]] = []
        while self.next_index < self.max_trials and len(wave) < slots:
            i, seed = self.next_index, self.seed_offset + self.next_index
            if confirm_reset(i):
                wave.append((i, seed))
            else:
                on_invalid(i, seed)
            self.next_index += 1
        return wave

    def shown_failures(self) -> dict[str, list[GapAttempt]] | None:
        """What a failure-aware proposal sees: the latest rejected attempts per gap."""
        if not self.failure_aware:
            return None
        return {k: v[-FAILED_SHOWN:] for k, v in self.failed.items()}

    def add(self, r: TrialResult) -> None:
        self.results.append(r)
        if self.failure_aware and not r.accepted:
            for label, attempts in r.gap_attempts().items():
                self.failed.setdefault(label, []).extend(attempts)

    def progress(self, elapsed_s: float) -> str:
        """'accepted a/target, ETA ...' from the yield and pace so far (the budget caps it)."""
        left = self.max_trials - self.next_index
        accepted, done = self.accepted, len(self.results)
        per_trial = elapsed_s / done
        to_go = (
            left
            if accepted == 0
            else min(left, math.ceil((self.target - accepted) * done / accepted))
        )
        return (
            f"accepted {accepted}/{self.target}, ETA {to_go * per_trial / 60:.0f} min "
            f"(at most {left} more trials)"
        )


def settle(r: TrialResult, person: Operator, buf: TrialBuffer) -> TrialResult:
    """The operator may override the oracle's verdict (kept in the staged record); the caller then
    commits the trial if it is accepted and rolls it back otherwise."""
    override = person.override_verdict(r.verdict) if r.verdict is not None else None
    if override is not None:
        r = r.model_copy(update={"verdict": override, "operator_override": True})
        buf.restate(r)
    return r
