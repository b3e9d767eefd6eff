"""Segmentation replies of the VLM: plan-step boundaries over a demo's (subsampled) frames."""

from __future__ import annotations

from pydantic import BaseModel, Field, model_validator


class FrameAlignment(BaseModel):
    """`boundaries[i]` is the index of the first frame of plan step i+1 (so n_steps - 1 entries)."""

    boundaries: list[int] = Field(default_factory=list)
    reasoning: str = ""

    @model_validator(mode="after")
    def _increasing(self) -> FrameAlignment:
        if any(a >= b for a, b in zip(self.boundaries, self.boundaries[1:], strict=False)):
            raise ValueError(f"boundaries must be strictly increasing, got {self.boundaries}")
        return self

    def segments(self, n_frames: int) -> list[tuple[int, int]]:
        """[start, end) frame ranges, one per plan step."""
        edges = [0, *self.boundaries, n_frames]
        return list(zip(edges, edges[1:], strict=False))


class BoundaryRefinement(BaseModel):
    """The refined first frame of the later of two adjacent plan steps."""

    frame: int
    reasoning: str = ""
