"""Teach-mode recording writes the recorder's MCAP layout; `check` reads and moves nothing."""

from __future__ import annotations

import json
import os
import signal

import cv2
import numpy as np
import pytest
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from mcap.reader import make_reader

from insight.cli.robot import run_check
from insight.robots.recorder import (
    ACTION_TOPIC,
    METADATA_NAME,
    STATE_TOPIC,
    DemoRecorder,
    camera_topic,
)
from insight.robots.teach import demo_action, record_teach_demo

MOTION_CALLS = {
    "set_position",
    "set_mode",
    "set_state",
    "motion_enable",
    "set_gripper_position",
    "clean_error",
    "emergency_stop",
}


def _read(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        msgs: dict[str, list] = {}
        for _schema, channel, message in reader.iter_messages():
            msgs.setdefault(channel.topic, []).append(message)
    return meta, msgs


def test_record_teach_demo_until_ctrl_c(make_env, arm, clock, tmp_path):
    def tick(n):
        arm.hand_guide(
            [2.0, -1.0, 0.0, 0.0, 0.0, -1.0]
        )  # the operator pushes 2 mm/-1 mm/-1 deg per tick
        arm.gripper = max(0.0, arm.gripper - 85.0)
        if n == 12:
            os.kill(os.getpid(), signal.SIGINT)

    clock.on_sleep = tick
    path = tmp_path / "demo.mcap"
    with (
        make_env() as env,
        DemoRecorder(
            path,
            task="twist the cap",
            control_hz=20,
            metadata={"task_name": "twist", "robot": "xarm"},
        ) as rec,
    ):
        frames = record_teach_demo(env, rec)
        assert arm.mode == 7  # back under position control after teach mode
    assert frames == 13
    assert ("set_mode", (2,), {}) in arm.calls and "set_position" not in arm.names()
    assert arm.names()[-2:] == ["set_state", "disconnect"]

    meta, msgs = _read(path)
    assert meta[METADATA_NAME]["task"] == "twist the cap" and meta[METADATA_NAME]["robot"] == "xarm"
    assert float(meta[METADATA_NAME]["control_hz"]) == 20
    for topic in (STATE_TOPIC, ACTION_TOPIC, camera_topic("scene"), camera_topic("wrist")):
        assert len(msgs[topic]) == 13, topic
    states = [json.loads(m.data) for m in msgs[STATE_TOPIC]]
    actions = np.array([json.loads(m.data)["action"] for m in msgs[ACTION_TOPIC]])
    assert states[0]["ee_position"] == pytest.approx([0.4, 0.0, 0.25])
    assert states[1]["ee_position"] == pytest.approx([0.402, -0.001, 0.25])
    np.testing.assert_allclose(actions[:-1, :3], np.tile([0.002, -0.001, 0.0], (12, 1)), atol=1e-6)
    # yaw -1 deg in base frame with the gripper pointing down = +1 deg about the gripper's z
    np.testing.assert_allclose(actions[:-1, 5], np.deg2rad(1.0), atol=1e-5)
    np.testing.assert_allclose(actions[:-1, 6], [s["gripper"] for s in states[1:]], atol=1e-6)
    np.testing.assert_allclose(actions[-1, :6], 0.0, atol=1e-9)
    img = CompressedImage()
    img.ParseFromString(msgs[camera_topic("wrist")][0].data)
    decoded = cv2.imdecode(np.frombuffer(img.data, np.uint8), cv2.IMREAD_COLOR)
    assert img.format == "jpeg" and decoded.shape == (48, 64, 3)
    stamps = [m.log_time for m in msgs[STATE_TOPIC]]
    assert np.all(np.diff(stamps) == int(1e9 / 20))


def test_record_max_frames_without_signal(make_env, tmp_path):
    path = tmp_path / "d.mcap"
    with make_env() as env, DemoRecorder(path, task="t", control_hz=20) as rec:
        assert record_teach_demo(env, rec, max_frames=5) == 5
    assert len(_read(path)[1][STATE_TOPIC]) == 5


def test_demo_action_is_the_delta_between_samples():
    s0 = np.array([0.4, 0.0, 0.2, np.pi, 0.0, 0.0, 0.1], dtype=np.float32)
    s1 = np.array([0.41, 0.0, 0.19, np.pi, 0.0, 0.0, 0.7], dtype=np.float32)
    np.testing.assert_allclose(demo_action(s0, s1), [0.01, 0.0, -0.01, 0, 0, 0, 0.7], atol=1e-6)


def test_check_reports_and_moves_nothing(make_env, arm, tmp_path):
    arm.pose[:] = [600.0, 0.0, 250.0, 180.0, 0.0, 0.0]
    with make_env(enable_motion=False) as env:
        lines = run_check(env, tmp_path / "frames")
    text = "\n".join(lines)
    assert "[600.0, 0.0, 250.0] mm" in text and "OUTSIDE" in text
    assert "100.0 mm/s" in text and "45.0 deg/s" in text
    for name in ("scene", "wrist"):
        assert cv2.imread(str(tmp_path / "frames" / f"{name}.png")).shape == (48, 64, 3)
    assert not MOTION_CALLS & set(arm.names()), arm.names()
    assert arm.names()[-1] == "disconnect"


def test_read_only_env_refuses_motion(make_env, arm):
    with make_env(enable_motion=False) as env, pytest.raises(RuntimeError, match="read-only"):
        env.step(np.zeros(7, dtype=np.float32))
    assert "set_position" not in arm.names()
