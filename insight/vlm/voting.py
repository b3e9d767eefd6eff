"""Temporal voting over primitive-completion checks: one "done" can be a fluke, N in a row
rarely is. Checks start after a warm-up and run every k control steps (each costs a VLM call)."""

from __future__ import annotations

from collections.abc import Callable

from insight.schemas import PrimitiveDone
from insight.vlm.config import CompletionConfig


class CompletionVoter:
    def __init__(self, config: CompletionConfig | None = None) -> None:
        self.config = config or CompletionConfig()
        self.streak = 0
        self.checks = 0

    def reset(self) -> None:
        """Call at the start of each primitive."""
        self.streak = self.checks = 0

    def due(self, step: int) -> bool:
        """Is a check due at this control step (0-based, counted from the primitive's start)?"""
        c = self.config
        return step >= c.warmup_steps and (step - c.warmup_steps) % c.check_every == 0

    def vote(self, done: bool) -> bool:
        """Record one check; True once `consecutive` checks in a row said done."""
        self.checks += 1
        self.streak = self.streak + 1 if done else 0
        return self.streak >= self.config.consecutive

    def step(self, step: int, check: Callable[[], PrimitiveDone]) -> bool:
        """Run `check` only when due; True when the primitive should terminate."""
        return self.due(step) and self.vote(check().done)
