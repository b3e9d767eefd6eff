"""Writing a LeRobot dataset episode by episode from frames in memory (LeRobot's own writer:
create -> add_frame -> save_episode -> finalize), shared by segmentation and acquisition.

Ingest has its own batched writer (insight.ingest.writer): it encodes whole recorded episodes in
a pool, which a frame-at-a-time writer cannot (tests/ingest/test_writer.py checks it against
LeRobot's own writer)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

from lerobot.datasets.lerobot_dataset import LeRobotDataset


def write_episodes(
    root: Path,
    episodes: Iterable[Iterable[dict[str, Any]]],
    *,
    repo_id: str,
    features: dict,
    fps: int,
    robot_type: str | None,
    parallel_encoding: bool = True,
) -> int:
    """A new dataset at `root` (which must not exist) with one episode per item of `episodes`,
    each an iterable of LeRobot frames (feature values plus "task"); returns the episodes written.

    `episodes` may be a generator: each episode is saved before the next is asked for."""
    ds = LeRobotDataset.create(
        repo_id=repo_id,
        fps=fps,
        features=features,
        root=root,
        robot_type=robot_type,
        use_videos=True,
    )
    n = 0
    for frames in episodes:
        for frame in frames:
            ds.add_frame(frame)
        ds.save_episode(parallel_encoding=parallel_encoding)
        n += 1
    ds.finalize()
    return n
