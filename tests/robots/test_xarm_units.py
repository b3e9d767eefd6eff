"""Unit conversion (mm/deg/pulses <-> SI) and the gripper-local rotation convention."""

from __future__ import annotations

import numpy as np
import pytest

from insight.robots.base import RobotEnv
from insight.robots.xarm import from_gripper_pulse, from_sdk_pose, to_gripper_pulse, to_sdk_pose
from insight.rotations import apply_local_delta, local_delta, matrix_to_rpy, rpy_to_matrix


def test_pose_roundtrip_and_scale():
    pos, rpy = from_sdk_pose([400.0, -20.0, 250.0, 180.0, 0.0, 90.0])
    np.testing.assert_allclose(pos, [0.4, -0.02, 0.25])
    np.testing.assert_allclose(rpy, [np.pi, 0.0, np.pi / 2])
    np.testing.assert_allclose(to_sdk_pose(pos, rpy), [400.0, -20.0, 250.0, 180.0, 0.0, 90.0])


def test_gripper_pulses():
    assert from_gripper_pulse(850) == 0.0 and from_gripper_pulse(0) == 1.0
    assert to_gripper_pulse(1.0) == 0.0 and to_gripper_pulse(0.0) == 850.0
    assert to_gripper_pulse(0.25) == pytest.approx(637.5)
    assert from_gripper_pulse(-10) == 1.0  # the gripper reports slightly below 0 when squeezing


@pytest.mark.parametrize("rpy", [(0.3, -0.4, 1.2), (np.pi, 0.0, 0.0), (-2.0, 0.7, -3.0)])
def test_rotation_helpers_roundtrip(rpy):
    np.testing.assert_allclose(
        rpy_to_matrix(matrix_to_rpy(rpy_to_matrix(rpy))), rpy_to_matrix(rpy), atol=1e-9
    )
    delta = np.array([0.05, -0.02, 0.1])
    np.testing.assert_allclose(local_delta(rpy, apply_local_delta(rpy, delta)), delta, atol=1e-9)


def test_env_reads_si_state(make_env, arm):
    arm.pose[:] = [420.0, 10.0, 200.0, 180.0, 0.0, 30.0]
    arm.gripper = 425.0
    with make_env() as env:
        assert isinstance(env, RobotEnv)
        obs = env.observe()
    np.testing.assert_allclose(obs.state, [0.42, 0.01, 0.2, np.pi, 0.0, np.pi / 6, 0.5], atol=1e-6)
    assert obs.state.dtype == np.float32
    assert set(obs.images) == {"scene", "wrist"} and obs.images["scene"].dtype == np.uint8
    assert arm.created_with == ("10.0.0.7", {"is_radian": False})


def test_step_sends_mm_and_degrees(make_env, arm):
    with make_env() as env:
        env.step(np.array([0.002, -0.001, 0.003, 0, 0, 0, 0], dtype=np.float32))
        cmd = [c for c in arm.calls if c[0] == "set_position"][-1][2]
    assert (cmd["x"], cmd["y"], cmd["z"]) == pytest.approx((402.0, -1.0, 253.0), abs=1e-4)
    assert (cmd["roll"], cmd["pitch"], cmd["yaw"]) == pytest.approx((180.0, 0.0, 0.0), abs=1e-6)
    assert cmd["speed"] == 100 and cmd["is_radian"] is False and cmd["wait"] is False


def test_rotation_delta_is_gripper_local(make_env, arm):
    """Gripper pointing down (roll 180): +drz about the gripper axis is -yaw in the base frame."""
    with make_env() as env:
        env.step(np.array([0, 0, 0, 0, 0, 0.02, 0], dtype=np.float32))
        cmd = [c for c in arm.calls if c[0] == "set_position"][-1][2]
    assert abs(abs(cmd["roll"]) - 180.0) < 1e-6
    assert cmd["yaw"] == pytest.approx(-np.rad2deg(0.02), abs=1e-6)


def test_gripper_command_in_pulses(make_env, arm):
    with make_env() as env:
        assert env.gripper_command is None  # nothing sent yet
        env.step(np.array([0, 0, 0, 0, 0, 0, 1.0], dtype=np.float32))
        env.step(np.array([0, 0, 0, 0, 0, 0, 0.5], dtype=np.float32))
        assert env.gripper_command == pytest.approx(0.5)  # what was sent, not what the fingers read
    sent = [c[1][0] for c in arm.calls if c[0] == "set_gripper_position"]
    assert sent == [0.0, 425.0]
