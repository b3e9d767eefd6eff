import pytest

from insight.segmentation import LabelLintError, lint_labels
from insight.segmentation.api import lint_or_fail


def test_clean_vocabulary_has_no_findings(cfg):
    labels = [
        "move gripper to the block",
        "close gripper",
        "lift upward",
        "move gripper above the target",
        "lower gripper",
        "open gripper",
    ]
    assert lint_labels(labels, cfg.lint) == []


def test_near_duplicates_are_flagged(cfg):
    found = lint_labels(["lift upward", "lift  Upward!", "lift upwards", "open gripper"], cfg.lint)
    pairs = {f.labels for f in found if f.kind == "near_duplicate"}
    assert ("lift  Upward!", "lift upward") in pairs and ("lift upward", "lift upwards") in pairs
    assert not any("open gripper" in f.labels for f in found)


def test_labels_differing_only_in_their_last_word(cfg):
    found = lint_labels(["move gripper to the bowl", "move gripper to the cup"], cfg.lint)
    assert "differs_only_at_end" in [f.kind for f in found]
    # the sim's own pick_place vocabulary has such a pair: reported, not fatal
    found = lint_labels(["move gripper to the block", "move gripper to the target"], cfg.lint)
    assert [f.kind for f in found] == ["differs_only_at_end"]


def test_lint_can_fail_the_run(cfg):
    labels = ["lift upward", "lift upwards"]
    assert len(lint_or_fail(labels, cfg)) >= 1  # warning only
    strict = cfg.model_copy(update={"lint": cfg.lint.model_copy(update={"fail": True})})
    with pytest.raises(LabelLintError, match="near_duplicate"):
        lint_or_fail(labels, strict)
