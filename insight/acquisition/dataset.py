"""Acquired gap episodes as a LeRobot dataset with exactly the base primitive dataset's features,
so LeRobot's merge tool can combine them."""

from __future__ import annotations

from pathlib import Path

from insight.acquisition.episode import PrimitiveEpisode


def write_primitive_episodes(
    root: Path,
    episodes: list[PrimitiveEpisode],
    *,
    features: dict,
    fps: int,
    robot_type: str | None,
    repo_id: str = "insight/acquired",
) -> int:
    """Write episodes into a new dataset at `root`; returns the number written."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    episodes = [e for e in episodes if len(e) > 0]
    if not episodes:
        raise ValueError("no non-empty episodes to write")
    cams = [k for k, v in features.items() if v["dtype"] in ("video", "image")]
    for cam in cams:
        want = tuple(features[cam]["shape"])
        got = episodes[0].images[cam.rsplit(".", 1)[-1]][0].shape
        if tuple(got) != want:
            raise ValueError(f"acquired {cam} frames are {got}, the base dataset expects {want}")
    ds = LeRobotDataset.create(
        repo_id=repo_id,
        fps=fps,
        features=features,
        root=root,
        robot_type=robot_type,
        use_videos=True,
    )
    for ep in episodes:
        prog = ep.progress
        for t in range(len(ep)):
            frame = {
                "observation.state": ep.states[t],
                "action": ep.actions[t],
                "progress": prog[t],
                "task": ep.label,
            }
            for cam in cams:
                frame[cam] = ep.images[cam.rsplit(".", 1)[-1]][t]
            ds.add_frame(frame)
        ds.save_episode()
    ds.finalize()
    return len(episodes)
