"""The skill's completion check reaches the policy runner: with `confirms_progress` the runner
asks the VLM before learned progress may end a checked primitive, otherwise it never does."""

from __future__ import annotations

import numpy as np

from insight.acquisition.runtime import PolicyRunner, VlmCompletionCheck, completion_checks
from insight.acquisition.skill import CompletionCheckConfig
from insight.schemas.primitive import PrimitiveDone
from insight.sim.tasks.registry import make_env


class _Vlm:
    def __init__(self, answers: list[bool]) -> None:
        self.answers, self.asked = list(answers), 0

    def primitive_done(self, label, scene, wrist) -> PrimitiveDone:
        self.asked += 1
        return PrimitiveDone(done=self.answers.pop(0) if self.answers else True, reasoning="")


class _Policy:
    """Progress "done" from the first step, a small move every step."""

    def reset(self) -> None:
        pass

    def act(self, obs, label):
        return np.array([0.01, 0, 0, 0, 0, 0, 0], np.float32), 1.0


def _run(confirms: bool, vlm: _Vlm):
    cfg = CompletionCheckConfig(labels=["move"], confirms_progress=confirms)
    check = completion_checks(vlm, cfg)("move gripper to the block")
    assert isinstance(check, VlmCompletionCheck) and check.confirms_progress is confirms
    assert completion_checks(vlm, cfg)("lift upward") is None  # not a checked label
    env = make_env("pick_place", width=32, height=32)
    try:
        env.reset(0)
        return PolicyRunner(_Policy(), max_steps=30)(
            env, "move gripper to the block", env.observe(), check
        )[0]
    finally:
        env.close()


def test_without_confirmation_learned_progress_ends_at_once():
    vlm = _Vlm([False] * 10)
    out = _run(False, vlm)
    assert out.ended_by == "progress" and out.steps == 0 and vlm.asked == 0


def test_a_confirming_check_keeps_the_approach_going_while_it_says_not_done():
    """Asked when progress first reads done (step 0), then every `check_every` (5) steps; the
    voter's own first vote falls at step 10 (its warm-up) and says no: no, no, no, yes."""
    vlm = _Vlm([False, False, False, True])
    out = _run(True, vlm)
    assert out.ended_by == "progress" and out.steps == 10 and vlm.asked == 4


class _SlowPolicy(_Policy):
    """Never reads "done" itself: only the check (or the step limit) ends its primitive."""

    def act(self, obs, label):
        return np.array([0.005, 0, 0, 0, 0, 0, 0], np.float32), 0.1


def _keeping(keeps: bool, vlm: _Vlm, check_given: bool = True, max_steps: int = 40):
    cfg = CompletionCheckConfig(labels=["move"], keeps_checked=keeps)
    check = completion_checks(vlm, cfg)("move gripper to the block") if check_given else None
    env = make_env("pick_place", width=32, height=32)
    try:
        env.reset(0)
        runner = PolicyRunner(_SlowPolicy(), max_steps=max_steps, keeps_checked=keeps)
        return runner(env, "move gripper to the block", env.observe(), check)[0]
    finally:
        env.close()


def test_keeps_checked_returns_the_frames_of_a_run_the_vlm_ended():
    out = _keeping(True, _Vlm([True] * 20))
    assert out.ended_by == "completion_check"
    ep = out.episode
    assert ep is not None and ep.known and ep.label == "move gripper to the block"
    assert len(ep) == out.steps == len(ep.images["scene"]) == len(ep.states)
    assert np.allclose(ep.actions[0], [0.005, 0, 0, 0, 0, 0, 0])
    assert ep.progress[0, 0] == 0 and ep.progress[-1, 0] < 1
    assert "episode" not in out.model_dump()  # frames never reach the trial's JSON record


def test_no_frames_without_the_setting_a_vlm_check_or_the_vlms_word():
    assert _keeping(False, _Vlm([True] * 20)).episode is None
    assert _keeping(True, _Vlm([True] * 20), check_given=False).episode is None
    never = _keeping(True, _Vlm([False] * 40), max_steps=20)  # the VLM never said done
    assert never.ended_by == "step_limit" and never.episode is None
