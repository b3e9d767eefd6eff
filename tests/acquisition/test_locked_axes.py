"""Which primitives the runner locks to their axis: those whose training actions move on fewer
than all six motion axes (acquired gaps), read from the datasets a checkpoint was trained on."""

from __future__ import annotations

import json

from insight.acquisition import runtime
from insight.policy import data
from insight.policy.training import META_FILE


def test_only_labels_that_move_on_fewer_than_six_axes_are_locked(tmp_path, monkeypatch):
    ck = tmp_path / "ck"
    ck.mkdir()
    (tmp_path / "train" / "meta").mkdir(parents=True)
    (ck / META_FILE).write_text(json.dumps({"dataset": str(tmp_path / "train")}))
    moved = {"move gripper above the bottle cap": (0, 1, 2, 3, 4, 5), "twist open the cap": (5,)}
    monkeypatch.setattr(data, "moved_axes", lambda root: moved)
    runtime.locked_axes.cache_clear()
    try:
        assert runtime.locked_axes(str(ck), str(tmp_path / "store")) == {"twist open the cap": (5,)}
    finally:
        runtime.locked_axes.cache_clear()


def test_a_checkpoint_trained_on_the_tiny_dataset_locks_its_dx_primitives(tmp_path):
    from tests.policy.conftest import build_dataset

    root = tmp_path / "tiny"
    build_dataset(root, episodes=1)
    ck = tmp_path / "ck"
    ck.mkdir()
    (ck / META_FILE).write_text(json.dumps({"dataset": str(root)}))
    runtime.locked_axes.cache_clear()
    try:
        assert runtime.locked_axes(str(ck), str(tmp_path / "store")) == {
            "move left": (0,),
            "move right": (0,),
        }
    finally:
        runtime.locked_axes.cache_clear()


def test_nothing_is_locked_when_the_training_data_is_not_in_the_store(tmp_path):
    """A checkpoint imported without its datasets: its gaps cannot be told from the rest."""
    ck = tmp_path / "ck"
    ck.mkdir()
    (ck / META_FILE).write_text(json.dumps({"dataset": ["flip-train@v1"]}))
    runtime.locked_axes.cache_clear()
    try:
        assert runtime.locked_axes(str(ck), str(tmp_path / "store")) == {}
    finally:
        runtime.locked_axes.cache_clear()
