import numpy as np
import pytest

from insight.schemas import GripperEvent, MotionTag, Primitive
from insight.segmentation import SegmentationError, compute_captions, gripper_transitions
from insight.segmentation.aligner import align
from insight.segmentation.signatures import from_spec, infer_signature
from tests.segmentation.conftest import demos
from tests.segmentation.factory import pick_place_spec

PLAN = [from_spec(p) for p in pick_place_spec().plan]


def _run(demo, cfg, plan=PLAN, aligner=None):
    cap = compute_captions(demo.state, cfg.captions)
    events = gripper_transitions(demo.action[:, 6], cfg.captions)
    return align(plan, cap, events, aligner or cfg.aligner)


def _check(demo, res, tol=2):
    assert [s.label for s in res.segments] == [lab for lab, _, _ in demo.truth]
    assert np.abs(np.array(res.boundaries()) - demo.boundaries).max() <= tol
    assert res.segments[0].start == 0 and res.segments[-1].end == len(demo.state)


@pytest.mark.parametrize("kind", ["clean", "pause", "regrasp"])
def test_boundaries_match_the_known_phases(cfg, kind):
    kw = {"clean": {}, "pause": {"pause": True}, "regrasp": {"regrasp": True}}[kind]
    for demo in demos(8, seed=3, **kw):
        _check(demo, _run(demo, cfg))


def test_pause_stays_inside_its_primitive(cfg):
    (demo,) = demos(1, seed=5, pause=True)
    res = _run(demo, cfg)
    labels = res.frame_labels()
    move = [t for t, lab in enumerate(labels) if lab == "move gripper to the bowl"]
    assert move == list(range(move[0], move[-1] + 1))  # one contiguous segment
    assert len([s for s in res.segments if s.label == "move gripper to the bowl"]) == 1


def test_regrasp_labels_the_failed_grasp_and_the_reapproach(cfg):
    (demo,) = demos(1, seed=9, regrasp=True)
    labels = [s.label for s in _run(demo, cfg).segments]
    assert labels[:7] == [
        "move gripper to the red block",
        "lower gripper to the block",
        "close gripper",
        "open gripper",
        "move gripper to the red block",
        "lower gripper to the block",
        "close gripper",
    ]
    assert labels.count("open gripper") == 2


def test_plan_with_more_primitives_than_motion_merges_or_errors(cfg):
    # the plan asks for a twist the demo never does
    twist = Primitive(label="twist the block", dominant_axis=MotionTag.RZ)
    plan = PLAN[:4] + [twist] + PLAN[4:]
    (demo,) = demos(1, seed=1)
    res = _run(demo, cfg, plan)
    assert res.merged == ["twist the block"]
    _check(demo, res)
    strict = cfg.aligner.model_copy(update={"missing_primitive": "error"})
    with pytest.raises(SegmentationError, match="more primitives than motion segments: 'twist"):
        _run(demo, cfg, plan, strict)


def test_too_many_primitives_for_the_frames_is_an_error(cfg):
    (demo,) = demos(1, seed=2)
    plan = PLAN[:2] + [infer_signature(f"lower gripper {i}") for i in range(40)] + PLAN[2:]
    strict = cfg.aligner.model_copy(update={"missing_primitive": "error"})
    with pytest.raises(SegmentationError, match="more primitives than frames"):
        _run(demo, cfg, plan, strict)


def test_gripper_events_that_do_not_fit_the_plan_are_an_error(cfg):
    (demo,) = demos(1, seed=2)
    no_open = [p for p in PLAN if p.gripper_event is not GripperEvent.OPEN]
    with pytest.raises(SegmentationError, match=r"gripper transitions \['close', 'open'\]"):
        _run(demo, cfg, no_open)


def test_signatures_from_label_words():
    def sig(label):
        p = infer_signature(label)
        return p.dominant_axis, p.direction, p.gripper_event

    none = GripperEvent.NONE
    assert sig("lift upward") == (MotionTag.Z, 1, none)
    assert sig("lower gripper") == (MotionTag.Z, -1, none)
    assert sig("close gripper") == (None, 0, GripperEvent.CLOSE)
    assert sig("open gripper") == (None, 0, GripperEvent.OPEN)
    assert sig("pull the drawer open") == (MotionTag.XY, 0, none)
    assert sig("twist the cap") == (MotionTag.RZ, 0, none)
    assert sig("pitch bottle forward to pour") == (MotionTag.RXY, 0, none)
    assert sig("move gripper to the side of the bowl") == (MotionTag.XY, 0, none)
