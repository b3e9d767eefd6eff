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
        "observation.images.scene": {"dtype": "video", "shape": (64, 64, 3), "names": ["height", "width", "channels"]},
        "observation.images.wrist": {"dtype": "video", "shape": (64, 64, 3), "names": ["height", "width", "channels"]},
        "progress": {"dtype": "float32", "shape": (1,), "names": ["progress"]},
    }
    ds = LeRobotDataset.create(repo_id="insight/tiny", fps=20, root=root, features=features,
                               use_videos=True)
    rng = np.random.default_rng(0)
    for _ in range(episodes):
        x = float(rng.uniform(-0.02, 0.02))
        for label, sign in zip(LABELS, (-1.0, 1.0)):
            for t in range(SEG_LEN):
                state = np.array([x, 0, 0.2, 0, 0, 0, 0], dtype=np.float32)
                action = np.array([sign * STEP, 0, 0, 0, 0, 0, 0], dtype=np.float32)
                ds.add_frame({
                    "observation.state": state, "action": action,
                    "observation.images.scene": scene_image(x),
                    "observation.images.wrist": scene_image(x, 1),
                    "progress": np.array([t / SEG_LEN], dtype=np.float32),
                    "task": label,
                })
                x += sign * STEP
        ds.save_episode()
    ds.finalize()
    return root


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory):
    return build_dataset(tmp_path_factory.mktemp("data") / "tiny")
