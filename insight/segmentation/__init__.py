"""Stage 1: demos -> primitive-labeled episodes with a progress channel.

`segment_dataset(store, "demos@v1", "prims", method="aligner", vlm=make_vlm(...))` is the plain
entry point; `insight.flows.segment` wraps it per episode for Prefect and `insight segment` for
the shell.
"""

from insight.segmentation.api import Planning, segment_dataset, segment_episode
from insight.segmentation.captions import (
    Captions,
    compute_captions,
    format_caption,
    gripper_transitions,
)
from insight.segmentation.config import SegmentConfig, load_config
from insight.segmentation.lint import LabelLintError, lint_labels
from insight.segmentation.models import EpisodeSegmentation, Segment, SegmentationError
from insight.segmentation.writer import SegmentRecord, read_provenance

__all__ = [
    "Captions",
    "EpisodeSegmentation",
    "LabelLintError",
    "Planning",
    "Segment",
    "SegmentConfig",
    "SegmentRecord",
    "SegmentationError",
    "compute_captions",
    "format_caption",
    "gripper_transitions",
    "lint_labels",
    "load_config",
    "read_provenance",
    "segment_dataset",
    "segment_episode",
]
