"""What a trial hands the VLM and takes from it: chained `previous`, failure-aware attempts,
plans with reworded labels, and evaluation judged by the oracle where there is no ground truth."""

from __future__ import annotations

import pytest

from insight.acquisition.evaluate import ORACLE, ORACLE_OPERATOR, TRUTH, evaluate
from insight.acquisition.trial import KnownOutcome, run_trial
from insight.schemas import GapAttempt, GapProposal, OracleVerdict, Plan, PrimitiveDone
from insight.sim.tasks.registry import load_task_spec, make_env
from insight.vlm import make_vlm

ROTATE = "rotate the block upright"


class Ungrounded:
    """The sim env seen as a real robot: no privileged GroundingSource methods."""

    _hidden = {
        "task_spec",
        "is_success",
        "is_primitive_done",
        "gap_motion",
        "success_margin",
        "primitive_margin",
    }

    def __init__(self, env) -> None:
        self._env = env

    def __getattr__(self, name):
        if name in self._hidden:
            raise AttributeError(name)
        return getattr(self._env, name)


class Recorder:
    """A VLM that answers a fixed plan with small +z gaps and records what it was asked."""

    def __init__(self, plan: Plan, oracle: bool = False) -> None:
        self._plan, self._oracle = plan, oracle
        self.proposals: list[tuple[str, GapProposal | None, list[GapAttempt]]] = []
        self.done_asked: list[str] = []
        self.looks_done: set[str] = set()

    def plan(self, instruction, vocabulary, images=(), context=""):
        return self._plan

    def propose_gap(self, label, images, previous=None, failed=()):
        self.proposals.append((label, previous, list(failed)))
        return GapProposal(axis="dz", signed_magnitude_m=0.01, reasoning=label)

    def primitive_done(self, label, scene, wrist):
        self.done_asked.append(label)
        return PrimitiveDone(done=label in self.looks_done)

    def oracle(self, task, before, after):
        return OracleVerdict(completed=self._oracle, reasoning="recorder")


def _idle(env, label, obs, check):
    return KnownOutcome(ended_by="progress", steps=0), obs


@pytest.fixture(scope="module")
def env():
    e = make_env("flip", width=32, height=32)
    yield e
    e.close()


def test_previous_reaches_only_the_next_gap_of_a_chain(env):
    plan = Plan(
        primitive_sequence=["gap a", "gap b", "lift upward", "gap c"],
        skill_gaps=["gap a", "gap b", "gap c"],
        requires_new_primitive=True,
    )
    vlm = Recorder(plan)
    out = run_trial(
        Ungrounded(env), vlm, _idle, instruction="x", vocabulary={"lift upward"}, seed=0
    )
    assert out.result.error is None
    (a, prev_a, _), (b, prev_b, _), (c, prev_c, _) = vlm.proposals
    assert prev_a is None and prev_b is not None and prev_b.reasoning == "gap a"
    assert prev_c is None  # a known primitive in between ends the chain
    assert vlm.done_asked == []  # no post-gap check unless failure-aware


def test_failure_aware_trial_shows_earlier_attempts_and_records_the_post_gap_check(env):
    plan = Plan(primitive_sequence=["gap a"], skill_gaps=["gap a"], requires_new_primitive=True)
    vlm = Recorder(plan)
    earlier = GapAttempt(
        axis="dx", signed_magnitude_m=0.05, looked_done=False, oracle_reasoning="not moved"
    )
    out = run_trial(
        Ungrounded(env),
        vlm,
        _idle,
        instruction="x",
        vocabulary=set(),
        seed=0,
        failed_attempts={"gap a": [earlier]},
    )
    assert vlm.proposals[0][2] == [earlier] and vlm.done_asked == ["gap a"]
    rec = out.result.primitives[0]
    assert rec.looked_done is False
    (attempt,) = out.result.gap_attempts()["gap a"]
    assert (attempt.axis, attempt.signed_magnitude_m, attempt.looked_done) == ("dz", 0.01, False)
    assert attempt.oracle_reasoning == "recorder"


def test_checked_gaps_keep_only_the_episodes_whose_step_looked_done(env):
    plan = Plan(
        primitive_sequence=["gap a", "gap b"],
        skill_gaps=["gap a", "gap b"],
        requires_new_primitive=True,
    )
    kw = dict(instruction="x", vocabulary=set(), seed=0)
    vlm = Recorder(plan, oracle=True)  # no step looks done
    out = run_trial(Ungrounded(env), vlm, _idle, checked_gaps=["gap b"], **kw)
    assert out.result.accepted and vlm.done_asked == ["gap b"]  # only the checked gap is asked
    assert [p.looked_done for p in out.result.primitives] == [None, False]
    assert [e.label for e in out.gap_episodes] == ["gap a"]  # the oracle cannot see gap b
    vlm = Recorder(plan, oracle=True)
    vlm.looks_done = {"gap b"}
    out = run_trial(Ungrounded(env), vlm, _idle, checked_gaps=["gap"], **kw)
    assert [e.label for e in out.gap_episodes] == ["gap b"]
    plain = run_trial(Ungrounded(env), Recorder(plan, oracle=True), _idle, **kw)
    assert [e.label for e in plain.gap_episodes] == ["gap a", "gap b"]


