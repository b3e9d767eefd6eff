"""`PandaEnv`: the tabletop with a Franka Panda arm in place of the floating gripper (`sim-panda`);
`XArm7Env`: the same with a UFactory xArm7 (`sim-xarm7`, the xArm twin's arm). What differs
between arms (model, joints, rest posture, servo gains, joint speed caps) is an `ArmModel`.

Same `RobotEnv` contract as `SimEnv` (it is one): EE-delta actions in the base frame, rotations in
the gripper frame, every command through `clip_action` (same box and caps), the same home routine
(release, rise, return; `HomeBlocked` when the rise is held back). Control: each 20 Hz action
moves a commanded TCP pose as in `SimEnv`; every 10 ms the interpolated pose, leashed to a few cm
of the measured TCP, goes through differential IK (`insight.sim.panda_ik`) to joint targets inside
the joint limits and speed limits, which stiff, torque-limited position servos track (gravity
compensated). The arm's links collide with the scene and with each other; a pose the arm cannot
reach is approached as closely as the joints allow. The wrist camera rides on the hand.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from insight.sim import panda_model, xarm7_model
from insight.sim.env import MOCAP_CHUNK, SimEnv
from insight.sim.panda_ik import DiffIK
from insight.sim.scene import HOME_POS, HOME_QUAT, TIMESTEP, RobotXml, build_mjcf

_HOME_Q: dict[tuple, np.ndarray] = {}  # (arm, pos, quat) -> joint solution, per process

JOINT_LEASH = 0.05  # rad a joint target may lead its joint (bounds the push of a blocked arm)


@dataclass(frozen=True)
class ArmModel:
    """What an arm brings to the scene: its MJCF fragment (+ mesh files), post-parse edits, the
    7 joints the IK drives, the IK's rest posture, servo gains (the lag fed forward) and joint
    speed limits."""

    name: str
    robot: Callable[[], tuple[RobotXml, dict[str, bytes]]]
    customize: Callable[[mujoco.MjSpec], None]
    joints: tuple[str, ...]
    rest_q: np.ndarray
    kp: tuple[float, ...]
    damping: tuple[float, ...]
    velocity: np.ndarray  # rad/s


PANDA = ArmModel(
    "panda",
    panda_model.panda_robot,
    panda_model.customize,
    panda_model.ARM_JOINTS,
    panda_model.REST_Q,
    panda_model.KP,
    panda_model.DAMPING,
    np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]),  # Franka's limits
)
XARM7 = ArmModel(
    "xarm7",
    xarm7_model.xarm7_robot,
    xarm7_model.customize,
    xarm7_model.ARM_JOINTS,
    xarm7_model.REST_Q,
    xarm7_model.KP,
    xarm7_model.DAMPING,
    xarm7_model.VELOCITY,
)


class PandaEnv(SimEnv):
    ARM = PANDA
    ROBOT_JOINT_PREFIXES = ("finger", "panda_joint")
    # a rotation faster than the joints can follow lags instead of being cut short at the
    # gripper's 0.3 rad (the joints' speed limits, not contact, hold it back)
    LEASH_RAD = 0.8

    def _make_model(self) -> mujoco.MjModel:
        robot, meshes = self.ARM.robot()
        xml = build_mjcf(self.parts, self.width, self.height, robot)
        spec = mujoco.MjSpec.from_string(xml, assets=meshes)
        self.ARM.customize(spec)
        return spec.compile()

    def _bind_robot(self) -> None:
        m = self.model
        self._hand = m.body("hand").id
        self._tcp = m.site("tcp").id
        self._finger_qadr = m.joint("finger_l").qposadr[0]
        self._arm_qadr = np.array([m.joint(j).qposadr[0] for j in self.ARM.joints])
        self._arm_dofadr = np.array([m.joint(j).dofadr[0] for j in self.ARM.joints])
        self._scratch = mujoco.MjData(m)
        self.ik = DiffIK(m, "tcp", self.ARM.joints, self.ARM.rest_q)
        # the null-space posture: home's
        self.ik.rest_q = self._solve(HOME_POS, HOME_QUAT, self.ARM.rest_q)
        self._cmd_pos, self._cmd_quat = HOME_POS.copy(), HOME_QUAT.copy()
        self._q_des = self.ik.rest_q.copy()
        self._lead = np.array(self.ARM.damping) / np.array(
            self.ARM.kp
        )  # s: a servo's lag behind a moving target

    def _solve(self, pos: np.ndarray, quat: np.ndarray, seed: np.ndarray) -> np.ndarray:
        key = (self.ARM.name, tuple(np.round(pos, 6)), tuple(np.round(quat, 6)))
        if key not in _HOME_Q:
            self._scratch.qpos[:] = self.model.qpos0
            _HOME_Q[key] = self.ik.solve(self._scratch, pos, quat, seed)
        return _HOME_Q[key].copy()

    # ------------------------------------------------------------ robot state
    def tcp_pose(self) -> tuple[np.ndarray, np.ndarray]:
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, self.data.site_xmat[self._tcp])
        return self.data.site_xpos[self._tcp].copy(), quat

    def joint_positions(self) -> np.ndarray:
        """The arm's 7 joint angles (rad)."""
        return self.data.qpos[self._arm_qadr].copy()

    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        r = self.model.jnt_range[[self.model.joint(j).id for j in self.ARM.joints]]
        return r[:, 0].copy(), r[:, 1].copy()

    # ------------------------------------------------------------ internals
    def _set_hand_pose(self, pos: np.ndarray, quat: np.ndarray) -> None:
        """Reset only: put the arm at the joint solution for this pose, at rest."""
        q = self._solve(np.asarray(pos, float), np.asarray(quat, float), self.ik.rest_q)
        self.data.qpos[self._arm_qadr] = q
        self.data.qvel[self._arm_dofadr] = 0.0
        self.data.ctrl[1:8] = q
        self._q_des = q.copy()
        self._cmd_pos, self._cmd_quat = np.array(pos, float), np.array(quat, float)
        self._target_pos, self._target_quat = np.array(pos, float), np.array(quat, float)

    def _command_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self._cmd_pos.copy(), self._cmd_quat.copy()

    def _drive(self, pos: np.ndarray, quat: np.ndarray) -> None:
        """One IK step from the joint targets (not the measured joints: servo lag must not feed
        back into the targets), then the servo targets with the joint damping's lag fed forward."""
        self._cmd_pos, self._cmd_quat = np.array(pos, float), np.array(quat, float)
        sc = self._scratch
        sc.qpos[self._arm_qadr] = self._q_des
        mujoco.mj_kinematics(self.model, sc)
        mujoco.mj_comPos(self.model, sc)
        dt = MOCAP_CHUNK * TIMESTEP
        dq = self.ik.step(sc, pos, quat) - self._q_des
        over = float(np.max(np.abs(dq) / (self.ARM.velocity * dt)))
        if over > 1.0:  # the joints' speed limits: the same path, slower
            dq /= over
        q = self.data.qpos[self._arm_qadr]
        q_des = np.clip(self._q_des + dq, q - JOINT_LEASH, q + JOINT_LEASH)  # blocked: no wind-up
        self.data.ctrl[1:8] = q_des + self._lead * (q_des - self._q_des) / dt
        self._q_des = q_des


class XArm7Env(PandaEnv):
    """The same tabletop and control with a UFactory xArm7 (`sim-xarm7`, the xArm twin's arm)."""

    ARM = XARM7
    ROBOT_JOINT_PREFIXES = ("finger", "xarm_joint")
