"""The reserved home step in a trial: the robot's own routine homes it mid-plan, the policy never
sees it, it needs no vocabulary entry, and a gap after it starts a new chain."""

from __future__ import annotations

import numpy as np
import pytest

from insight.acquisition.trial import ENDED_BY_HOME, KnownOutcome, run_trial
from insight.schemas import HOME_STEP, GapProposal, OracleVerdict, Plan
from insight.sim.scene import HOME_POS
from insight.sim.tasks.registry import make_env
from tests.acquisition.test_trial_vlm import Ungrounded

LIFT, MOVE = "lift upward", "move gripper to the block"


class Policy:
    """A known runner that drives the hand away from home (+x, +z) and records what it was given."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, np.ndarray]] = []  # label, the state it started from
        self.ended: list[np.ndarray] = []  # the state it left

    def __call__(self, env, label, obs, check):
        self.calls.append((label, obs.state.copy()))
        for _ in range(8):
            obs = env.step(np.array([0.01, 0.0, 0.005, 0.0, 0.0, 0.0, 1.0])).observation
        self.ended.append(obs.state.copy())
        return KnownOutcome(ended_by="progress", steps=8), obs


class Planner:
    """A VLM with a fixed plan and small +z gap proposals; records each proposal's `previous`."""

    def __init__(self, plan: Plan) -> None:
        self._plan = plan
        self.previous: dict[str, GapProposal | None] = {}

    def plan(self, instruction, vocabulary, images=(), context=""):
        return self._plan

    def propose_gap(self, label, images, previous=None, failed=()):
        self.previous[label] = previous
        return GapProposal(axis="dz", signed_magnitude_m=0.01, reasoning=label)

    def oracle(self, task, before, after):
        return OracleVerdict(completed=True)


@pytest.fixture(scope="module")
def env():
    e = make_env("pick_place", width=32, height=32)
    yield e
    e.close()


def test_a_home_step_homes_the_robot_mid_plan_and_never_reaches_the_policy(env):
    policy = Policy()
    plan = Plan(primitive_sequence=[MOVE, HOME_STEP, LIFT])
    r = run_trial(
        env, Planner(plan), policy, instruction="x", vocabulary={MOVE, LIFT}, seed=0
    ).result
    assert r.error is None
    assert [label for label, _ in policy.calls] == [MOVE, LIFT]  # never HOME_STEP
    before_home, after_home = policy.calls[0][1], policy.calls[1][1]
    assert np.linalg.norm(before_home[:3] - HOME_POS) < 0.01  # the trial starts at home
    assert (
        np.linalg.norm(policy.ended[0][:3] - HOME_POS) > 0.05
    )  # the first step left home, gripper shut
    assert policy.ended[0][6] > 0.5
    assert np.linalg.norm(after_home[:3] - HOME_POS) < 0.005  # the home step brought it back
    assert after_home[6] < 0.05  # fingers open
    home = r.primitives[1]
    assert (home.label, home.known, home.ended_by, home.proposal) == (
        HOME_STEP,
        True,
        ENDED_BY_HOME,
        None,
    )
    assert home.truth_done is True  # the sim's privileged check: at the home pose, fingers open


def test_the_home_step_needs_no_vocabulary_entry_even_in_evaluation(env):
    policy = Policy()
    plan = Plan(primitive_sequence=[HOME_STEP, LIFT])
    r = run_trial(
        env, Planner(plan), policy, instruction="x", vocabulary={LIFT}, seed=1, allow_gaps=False
    ).result
    assert r.error is None and [p.label for p in r.primitives] == [HOME_STEP, LIFT]
    policy = Policy()  # the base baseline prompts the policy with unknown steps, but not this one
    r = run_trial(
        env,
        Planner(plan),
        policy,
        instruction="x",
        vocabulary=set(),
        seed=1,
        unknown_on_policy=True,
        allow_gaps=False,
    ).result
    assert r.error is None and [label for label, _ in policy.calls] == [LIFT]


def test_a_gap_after_the_home_step_gets_no_previous_and_home_is_no_episode(env):
    plan = Plan(
        primitive_sequence=["gap a", "gap b", HOME_STEP, "gap c"],
        skill_gaps=["gap a", "gap b", "gap c"],
        requires_new_primitive=True,
    )
    vlm = Planner(plan)
    out = run_trial(
        Ungrounded(env), vlm, Policy(), instruction="x", vocabulary=set(), seed=2
    )  # no truth for gaps
    assert out.result.error is None
    assert vlm.previous["gap b"] is not None and vlm.previous["gap b"].reasoning == "gap a"
    assert vlm.previous["gap c"] is None  # the home step ends the chain, like a known primitive
    assert HOME_STEP not in vlm.previous  # never sent to the gap controller
    assert [e.label for e in out.gap_episodes] == ["gap a", "gap b", "gap c"]
    assert out.result.gap_attempts().keys() == {"gap a", "gap b", "gap c"}
