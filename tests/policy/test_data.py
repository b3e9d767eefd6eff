"""Training chunks: cut at primitive boundaries, progress 1.0 past the end, frames as stored."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from insight.policy.data import PROGRESS_INDEX, MotionEnvelope, ProgressChunks, motion_envelopes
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


def test_motion_envelopes_name_each_labels_axes_and_how_far_its_episodes_went(tiny_dataset):
    # every action of the tiny dataset is a pure dx step (the single-axis controller's kind), a
    # segment SEG_LEN of them, each LeRobot episode holding one segment of both labels
    found = motion_envelopes(tiny_dataset)
    assert sorted(found) == ["move left", "move right"]
    left, right = found["move left"], found["move right"]
    assert left.axes == right.axes == (0,)
    assert np.allclose(left.low, [-SEG_LEN * STEP, 0, 0, 0, 0, 0], atol=1e-6)
    assert np.allclose(left.high, 0.0) and np.allclose(right.low, 0.0)
    assert np.isclose(right.high[0], SEG_LEN * STEP, atol=1e-6)
    assert len(right.nets) == 3 and np.allclose(np.asarray(right.nets)[:, 0], SEG_LEN * STEP)


def test_an_envelope_keeps_its_axes_and_cuts_where_the_travel_would_leave_it():
    twist = MotionEnvelope(axes=(5,), low=(0.0,) * 6, high=(0, 0, 0, 0, 0, 1.0))
    act = np.array([0.01, 0.0, 0.02, 0.1, 0.0, 0.3, 0.8], np.float32)
    out = twist.clip(act, np.zeros(6))
    assert np.allclose(out, [0, 0, 0, 0, 0, 0.3, 0.8])  # other axes zeroed, the gripper passes
    out = twist.clip(act, np.array([0, 0, 0, 0, 0, 0.9]))
    assert np.isclose(out[5], 0.1) and out[6] == np.float32(0.8)
    out = twist.clip(-act, np.array([0, 0, 0, 0, 0, 0.1]))
    assert np.isclose(out[5], -0.1)  # back to where it began, not below the low (0)
    assert np.isclose(twist.unbounded().clip(act, np.array([0, 0, 0, 0, 0, 9.0]))[5], 0.3)
    wider = twist.merged(MotionEnvelope((2,), (0, 0, -0.1, 0, 0, 0), (0,) * 6))
    assert wider.axes == (2, 5) and wider.low[2] == -0.1 and wider.high[5] == 1.0


def test_an_envelope_is_reached_at_the_far_end_of_an_axis_not_at_its_start():
    """A twist learned from accepted drz turns plus one drx trial (a false accept): the policy's
    first small +drx is cut at the start side (drx only went negative), the primitive goes on; it
    ends once the drz travel is as far as the farthest episode's."""
    deg = np.pi / 180
    twist = MotionEnvelope((3, 5), (0, 0, 0, -90 * deg, 0, -135 * deg), (0.0,) * 6)
    along = np.zeros(6)
    along += twist.clip(np.array([0, 0, 0, 0.01, 0, -0.1, 1.0], np.float32), along)[:6]
    assert along[3] == 0.0 and not twist.reached(along)
    along[5] = -135 * deg
    assert twist.reached(along)
    assert not MotionEnvelope((5,), (0.0,) * 6, (0.0,) * 6).reached(np.zeros(6))


def test_a_median_ending_envelope_stops_at_its_episodes_median_net_travel():
    """Forward tilts accepted at -105..-145 deg: the median one is -115; a run is cut to land on
    it and ends there, where the farthest rule goes on to -145."""
    deg = np.pi / 180
    nets = tuple((0, 0, 0, 0, a * deg, 0) for a in (-105, -110, -115, -140, -145))
    tilt = MotionEnvelope((4,), (0, 0, 0, 0, -145 * deg, 0), (0.0,) * 6, nets)
    median = tilt.ending("median")
    along = np.array([0, 0, 0, 0, -112 * deg, 0])
    step = np.array([0, 0, 0, 0, -0.08, 0, 1.0], np.float32)
    assert np.isclose(median.clip(step, along)[4], -3 * deg, atol=1e-6)
    assert np.isclose(tilt.clip(step, along)[4], -0.08)
    along[4] = -115 * deg
    assert median.reached(along) and not tilt.reached(along)
    assert tilt.merged(tilt).ending("median").nets == nets + nets
    assert median.unbounded().end == "farthest"
    with pytest.raises(ValueError, match="net travel"):
        MotionEnvelope((4,), (0.0,) * 6, (0.0,) * 6, end="median")
