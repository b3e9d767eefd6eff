"""Cassettes, temporal voting, prompt files and reply parsing."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from insight.schemas import GapMotion, GapProposal, Plan, PrimitiveDone
from insight.vlm import ROLES, CompletionConfig, CompletionVoter, VLMError, make_vlm
from insight.vlm.backends.replay import CassetteRecorder
from insight.vlm.config import BoundsConfig
from insight.vlm.prompting import available_versions, load_prompt
from insight.vlm.validation import ReplyRejected, check_reply, parse_reply
from tests.vlm.test_sim import POUR, SPECS, Grounding


def test_record_then_replay_gives_the_same_answers(tmp_path, images):
    env = Grounding(POUR, GapMotion(axis="dry", magnitude=math.radians(100)))
    cassette = tmp_path / "run.jsonl"
    rec = CassetteRecorder(
        make_vlm({"type": "sim"}, grounding=env, task_lookup=SPECS.get), cassette
    )
    plan = rec.plan(POUR.instruction, ["close gripper"], [images[0]])
    gap = rec.propose_gap(plan.skill_gaps[0], images, previous=None)
    env.success = True
    verdict = rec.oracle(POUR.instruction, *images)
    assert len(cassette.read_text().splitlines()) == 3 and len(rec.ledger.records) == 3

    replay = make_vlm({"type": "replay", "replay": {"cassette": str(cassette)}})
    assert replay.plan(POUR.instruction, ["close gripper"], [images[0]]) == plan
    assert replay.propose_gap(plan.skill_gaps[0], images) == gap
    assert replay.oracle(POUR.instruction, *images) == verdict
    with pytest.raises(VLMError, match="no cassette entry"):
        replay.oracle(POUR.instruction, images[1], images[0])  # swapped images: another request

    by_order = make_vlm(
        {"type": "replay", "replay": {"cassette": str(cassette), "match": "role_order"}}
    )
    assert by_order.oracle("anything", None, None) == verdict


def test_replayed_replies_are_validated(tmp_path):
    bad = {
        "role": "propose_gap",
        "fingerprint": "-",
        "reply": {"axis": "dz", "signed_magnitude_m": 2.0, "signed_magnitude_deg": 0.0},
    }
    path = tmp_path / "bad.jsonl"
    path.write_text(json.dumps(bad) + "\n")
    vlm = make_vlm({"type": "replay", "replay": {"cassette": str(path), "match": "role_order"}})
    with pytest.raises(VLMError, match="exceeds the bound"):
        vlm.propose_gap("lower", (None, None))
    with pytest.raises(VLMError, match="cassette not found"):
        make_vlm({"type": "replay", "replay": {"cassette": str(tmp_path / "none.jsonl")}})


def test_voter_checks_on_schedule_and_fires_after_n_consecutive():
    voter = CompletionVoter(CompletionConfig(consecutive=3, check_every=4, warmup_steps=8))
    assert [s for s in range(25) if voter.due(s)] == [8, 12, 16, 20, 24]
    answers = iter([True, False, True, True, True])
    fired = [s for s in range(25) if voter.step(s, lambda: PrimitiveDone(done=next(answers)))]
    assert fired == [24] and voter.checks == 5
    voter.reset()
    assert (voter.streak, voter.checks) == (0, 0)
    assert not voter.vote(True) and not voter.vote(True) and voter.vote(True)


def test_voter_with_the_sim_backend_filters_false_positives():
    """A primitive that never finishes: how often does a 20-check episode end anyway?"""
    env = Grounding(POUR, GapMotion(axis="dz", magnitude=-0.05))
    vlm = make_vlm(
        {"type": "sim", "sim": {"seed": 1, "done_false_positive_rate": 0.2}}, grounding=env
    )

    def spurious_rate(consecutive: int) -> float:
        voter = CompletionVoter(
            CompletionConfig(consecutive=consecutive, check_every=1, warmup_steps=0)
        )
        ended = 0
        for episode in range(200):  # each check sees a new frame: the backend draws per request
            voter.reset()
            frame = lambda s, episode=episode: np.full(  # noqa: E731
                (2, 2, 3), [episode % 256, episode // 256, s], np.uint8
            )
            ended += any(
                voter.step(
                    s, lambda s=s, frame=frame: vlm.primitive_done("lower gripper", frame(s), None)
                )
                for s in range(20)
            )
        return ended / 200

    assert spurious_rate(1) > 0.9  # 1 - 0.8**20 = 0.99
    assert spurious_rate(3) < 0.3  # about 18 * 0.2**3 = 0.14


@pytest.mark.parametrize("role", ROLES)
def test_every_role_has_a_versioned_prompt_with_both_sections(role):
    assert available_versions(role)[0] == "v1"
    p = load_prompt(role)
    assert p.id.startswith(f"{role}.v1#") and p.system and "JSON" in p.system


def test_prompts_convey_axes_frames_and_image_roles():
    gap = load_prompt("propose_gap").system
    for needle in ("BASE frame", "OWN axes", "Image 1", "Image 2", "ONE axis", "drz", "exactly 0"):
        assert needle in gap
    plan = load_prompt("plan").system
    assert "skill_gaps" in plan and "one motion" in plan


def test_parse_reply_is_strict():
    good = {"primitive_sequence": ["a"], "skill_gaps": [], "requires_new_primitive": False}
    assert parse_reply("```json\n" + json.dumps(good) + "\n```", Plan).primitive_sequence == ["a"]
    with pytest.raises(ReplyRejected, match="not valid JSON"):
        parse_reply("Here you go: " + json.dumps(good), Plan)
    with pytest.raises(ReplyRejected, match="expected a JSON object"):
        parse_reply("[1, 2]", Plan)
    with pytest.raises(ReplyRejected, match="skill_gaps not in primitive_sequence"):
        parse_reply(json.dumps(dict(good, skill_gaps=["b"], requires_new_primitive=True)), Plan)


def test_bounds_come_from_config():
    gap = GapProposal(axis="dz", signed_magnitude_m=0.25)
    check_reply(gap, {}, BoundsConfig())
    with pytest.raises(ReplyRejected, match="exceeds the bound 0.2"):
        check_reply(gap, {}, BoundsConfig(max_translation_m=0.2))
