"""Assemble the tabletop MJCF: table, lights, cameras, a robot (by default the mocap-welded
gripper; the Panda arm is insight/sim/panda_model.py) and task objects.

Physics settings follow what was measured to grasp reliably here (docs: shared/notes/platform.md):
elliptic cones with impratio 10, implicitfast, a soft weld from a mocap body to a free hand,
coupled fingers driven by one force-limited position actuator. Shadows and offscreen
multisampling are off because the CPU renderer is otherwise far too slow.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from insight.sim.objects import ObjectPart


def look_at_xyaxes(pos: np.ndarray, target: np.ndarray) -> str:
    """MJCF `xyaxes` for a camera at `pos` looking at `target` with world z up."""
    fwd = np.asarray(target, float) - np.asarray(pos, float)
    fwd /= np.linalg.norm(fwd)
    x = np.cross(fwd, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(x, fwd)
    return " ".join(f"{v:.5f}" for v in (*x, *y))


TIMESTEP = 0.002
FINGER_TRAVEL = 0.04  # m per finger, fully open
HOME_POS = np.array([0.0, -0.05, 0.22])
HOME_QUAT = np.array(
    [0.0, 1.0, 0.0, 0.0]
)  # gripper z (approach axis) points down, y along -world y
# Front, elevated, framing the workspace: at 64x64 a target patch spans ~4x3 pixels (it was ~3x1
# from the previous low side view, and pick-and-place failures were transports heading the wrong
# way).
SCENE_CAM_POS = np.array([0.0, -0.42, 0.52])
SCENE_CAM_TARGET = np.array([0.0, -0.03, 0.0])


def _f(v) -> str:
    return " ".join(f"{float(x):.6g}" for x in np.atleast_1d(v))


def gripper_xml() -> str:
    """Hand body whose frame is the tool centre point (between the fingertips); local z =
    approach."""
    fl = FINGER_TRAVEL
    return f"""
<body name="mocap" mocap="true" pos="{_f(HOME_POS)}" quat="{_f(HOME_QUAT)}"/>
<body name="hand" pos="{_f(HOME_POS)}" quat="{_f(HOME_QUAT)}" gravcomp="1">
  <freejoint name="hand_free"/>
  <site name="tcp" size="0.003" rgba="1 0 0 0"/>
  <geom name="palm" type="box" size="0.02 0.06 0.012" pos="0 0 -0.067" mass="0.4" \
rgba="0.25 0.25 0.3 1"/>
  <geom name="wrist_link" type="cylinder" size="0.025 0.03" pos="0 0 -0.11" mass="0.1" \
rgba="0.3 0.3 0.35 1"/>
  <camera name="wrist" pos="0.035 0 -0.075" quat="0 1 0 0" fovy="75"/>
  <body name="finger_l" gravcomp="1">
    <joint name="finger_l" type="slide" axis="0 1 0" range="0 {fl}" damping="8" armature="0.01"/>
    <geom name="finger_l_geom" type="box" size="0.016 0.006 0.03" pos="0 0.006 -0.025" mass="0.03"
          friction="1.5 0.03 0.001" condim="4" rgba="0.8 0.8 0.85 1"/>
  </body>
  <body name="finger_r" gravcomp="1">
    <joint name="finger_r" type="slide" axis="0 -1 0" range="0 {fl}" damping="8" armature="0.01"/>
    <geom name="finger_r_geom" type="box" size="0.016 0.006 0.03" pos="0 -0.006 -0.025" mass="0.03"
          friction="1.5 0.03 0.001" condim="4" rgba="0.8 0.8 0.85 1"/>
  </body>
