"""Every command stays in the workspace box and under the speed/rotation caps, and is logged."""

from __future__ import annotations

import logging

import numpy as np
import pytest

from insight.robots.base import HomeBlocked
from insight.robots.xarm import SafetyError
from insight.rotations import local_delta

CAP_MM_PER_STEP = 100 / 20  # max_tcp_speed_mm_s / control_hz
ROT_DEG_PER_STEP = 45 / 20


def _moves(arm):
    return [c[2] for c in arm.calls if c[0] == "set_position"]


def test_translation_clipped_to_speed_cap_and_logged(make_env, arm, caplog):
    with make_env() as env, caplog.at_level(logging.WARNING):
        before = arm.pose.copy()
        res = env.step(np.array([0.05, 0.0, 0.0, 0, 0, 0, 0], dtype=np.float32))  # 1 m/s asked
    cmd = _moves(arm)[-1]
    assert cmd["x"] - before[0] == pytest.approx(CAP_MM_PER_STEP, abs=1e-3)
    assert res.clipped and any("translation" in r for r in res.info["clip_reasons"])
    assert "safety clip" in caplog.text


def test_rotation_clipped_per_step(make_env, arm):
    with make_env() as env:
        res = env.step(np.array([0, 0, 0, 0, 0, 1.0, 0], dtype=np.float32))
    assert abs(_moves(arm)[-1]["yaw"]) == pytest.approx(ROT_DEG_PER_STEP, abs=1e-4)
    assert res.clipped


def test_box_clip_at_the_wall(make_env, arm):
    arm.pose[:3] = [548.0, 0.0, 32.0]
    with make_env() as env:
        for _ in range(5):
            res = env.step(np.array([0.004, 0.0, -0.004, 0, 0, 0, 0], dtype=np.float32))
    xs = [m["x"] for m in _moves(arm)]
    zs = [m["z"] for m in _moves(arm)]
    assert max(xs) == pytest.approx(550.0) and min(zs) == pytest.approx(30.0)
    assert res.clipped and any("workspace box" in r for r in res.info["clip_reasons"])


def test_random_actions_never_leave_box_or_cap(make_env, arm):
    rng = np.random.default_rng(0)
    with make_env() as env:
        for _ in range(300):
            a = rng.normal(0, 0.05, 7) * rng.choice([0.1, 1, 10], 7)
            a[6] = rng.uniform(-1, 2)
            before = arm.pose[:3].copy()
            env.step(a.astype(np.float32))
            m = _moves(arm)[-1]
            target = np.array([m["x"], m["y"], m["z"]])
            assert np.all(target >= [250, -250, 30]) and np.all(target <= [550, 250, 350])
            assert np.linalg.norm(target - before) <= CAP_MM_PER_STEP + 1e-3
            assert m["speed"] <= 100
    grip = [c[1][0] for c in arm.calls if c[0] == "set_gripper_position"]
    assert min(grip) >= 0 and max(grip) <= 850


def _pose_steps(arm, start) -> tuple[np.ndarray, np.ndarray]:
    """Per-command translation (mm) and rotation (deg) from the pose before it (the fake tracks
    each target within a tick at these caps)."""
    poses = np.array(
        [start] + [[m[k] for k in ("x", "y", "z", "roll", "pitch", "yaw")] for m in _moves(arm)]
    )
    rot = [
        np.linalg.norm(local_delta(np.deg2rad(a[3:]), np.deg2rad(b[3:])))
        for a, b in zip(poses, poses[1:], strict=False)
    ]
    return np.linalg.norm(np.diff(poses[:, :3], axis=0), axis=1), np.rad2deg(rot)


