"""Write segmented episodes as a new LeRobot dataset, re-encoding video from decoded frames.

LeRobot's dataset tools can drop or split whole episodes but not cut one into pieces, so every
output episode is rebuilt frame by frame from the decoded source: frame k of a segment is the
source frame start+k in the tables and in every camera (checked by tests/segmentation).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel

from insight.schemas import HOME_STEP
from insight.segmentation.episodes import SourceEpisode, decode_episode, read_episodes
from insight.segmentation.models import EpisodeSegmentation
from insight.storage.episodes import write_episodes

PROVENANCE_FILE = "meta/insight_segments.json"


class SegmentRecord(BaseModel):
    """Provenance of one output episode."""

    episode_index: int
    source_episode: int
    start_frame: int
    end_frame: int  # exclusive
    label: str
    kind: Literal["segment", "whole"]
    method: str


def output_features(ds) -> dict:
    """The source's features (minus LeRobot's defaults) plus `progress` (1,) float32."""
    from lerobot.utils.constants import DEFAULT_FEATURES

    feats = {
        k: {f: v[f] for f in ("dtype", "shape", "names") if f in v}
        for k, v in ds.meta.features.items()
        if k not in DEFAULT_FEATURES
    }
    feats["progress"] = {"dtype": "float32", "shape": (1,), "names": ["progress"]}
    return feats


def _pieces(
    res: EpisodeSegmentation, ep: SourceEpisode, keep_whole: bool
) -> list[tuple[str, int, int, Literal["segment", "whole"]]]:
    """A demo's segments as output episodes; a `HOME_STEP` segment is none (the robot's homing
    routine runs it, the policy never learns it), though its frames stay in a whole episode."""
    pieces: list[tuple[str, int, int, Literal["segment", "whole"]]] = [
        (s.label, s.start, s.end, "segment") for s in res.segments if s.label != HOME_STEP
    ]
    if keep_whole:
        pieces.append((ep.instruction, 0, len(ep), "whole"))
    return pieces


def _frames(ep: SourceEpisode, images: dict, label: str, start: int, end: int):
    """Source frames start..end as one output episode, progress i/n from 0."""
    n = end - start
    for i in range(n):
        t = start + i
        frame = {
            "observation.state": ep.state[t],
            "action": ep.action[t],
            "progress": np.array([i / n], dtype=np.float32),
            "task": label,
        }
        frame.update({cam: images[cam][t] for cam in images})
        yield frame


def write_segmented(
    ds,
    results: list[EpisodeSegmentation],
    root: Path,
    *,
    keep_whole: bool = False,
    repo_id: str = "insight/segmented",
) -> list[SegmentRecord]:
    """Write one episode per segment (and per whole demo with `keep_whole`) at `root`."""
    feats = output_features(ds)
    tables = {
        k for k, v in feats.items() if v["dtype"] not in ("video", "image") and k != "progress"
    }
    unknown = tables - {"observation.state", "action"}
    if unknown:
        raise ValueError(f"source has features segmentation does not carry over: {sorted(unknown)}")
    episodes = {e.index: e for e in read_episodes(ds)}
    cams = [k for k, v in feats.items() if v["dtype"] in ("video", "image")]
    records: list[SegmentRecord] = []

    def output_episodes():
        for res in results:
            ep = episodes[res.episode_index]
            frames = {cam: decode_episode(ds, ep, cam) for cam in cams}
            for label, start, end, kind in _pieces(res, ep, keep_whole):
                yield _frames(ep, frames, label, start, end)
                records.append(
                    SegmentRecord(
                        episode_index=len(records),
                        source_episode=ep.index,
                        start_frame=start,
                        end_frame=end,
                        label=label,
                        kind=kind,
                        method=res.method,
                    )
                )

    write_episodes(
        root,
        output_episodes(),
        repo_id=repo_id,
        features=feats,
        fps=ds.fps,
        robot_type=ds.meta.robot_type,
        parallel_encoding=False,
    )
    path = Path(root) / PROVENANCE_FILE
    path.write_text(json.dumps([r.model_dump() for r in records], indent=1))
    return records


def read_provenance(root: Path) -> list[SegmentRecord]:
    """Per-episode provenance of a segmented dataset."""
    rows = json.loads((Path(root) / PROVENANCE_FILE).read_text())
    return [SegmentRecord.model_validate(r) for r in rows]
