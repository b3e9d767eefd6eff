"""The sim's arms, the Franka Panda (`robot.type: sim-panda`) and the UFactory xArm7 (`sim-xarm7`,
the xArm twin's): the floating gripper's RobotEnv contract, each."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from insight import rotations
from insight.robot_factory import make_robot
from insight.robots.base import GroundingSource, HomeBlocked, RobotEnv
from insight.sim import make_env, xarm7_model
from insight.sim.panda_env import PandaEnv, XArm7Env
from insight.sim.scene import HOME_POS
from insight.sim.scripted import run_scripted


@pytest.fixture(scope="module", params=["panda", "xarm7"])
def env(request):
    e = make_env("pick_place", robot=request.param, width=32, height=32)
    yield e
    e.close()


def _settle(env, n=10):
    for _ in range(n):
        env.step(np.zeros(7))


def test_builds_with_the_contract(env):
    assert isinstance(env, PandaEnv)
    assert isinstance(env, RobotEnv) and isinstance(env, GroundingSource)
    obs = env.reset(0)
    assert obs.state.shape == (7,) and obs.state.dtype == np.float32
    assert np.linalg.norm(obs.state[:3] - HOME_POS) < 1e-3
    assert obs.state[3] == pytest.approx(np.pi, abs=0.01) and obs.state[6] < 0.05
    assert set(obs.images) == {"scene", "wrist"}
    assert all(img.shape == (32, 32, 3) for img in obs.images.values())
    assert not env.privileged()["joints"]  # the arm's joints are robot state, not task state


def test_ik_tracks_a_commanded_delta(env):
    env.reset(0)
    p0, q0 = env.tcp_pose()
    for _ in range(5):
        env.step(np.array([0.01, -0.005, -0.008, 0, 0, 0, 0]))
    _settle(env)
    p1, q1 = env.tcp_pose()
    assert np.allclose(p1 - p0, [0.05, -0.025, -0.04], atol=0.003)
    assert (
        np.linalg.norm(rotations.rotvec_from_quat(rotations.quat_mul(rotations.quat_conj(q0), q1)))
        < 0.02
    )
    for _ in range(5):  # a yaw in the gripper frame turns the hand about its approach axis
        env.step(np.array([0, 0, 0, 0, 0, 0.06, 0]))
    _settle(env)
    p2, q2 = env.tcp_pose()
    assert np.linalg.norm(p2 - p1) < 0.004
    rel = rotations.rotvec_from_quat(rotations.quat_mul(rotations.quat_conj(q1), q2))
    assert np.allclose(rel, [0, 0, 0.3], atol=0.02)


def test_speed_cap_and_box(env):
    env.reset(0)
    before = env.tcp_pose()[0]
    res = env.step(np.array([0.0, 0.0, 1.0, 0, 0, 0, 0]))
    assert res.clipped
    _settle(env, 3)
    cap = env.limits.max_speed_m_s / env.control_hz
    assert np.linalg.norm(env.tcp_pose()[0] - before) <= cap + 1e-3
    lo, hi = np.array(env.limits.box_min), np.array(env.limits.box_max)
    for _ in range(40):
        env.step(np.array([0, 0, 2.0, 0, 0, 0, 0]))
    pos = env.tcp_pose()[0]
    assert np.all(pos >= lo - 0.005) and np.all(pos <= hi + 0.005)
    assert pos[2] == pytest.approx(hi[2], abs=0.01)


def test_joint_limits_hold(env):
    """Spinning the hand about its axis for two turns and reaching past the arm's span both run
    into joint limits: the joints stop inside them."""
    lo, hi = env.joint_limits()
    env.reset(0)
    for _ in range(120):
        env.step(np.array([0, 0, 0, 0, 0, 0.12, 0]))
        q = env.joint_positions()
        assert np.all(q >= lo - 0.01) and np.all(q <= hi + 0.01)
    env.reset(0)
    for _ in range(80):
        env.step(np.array([0.015, -0.015, -0.01, 0, 0, 0, 0]))
        q = env.joint_positions()
        assert np.all(q >= lo - 0.01) and np.all(q <= hi + 0.01)


def test_scripted_pick_and_place_and_home(env):
    roll = run_scripted(env, 1)
    assert roll.success
    obs = env.home()
    assert np.linalg.norm(obs.state[:3] - HOME_POS) < 0.005 and obs.state[6] < 0.05
    assert env.is_success()  # the retreat left the block where it was placed


def test_home_raises_when_the_rise_is_held_back(env):
    """The floating gripper's hook under a drawer bar cannot happen here (the Panda's fingers
    reach 9 cm above the tcp, the bar is 5 cm up); a rise held back by a lowered box ceiling
    takes the same path and must stop the same way."""
    env.reset(0)
    for _ in range(30):
        env.step(np.array([0.0, 0.0, -0.01, 0, 0, 0, 0]))
    keep = env.limits
    env.limits = dataclasses.replace(keep, box_max=(*keep.box_max[:2], 0.12))
    try:
        with pytest.raises(HomeBlocked, match="held back"):
            env.home()
        assert env.tcp_pose()[0][2] < 0.125
    finally:
        env.limits = keep


@pytest.mark.parametrize("robot_type", ["sim-panda", "sim-xarm7"])
def test_camera_preset_224(robot_type):
    e = make_robot({"type": robot_type, "camera": "224x224"}, task="pick_place")
    try:
        assert {k: v.shape for k, v in e.observe().images.items()} == {
            "scene": (224, 224, 3),
            "wrist": (224, 224, 3),
        }
    finally:
        e.close()


@pytest.mark.parametrize(
    "cfg, match",
    [
        (
            {"type": "sim-pandas"},
            "robot.type must be one of sim, sim-gripper, sim-panda, sim-xarm7, xarm",
        ),
        ({"type": "sim-panda", "camera": "100x100"}, "robot camera must be one of 64x64, 224x224"),
        ({"type": "sim", "width": 96, "height": 96}, "camera size 96x96 is not a preset"),
    ],
)
def test_bad_config_is_one_line(cfg, match):
    with pytest.raises(ValueError, match=match) as err:
        make_robot(cfg)
    assert "\n" not in str(err.value)


def test_unknown_sim_robot():
    with pytest.raises(ValueError, match="sim robot must be one of gripper, panda"):
        make_env("pick_place", robot="ur5")


def test_xarm7_is_the_packaged_model():
    """Joint ranges and link count are robosuite's xArm7 file's; the hand is the sim's."""
    import xml.etree.ElementTree as ET

    e = make_env("pick_place", robot="xarm7", cameras=())
    try:
        assert type(e) is XArm7Env
        tree = ET.parse(xarm7_model.asset_dir() / "robot.xml")
        ranges = [[float(v) for v in j.get("range").split()] for j in tree.getroot().iter("joint")]
        lo, hi = e.joint_limits()
        np.testing.assert_allclose(np.c_[lo, hi], ranges)
        assert e.model.body("hand").parentid == e.model.body("xarm_link7").id
    finally:
        e.close()


def test_xarm7_without_its_package_is_one_line(monkeypatch):
    monkeypatch.setattr(xarm7_model.importlib.util, "find_spec", lambda name: None)
    with pytest.raises(xarm7_model.XArm7AssetsMissing, match="robosuite==1.5.2") as err:
        xarm7_model.asset_dir()
    assert "\n" not in str(err.value)
