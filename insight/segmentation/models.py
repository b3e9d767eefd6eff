"""Segments and per-episode segmentation results."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field


class SegmentationError(ValueError):
    """A demo cannot be segmented against its plan (message is one line)."""


class Segment(BaseModel):
    """Frames [start, end) of one source episode labeled with one primitive."""

    model_config = ConfigDict(frozen=True)

    label: str
    start: int
    end: int  # exclusive

    @property
    def length(self) -> int:
        return self.end - self.start


class EpisodeSegmentation(BaseModel):
    """Result for one source episode: contiguous segments covering all its frames."""

    episode_index: int
    instruction: str
    num_frames: int
    method: str
    segments: list[Segment]
    merged: list[str] = Field(default_factory=list)  # plan labels absorbed by neighbours
    vlm_calls: int = 0

    def boundaries(self) -> list[int]:
        return [s.start for s in self.segments[1:]]

    def frame_labels(self) -> list[str]:
        return [s.label for s in self.segments for _ in range(s.length)]


def check_contiguous(segments: list[Segment], num_frames: int) -> None:
    """Raise unless `segments` tile [0, num_frames) in order with no empty segment."""
    pos = 0
    for s in segments:
        if s.start != pos or s.end <= s.start:
            raise SegmentationError(f"segments are not contiguous at frame {pos}: {s}")
        pos = s.end
    if pos != num_frames:
        raise SegmentationError(f"segments cover {pos} of {num_frames} frames")
