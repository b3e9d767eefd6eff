"""SimEnv physics and interface: determinism, safety clipping, real grasps, frames, homing."""

from __future__ import annotations

import numpy as np
import pytest

from insight.robots.base import GroundingSource, HomeBlocked, RobotEnv
from insight.sim import make_env
from insight.sim.scene import HOME_POS
from insight.sim.scripted import _Driver
from insight.sim.tasks.scripts import SCRIPTS, Style


@pytest.fixture(scope="module")
def env():
    e = make_env("pick_place", cameras=())
    yield e
    e.close()


def test_protocols(env):
    assert isinstance(env, RobotEnv) and isinstance(env, GroundingSource)
    assert env.limits is not None and env.control_hz == 20


def test_reset_is_deterministic_per_seed(env):
    a = env.reset(11)
    pa = env.privileged()
    env.step(np.array([0.01, 0, 0, 0, 0, 0.05, 0.0]))
    b = env.reset(11)
    pb = env.privileged()
    assert np.array_equal(a.state, b.state)
    assert pa["objects"] == pb["objects"]
    env.reset(12)
    assert env.privileged()["objects"]["block"] != pa["objects"]["block"]


def test_huge_command_stays_in_workspace_box(env):
    env.reset(0)
    lo, hi = np.array(env.limits.box_min), np.array(env.limits.box_max)
    for _ in range(60):
        res = env.step(np.array([2.0, -2.0, 2.0, 0, 0, 0, 0]))
        assert res.clipped
    pos = env.tcp_pose()[0]
    assert np.all(pos >= lo - 0.005) and np.all(pos <= hi + 0.005)
    assert np.linalg.norm(pos - hi * [1, 0, 1] - lo * [0, 1, 0]) < 0.02  # pushed into the corner


def test_speed_cap_per_step(env):
    env.reset(0)
    before = env.tcp_pose()[0]
    env.step(np.array([0.0, 0.0, 1.0, 0, 0, 0, 0]))
    env.step(np.zeros(7))
    moved = np.linalg.norm(env.tcp_pose()[0] - before)
    cap = env.limits.max_speed_m_s / env.control_hz
    assert 0.5 * cap < moved <= cap + 1e-3


def test_rotation_is_in_gripper_frame(env):
    env.reset(0)
    yaw0 = env.observe().state[5]
    for _ in range(5):
        env.step(np.array([0, 0, 0, 0, 0, 0.05, 0]))
    for _ in range(5):
        env.step(np.zeros(7))
    # gripper z points down, so +drz in the gripper frame is a negative world yaw
    assert env.observe().state[5] - yaw0 == pytest.approx(-0.25, abs=0.03)


def test_fingers_hold_a_lifted_block(env):
    env.reset(3)
    drv = _Driver(env, None, np.random.default_rng(0), Style())
    for step in env.task.plan[:3]:  # reach, close, lift
        ((name, params),) = step.script.items()
        for wp in SCRIPTS[name](env, drv.rng, drv.style, **params):
            drv.follow(wp)
    assert env.privileged()["objects"]["block"]["pos"][2] > 0.07
    assert env.is_primitive_done("lift upward") and env.is_primitive_done("close gripper")
    for _ in range(20):  # hold still and shake sideways: real friction must keep it
        env.step(np.array([0.01, 0, 0, 0, 0, 0, 1.0]))
    for _ in range(20):
        env.step(np.array([-0.01, 0, 0, 0, 0, 0, 1.0]))
    block_z = env.privileged()["objects"]["block"]["pos"][2]
    tcp_z = env.tcp_pose()[0][2]
    assert block_z > 0.07 and abs(block_z - tcp_z) < 0.01
    for _ in range(15):  # and open: it falls to the table
        env.step(np.array([0, 0, 0, 0, 0, 0, 0.0]))
    assert env.privileged()["objects"]["block"]["pos"][2] < 0.03


def test_home_is_driven_not_teleported(env):
    env.reset(0)
    for _ in range(10):
        env.step(np.array([0.01, 0.01, -0.01, 0.05, 0, 0, 1.0]))
    t0 = env.data.time
    obs = env.home()
    assert env.data.time > t0 + 0.2
    assert np.linalg.norm(obs.state[:3] - HOME_POS) < 0.005
    assert obs.state[3] == pytest.approx(np.pi, abs=0.03) and obs.state[6] < 0.05


