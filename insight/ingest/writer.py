"""Write cached episodes as a LeRobot v3 dataset with lerobot's own writer and video encoder."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from insight.ingest.cache import FileManifest, load_episode
from insight.robots.base import ACTION_NAMES, STATE_NAMES

if TYPE_CHECKING:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

ROBOT_TYPE = "insight_ee"


def image_key(camera: str) -> str:
    return f"observation.images.{camera}"


def dataset_features(cameras: dict[str, list[int]]) -> dict:
    feats: dict = {
        "observation.state": {"dtype": "float32", "shape": (7,), "names": list(STATE_NAMES)},
        "action": {"dtype": "float32", "shape": (7,), "names": list(ACTION_NAMES)},
    }
    for name, (h, w) in sorted(cameras.items()):
        feats[image_key(name)] = {"dtype": "video", "shape": (h, w, 3), "names": ["height", "width", "channels"]}
    return feats


def write_dataset(root: Path, repo_id: str, fps: int, manifests: list[FileManifest],
                  on_episode: Callable[[int], None] | None = None) -> LeRobotDataset:
    """One episode per manifest, in order. `root` must not exist (lerobot creates it).

    Frames go straight to lerobot's streaming encoder (no PNG round-trip). Its queue holds a whole
    episode, because a full queue drops frames: offline ingest must never lose one.
    """
    from lerobot.datasets.lerobot_dataset import LeRobotDataset  # heavy: not at CLI start-up

    ds = LeRobotDataset.create(repo_id=repo_id, fps=fps, features=dataset_features(manifests[0].cameras),
                               root=root, robot_type=ROBOT_TYPE, use_videos=True,
                               streaming_encoding=True, encoder_queue_maxsize=max(m.frames for m in manifests) + 1)
    try:
        for i, m in enumerate(manifests):
            ep = load_episode(m, fps)
            for k in range(ep.num_frames):
                frame = {"observation.state": ep.state[k], "action": ep.action[k], "task": ep.task}
                for name, frames in ep.images.items():
                    frame[image_key(name)] = frames[k]
                ds.add_frame(frame)
            ds.save_episode()
            if on_episode:
                on_episode(i)
    finally:
        ds.finalize()
    return ds
