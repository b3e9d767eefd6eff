"""A gap holds the gripper command that was in force: fingers stopped on a block read about half
closed, and a gap must not read that as "open" and drop what the policy grasped."""

from __future__ import annotations

import numpy as np
import pytest

from insight.acquisition.controller import execute_gap
from insight.schemas import GapProposal
from insight.sim.tasks.registry import make_env


def _grasped(env, seed: int = 0):
    """Replay the scripted solution up to the end of "lift upward" (the sim is deterministic)."""
    from insight.sim.scripted import run_scripted

    roll = run_scripted(env, seed)
    lift = next(s for s in roll.segments if s.label == "lift upward")
    obs = env.reset(seed)
    for action in roll.actions[: lift.end_frame]:
        obs = env.step(action).observation
    return obs


@pytest.mark.parametrize("command", [1.0, 0.97, None])  # scripted, a policy's, none given (state)
def test_gap_keeps_a_grasp_whose_fingers_read_half_closed(command):
    env = make_env("flip", width=32, height=32)
    try:
        obs = _grasped(env)
        assert env.is_primitive_done("lift upward")
        state = float(obs.state[6])
        assert 0.1 < state < 0.9, state  # stopped on the block, not touching each other
        proposal = GapProposal(axis="dry", signed_magnitude_deg=float(np.degrees(env.gap_motion(
            "rotate the block upright").magnitude)))
        _, outcome, obs = execute_gap(env, "rotate the block upright", proposal, obs, limits=env.limits,
                                      gripper_command=command)
        assert outcome.ended_by == "magnitude"
        assert env.is_primitive_done("lift upward"), "the block fell out of the grasp"
        assert env.is_primitive_done("rotate the block upright")
        assert abs(float(obs.state[6]) - state) < 0.1
    finally:
        env.close()
