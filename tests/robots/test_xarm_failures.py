"""Failures end cleanly: motion stopped, then disconnected; errors name what went wrong."""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest

from insight.robots.cameras import CameraError
from insight.robots.xarm import XArmError
from tests.robots.fakes import FakeXArmAPI

MOVE = np.array([0.002, 0, 0, 0, 0, 0, 0], dtype=np.float32)


def _assert_stopped_then_disconnected(arm):
    names = arm.names()
    assert names[-2:] == ["set_state", "disconnect"], names[-4:]
    assert arm.calls[-2][1] == (4,) and not arm.connected


def test_sdk_error_mid_run_names_code_and_ends_cleanly(make_env, arm):
    arm.fail["set_position"] = (3, 1, 22)  # 3rd move: controller error 22 (self-collision)
    env = make_env()
    with pytest.raises(XArmError) as err:
        for _ in range(10):
            env.step(MOVE)
    msg = str(err.value)
    assert err.value.code == 1 and err.value.call == "set_position"
    assert "set_position" in msg and "code 1" in msg and "controller error 22" in msg
    assert "Self-Collision" in msg or "collision" in msg.lower()
    assert arm.names().count("set_position") == 3
    _assert_stopped_then_disconnected(arm)
    assert not env.connected


def test_getter_error_code_is_raised(make_env, arm):
    arm.fail["get_gripper_position"] = (1, 3, 0)
    with (
        make_env() as env,
        pytest.raises(XArmError, match=r"get_gripper_position returned code 3 \(reply timeout\)"),
    ):
        env.step(MOVE)
    _assert_stopped_then_disconnected(arm)


def test_ctrl_c_during_motion_sends_stop(make_env, arm, clock):
    previous = signal.getsignal(signal.SIGINT)  # SIG_IGN in a background job, else the default
    clock.on_sleep = lambda n: os.kill(os.getpid(), signal.SIGINT) if n == 3 else None
    steps = 0
    with pytest.raises(KeyboardInterrupt):
        with make_env() as env:
            for _ in range(10):
                env.step(MOVE)
                steps += 1
    assert steps == 2
    _assert_stopped_then_disconnected(arm)
    assert signal.getsignal(signal.SIGINT) == previous


def test_sigterm_is_handled_like_ctrl_c(make_env, arm, clock):
    previous = signal.getsignal(signal.SIGTERM)
    clock.on_sleep = lambda n: os.kill(os.getpid(), signal.SIGTERM) if n == 2 else None
    with pytest.raises(KeyboardInterrupt, match="SIGTERM"):
        with make_env() as env:
            for _ in range(10):
                env.step(MOVE)
    _assert_stopped_then_disconnected(arm)
    assert signal.getsignal(signal.SIGTERM) is previous


def test_interrupt_without_context_manager_still_stops(make_env, arm, clock):
    def interrupt(n):
        raise KeyboardInterrupt

    clock.on_sleep = interrupt
    env = make_env()
    with pytest.raises(KeyboardInterrupt):
        env.step(MOVE)
    _assert_stopped_then_disconnected(arm)


def test_failed_stop_falls_back_to_emergency_stop(make_env, arm):
    arm.fail["set_position"] = (1, -9, 0)
    arm.fail["set_state"] = (2, 9, 0)  # 1st set_state is enable at connect; 2nd is the stop
    with pytest.raises(XArmError, match="emergency stop"):
        make_env().step(MOVE)
    assert arm.names()[-2:] == ["emergency_stop", "disconnect"]


def test_missing_camera_fails_before_the_arm_is_touched(make_env, arm, cams):
    cams.missing = {"rtsp://cam/wrist"}
    with pytest.raises(CameraError, match=r"camera 'wrist'.*rtsp://cam/wrist"):
        make_env()
    assert arm.created_with is None and arm.calls == []
    assert all(c.released for c in cams.opened)


def test_unreachable_arm(make_env, clock, cams):
    dead = FakeXArmAPI(clock, connected=False)
    with pytest.raises(XArmError, match="no xArm reachable at 10.0.0.7"):
        make_env(api_factory=dead.factory)
    assert all(c.released for c in cams.opened)


def test_startup_clears_errors_and_enables(make_env, arm):
    arm.error_code = 31
    with make_env():
        names = arm.names()
        assert names.index("clean_error") < names.index("motion_enable") < names.index("set_state")
        assert arm.mode == 7 and arm.state in (0, 1, 2) and arm.error_code == 0


def test_sdk_constructor_failure_is_an_xarm_error(make_env, cams):
    def refuse(port, **kwargs):
        raise Exception("connect socket failed")  # what XArmAPI raises when nothing answers

    with pytest.raises(XArmError, match="no xArm reachable at 10.0.0.7: connect socket failed"):
        make_env(api_factory=refuse)
    assert all(c.released for c in cams.opened)
