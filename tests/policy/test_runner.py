"""How a primitive run ends: a rotation in place is motion, not a stall."""

from __future__ import annotations

import numpy as np

from insight.policy.runner import run_primitive
from insight.sim.tasks.registry import make_env


class _Constant:
    """Stands in for a loaded policy: the same action, progress 0, every step."""

    def __init__(self, action) -> None:
        self.action = np.asarray(action, dtype=np.float32)

    def reset(self) -> None:
        pass

    def act(self, obs, label):
        return self.action, 0.0


def test_turning_in_place_is_not_a_stall_but_standing_still_is():
    env = make_env("flip", width=32, height=32)
    try:
        env.reset(0)
        turn = run_primitive(_Constant([0, 0, 0, 0, 0.05, 0, 0]), env, "rotate", max_steps=25)
        assert turn.outcome.ended_by == "step_limit" and turn.outcome.steps == 25
        hold = run_primitive(_Constant(np.zeros(7)), env, "hold", max_steps=25)
        assert (
            hold.outcome.ended_by == "stall" and hold.outcome.steps < 25
        )  # 10 still steps, once settled
    finally:
        env.close()


class _SaysDone(_Constant):
    """A policy whose progress head reads "done" from the first step (an OOD approach)."""

    def act(self, obs, label):
        return self.action, 1.0


def test_a_confirming_check_lets_a_premature_progress_end_run_on():
    env = make_env("pick_place", width=32, height=32)
    try:
        env.reset(0)
        policy = _SaysDone([0.01, 0, 0, 0, 0, 0, 0])
        alone = run_primitive(policy, env, "move", max_steps=30)
        assert alone.outcome.ended_by == "progress" and alone.outcome.steps == 0
        asked = []

        def agrees(obs) -> bool:
            asked.append(obs.state[0])
            return len(asked) > 4

        confirmed = run_primitive(policy, env, "move", max_steps=30, confirm_progress=agrees)
        assert confirmed.outcome.ended_by == "progress" and confirmed.outcome.steps == 4
        assert asked[-1] > asked[0] + 0.03  # it ran on, moving, while the check disagreed
    finally:
        env.close()


def test_a_primitive_locked_to_its_axes_moves_on_those_only():
    """An acquired gap runs on the axis its single-axis episodes moved (`axes`): whatever small
    translation the policy adds to a learned twist (a hand creeping up lifted the bottle by its
    cap) is not commanded; the gripper command always passes."""
    env = make_env("flip", width=32, height=32)
    try:
        env.reset(0)
        policy = _Constant([0.004, -0.003, 0.005, 0.02, 0.01, 0.05, 1.0])
        free = run_primitive(policy, env, "twist", max_steps=5)
        assert (free.actions[:, :6] != 0).all()
        env.reset(0)
        locked = run_primitive(policy, env, "twist", max_steps=5, axes=(5,))
        assert np.allclose(locked.actions[:, :5], 0) and np.allclose(locked.actions[:, 5], 0.05)
        assert np.allclose(locked.actions[:, 6], 1.0)
        assert np.allclose(locked.states[-1][:3], locked.states[0][:3], atol=2e-3)  # no drift
    finally:
        env.close()
