"""Synthetic demos with known primitive boundaries, written as LeRobot datasets.

Images carry the frame index as a barcode (8 black/white bars) so a test can decode which
source frame a video frame shows, despite lossy re-encoding.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from insight.schemas import GripperEvent, MotionTag, PrimitiveSpec, TaskSpec

H = W = 64
BITS = 8
INSTRUCTION = "put the red block in the bowl"
SPEED = 0.006  # m per frame, 3x the default xy/z thresholds


@dataclass(frozen=True)
class Phase:
    label: str
    frames: int
    velocity: tuple[float, float, float, float, float, float] = (0, 0, 0, 0, 0, 0)
    gripper: float | None = None  # command from this phase on (None: unchanged)


@dataclass
class Demo:
    state: np.ndarray
    action: np.ndarray
    truth: list[tuple[str, int, int]] = field(default_factory=list)  # label, start, end

    @property
    def boundaries(self) -> list[int]:
        return [s for _, s, _ in self.truth[1:]]


def pick_place_spec() -> TaskSpec:
    z, xy = MotionTag.Z, MotionTag.XY
    return TaskSpec(
        name="synthetic_pick_place",
        instruction=INSTRUCTION,
        plan=[
            PrimitiveSpec(label="move gripper to the red block", dominant_axis=xy),
            PrimitiveSpec(label="lower gripper to the block", dominant_axis=z, direction=-1),
            PrimitiveSpec(label="close gripper", gripper_event=GripperEvent.CLOSE),
            PrimitiveSpec(label="lift upward", dominant_axis=z, direction=1),
            PrimitiveSpec(label="move gripper to the bowl", dominant_axis=xy),
            PrimitiveSpec(label="lower gripper", dominant_axis=z, direction=-1),
            PrimitiveSpec(label="open gripper", gripper_event=GripperEvent.OPEN),
        ],
    )


def pick_place_phases(
    rng: np.random.Generator, *, pause: bool = False, regrasp: bool = False
) -> list[Phase]:
    """approach in xy, descend -z, close, lift +z, move xy, lower, open (optionally with extras)."""

    def n(lo: int, hi: int) -> int:
        return int(rng.integers(lo, hi))

    ang = rng.uniform(0, 2 * np.pi)
    vx, vy = SPEED * np.cos(ang), SPEED * np.sin(ang)
    phases = [
        Phase("move gripper to the red block", n(12, 25), (vx, vy, 0, 0, 0, 0)),
        Phase("lower gripper to the block", n(8, 15), (0, 0, -SPEED, 0, 0, 0)),
        Phase("close gripper", n(5, 9), gripper=1.0),
    ]
    if regrasp:
        phases += [
            Phase("open gripper", n(5, 8), gripper=0.0),
            Phase("move gripper to the red block", n(6, 10), (-vy, vx, 0, 0, 0, 0)),
            Phase("lower gripper to the block", n(5, 8), (0, 0, -SPEED, 0, 0, 0)),
            Phase("close gripper", n(5, 9), gripper=1.0),
        ]
    phases.append(Phase("lift upward", n(8, 15), (0, 0, SPEED, 0, 0, 0)))
    move = Phase("move gripper to the bowl", n(15, 25), (-vx, vy, 0, 0, 0, 0))
    if pause:  # the operator stops mid-transport, then carries on
        phases += [move, Phase("move gripper to the bowl", n(8, 12)), move]
    else:
        phases.append(move)
    phases += [
        Phase("lower gripper", n(8, 15), (0, 0, -SPEED, 0, 0, 0)),
        Phase("open gripper", n(5, 9), gripper=0.0),
    ]
    return phases


#: the registered sim task `pick_place` (configs/tasks/pick_place.yaml) names the phases so
SIM_PICK_PLACE = "pick up the red block and place it on the green target"
SIM_LABELS = {
    "move gripper to the red block": "move gripper to the block",
    "lower gripper to the block": "move gripper to the block",
    "move gripper to the bowl": "move gripper to the target",
}


def relabel(phases: list[Phase], mapping: dict[str, str]) -> list[Phase]:
    return [Phase(mapping.get(p.label, p.label), p.frames, p.velocity, p.gripper) for p in phases]


def synth_demo(phases: list[Phase], rng: np.random.Generator, noise: float = 3e-4) -> Demo:
    """Integrate phase velocities into EE states; action = next-state delta + gripper command."""
    pose = np.array([0.3, 0.0, 0.2, np.pi, 0.0, 0.0])
    grip_cmd, grip = 0.0, 0.0
    states, actions, truth = [], [], []
    t = 0
    for ph in phases:
        if ph.gripper is not None:
            grip_cmd = ph.gripper
        if truth and truth[-1][0] == ph.label:
            truth[-1] = (ph.label, truth[-1][1], t + ph.frames)
        else:
            truth.append((ph.label, t, t + ph.frames))
        for _ in range(ph.frames):
            step = np.asarray(ph.velocity, dtype=float) + rng.normal(0, noise, 6) * [
                1,
                1,
                1,
                0,
                0,
                0,
            ]
            states.append(np.r_[pose, grip])
            actions.append(np.r_[step, grip_cmd])
            pose = pose + step
            grip += 0.5 * (grip_cmd - grip)
            t += 1
    return Demo(np.asarray(states, np.float32), np.asarray(actions, np.float32), truth)


def barcode(index: int, salt: int = 0) -> np.ndarray:
    """An HxWx3 image showing `index` as 8 bars (MSB first); `salt` tints the background."""
    img = np.full((H, W, 3), (salt * 37) % 128, np.uint8)
    bar = W // BITS
    for b in range(BITS):
        if (index >> (BITS - 1 - b)) & 1:
            img[:, b * bar : (b + 1) * bar] = 255
        else:
            img[:, b * bar : (b + 1) * bar, :] = 0
    return img


def read_barcode(img: np.ndarray) -> int:
    """Inverse of `barcode` for an HxWx3 (or 3xHxW) uint8/float image."""
    a = np.asarray(img, dtype=np.float32)
    if a.shape[0] == 3:
        a = a.transpose(1, 2, 0)
    if a.max() <= 1.0:
        a = a * 255
    bar = W // BITS
    bits = [int(a[8:-8, b * bar + 2 : (b + 1) * bar - 2].mean() > 127) for b in range(BITS)]
    return int("".join(map(str, bits)), 2)


FEATURES = {
    "observation.state": {
        "dtype": "float32",
        "shape": (7,),
        "names": ["x", "y", "z", "roll", "pitch", "yaw", "gripper"],
    },
    "action": {
        "dtype": "float32",
        "shape": (7,),
        "names": ["dx", "dy", "dz", "drx", "dry", "drz", "gripper"],
    },
    "observation.images.scene": {
        "dtype": "video",
        "shape": (H, W, 3),
        "names": ["height", "width", "channels"],
    },
    "observation.images.wrist": {
        "dtype": "video",
        "shape": (H, W, 3),
        "names": ["height", "width", "channels"],
    },
}


def write_dataset(
    root: Path, demos: list[Demo], instruction: str = INSTRUCTION, fps: int = 20
) -> Path:
    """Write demos as an ingest-shaped LeRobot dataset at `root` (must not exist)."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset.create(repo_id="insight/synthetic", fps=fps, features=FEATURES, root=root)
    for e, demo in enumerate(demos):
        for t in range(len(demo.state)):
            ds.add_frame(
                {
                    "observation.state": demo.state[t],
                    "action": demo.action[t],
                    "observation.images.scene": barcode(t % 256),
                    "observation.images.wrist": barcode((t + 100) % 256, salt=e),
                    "task": instruction,
                }
            )
        ds.save_episode(parallel_encoding=False)
    ds.finalize()
    return root


def publish_demos(store, name: str, demos: list[Demo], instruction: str = INSTRUCTION):
    """Publish demos as a dataset version in `store`; returns its ref."""
    with store.publish(name, stage="ingest") as pub:
        pub.path.rmdir()  # LeRobot creates its root itself
        write_dataset(pub.path, demos, instruction)
    return pub.ref
