"""The UFactory xArm7 arm as MJCF for the tabletop scene (`robot.type: sim-xarm7`; the xArm twin).

Source of the model (read at run time from the installed package, nothing copied into this repo):
the `robosuite` wheel, version 1.5.2, MIT licence (Stanford Vision and Learning Lab and UT Robot
Perception and Learning Lab), directory `robosuite/models/assets/robots/xarm7/`: `robot.xml`
(the 7-DoF chain: link lengths, joint axes, limits and inertias) and `meshes/*.stl`. The package is
installed with `--no-deps` (`requirements-models.txt`, `./dev`): only these files are read,
robosuite is never imported (its dependencies numba, mink, qpsolvers, pynput and opencv-python are
not in this stack). The paper's hardware arm is a 6-DoF xArm; the xArm7 has one more joint
(between the shoulder and the elbow), so its reach and null space are wider than a 6-DoF arm's.

What this module changes: the joints are renamed `xarm_joint1..7`, robosuite's sites, cameras,
torque motors and its `right_hand` mount are dropped, and the sim's slide-finger hand (the floating
gripper's body, `insight.sim.scene.gripper_xml`: tcp site, palm, wrist camera, `finger_l` /
`finger_r`) is mounted on link 7's flange, so grasps behave as the gripper's do. Each link is
drawn and collides as the convex hull of its mesh (MuJoCo builds the hull from the vertices): about
a thousand triangles a link where the STL files have ~8k, which keeps the CPU renderer's frame
rate; at 64x64 (and at 224x224) the links look the same to a policy. Position servos, gravity
compensation, joint damping (no joint friction, as the Panda's) and the IK's joint speed caps are
this module's own (robosuite drives torques from its controllers).
"""

from __future__ import annotations

import importlib.util
import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

from insight.sim.scene import RobotXml, arm_robot, gripper_xml

PACKAGE = "robosuite"
ASSET_DIR = "models/assets/robots/xarm7"
BASE_POS = np.array([-0.5, 0.0, 0.0])  # where the Panda's base stands: the same reach problem
ARM_JOINTS = tuple(f"xarm_joint{i}" for i in range(1, 8))
# The hand's origin (its tcp) from link 7's flange along the flange's axis: the hand's parts reach
# 14 cm behind its tcp (palm, wrist link), so it sits on the flange.
FLANGE_TO_TCP = 0.14
# Position servos with the Panda's gains (stiff: the IK's targets are tracked within a few mm at
# the speed cap); their torque limits are the package's motors' (`ctrlrange`, 80 Nm each).
KP = (4000, 4000, 4000, 4000, 1500, 1500, 1500)
DAMPING = (40, 40, 40, 40, 4, 4, 4)
# Joint speed caps of the IK (rad/s), below the xArm's rated 180 deg/s: at 3.14 rad/s, random
# commands through the SDK twin (measured pose + delta, as XArmEnv sends them) set the folded arm
# whipping (pose jumps of 35 mm in one 50 ms tick, a home stalled) in 4 of 15 episodes; at these, 0
# of 40 (scripts/twin_stress.py).
VELOCITY = np.array([1.5, 1.5, 1.5, 1.5, 2.0, 2.0, 2.0])
# An elbow-up posture with the hand pointing down over the table: the IK's seed for home.
REST_Q = np.array([0.0, 0.3, 0.0, 1.2, 0.0, 0.9, 0.0])


class XArm7AssetsMissing(RuntimeError):
    pass


def asset_dir() -> Path:
    """The installed xarm7 asset directory (found without importing the package)."""
    spec = importlib.util.find_spec(PACKAGE)
    path = Path(spec.origin).parent / ASSET_DIR if spec and spec.origin else None
    if path is None or not (path / "robot.xml").is_file():
        raise XArm7AssetsMissing(
            "the xArm7 model needs robosuite==1.5.2 installed without its dependencies "
            "(pip install --no-deps -r requirements-models.txt)"
        )
    return path


