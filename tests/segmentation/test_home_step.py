"""The reserved home step in segmentation: its frames are segmented like any step's (so the
boundaries around it are right) but it never becomes a training episode or a vocabulary entry."""

from __future__ import annotations

import numpy as np

from insight.schemas import HOME_STEP, Plan
from insight.segmentation.episodes import SourceEpisode
from insight.segmentation.models import EpisodeSegmentation, Segment
from insight.segmentation.plan import Vocabulary, plan_primitives
from insight.segmentation.writer import _pieces


def test_a_home_segment_is_no_output_episode():
    segs = [
        Segment(label="open gripper", start=0, end=5),
        Segment(label=HOME_STEP, start=5, end=12),
        Segment(label="lift upward", start=12, end=20),
    ]
    res = EpisodeSegmentation(
        episode_index=0, instruction="task", num_frames=20, method="aligner", segments=segs
    )
    ep = SourceEpisode(0, "task", np.zeros((20, 7)), np.zeros((20, 7)), np.arange(20) / 20.0)
    assert _pieces(res, ep, keep_whole=False) == [
        ("open gripper", 0, 5, "segment"),
        ("lift upward", 12, 20, "segment"),
    ]
    assert _pieces(res, ep, keep_whole=True)[-1] == (
        "task",
        0,
        20,
        "whole",
    )  # the whole demo keeps its frames


def test_the_home_step_never_grows_the_vocabulary(tmp_path):
    vocab = Vocabulary(["lift upward"], path=tmp_path / "vocabulary.json")
    plan = Plan(
        primitive_sequence=["lift upward", HOME_STEP, "tip the cup over"],
        skill_gaps=["tip the cup over"],
        requires_new_primitive=True,
    )
    signatures = plan_primitives(plan, "task", vocab)
    assert [p.label for p in signatures] == plan.primitive_sequence
    assert (
        signatures[1].dominant_axis is None
    )  # no motion signature: the aligner does not constrain it
    assert vocab.added == ["tip the cup over"] and HOME_STEP not in vocab.labels()
