"""Training chunks: cut at primitive boundaries, progress 1.0 past the end, frames as stored."""

from __future__ import annotations

import torch

from insight.policy.data import PROGRESS_INDEX, ProgressChunks, moved_axes
from tests.policy.conftest import SEG_LEN, STEP


def test_chunks_stop_at_the_segment_end_with_progress_one_after_it(tiny_dataset):
    data = ProgressChunks(tiny_dataset, chunk_size=5, image_size=None)
    assert len(data) == 3 * 2 * SEG_LEN
    first = data[0]  # 'move left', frame 0: a full chunk inside the segment
    assert not first["action_is_pad"].any()
    assert torch.allclose(first["action"][:, PROGRESS_INDEX], torch.arange(5) / SEG_LEN)
    last = data[SEG_LEN - 2]  # two frames before the label changes to 'move right'
    assert last["task"] == "move left"
    assert last["action_is_pad"].tolist() == [False, False, True, True, True]
    assert torch.allclose(
        last["action"][2:, 0], torch.full((3,), -STEP)
    )  # last action repeated, not the next one's
    assert torch.allclose(
        last["action"][:2, PROGRESS_INDEX], torch.tensor([SEG_LEN - 2, SEG_LEN - 1]) / SEG_LEN
    )
    assert (last["action"][2:, PROGRESS_INDEX] == 1.0).all()
    assert first["observation.images.scene"].shape == (3, 64, 64)
    assert (
        0.0
        <= float(first["observation.images.scene"].min())
        <= float(first["observation.images.scene"].max())
        <= 1.0
    )


def test_moved_axes_names_the_motion_dims_each_label_moves(tiny_dataset):
    # every action of the tiny dataset is a pure dx step (the single-axis controller's kind)
    assert moved_axes(tiny_dataset) == {"move left": (0,), "move right": (0,)}