def test_a_plan_with_a_dropped_step_is_asked_again_with_the_doubt_in_its_context(env):
    from insight.acquisition.plan_grammar import PlanGrammar

    demo = ["move gripper to the block", "close gripper", "lift upward"]
    full = Plan(
        primitive_sequence=[*demo, "gap a"], skill_gaps=["gap a"], requires_new_primitive=True
    )

    class DropsFirst(Recorder):
        def plan(self, instruction, vocabulary, images=(), context=""):
            self.contexts = [*getattr(self, "contexts", []), context]
            return (
                full.model_copy(update={"primitive_sequence": full.primitive_sequence[1:]})
                if not context
                else full
            )

    ran: list[str] = []

    def known(env, label, obs, check):
        ran.append(label)
        return KnownOutcome(ended_by="progress", steps=0), obs

    vlm = DropsFirst(full, oracle=True)
    kw = dict(instruction="x", vocabulary=set(demo), seed=0)
    out = run_trial(
        Ungrounded(env), vlm, known, plan_grammar=PlanGrammar.of_sequences([demo]), **kw
    )
    assert out.result.plan == full and out.result.plan_asks == 3
    assert vlm.contexts[0] == "" and "close gripper" in vlm.contexts[1]
    assert ran == demo  # the approach the first plan left out ran
    ran.clear()
    vlm = DropsFirst(full, oracle=True)
    out = run_trial(Ungrounded(env), vlm, known, **kw)  # no grammar: the first plan stands
    assert out.result.plan_asks == 1 and ran == demo[1:]


def test_a_reworded_known_label_never_reaches_the_gap_controller(env):
    vocab = set(load_task_spec("pick_place").labels())
    vlm = make_vlm({"type": "sim", "sim": {"plan_reword_rate": 1.0}}, grounding=env)
    ran_known: list[str] = []

    def known(env, label, obs, check):
        ran_known.append(label)
        return KnownOutcome(ended_by="progress", steps=0), obs

    seen_gaps, errors = set(), 0
    for seed in range(6):
        r = run_trial(
            env, vlm, known, instruction=env.task_spec().instruction, vocabulary=vocab, seed=seed
        ).result
        errors += r.error is not None
        seen_gaps |= {p.label for p in r.primitives if not p.known}
        assert all(p.label in vocab for p in r.primitives if p.known)
    assert seen_gaps <= {ROTATE} and set(ran_known) <= vocab
    assert errors < 6  # some plans get through: cosmetic rewordings map back, synonyms are re-asked


def test_evaluation_without_ground_truth_is_judged_by_the_oracle(env):
    vocab = set(load_task_spec("pick_place").labels()) | {ROTATE}
    plan = Plan(primitive_sequence=["lift upward"], requires_new_primitive=False)
    yes = Recorder(plan, oracle=True)
    report = evaluate(
        Ungrounded(env), yes, _idle, task="flip", instruction="flip", vocabulary=vocab, seeds=[0, 1]
    )
    assert report.judged_by == ORACLE and report.successes == report.oracle_successes == 2
    assert report.funnel == []  # no per-primitive truth on a real robot

    class Doubter:  # a person at the robot who rejects every success
        def override_verdict(self, v):
            return OracleVerdict(completed=False, reasoning="operator: block still on its side")

    report = evaluate(
        Ungrounded(env),
        yes,
        _idle,
        task="flip",
        instruction="flip",
        vocabulary=vocab,
        seeds=[0],
        operator=Doubter(),
    )
    assert report.judged_by == ORACLE_OPERATOR and report.successes == 0

    grounded = evaluate(
        env, yes, _idle, task="flip", instruction="flip", vocabulary=vocab, seeds=[0]
    )
    assert (
        grounded.judged_by == TRUTH and grounded.successes == 0 and grounded.oracle_successes == 1
    )


def test_a_plan_the_vlm_cannot_give_fails_the_trial_not_the_flywheel(env):
    """A merged step re-asked and merged again: the trial is a failure with its cause, nothing
    raises."""
    vlm = make_vlm({"type": "sim", "sim": {"plan_merge_rate": 1.0}}, grounding=env)
    r = run_trial(
        env,
        vlm,
        _idle,
        instruction=env.task_spec().instruction,
        vocabulary=set(load_task_spec("pick_place").labels()),
        seed=0,
    ).result
    assert r.plan is None and not r.accepted and "repair attempts" in r.error
    assert r.failure_cause().startswith("error: VLMError")