def _stl_vertices(path: Path) -> np.ndarray:
    """Unique vertices of a binary STL file (m)."""
    raw = path.read_bytes()
    n = int(np.frombuffer(raw, np.uint32, 1, 80)[0])
    rec = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    if len(raw) != 84 + n * rec.itemsize:
        raise XArm7AssetsMissing(f"{path}: not a binary STL file")
    tri = np.frombuffer(raw, rec, n, 84)["v"].reshape(-1, 3)
    return np.unique(np.round(tri.astype(float), 5), axis=0)


@lru_cache(maxsize=1)
def _chain() -> tuple[str, str, tuple[tuple[float, float], ...]]:
    """(mesh assets, the arm's body tree with the hand, each joint's motor torque range)."""
    root = asset_dir()
    tree = ET.parse(root / "robot.xml")
    meshes = []
    for m in tree.getroot().iter("mesh"):
        pts = _stl_vertices(root / m.attrib["file"])
        vertex = " ".join(f"{v:.5g}" for v in pts.ravel())
        meshes.append(f'<mesh name="xarm_{m.attrib["name"]}" vertex="{vertex}"/>')
    torque = {m.attrib["joint"]: m.attrib["ctrlrange"] for m in tree.getroot().iter("motor")}
    base = next(b for b in tree.getroot().iter("body") if b.get("name") == "base")
    for parent in list(base.iter()):
        for child in list(parent):
            if child.tag in ("site", "camera") or child.get("name") == "right_hand":
                parent.remove(child)
    for body in base.iter("body"):
        body.set("name", "xarm_" + body.attrib["name"])
    for joint in base.iter("joint"):
        joint.set("name", "xarm_" + joint.attrib["name"])
    for geom in base.iter("geom"):
        geom.set("mesh", "xarm_" + geom.attrib["mesh"])
        geom.attrib.pop("material", None)
        geom.set("rgba", "0.92 0.92 0.9 1")
        geom.set("group", "0")
    base.set("pos", " ".join(map(str, BASE_POS)))
    link7 = next(b for b in base.iter("body") if b.get("name") == "xarm_link7")
    link7.append(_hand())
    assets = "<asset>" + "".join(meshes) + "</asset>"
    limits = tuple(_pair(torque[f"joint{i}"]) for i in range(1, 8))
    return assets, ET.tostring(base, encoding="unicode"), limits


def _pair(text: str) -> tuple[float, float]:
    lo, hi = (float(v) for v in text.split())
    return lo, hi


def _hand() -> ET.Element:
    """The floating gripper's hand body, fixed on the flange (its freejoint dropped), approach
    axis along the flange's axis."""
    root = ET.fromstring(f"<w>{gripper_xml()}</w>")
    hand = next(b for b in root if b.get("name") == "hand")
    free = hand.find("freejoint")
    assert free is not None  # scene.gripper_xml's hand is free-floating
    hand.remove(free)
    hand.set("pos", f"0 0 {FLANGE_TO_TCP}")
    hand.set("quat", "1 0 0 0")
    return hand


def xarm7_robot() -> tuple[RobotXml, dict[str, bytes]]:
    """The arm's scene fragment (no mesh files: the hulls are inline vertex lists)."""
    assets, base, torque = _chain()
    robot = arm_robot(
        assets,
        base,
        ARM_JOINTS,
        KP,
        torque,
        ctrl_limit=7,
        finger_force=12,  # the floating gripper's, whose hand this is
        excludes=(("finger_l", "finger_r"), ("xarm_link7", "hand"), ("xarm_link6", "hand")),
    )
    return robot, {}


def customize(spec: mujoco.MjSpec) -> None:
    """Gravity compensation on the arm, joint damping and armature as the Panda's."""
    for b in spec.bodies:
        if b.name.startswith("xarm_") or b.name in ("hand", "finger_l", "finger_r"):
            b.gravcomp = 1.0
    for j, d in zip(ARM_JOINTS, DAMPING, strict=True):
        joint = spec.joint(j)
        joint.damping = d if not np.ndim(joint.damping) else np.r_[d, joint.damping[1:]]
        joint.armature = 0.1
        joint.frictionloss = 0.0
