"""Which primitives the runner locks to their axis and travel: those whose training actions move
on fewer than all six motion axes (acquired gaps), read from the datasets a checkpoint was
trained on."""

from __future__ import annotations

import json

import pytest

from insight.acquisition import runtime
from insight.policy import data
from insight.policy.data import MotionEnvelope
from insight.policy.training import META_FILE


def test_only_labels_that_move_on_fewer_than_six_axes_are_locked(tmp_path, monkeypatch):
    ck = tmp_path / "ck"
    ck.mkdir()
    (tmp_path / "train" / "meta").mkdir(parents=True)
    (ck / META_FILE).write_text(json.dumps({"dataset": str(tmp_path / "train")}))
    zero = (0.0,) * 6
    twist = MotionEnvelope((5,), zero, (0, 0, 0, 0, 0, 1.5))
    demo = MotionEnvelope(tuple(range(6)), zero, zero)
    found = {"move gripper above the bottle cap": demo, "twist open the cap": twist}
    monkeypatch.setattr(data, "motion_envelopes", lambda root: found)
    runtime.gap_envelopes.cache_clear()
    try:
        assert runtime.gap_envelopes(str(ck), str(tmp_path / "store")) == {
            "twist open the cap": twist
        }
    finally:
        runtime.gap_envelopes.cache_clear()


def test_a_skill_ends_the_locked_gaps_it_names_at_their_median_travel(tmp_path, monkeypatch):
    from insight.acquisition.skill import load_skill

    nets = ((0, 0, 0, 0, 0, 1.5), (0, 0, 0, 0, 0, 1.7), (0, 0, 0, 0, 0, 2.3))
    twist = MotionEnvelope((5,), (0.0,) * 6, (0, 0, 0, 0, 0, 2.3), nets)
    monkeypatch.setattr(runtime, "gap_envelopes", lambda ck, store: {"twist open the cap": twist})
    farthest = load_skill("twist", median_gaps=[])
    assert runtime.skill_envelopes(farthest, "ck", "st")["twist open the cap"] == twist
    median = load_skill("twist", median_gaps=["twist"])
    assert runtime.skill_envelopes(median, "ck", "st")["twist open the cap"].bounds()[1][5] == 1.7
    with pytest.raises(ValueError, match="median_gaps"):
        load_skill("twist", median_gaps=["tilt"])  # no step of the twist task starts so
    assert runtime.skill_envelopes(load_skill("twist", axis_locked=False), "ck", "st") == {}


def test_a_checkpoint_trained_on_the_tiny_dataset_bounds_its_dx_primitives(tmp_path):
    from tests.policy.conftest import build_dataset

    root = tmp_path / "tiny"
    build_dataset(root, episodes=1)
    ck = tmp_path / "ck"
    ck.mkdir()
    (ck / META_FILE).write_text(json.dumps({"dataset": str(root)}))
    runtime.gap_envelopes.cache_clear()
    try:
        found = runtime.gap_envelopes(str(ck), str(tmp_path / "store"))
        assert {label: e.axes for label, e in found.items()} == {
            "move left": (0,),
            "move right": (0,),
        }
        assert found["move right"].high[0] > 0.1 and found["move left"].low[0] < -0.1
    finally:
        runtime.gap_envelopes.cache_clear()


def test_nothing_is_locked_when_the_training_data_is_not_in_the_store(tmp_path):
    """A checkpoint imported without its datasets: its gaps cannot be told from the rest."""
    ck = tmp_path / "ck"
    ck.mkdir()
    (ck / META_FILE).write_text(json.dumps({"dataset": ["flip-train@v1"]}))
    runtime.gap_envelopes.cache_clear()
    try:
        assert runtime.gap_envelopes(str(ck), str(tmp_path / "store")) == {}
    finally:
        runtime.gap_envelopes.cache_clear()
