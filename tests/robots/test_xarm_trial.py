"""The flywheel's trial executor runs unchanged on `robot.type: xarm` (against the fake arm)."""

from __future__ import annotations

import numpy as np

from insight.acquisition.trial import run_trial
from insight.robot_factory import make_robot
from insight.schemas import GapProposal, OracleVerdict, Plan


class StubVLM:
    def propose_gap(self, label, images, previous, failed=()):
        assert {img.shape for img in images} == {(48, 64, 3)}
        return GapProposal(axis="dx", signed_magnitude_m=0.05)

    def oracle(self, instruction, before, after):
        return OracleVerdict(completed=True, reasoning="stub")


def _known(*_args):
    raise AssertionError("no known primitives in this plan")


def _trial(config, arm, cams, clock):
    env = make_robot(
        config, api_factory=arm.factory, camera_factory=cams, clock=clock.time, sleep=clock.sleep
    )
    with env:
        return run_trial(
            env,
            StubVLM(),
            _known,
            instruction="push the drawer",
            vocabulary=set(),
            seed=0,
            plan=Plan(primitive_sequence=["push_drawer"]),
        )


def test_gap_trial_runs_on_xarm_within_limits(config, arm, cams, clock):
    out = _trial(config, arm, cams, clock)
    assert out.result.error is None and out.result.verdict.completed
    assert len(out.gap_episodes) == 1
    moves = [c[2] for c in arm.calls if c[0] == "set_position"]
    moves = moves[: int(np.argmax([m["x"] for m in moves])) + 4]  # the gap motion; home follows
    steps = np.diff([400.0] + [m["x"] for m in moves])
    # the controller sizes its steps from the 100 mm/s cap (< 5 mm per step at 20 Hz), so the
    # whole 50 mm is travelled without a clip: 11 steps + 3 settle steps
    assert len(moves) == 11 + 3 and np.all(steps <= 100 / 20 + 1e-3) and steps.max() > 4.5
    assert abs(moves[-1]["x"] - 450.0) < 0.5
    assert arm.names()[-2:] == ["set_state", "disconnect"]


def test_sdk_error_mid_trial_ends_it_cleanly_and_commits_nothing(config, arm, cams, clock):
    arm.fail["set_position"] = (6, 1, 22)
    out = _trial(config, arm, cams, clock)
    assert out.result.error.startswith("XArmError: xArm set_position returned code 1")
    assert out.gap_episodes == []
    assert arm.names()[-2:] == ["set_state", "disconnect"] and arm.calls[-2][1] == (4,)
