"""The xArm SDK twin: its SDK surface (units, codes, modes), XArmEnv running on it, and each
injected fault stopping the arm through XArmEnv's own failsafe."""

from __future__ import annotations

import json

import numpy as np
import pytest

from insight.robot_factory import make_robot
from insight.robots.base import GroundingSource, world_of
from insight.robots.cameras import CameraError
from insight.robots.config import load_robot_config
from insight.robots.xarm import SafetyError, XArmConfig, XArmError
from insight.sim.xarm_twin import Fault, TwinXArmEnv, XArmTwin

MOVE = np.array([0.004, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], dtype=np.float32)


@pytest.fixture(scope="module")
def twin_env():
    env = make_robot("xarm-twin", task="pick_place")
    yield env
    env.close()


def _twin(**cfg) -> XArmTwin:
    raw = load_robot_config("xarm-twin")
    raw.pop("twin")
    raw.update(cfg)
    return XArmTwin(XArmConfig.parse(raw))


def test_sdk_surface_units_modes_and_codes():
    twin = _twin()
    api = twin.api_factory("10.0.0.1", is_radian=False)
    assert twin.created_with == ("10.0.0.1", {"is_radian": False})
    code, pose = api.get_position(is_radian=False)
    assert code == 0 and len(pose) == 6
    np.testing.assert_allclose(pose[:3], [0.0, -50.0, 220.0], atol=0.5)  # mm
    assert abs(abs(pose[3]) - 180.0) < 0.5 and -180.0 < pose[3] <= 180.0  # degrees, as reported
    assert api.state == 4 and api.mode == 0
    assert api.set_position(x=0, y=0, z=200, roll=180, pitch=0, yaw=0, speed=100) == 9  # not ready
    assert api.motion_enable(enable=True) == 0 and api.set_mode(7) == 0
    assert api.mode == 0  # a mode takes effect on set_state(0)
    assert api.set_state(0) == 0 and api.mode == 7 and api.state == 2
    t0 = twin.time()
    assert api.set_position(x=50, y=-50, z=200, roll=180, pitch=0, yaw=0, speed=100, wait=True) == 0
    code, pose = api.get_position(is_radian=False)
    np.testing.assert_allclose(pose[:3], [50.0, -50.0, 200.0], atol=2.0)
    assert twin.time() - t0 >= np.hypot(50, 20) / 100  # blocking: it took the time at 100 mm/s
    assert api.set_gripper_position(400) == 103  # gripper not enabled
    assert api.set_gripper_enable(True) == 0 and api.set_gripper_position(0, wait=True) == 0
    assert api.get_gripper_position()[1] < 50  # pulses: closed
    api.warn_code = 11  # a warning fails nothing
    assert api.set_position(x=50, y=-50, z=210, roll=180, pitch=0, yaw=0, speed=100) == 0
    twin._fire(Fault(kind="error", code=31))
    assert api.state == 4 and api.error_code == 31
    assert api.get_position(is_radian=False)[0] == 0  # getters answer while the error stands
    assert api.set_position(x=50, y=-50, z=220, roll=180, pitch=0, yaw=0, speed=100) == 1
    assert api.set_state(0) == 1  # not before clean_error
    assert api.clean_error() == 0 and api.set_state(0) == 0
    api.disconnect()
    assert api.get_position(is_radian=False)[0] == -1 and api.set_state(4) == -1


def test_xarm_env_runs_on_the_twin(twin_env):
    env = twin_env
    assert isinstance(env, TwinXArmEnv) and not isinstance(env, GroundingSource)
    assert isinstance(world_of(env), GroundingSource)  # the scene, for the oracle's score only
    obs = env.reset(5)
    np.testing.assert_allclose(obs.state[:3], [0.0, -0.05, 0.22], atol=0.003)
    assert abs(obs.state[3] - np.pi) < 0.01  # the sim's roll range, not the controller's +-pi
    assert obs.images["scene"].shape == (64, 64, 3) and obs.images["scene"].dtype == np.uint8
    np.testing.assert_array_equal(obs.images["scene"], env.twin.sim.render()["scene"])  # RGB
    start = obs.state.copy()
    for _ in range(10):
        res = env.step(np.array([0.05, 0, 0, 0, 0, 0, 0], dtype=np.float32))
    assert res.clipped  # 5 cm per step asked, 15 mm (300 mm/s at 20 Hz) allowed
    moved = res.observation.state[0] - start[0]
    assert 0.10 < moved <= 0.15 + 0.005
    assert env.twin.time() > 1000.0 + 0.5  # simulated time: ten 50 ms ticks
    back = env.home()
    np.testing.assert_allclose(back.state[:3], [0.0, -0.05, 0.22], atol=0.005)


