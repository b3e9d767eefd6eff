"""The demo grammar's plan check: a dropped step is asked again, a new composition is kept."""

from __future__ import annotations

from insight.acquisition.plan_grammar import END, START, PlanGrammar, checked_plan, demo_grammar
from insight.schemas import HOME_STEP, Plan
from insight.vlm.errors import VLMError

PICK = ["move to block", "close gripper", "lift upward", "move to target", "open gripper"]
GRAMMAR = PlanGrammar.of_sequences([PICK])


def _plan(steps: list[str], gaps: tuple[str, ...] = ()) -> Plan:
    return Plan(primitive_sequence=steps, skill_gaps=list(gaps), requires_new_primitive=bool(gaps))


class Asker:
    """Answers re-asks from a list and records each context it was given."""

    def __init__(self, *answers: Plan | Exception) -> None:
        self.answers, self.contexts = list(answers), []

    def __call__(self, context: str) -> Plan:
        self.contexts.append(context)
        a = self.answers.pop(0)
        if isinstance(a, Exception):
            raise a
        return a


def test_unseen_transitions_between_demonstrated_steps_only():
    assert GRAMMAR.unseen(PICK) == []
    assert GRAMMAR.unseen(PICK[1:]) == [(START, "close gripper")]  # the approach dropped
    assert GRAMMAR.unseen(["move to block", "close gripper", "lift upward", "open gripper"]) == [
        ("lift upward", "open gripper")
    ]
    # next to a gap nothing is checked; a home step ends one part and starts the next
    assert GRAMMAR.unseen(["move to block", "close gripper", "rotate", "open gripper"]) == []
    assert GRAMMAR.unseen([*PICK, HOME_STEP, *PICK]) == []
    assert GRAMMAR.unseen([*PICK[:-1], HOME_STEP, *PICK]) == [("move to target", END)]


def test_a_plan_the_demos_explain_is_taken_without_asking_again():
    ask = Asker()
    assert checked_plan(_plan(PICK), GRAMMAR, ask) == (_plan(PICK), 1)
    assert checked_plan(_plan(PICK[1:]), None, ask) == (_plan(PICK[1:]), 1)  # no demos: no check
    assert ask.contexts == []


def test_a_dropped_step_is_replaced_by_the_plan_given_twice():
    ask = Asker(_plan(PICK), _plan(PICK))
    plan, asks = checked_plan(_plan(PICK[1:]), GRAMMAR, ask)
    assert plan.primitive_sequence == PICK and asks == 3
    assert "'<start>' -> 'close gripper'" in ask.contexts[0]
    assert ask.contexts[0] != ask.contexts[1]  # a second check is a new request, not a cached one


def test_a_new_composition_the_vlm_repeats_is_kept():
    new = ["move to block", "close gripper", "twist", "lift upward", "open gripper"]
    assert GRAMMAR.unseen(new) == [("lift upward", "open gripper")]  # no demo does this
    plan, asks = checked_plan(_plan(new), GRAMMAR, Asker(_plan(new)))
    assert plan.primitive_sequence == new and asks == 2


def test_without_agreement_the_plan_with_fewest_unseen_transitions_wins():
    worse = _plan(["close gripper", "lift upward", "open gripper"])  # two unseen
    one_off = _plan(PICK[1:])  # one unseen
    failed = VLMError("plan", "rejected after one repair attempt")
    plan, asks = checked_plan(worse, GRAMMAR, Asker(failed, one_off))
    assert plan == one_off and asks == 3


def test_demo_grammar_reads_the_segmented_demos_behind_a_checkpoint(base_store):
    grammar = demo_grammar(base_store, "pick_place-primitives-policy")
    assert grammar is not None
    assert (START, "move gripper to the block") in grammar.transitions
    assert ("close gripper", "lift upward") in grammar.transitions
    assert grammar.unseen(["close gripper", "lift upward"]) == [
        (START, "close gripper"),
        ("lift upward", END),
    ]


def test_a_trial_module_stays_light():
    """run_trial imports the grammar check; reading demos (segmentation: torch, LeRobot) waits
    until a grammar is built, so importing a trial does not cost seconds."""
    import subprocess
    import sys

    code = (
        "import sys, insight.acquisition.trial; "
        "print(sorted(m for m in ('torch', 'lerobot') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
