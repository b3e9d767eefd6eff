"""The paper's `vlm` method against the offline `sim` backend (grounded in the task spec)."""

import numpy as np
import pytest

from insight.segmentation import Planning, segment_episode
from insight.segmentation.episodes import SourceEpisode
from tests.segmentation.conftest import demos
from tests.segmentation.factory import INSTRUCTION, barcode


def _episode(demo, index=0):
    n = len(demo.state)
    return SourceEpisode(index, INSTRUCTION, demo.state, demo.action, np.arange(n) / 20.0)


@pytest.mark.parametrize("refine", ["vlm", "motion"])
def test_vlm_method_finds_the_boundaries(cfg, sim_vlm, refine):
    cfg = cfg.model_copy(update={"vlm": cfg.vlm.model_copy(update={"refine": refine})})
    planning = Planning(sim_vlm, cfg)
    plan = planning.primitives(INSTRUCTION)
    for i, demo in enumerate(demos(4, seed=21)):
        frames = np.stack([barcode(t % 256) for t in range(len(demo.state))])
        res = segment_episode(_episode(demo, i), plan, "vlm", cfg, vlm=sim_vlm, frames=frames)
        assert [s.label for s in res.segments] == [lab for lab, _, _ in demo.truth]
        assert np.abs(np.array(res.boundaries()) - demo.boundaries).max() <= 3
        assert res.vlm_calls == (len(plan) if refine == "vlm" else 1)
    assert planning.cache.calls == 1  # one plan call for all demos of the instruction


def test_vlm_method_needs_a_vlm(cfg, sim_vlm):
    plan = Planning(sim_vlm, cfg).primitives(INSTRUCTION)
    (demo,) = demos(1)
    with pytest.raises(ValueError, match="needs a VLM"):
        segment_episode(_episode(demo), plan, "vlm", cfg)
    with pytest.raises(ValueError, match="unknown segmentation method"):
        segment_episode(_episode(demo), plan, "hmm", cfg)


def test_plan_cache_and_vocabulary_growth(cfg, sim_vlm, tmp_path):
    planning = Planning(sim_vlm, cfg, tmp_path)
    plan = planning.primitives(INSTRUCTION)
    assert "lower gripper to the block" in planning.vocabulary.added  # not an example label
    again = Planning(sim_vlm, cfg, tmp_path)  # a new run reads the plan and vocabulary back
    assert [p.label for p in again.primitives(INSTRUCTION)] == [p.label for p in plan]
    assert again.cache.calls == 0 and again.vocabulary.added == []
    assert "lower gripper to the block" in again.vocabulary.labels()
