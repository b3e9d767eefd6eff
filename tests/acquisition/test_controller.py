"""The single-axis gap controller on the real sim: box clamping, speed cap, rotation frame."""

from __future__ import annotations

import numpy as np
import pytest

from insight.acquisition.controller import ControllerConfig, clamp_to_box, execute_gap
from insight.schemas import GapProposal


@pytest.fixture(scope="module")
def env():
    from insight.sim.tasks.registry import make_env

    e = make_env("flip")
    yield e
    e.close()


def test_two_metre_proposal_is_clamped_to_the_box(env, caplog):
    obs = env.reset(3)
    obs = env.home()
    p = GapProposal(axis="dz", signed_magnitude_m=2.0)
    mag, clamped = clamp_to_box(p, obs.state[:3], env.limits)
    assert clamped and mag < 2.0
    assert obs.state[2] + mag == pytest.approx(env.limits.box_max[2])
    episode, outcome, obs = execute_gap(env, "lift a lot", p, obs, limits=env.limits)
    assert outcome.clamped and outcome.requested == 2.0 and outcome.executed < 2.0
    z = np.array([s[2] for s in episode.states] + [obs.state[2]])
    assert z.max() <= env.limits.box_max[2] + 1e-3
    assert "outside" in caplog.text or "clamped" in caplog.text


def test_steps_respect_speed_cap_and_progress(env):
    obs = env.reset(4)
    obs = env.home()
    cfg = ControllerConfig(step_m=10.0)  # asks for far more than the cap allows
    p = GapProposal(axis="dx", signed_magnitude_m=-0.05)
    episode, outcome, obs = execute_gap(env, "push", p, obs, limits=env.limits, config=cfg)
    cap = env.limits.max_speed_m_s / env.control_hz
    steps = np.abs(np.stack(episode.actions)[:, 0])
    assert steps.max() <= cap + 1e-6
    assert np.sum(np.stack(episode.actions)[:, 0]) == pytest.approx(-0.05, abs=1e-4)
    prog = episode.progress[:, 0]
    assert prog[0] == 0.0 and prog[-1] < 1.0 and np.all(np.diff(prog) > 0)


def test_rotation_about_gripper_z_turns_yaw(env):
    obs = env.reset(5)
    obs = env.home()
    yaw0 = obs.state[5]
    p = GapProposal(axis="drz", signed_magnitude_deg=45.0)
    _, outcome, obs = execute_gap(env, "twist", p, obs, limits=env.limits)
    turned = np.degrees(np.angle(np.exp(1j * (obs.state[5] - yaw0))))
    assert abs(abs(turned) - 45.0) < 8.0, turned
    assert outcome.ended_by == "magnitude"


def test_completion_check_ends_early(env):
    obs = env.reset(6)
    obs = env.home()
    calls = {"n": 0}

    def check(_obs):
        calls["n"] += 1
        return calls["n"] >= 3

    p = GapProposal(axis="dy", signed_magnitude_m=0.1)
    episode, outcome, _ = execute_gap(
        env, "slide", p, obs, limits=env.limits, completion_check=check
    )
    assert outcome.ended_by == "completion_check" and len(episode) == 3
