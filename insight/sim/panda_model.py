"""The Franka Panda arm as MJCF for the tabletop scene (`robot.type: sim-panda`).

Source of the model (loaded at run time from the installed package, nothing copied into this repo):
the `gymnasium-robotics` wheel, version 1.4.2 (pinned in requirements.lock and pyproject.toml),
directory `gymnasium_robotics/envs/assets/kitchen_franka/franka_assets/`: `assets.xml` (meshes and
default classes), `chain.xml` (the 7-DoF arm and the two fingers), `meshes/{visual,collision}/`.
Licence: the package is MIT (Farama Foundation); these files say they are modified from Vikash
Kumar's `franka` model, Apache License 2.0 (see `gymnasium_robotics/envs/assets/LICENSE.md`).
Kinematics and joint limits are Franka's (the file cites Franka's control-parameter constants);
that model's fingers are 1.75x longer than the stock hand's.

What this module changes, on the text it reads: names (`finger_l`/`finger_r` bodies and joints
as the floating gripper has them, `hand` for link 7, `panda_joint1..7`), the package's own
`<compiler>`, `<option>` and `<size>` lines (the scene sets those); after parsing (MjSpec): gravity
compensation on every arm body, the joints' damping, the finger joints' dynamics and pad friction
set to the floating gripper's (so grasps behave alike), a `tcp` site between the fingertips and
the `wrist` camera on the hand. The arm's servos and the finger actuator are this module's own.
"""

from __future__ import annotations

import importlib.util
import re
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

from insight.sim.scene import RobotXml, arm_robot

PACKAGE = "gymnasium_robotics"
ASSET_DIR = "envs/assets/kitchen_franka/franka_assets"
# The base stands on the table's far edge facing the scene camera (LIBERO's agent view faces the
# robot the same way): robot +x is world -y.
BASE_POS = np.array([-0.5, 0.0, 0.0])
BASE_EULER_Z = 0.0
ARM_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
# TCP in the link-7 frame: 5 mm short of the fingertips (as the floating gripper's), on the axis,
# axes as the hand's (x, y = finger travel, z = approach).
TCP_Z = 0.255
HAND_YAW = -np.pi / 4  # the hand sits on link 7 turned -45 deg about its axis
# Position servos: stiff enough that the IK's joint targets are tracked within a few mm at the speed
# cap; torque limits are Franka's (87 Nm joints 1-4, 12 Nm joints 5-7).
KP = (4000, 4000, 4000, 4000, 1500, 1500, 1500)
DAMPING = (40, 40, 40, 40, 4, 4, 4)
FORCE = (87, 87, 87, 87, 12, 12, 12)
# A folded, elbow-up posture with the hand pointing down: the IK's null-space pull and home seed.
REST_Q = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.0])


class PandaAssetsMissing(RuntimeError):
    pass


def asset_dir() -> Path:
    """The installed franka_assets directory (found without importing the package)."""
    spec = importlib.util.find_spec(PACKAGE)
    path = Path(spec.origin).parent / ASSET_DIR if spec and spec.origin else None
    if path is None or not (path / "chain.xml").is_file():
        raise PandaAssetsMissing(
            "robot sim-panda needs the Panda model from gymnasium-robotics==1.4.2 "
            "(pip install -r requirements.lock)"
        )
    return path


def _inner(path: Path) -> str:
    text = re.sub(r"<!--.*?-->", "", path.read_text(), flags=re.S)
    m = re.search(r"<mujocoinclude>(.*)</mujocoinclude>", text, re.S)
    if m is None:
        raise PandaAssetsMissing(f"{path}: not a <mujocoinclude> file")
    return m.group(1)


RENAMES = {
    "panda0_leftfinger": "finger_l",
    "panda0_rightfinger": "finger_r",
    "robot:panda0_finger_joint1": "finger_l",
    "robot:panda0_finger_joint2": "finger_r",
    "panda0_link7": "hand",
    **{f"robot:panda0_joint{i}": f"panda_joint{i}" for i in range(1, 8)},
}


@lru_cache(maxsize=1)
def _texts() -> tuple[str, str, tuple[tuple[str, bytes], ...]]:
    root = asset_dir()
    top = _inner(root / "assets.xml")
    top = re.sub(r"<(compiler|option|size)\b[^>]*/>", "", top)
    chain = _inner(root / "chain.xml")
    for old, new in RENAMES.items():
        chain = chain.replace(f'name="{old}"', f'name="{new}"')
    meshes = tuple(
        (str(f.relative_to(root / "meshes")), f.read_bytes())
        for f in sorted((root / "meshes").rglob("*.stl"))
    )
    return top, chain, meshes


