"""A gap holds the gripper command that was in force: fingers stopped on a block read about half
closed, and a gap must not read that as "open" and drop what the policy grasped."""

from __future__ import annotations

import dataclasses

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


class _NoCommandYet:
    """A robot that has sent no gripper command (the state reading is all there is)."""

    gripper_command = None

    def __init__(self, env) -> None:
        self._env = env

    def __getattr__(self, name):
        return getattr(self._env, name)


def _rotate_upright(env, obs, run_on=None):
    proposal = GapProposal(
        axis="dry",
        signed_magnitude_deg=float(
            np.degrees(env.gap_motion("rotate the block upright").magnitude)
        ),
    )
    return execute_gap(run_on or env, "rotate the block upright", proposal, obs, limits=env.limits)


# scripted (1.0) and policy (0.97) commands are held as sent; with none sent yet, the fingers'
# reading decides, and a policy's grasp reads ~0.39 (measured on flip trials; the scripted one reads
# 0.59)
@pytest.mark.parametrize(
    "command, reads, held", [(1.0, None, 1.0), (0.97, None, 0.97), (None, 0.39, 1.0)]
)
def test_gap_keeps_a_grasp_whose_fingers_read_half_closed(command, reads, held):
    env = make_env("flip", width=32, height=32)
    try:
        obs = _grasped(env)
        assert env.is_primitive_done("lift upward")
        run_on = None
        if command is not None:  # one still step with this command: it is then the one in force
            obs = env.step(np.array([0, 0, 0, 0, 0, 0, command], dtype=np.float32)).observation
            assert env.gripper_command == pytest.approx(command)
        state = float(obs.state[6])
        assert 0.1 < state < 0.9, state  # stopped on the block, not touching each other
        if reads is not None:
            obs = dataclasses.replace(
                obs, state=np.concatenate([obs.state[:6], [reads]]).astype(np.float32)
            )
            run_on = _NoCommandYet(env)
        episode, outcome, obs = _rotate_upright(env, obs, run_on)
        assert outcome.ended_by == "magnitude"
        assert np.allclose(np.stack(episode.actions)[:, 6], held)
        assert env.is_primitive_done("lift upward"), "the block fell out of the grasp"
        assert env.is_primitive_done("rotate the block upright")
        assert abs(float(obs.state[6]) - state) < 0.1
    finally:
        env.close()