</body>"""


@dataclass(frozen=True)
class RobotXml:
    """The robot's share of the scene MJCF: top-level sections (`<asset>`, `<default>`), worldbody
    bodies, equalities, actuators and contact excludes. Fingers are bodies and slide joints named
    `finger_l` / `finger_r` (0 = closed, FINGER_TRAVEL = open) whatever the robot."""

    top: str
    body: str
    equality: str
    actuator: str
    excludes: tuple[tuple[str, str], ...] = ()


def gripper_robot() -> RobotXml:
    """The floating mocap gripper (`robot.type: sim` / `sim-gripper`)."""
    return RobotXml(
        top="",
        body=gripper_xml(),
        equality=(
            '<weld name="hand_weld" body1="mocap" body2="hand" solref="0.02 1" '
            'relpose="0 0 0 1 0 0 0"/>\n'
            '<joint name="finger_couple" joint1="finger_r" joint2="finger_l" polycoef="0 1 0 0 0"/>'
        ),
        actuator=(
            f'<position name="fingers" joint="finger_l" kp="1000" ctrlrange="0 {FINGER_TRAVEL}" '
            'forcerange="-12 12"/>'
        ),
        excludes=(("finger_l", "finger_r"),),
    )


def arm_robot(
    top: str,
    body: str,
    joints: tuple[str, ...],
    kp: tuple[float, ...],
    force: tuple[tuple[float, float], ...],
    ctrl_limit: float,
    finger_force: float,
    excludes: tuple[tuple[str, str], ...],
) -> RobotXml:
    """An arm's share of the scene: its bodies (ending in the fingers `finger_l`/`finger_r`), the
    coupled fingers' actuator first (the env drives ctrl[0] as the gripper, ctrl[1:8] as the arm),
    then one torque-limited position servo per joint."""
    servos = "\n".join(
        f'<position name="{j}" joint="{j}" kp="{k}" forcerange="{lo:g} {hi:g}" '
        f'ctrlrange="{-ctrl_limit:g} {ctrl_limit:g}"/>'
        for j, k, (lo, hi) in zip(joints, kp, force, strict=True)
    )
    return RobotXml(
        top=top,
        body=body,
        equality=(
            '<joint name="finger_couple" joint1="finger_r" joint2="finger_l" polycoef="0 1 0 0 0"/>'
        ),
        actuator=(
            f'<position name="fingers" joint="finger_l" kp="1000" ctrlrange="0 {FINGER_TRAVEL}" '
            f'forcerange="{-finger_force:g} {finger_force:g}"/>\n{servos}'
        ),
        excludes=excludes,
    )


def build_mjcf(
    parts: dict[str, ObjectPart], width: int, height: int, robot: RobotXml | None = None
) -> str:
    robot = robot or gripper_robot()
    objects = "\n".join(p.xml for p in parts.values())
    excludes = list(robot.excludes) + [e for p in parts.values() for e in p.excludes]
    exclude_xml = "\n".join(f'<exclude body1="{a}" body2="{b}"/>' for a, b in excludes)
    pairs = "\n".join(p.pairs for p in parts.values() if p.pairs)
    equalities = "\n".join(p.equalities for p in parts.values() if p.equalities)
    return f"""
<mujoco model="insight_tabletop">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{TIMESTEP}" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <visual>
    <quality shadowsize="0" offsamples="0"/>
    <global offwidth="{max(width, 64)}" offheight="{max(height, 64)}"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5"/>
  </visual>
  <default>
    <geom friction="1 0.005 0.0001" solref="0.01 1"/>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.62 0.6 0.56" rgb2="0.58 0.56 0.52" \
width="64" height="64"/>
    <material name="table" texture="grid" texrepeat="6 6"/>
  </asset>
  {robot.top}
  <worldbody>
    <light name="sun" pos="0 0 1.5" dir="0 0 -1" directional="true" castshadow="false" \
diffuse="0.5 0.5 0.5"/>
    <geom name="table" type="box" size="0.5 0.5 0.02" pos="0 0 -0.02" material="table"/>
    <camera name="scene" pos="{_f(SCENE_CAM_POS)}" \
xyaxes="{look_at_xyaxes(SCENE_CAM_POS, SCENE_CAM_TARGET)}" fovy="50"/>
    {robot.body}
    {objects}
  </worldbody>
  <contact>
    {exclude_xml}
    {pairs}
  </contact>
  <equality>
    {robot.equality}
    {equalities}
  </equality>
  <actuator>
    {robot.actuator}
  </actuator>
</mujoco>"""
