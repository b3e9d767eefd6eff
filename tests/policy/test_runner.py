"""How a primitive run ends: a rotation in place is motion, not a stall."""

from __future__ import annotations

import numpy as np

from insight.policy.data import MotionEnvelope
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


def test_a_close_ends_once_the_fingers_rest_though_the_arm_drifts():
    """A learned close whose progress head never reads done and whose hand keeps pitching a
    little each step (above the stall's rotation speed) ran to its step limit and tipped the
    bottle it held; it ends once the fingers have closed and rest."""
    env = make_env("flip", width=32, height=32)
    try:
        drift_close = _Constant([0, 0, 0, 0, 0.012, 0, 1.0])  # 6e-3 rad/step: above stall_rot
        env.reset(0)
        close = run_primitive(drift_close, env, "close gripper", max_steps=60)
        assert close.outcome.ended_by == "gripper_settled" and close.outcome.steps < 30
        assert close.states[-1][6] > 0.9  # the fingers closed (on nothing) before it ended
        env.reset(0)
        off = run_primitive(drift_close, env, "close gripper", max_steps=60, gripper_travel=None)
        assert off.outcome.ended_by == "step_limit" and off.outcome.steps == 60
        env.reset(0)  # a gripper that does not move is no reason to end: the turn runs on
        turn = run_primitive(_Constant([0, 0, 0, 0, 0.012, 0, 0]), env, "rotate", max_steps=40)
        assert turn.outcome.ended_by == "step_limit"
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
    """An acquired gap runs on the axis its single-axis episodes moved (its `envelope`): whatever
    small translation the policy adds to a learned twist (a hand creeping up lifted the bottle by
    its cap) is not commanded; the gripper command always passes."""
    env = make_env("flip", width=32, height=32)
    try:
        env.reset(0)
        policy = _Constant([0.004, -0.003, 0.005, 0.02, 0.01, 0.05, 1.0])
        free = run_primitive(policy, env, "twist", max_steps=5)
        assert (free.actions[:, :6] != 0).all()
        env.reset(0)
        twist = MotionEnvelope(axes=(5,), low=(0.0,) * 6, high=(0, 0, 0, 0, 0, 1.0))
        locked = run_primitive(policy, env, "twist", max_steps=5, envelope=twist)
        assert np.allclose(locked.actions[:, :5], 0) and np.allclose(locked.actions[:, 5], 0.05)
        assert np.allclose(locked.actions[:, 6], 1.0)
        assert np.allclose(locked.states[-1][:3], locked.states[0][:3], atol=2e-3)  # no drift
        assert locked.outcome.ended_by == "step_limit"  # 0.25 rad of the episodes' 1.0
    finally:
        env.close()


def test_an_acquired_gap_ends_where_its_training_episodes_ended():
    """A policy that keeps turning (a learned pour tilt that asked for 263-276 deg where its
    episodes turned at most 165) stops at the envelope's end, the last step cut to land on it."""
    env = make_env("flip", width=32, height=32)
    try:
        env.reset(0)
        policy = _Constant([0.0, 0.0, 0.0, 0.0, 0.0, 0.05, 1.0])
        twist = MotionEnvelope(axes=(5,), low=(0.0,) * 6, high=(0, 0, 0, 0, 0, 0.12))
        run = run_primitive(policy, env, "twist", max_steps=50, envelope=twist)
        assert run.outcome.ended_by == "travel_limit" and run.outcome.steps == 3
        assert np.isclose(run.actions[:, 5].sum(), 0.12) and np.isclose(run.actions[-1, 5], 0.02)
        env.reset(0)
        free = run_primitive(policy, env, "twist", max_steps=50, envelope=twist.unbounded())
        assert free.outcome.ended_by != "travel_limit" and free.outcome.steps > 3
    finally:
        env.close()


def test_fingers_springing_open_do_not_end_an_acquired_gap():
    """A drawer push that began with the fingers squeezed half shut ended, by the gripper rest
    rule, once they had sprung open, short of closing the drawer; a gap ends by its own end."""
    env = make_env("flip", width=32, height=32)
    try:
        push = _Constant([0.0, 0.0, 0.0, 0.0, 0.0, 0.01, 0.0])  # turns on, fingers commanded open
        reach = MotionEnvelope(axes=(5,), low=(0.0,) * 6, high=(0, 0, 0, 0, 0, 0.3))
        ends = []
        for envelope in (reach, None):
            env.reset(0)
            run_primitive(_Constant([0.0] * 6 + [1.0]), env, "close gripper", max_steps=30)
            assert env.gripper_state() > 0.9
            ends.append(run_primitive(push, env, "push", max_steps=40, envelope=envelope).outcome)
        assert ends[0].ended_by == "travel_limit" and ends[0].steps == 30
        assert ends[1].ended_by == "gripper_settled"  # a known primitive: the rule applies
    finally:
        env.close()
