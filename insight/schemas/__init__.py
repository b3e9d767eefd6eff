"""Pydantic contracts passed between stages."""

from insight.schemas.dataset import DatasetRef, EpisodeRef, LineageRecord, SourceFile
from insight.schemas.primitive import (
    AXES,
    HOME_STEP,
    Axis,
    GapAttempt,
    GapProposal,
    GripperEvent,
    MotionTag,
    OracleVerdict,
    Plan,
    Primitive,
    PrimitiveDone,
)
from insight.schemas.task import GapMotion, PrimitiveSpec, TaskSpec

__all__ = [
    "AXES",
    "HOME_STEP",
    "Axis",
    "DatasetRef",
    "EpisodeRef",
    "GapAttempt",
    "GapMotion",
    "GapProposal",
    "GripperEvent",
    "LineageRecord",
    "MotionTag",
    "OracleVerdict",
    "Plan",
    "Primitive",
    "PrimitiveDone",
    "PrimitiveSpec",
    "SourceFile",
    "TaskSpec",
]
