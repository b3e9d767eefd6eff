"""A tiny segmented dataset (two primitive labels, progress column) built with LeRobot."""

from __future__ import annotations

import numpy as np
import pytest

from insight.robots.base import ACTION_NAMES, STATE_NAMES

LABELS = ("move left", "move right")
SEG_LEN = 12
STEP = 0.01  # m per control step


def scene_image(x: float, label_hint: int = 0) -> np.ndarray:
    """64x64 frame with a bright column at the end-effector x position."""
    img = np.zeros((64, 64, 3), dtype=np.uint8)
    col = int(np.clip(32 + x * 200, 0, 63))
    img[:, max(col - 2, 0) : col + 2, :] = 255
    img[..., 2] = 40 * label_hint
    return img


def build_dataset(root, episodes: int = 3):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    features = {
        "observation.state": {"dtype": "float32", "shape": (7,), "names": list(STATE_NAMES)},
        "action": {"dtype": "float32", "shape": (7,), "names": list(ACTION_NAMES)},
        "observation.images.scene": {
            "dtype": "video",
            "shape": (64, 64, 3),
            "names": ["height", "width", "channels"],
        },
        "observation.images.wrist": {
            "dtype": "video",
            "shape": (64, 64, 3),
            "names": ["height", "width", "channels"],
        },
        "progress": {"dtype": "float32", "shape": (1,), "names": ["progress"]},
    }
    ds = LeRobotDataset.create(
        repo_id="insight/tiny", fps=20, root=root, features=features, use_videos=True
    )
    rng = np.random.default_rng(0)
    for _ in range(episodes):
        x = float(rng.uniform(-0.02, 0.02))
        for label, sign in zip(LABELS, (-1.0, 1.0), strict=True):
            for t in range(SEG_LEN):
                state = np.array([x, 0, 0.2, 0, 0, 0, 0], dtype=np.float32)
                action = np.array([sign * STEP, 0, 0, 0, 0, 0, 0], dtype=np.float32)
                ds.add_frame(
                    {
                        "observation.state": state,
                        "action": action,
                        "observation.images.scene": scene_image(x),
                        "observation.images.wrist": scene_image(x, 1),
                        "progress": np.array([t / SEG_LEN], dtype=np.float32),
                        "task": label,
                    }
                )
                x += sign * STEP
        ds.save_episode()
    ds.finalize()
    return root


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory):
    return build_dataset(tmp_path_factory.mktemp("data") / "tiny")


class PointEnv:
    """A minimal RobotEnv: the end effector moves along x; cameras show its position."""

    control_hz = 20.0

    def __init__(self) -> None:
        self.x, self.t, self.gripper = 0.0, 0, 0.0

    def _obs(self):
        from insight.robots.base import Observation

        state = np.array([self.x, 0, 0.2, 0, 0, 0, self.gripper], dtype=np.float32)
        return Observation(
            state=state,
            images={"scene": scene_image(self.x), "wrist": scene_image(self.x, 1)},
            time_s=self.t / self.control_hz,
        )

    def reset(self, seed=None):
        self.x, self.t, self.gripper = (
            float(np.random.default_rng(seed).uniform(-0.02, 0.02)),
            0,
            0.0,
        )
        return self._obs()

    def step(self, action):
        from insight.robots.base import StepResult

        a = np.clip(np.asarray(action, dtype=np.float32), -0.02, 0.02)
        self.x = float(np.clip(self.x + a[0], -0.2, 0.2))
        self.gripper = float(np.clip(action[6], 0, 1))
        self.t += 1
        return StepResult(observation=self._obs())

    def observe(self):
        return self._obs()

    @property
    def gripper_command(self) -> float:  # the fingers follow the command at once here
        return self.gripper

    def home(self, release: bool = True):
        return self.reset(0)

    def close(self) -> None:
        pass
