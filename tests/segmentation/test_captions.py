import re

import numpy as np

from insight.schemas import GripperEvent, MotionTag
from insight.segmentation import compute_captions, format_caption, gripper_transitions
from insight.segmentation.captions import format_captions


def _state(deltas: np.ndarray) -> np.ndarray:
    pose = np.cumsum(np.vstack([np.zeros(6), deltas]), axis=0)[:-1]
    return np.hstack([pose, np.zeros((len(pose), 1))])


def test_dominant_axis_tags_and_signs(cfg):
    c = cfg.captions
    moves = np.vstack(
        [
            np.tile([0.005, 0.004, 0, 0, 0, 0], (10, 1)),  # xy
            np.tile([0, 0, -0.006, 0, 0, 0], (10, 1)),  # -z
            np.zeros((10, 6)),  # idle
            np.tile([0, 0, 0, 0.05, 0.0, 0], (10, 1)),  # rxy
            np.tile([0.0005, 0, 0, 0, 0, -0.08], (10, 1)),  # -rz, tiny xy drift
        ]
    )
    cap = compute_captions(_state(moves), c)
    assert [cap.signed_tag(t) for t in (4, 14, 24, 34, 44)] == ["xy", "-z", "idle", "rxy", "-rz"]
    assert cap.tags[14] is MotionTag.Z and cap.signs[14] == -1


def test_caption_line_has_the_paper_fields(cfg):
    cap = compute_captions(_state(np.tile([0, 0, -0.01, 0, 0, 0], (5, 1))), cfg.captions)
    line = format_caption(cap, 2)
    assert re.fullmatch(
        r"Frame 2 \| EE x=\S+ y=\S+ z=\S+ rx=\S+ ry=\S+ rz=\S+ \| d dx=\S+ dy=\S+ dz=-0\.010 "
        r"\|dxy\|=0\.000 \|dz\|=0\.010 \|drxy\|=0\.00 \|drz\|=0\.00 dom=-z",
        line,
    )
    assert len(format_captions(cap).splitlines()) == 5


def test_gripper_transitions_from_command_velocity(cfg):
    c = cfg.captions
    step = np.r_[np.zeros(10), np.ones(10), np.zeros(5)]
    assert [(e.frame, e.event) for e in gripper_transitions(step, c)] == [
        (10, GripperEvent.CLOSE),
        (20, GripperEvent.OPEN),
    ]
    ramp = np.r_[np.zeros(5), np.linspace(0, 1, 6)[1:], np.ones(5)]  # closes over 5 frames
    assert [(e.frame, e.event) for e in gripper_transitions(ramp, c)] == [(5, GripperEvent.CLOSE)]
    jitter = 0.5 + 0.1 * (np.arange(30) % 2)  # fast but small wiggles are not transitions
    assert gripper_transitions(jitter, c) == []