def test_home_releases_before_it_leaves():
    """After pulling a drawer open the hand still grips the handle: going home must not drag the
    drawer back in (it did: drawer_open retention scored 3/10 with every primitive done)."""
    from insight.sim.scripted import run_scripted

    e = make_env("drawer_open", width=32, height=32)
    try:
        roll = run_scripted(e, 3)
        e.reset(3)
        for action in roll.actions:
            e.step(action)
        assert e.is_success() and e.gripper_command == 1.0
        e.home()
        assert e.is_success(), f"drawer dragged to {e.joint_q('cabinet_slide'):.3f}"
        assert np.linalg.norm(e.tcp_pose()[0] - HOME_POS) < 0.005 and e.gripper_state() < 0.05
    finally:
        e.close()


def test_home_can_keep_holding_what_the_task_took():
    """Scoop ends with rocks in the closed hand: a retreat home that releases drops them back
    (scoop retention scored 0/15 with every primitive done). `release=False` keeps the grip."""
    from insight.sim.scripted import run_scripted
    from insight.sim.tasks.registry import load_task_spec

    assert load_task_spec("scoop").release_at_home is False
    assert load_task_spec("pick_place").release_at_home is True
    e = make_env("scoop", width=32, height=32)
    try:
        for release, kept in ((False, True), (True, False)):
            roll = run_scripted(e, 2)
            e.reset(2)
            for action in roll.actions:
                e.step(action)
            assert e.is_success() and e.gripper_command == 1.0
            e.home(release=release)
            assert e.is_success() is kept
            assert np.linalg.norm(e.tcp_pose()[0] - HOME_POS) < 0.005
            assert (e.gripper_command == 1.0) is not release
    finally:
        e.close()


def test_home_stops_when_fingers_are_hooked_under_the_bar():
    """A low push that runs the open hand under the handle bar hooks the fingers on it: the rise
    stalls at ~0.13 m and the old return home dragged the closed drawer 7 cm open (a learned push
    did the same on a fresh evaluation seed). Home must stop there instead."""
    e = make_env("drawer_close", width=32, height=32)
    try:
        e.reset(1)
        e.home()
        bar = e.site_pos("cabinet_handle")
        goal = np.array([bar[0] + 0.02, bar[1] - 0.10, 0.007])  # 10 cm in front of the bar, low
        for _ in range(80):
            e.step(np.concatenate([goal - e.tcp_pose()[0], np.zeros(4)]))
        for _ in range(26):  # the push runs the hand under the bar, closing the drawer
            e.step(np.array([0, 0.01, 0, 0, 0, 0, 0]))
        assert e.is_success()
        with pytest.raises(HomeBlocked, match="held back"):
            e.home()
        assert e.is_success(), f"drawer dragged to {e.joint_q('cabinet_slide'):.3f}"
        assert e.tcp_pose()[0][2] < HOME_POS[2] - 0.05
    finally:
        e.close()


def test_observation_has_two_cameras_and_no_privileged_state():
    e = make_env("pick_place", width=32, height=24)
    obs = e.reset(0)
    assert obs.state.shape == (7,) and obs.state.dtype == np.float32
    assert set(obs.images) == {"scene", "wrist"}
    for img in obs.images.values():
        assert img.shape == (24, 32, 3) and img.dtype == np.uint8 and img.std() > 1
    e.close()


def test_a_stiffer_finger_limit_holds_a_finger_pushed_past_its_range():
    """MuJoCo's default joint limit (as soft as the hand's weld) yields centimetres to a hard
    push; `finger_limit_solref` stiffens the fingers' limits (the drawer push spread them 1-5 cm
    past their 4 cm range)."""
    import mujoco

    from insight.sim.scene import FINGER_TRAVEL

    def past_range(**opts) -> float:
        env = make_env("pick_place", width=32, height=32, cameras=(), **opts)
        m, d = env.model, env.data
        dof = m.joint("finger_l").dofadr[0]
        for _ in range(400):  # 0.8 s of a 300 N push opening the finger, the actuator at open
            d.qfrc_applied[dof] = 300.0
            mujoco.mj_step(m, d)
        past = float(d.qpos[m.joint("finger_l").qposadr[0]]) - FINGER_TRAVEL
        env.close()
        return past

    soft, stiff = past_range(), past_range(finger_limit_solref=(0.002, 1.0))
    assert soft > 0.005 and stiff < soft / 5


def test_the_stiff_fingers_robot_preset_reaches_the_env_its_skill_runs_on():
    from insight.acquisition.skill import load_skill
    from insight.robot_factory import make_robot

    skill = load_skill("drawer_close-stiff-fingers")
    env = make_robot(skill.robot, task=skill.task)
    m = env.model
    assert [m.jnt_solref[m.joint(n).id].tolist() for n in ("finger_l", "finger_r")] == [
        [0.002, 1.0]
    ] * 2
    default = make_robot("sim", task="drawer_close")
    assert default.model.jnt_solref[m.joint("finger_l").id].tolist() == [
        0.02,
        1.0,
    ]  # MuJoCo's default, what every base was built with
    env.close()
    default.close()