@pytest.mark.parametrize("seed", [10, 12, 13, 14])
def test_random_commands_never_set_the_arm_whipping(seed):
    """Wandering commands as an untrained policy sends them (measured pose + delta, every 50 ms):
    the arm follows within the speed caps, never jumps, stays in the box, and homes. Before the
    xArm7's joint speed caps these seeds ended in pose jumps, a stalled home or a TCP out of the
    box."""
    env = make_robot("xarm-twin", task="flip")
    rng = np.random.default_rng(seed)
    try:
        env.reset(seed)
        for k in range(100):
            if k % 10 == 0:
                a = rng.normal(0, 1, 7) * np.array([0.008, 0.008, 0.008, 0.05, 0.05, 0.05, 0])
                a[6] = float(rng.random() < 0.5)
                if rng.random() < 0.3:
                    a[:6] = 0
            env.step(a.astype(np.float32))  # a jump or leaving the box raises SafetyError
        back = env.home()
        np.testing.assert_allclose(back.state[:3], [0.0, -0.05, 0.22], atol=0.005)
    finally:
        env.close()


def test_read_only_check_moves_nothing():
    env = make_robot("xarm-twin", enable_motion=False)
    try:
        pos, _ = env.read_pose()
        np.testing.assert_allclose(pos, [0.0, -0.05, 0.22], atol=0.003)
        assert env.controller_status()["state"] == 4  # never enabled
        assert not {"set_mode", "set_state", "set_position", "motion_enable"} & set(
            env.twin.api.calls
        )
    finally:
        env.close()


FAULTS = {
    "error": (Fault(kind="error", code=31, after_moves=4), XArmError, "controller error 31"),
    "disconnect": (Fault(kind="disconnect", after_moves=4), XArmError, "code -1"),
    "camera_stop": (Fault(kind="camera_stop", camera="wrist", after_moves=4), CameraError, "wrist"),
    "pose_nan": (Fault(kind="pose_nan", after_moves=4), SafetyError, "non-finite"),
    "pose_jump": (
        Fault(kind="pose_jump", jump_mm=(0, 40, 0), after_moves=4),
        SafetyError,
        "jumped",
    ),
}


@pytest.mark.parametrize("kind", list(FAULTS))
def test_each_fault_stops_the_arm_and_disconnects(kind):
    fault, error, text = FAULTS[kind]
    env = make_robot("xarm-twin")
    twin = env.twin
    env.reset(1)
    twin.inject(fault)
    with pytest.raises(error, match=text):
        for _ in range(20):
            env.step(MOVE)
    assert twin.api.moves == 4  # it fired mid-run, and no command went out after it
    assert not env.connected and twin.api.calls[-1] == "disconnect"
    if kind != "disconnect":  # the stop reached the controller
        assert twin.api.calls[-2] == "set_state" and twin.api.state == 4
    pos = twin.tcp_pose()[0]
    twin.advance(1.0)  # a second later the arm has not gone anywhere
    drift = np.linalg.norm(twin.tcp_pose()[0] - pos)
    # at most the last commanded step (a dropped connection: the controller completes its target)
    assert drift < (0.0045 if kind == "disconnect" else 0.002), drift
    with pytest.raises(XArmError, match="connection was closed"):
        env.step(MOVE)  # and nothing more goes out


def test_a_hand_guide_jump_is_not_a_fault_in_teach_mode():
    env = make_robot({**load_robot_config("xarm-twin"), "twin": {"hand_guide_mm_s": [400, 0, 0]}})
    try:
        env.manual_mode()  # 400 mm/s is past the 300 mm/s cap: a hand may do it
        for _ in range(5):
            env.wait_tick()
            env.observe()
        env.hold_mode()
        assert env.read_pose()[0][0] > 0.05
    finally:
        env.close()


def test_cli_check_and_record_run_on_the_twin(tmp_path):
    from mcap.reader import make_reader
    from typer.testing import CliRunner

    from insight.cli.main import app
    from insight.robots.recorder import STATE_TOPIC

    runner = CliRunner()
    out = runner.invoke(app, ["robot", "check", "--config", "xarm-twin", "--out", str(tmp_path)])
    assert out.exit_code == 0, out.output
    assert "pose: x,y,z = [0.0, -50.0, 220.0] mm" in out.output and "TCP inside" in out.output
    assert (tmp_path / "scene.png").is_file() and (tmp_path / "wrist.png").is_file()
    args = ["robot", "record", "--task", "rehearse", "--seconds", "1", "--config", "xarm-twin"]
    out = runner.invoke(app, [*args, "--out", str(tmp_path / "demos")])
    assert out.exit_code == 0, out.output
    [path] = (tmp_path / "demos").glob("*.mcap")
    with open(path, "rb") as f:
        states = [
            json.loads(m.data)
            for _, c, m in make_reader(f).iter_messages()
            if c.topic == STATE_TOPIC
        ]
    assert len(states) == 20  # 1 s at 20 Hz
    xs = [s["ee_position"][0] for s in states]
    assert xs[-1] - xs[0] == pytest.approx(0.019, abs=0.004)  # the scripted hand: 20 mm/s in x
