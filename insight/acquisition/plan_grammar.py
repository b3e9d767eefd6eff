"""Which primitive follows which in the demonstrations: a check for plans that dropped a step.

A VLM's plan is validated step by step (every step a known label or a listed gap), but a plan
that leaves a step out is made of valid steps. The segmented demos say which known primitive
follows which (and which start and end a demo): a plan in which one known primitive follows
another, or starts or ends the task, in a way no demonstration shows (gripper closed before any
approach; a lift straight into opening) is asked again. A new task may also compose known
primitives in a new order, so the check never rejects: the plan the VLM gives twice is taken.
Steps next to a gap or an acquired primitive (no demonstrated neighbours) are not checked, and a
home step starts the task afresh.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from itertools import groupby, pairwise
from typing import TYPE_CHECKING

from insight.schemas import HOME_STEP, Plan
from insight.vlm.errors import VLMError

if TYPE_CHECKING:
    from insight.storage import Store

#: the ends of a demonstration (and of each part of a plan between home steps)
START, END = "<start>", "<end>"
#: plans asked at most for one planning (the first, then re-asked until one comes twice)
MAX_ASKS = 3


@dataclass(frozen=True)
class PlanGrammar:
    transitions: frozenset[tuple[str, str]]  # (a, b): b right after a in some demo
    labels: frozenset[str]  # every label the demos show

    @classmethod
    def of_sequences(cls, sequences: Iterable[Sequence[str]]) -> PlanGrammar:
        pairs: set[tuple[str, str]] = set()
        labels: set[str] = set()
        for seq in sequences:
            labels.update(seq)
            pairs.update(pairwise([START, *seq, END]))
        return cls(frozenset(pairs), frozenset(labels))

    def unseen(self, steps: Sequence[str]) -> list[tuple[str, str]]:
        """The plan's transitions between demonstrated labels (or a start or end) no demo shows."""
        known = self.labels | {START, END}
        out: list[tuple[str, str]] = []
        for home, part in groupby(steps, key=lambda s: s == HOME_STEP):
            if not home:
                out += [
                    (a, b)
                    for a, b in pairwise([START, *part, END])
                    if a in known and b in known and (a, b) not in self.transitions
                ]
        return out


def demo_grammar(store: Store, ref: str) -> PlanGrammar | None:
    """The grammar of the segmented demos among `ref`'s ancestors (None if it has none)."""
    # heavy (the segmentation package pulls torch and LeRobot): a trial imports this module
    from insight.segmentation.writer import PROVENANCE_FILE, read_provenance

    sequences: list[list[str]] = []
    seen: set[str] = set()
    todo = [store.resolve(ref)]
    while todo:
        r = todo.pop()
        if str(r) in seen or not store.holds(r):
            continue
        seen.add(str(r))
        root = store.path(r)
        if (root / PROVENANCE_FILE).exists():
            rows = [x for x in read_provenance(root) if x.kind == "segment"]
            rows.sort(key=lambda x: (x.source_episode, x.start_frame))
            sequences += [
                [x.label for x in g] for _, g in groupby(rows, key=lambda x: x.source_episode)
            ]
        todo += store.lineage(r).parents
    return PlanGrammar.of_sequences(sequences) if sequences else None


def checked_plan(
    first: Plan, grammar: PlanGrammar | None, ask: Callable[[str], Plan]
) -> tuple[Plan, int]:
    """(plan, plans asked): `first` if the demos show all its transitions, else the first plan
    the VLM gives twice when asked again (`ask(context)`), else the one with the fewest unseen
    transitions. A re-ask that fails (a reply rejected after its repair turns) is skipped."""
    if grammar is None or not (bad := grammar.unseen(first.primitive_sequence)):
        return first, 1
    plans, asks = [first], 1
    note = "; ".join(f"{a!r} -> {b!r}" for a, b in bad)
    while asks < MAX_ASKS:
        asks += 1
        context = (
            f"Check {asks - 1} of an earlier plan: no demonstration shows these steps in a row "
            f"({note}); a step may be missing or merged. Give the whole plan again, unchanged "
            "if it is right."
        )
        try:
            again = ask(context)
        except VLMError:
            continue
        if any(p.primitive_sequence == again.primitive_sequence for p in plans):
            return again, asks
        plans.append(again)
    return min(plans, key=lambda p: len(grammar.unseen(p.primitive_sequence))), asks