def test_home_steps_at_the_caps_inside_box_and_opens_gripper(make_env, arm):
    start = [300, 100, 100, 180, 0, 60]
    arm.pose[:] = arm.target[:] = start
    arm.gripper = 0
    with make_env() as env:
        obs = env.home()
    names = arm.names()
    assert names.index("set_gripper_position") < names.index("set_position")  # release first
    moves = _moves(arm)
    rise = [m for m in moves if m["z"] < 249.99]
    assert rise and all(
        (m["x"], m["y"]) == (300, 100) for m in rise
    )  # straight up to the home height
    step_mm, step_deg = _pose_steps(arm, start)
    assert step_mm.max() <= CAP_MM_PER_STEP + 1e-6 and step_deg.max() <= ROT_DEG_PER_STEP + 1e-4
    assert all(m["speed"] == 100 and m["wait"] is False for m in moves)
    np.testing.assert_allclose(
        [moves[-1][k] for k in ("x", "y", "z", "roll", "pitch", "yaw")],
        [400, 0, 250, 180, 0, 0],
        atol=1e-4,
    )
    np.testing.assert_allclose(obs.state[:3], [0.4, 0.0, 0.25], atol=1e-6)
    assert obs.state[6] == pytest.approx(0.0)


def test_home_stops_when_the_rise_is_held_back(make_env, arm):
    """Caught under something, the arm must not go on sideways below the home height."""
    arm.pose[:] = [300, 100, 100, 180, 0, 20]
    arm.ceiling_mm = 160.0
    with make_env() as env, pytest.raises(HomeBlocked, match="z=0.160"):
        env.home()
    assert all(
        (m["x"], m["y"]) == (300, 100) for m in _moves(arm)
    )  # the rise, and nothing after it
    np.testing.assert_allclose(arm.pose[:2], [300, 100])


def test_step_from_the_tolerance_band_keeps_the_cap(make_env, arm):
    """Measured 4 mm outside on three axes (tracking overshoot): the step back stays under the
    cap."""
    arm.pose[:3] = [554, 254, 26]
    with make_env() as env:
        env.step(np.array([0.005, 0.005, -0.005, 0, 0, 0, 0], dtype=np.float32))
    m = _moves(arm)[-1]
    step = np.linalg.norm(np.array([m["x"], m["y"], m["z"]]) - [554, 254, 26])
    assert step <= CAP_MM_PER_STEP + 1e-3
    assert m["x"] < 554 and m["y"] < 254 and m["z"] > 26  # toward the box


@pytest.mark.parametrize("where", [0, 2, 5])
def test_nan_measured_pose_stops_the_arm(make_env, arm, where):
    arm.pose[where] = np.nan
    env = make_env()
    with pytest.raises(SafetyError, match="non-finite"):
        env.step(np.zeros(7, dtype=np.float32))
    assert "set_position" not in arm.names() and not arm.connected
    assert arm.calls[-2][0] == "set_state" and arm.calls[-2][1] == (4,)


def test_nan_pose_during_home_stops_the_arm(make_env, arm, clock):
    arm.pose[:] = [300, 100, 100, 180, 0, 20]
    clock.on_sleep = lambda n: arm.pose.__setitem__(1, np.nan) if n == 3 else None
    env = make_env()
    with pytest.raises(SafetyError, match="non-finite"):
        env.home()
    assert all(np.isfinite(list(m.values())[:6]).all() for m in _moves(arm)) and not arm.connected


def test_refuses_to_command_from_outside_box(make_env, arm):
    arm.pose[:3] = [700, 0, 250]
    env = make_env()
    with pytest.raises(SafetyError, match="outside workspace_mm"):
        env.step(np.zeros(7, dtype=np.float32))
    assert "set_position" not in arm.names() and not arm.connected


def test_a_target_microns_past_a_face_is_clipped(make_env, arm):
    """np.allclose's relative tolerance (5 um at 0.55 m) once let such a target through."""
    arm.pose[:3] = arm.target[:3] = [549.999, 0.0, 250.0]
    with make_env() as env:
        res = env.step(np.array([4e-6, 0, 0, 0, 0, 0, 0], dtype=np.float32))
    assert _moves(arm)[-1]["x"] <= 550.0 + 1e-6 and res.clipped


def test_home_from_far_outside_comes_into_the_box_at_the_cap(make_env, arm):
    start = [200, 100, 100, 180, 0, 0]  # 50 mm outside in x, below the home height
    arm.pose[:] = arm.target[:] = start
    with make_env() as env:
        env.home()
    step_mm, _ = _pose_steps(arm, start)
    assert step_mm.max() <= CAP_MM_PER_STEP + 1e-6
    np.testing.assert_allclose(arm.pose[:3], [400, 0, 250], atol=1e-3)
