"""Acquired gap episodes as a LeRobot dataset with exactly the base primitive dataset's features,
so LeRobot's merge tool can combine them."""

from __future__ import annotations

from pathlib import Path

from insight.acquisition.episode import PrimitiveEpisode
from insight.storage.episodes import write_episodes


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
    episodes = [e for e in episodes if len(e) > 0]
    if not episodes:
        raise ValueError("no non-empty episodes to write")
    cams = [k for k, v in features.items() if v["dtype"] in ("video", "image")]
    for cam in cams:
        want = tuple(features[cam]["shape"])
        got = episodes[0].images[cam.rsplit(".", 1)[-1]][0].shape
        if tuple(got) != want:
            raise ValueError(f"acquired {cam} frames are {got}, the base dataset expects {want}")

    def frames(ep: PrimitiveEpisode):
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
            yield frame

    return write_episodes(
        root,
        (frames(ep) for ep in episodes),
        repo_id=repo_id,
        features=features,
        fps=fps,
        robot_type=robot_type,
    )