def panda_robot() -> tuple[RobotXml, dict[str, bytes]]:
    """The arm's scene fragment and the mesh files it names (a MuJoCo VFS dict)."""
    top, chain, meshes = _texts()
    base = (
        f'<body name="panda_base" pos="{" ".join(map(str, BASE_POS))}" euler="0 0 {BASE_EULER_Z}">'
        f"{chain}</body>"
    )
    robot = arm_robot(
        top,
        base,
        ARM_JOINTS,
        KP,
        tuple((-f, f) for f in FORCE),
        ctrl_limit=10,
        finger_force=20,
        excludes=(("finger_l", "finger_r"), ("hand", "finger_l"), ("hand", "finger_r")),
    )
    return robot, dict(meshes)


def customize(spec: mujoco.MjSpec) -> None:
    """Edits after parsing: gravity compensation, damping, finger pads, tcp site, wrist camera."""
    arm = [
        "panda0_link0",
        *(f"panda0_link{i}" for i in range(1, 7)),
        "hand",
        "finger_l",
        "finger_r",
    ]
    for name in arm:
        spec.body(name).gravcomp = 1.0
    for j, d in zip(ARM_JOINTS, DAMPING, strict=True):
        _set_damping(spec.joint(j), d)
        spec.joint(j).armature = 0.1
    for f in ("finger_l", "finger_r"):
        _set_damping(spec.joint(f), 8.0)
        spec.joint(f).armature = 0.01
        for g in spec.body(f).geoms:
            if g.contype:  # the collision capsules/box (the mesh is visual only)
                g.friction = [1.5, 0.03, 0.001]
                g.condim = 4
                g.margin = 0.0
    _coarse_visuals(spec)
    spec.delete(spec.site("end_effector"))  # the package's marker sphere (drawn in the wrist view)
    hand = spec.body("hand")
    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, np.array([0.0, 0.0, 1.0]), HAND_YAW)
    hand.add_site(name="tcp", pos=[0, 0, TCP_Z], quat=quat, size=[0.003, 0, 0], rgba=[1, 0, 0, 0])
    # on the hand's side, 13 cm behind the tcp, looking along the approach axis (camera -z = +z
    # of the tcp frame: turned half a turn about x)
    cam = np.zeros(4)
    mujoco.mju_mulQuat(cam, quat, np.array([0.0, 1.0, 0.0, 0.0]))
    hand.add_camera(name="wrist", pos=_in_hand([0.06, 0.0, TCP_Z - 0.13]), quat=cam, fovy=75)


def _coarse_visuals(spec: mujoco.MjSpec) -> None:
    """Draw the arm with its collision meshes (a few hundred triangles a link) instead of the visual
    ones (~20k): the CPU renderer drew 48 steps/s of the arm scene with them, 357 without the arm.
    At 64x64 (and at 224x224) the links look the same to a policy."""
    for g in list(spec.geoms):
        if g.type == mujoco.mjtGeom.mjGEOM_MESH and not g.contype and not g.conaffinity:
            spec.delete(g)  # the visual-only meshes (class panda_viz)
    for m in list(spec.meshes):
        if m.name.endswith("_viz"):
            spec.delete(m)
    for g in spec.geoms:
        if g.type == mujoco.mjtGeom.mjGEOM_MESH and g.name == "" and g.group == 3:
            g.group = 0
            g.rgba = [0.92, 0.92, 0.9, 1.0]  # Franka white
        elif g.group == 3:  # the finger pads (capsules, box)
            g.group = 0
            g.rgba = [0.25, 0.25, 0.28, 1.0]


def _set_damping(joint, value: float) -> None:
    d = np.atleast_1d(np.array(joint.damping, float))  # an array in MuJoCo 4 (first entry: linear)
    d[0] = value
    joint.damping = d if np.ndim(joint.damping) else float(value)


def _in_hand(p_tcp_axes) -> list[float]:
    """A point in hand axes (link 7's turned by HAND_YAW about z) in link-7 coordinates."""
    c, s = np.cos(HAND_YAW), np.sin(HAND_YAW)
    x, y, z = p_tcp_axes
    return [c * x - s * y, s * x + c * y, z]
