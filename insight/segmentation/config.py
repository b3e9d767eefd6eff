"""Segmentation settings (`configs/segmentation/<preset>.yaml`)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from insight.config import load_preset


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class CaptionConfig(_Frozen):
    smoothing_window: int = Field(default=3, ge=1)
    xy_threshold: float = Field(default=0.002, gt=0)
    z_threshold: float = Field(default=0.002, gt=0)
    rxy_threshold: float = Field(default=0.02, gt=0)
    rz_threshold: float = Field(default=0.02, gt=0)
    gripper_velocity_threshold: float = Field(default=0.05, gt=0)
    gripper_min_change: float = Field(default=0.5, gt=0)


class AlignerConfig(_Frozen):
    min_segment_frames: int = Field(default=2, ge=1)
    max_segment_frames: int = Field(default=2000, ge=1)
    idle_cost: float = Field(default=0.3, ge=0)
    mismatch_cost: float = Field(default=1.0, ge=0)
    missing_primitive: Literal["merge", "error"] = "merge"


class VLMAlignConfig(_Frozen):
    subsample: int = Field(default=2, ge=1)
    refine_window: int = Field(default=6, ge=0)
    refine: Literal["vlm", "motion"] = "vlm"  # who places each boundary inside its window
    # times an answer at its window's edge moves it on, asked again
    recenter: int = Field(default=3, ge=0)
    camera: str = "observation.images.scene"  # frames sent with the captions


class LintConfig(_Frozen):
    max_similarity: float = Field(default=0.85, ge=0, le=1)
    max_jaccard: float = Field(default=0.8, ge=0, le=1)
    tail_words: int = Field(default=1, ge=0)
    fail: bool = False


class SegmentConfig(_Frozen):
    prompt_version: str = "seg-v1"
    captions: CaptionConfig = CaptionConfig()
    aligner: AlignerConfig = AlignerConfig()
    vlm: VLMAlignConfig = VLMAlignConfig()
    lint: LintConfig = LintConfig()
    use_task_specs: bool = True  # signatures from configs/tasks when the instruction matches
    example_primitives: list[str] = Field(default_factory=list)


def load_config(preset: str = "default") -> SegmentConfig:
    """Load a segmentation preset by name."""
    return SegmentConfig.model_validate(load_preset("segmentation", preset))
