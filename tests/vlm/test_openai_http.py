"""The openai backend against a real local chat-completions server."""

from __future__ import annotations

import base64
import json
import logging
import time

import pytest

from insight.errors import TransientError
from insight.schemas import GapProposal
from insight.vlm import VLMError, VLMUnavailable, make_vlm
from tests.vlm.server import Reply

KEY = "sk-test-Zq9SECRETkey-4471"
GAP = {
    "current_state": "bottle upright in the gripper",
    "target_state": "bottle tipped over the bowl",
    "reasoning": "tip forward relative to the fingers",
    "axis": "dry",
    "signed_magnitude_m": 0.0,
    "signed_magnitude_deg": 110.0,
    "already_complete": False,
}
PLAN = {
    "primitive_sequence": ["move gripper to the bottle", "close gripper", "tilt bottle forward"],
    "step_notes": ["approach", "grasp", "pour"],
    "skill_gaps": ["tilt bottle forward"],
    "reasoning": "pouring is new",
    "confidence": 0.9,
    "requires_new_primitive": True,
}
VOCAB = ["move gripper to the bottle", "close gripper", "lift upward"]


def _vlm(server, store=None, **over):
    cfg = {
        "type": "openai",
        "model": "qwen-vl-test",
        "base_url": server.url + "/v1",
        "timeout_s": 5.0,
        "retry": {"max_retries": 2, "backoff_s": 0.01},
        **over,
    }
    return make_vlm(cfg, store=store)


@pytest.fixture(autouse=True)
def _key(monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", KEY)


def _images_in(seen) -> list[bytes]:
    user = [m for m in seen.body["messages"] if m["role"] == "user"][0]
    urls = [p["image_url"]["url"] for p in user["content"] if p["type"] == "image_url"]
    assert all(u.startswith("data:image/png;base64,") for u in urls)
    return [base64.b64decode(u.split(",", 1)[1]) for u in urls]


def test_valid_reply_carries_images_and_prompt(server, images):
    server.push(json.dumps(GAP))
    vlm = _vlm(server)
    gap = vlm.propose_gap("tilt bottle forward", images)
    assert gap == GapProposal(**GAP)
    (seen,) = server.seen
    assert seen.path == "/v1/chat/completions"
    assert seen.headers["authorization"] == f"Bearer {KEY}"
    assert seen.body["model"] == "qwen-vl-test"
    assert seen.body["response_format"] == {"type": "json_object"}
    pngs = _images_in(seen)
    assert len(pngs) == 2 and all(p.startswith(b"\x89PNG") for p in pngs) and pngs[0] != pngs[1]
    system = seen.body["messages"][0]
    assert system["role"] == "system" and "drz" in system["content"]
    text = [p["text"] for p in seen.body["messages"][1]["content"] if p["type"] == "text"][0]
    assert "tilt bottle forward" in text and "$" not in text
    rec = vlm.ledger.records[-1]
    assert (rec.role, rec.attempts, rec.input_tokens, rec.output_tokens) == (
        "propose_gap",
        1,
        120,
        30,
    )
    assert rec.prompt == vlm.info().prompts["propose_gap"] and rec.prompt.startswith(
        "propose_gap.v1#"
    )


def test_invalid_json_then_valid_is_repaired(server):
    server.push("Sure! Here is the plan: {primitive_sequence: ...", json.dumps(PLAN))
    plan = _vlm(server).plan("pour the beans into the bowl", VOCAB)
    assert plan.skill_gaps == ["tilt bottle forward"]
    assert server.count == 2
    repair = server.seen[1].body["messages"]
    assert repair[-2] == {
        "role": "assistant",
        "content": "Sure! Here is the plan: {primitive_sequence: ...",
    }
    assert "not valid JSON" in repair[-1]["content"]


@pytest.mark.parametrize("repairs", [1, 2])
def test_schema_violation_on_every_repair_is_a_clear_error(server, repairs):
    bad = dict(GAP, axis="dw")
    server.push(*[json.dumps(bad)] * (repairs + 1), json.dumps(GAP))
    vlm = _vlm(server, retry={"max_retries": 2, "backoff_s": 0.01, "max_repairs": repairs})
    with pytest.raises(VLMError) as e:
        vlm.propose_gap("tilt", {"scene": b"\x89PNG-scene", "wrist": b"\x89PNG-wrist"})
    assert e.value.role == "propose_gap"
    assert "schema violation" in e.value.reason and "axis" in e.value.reason
    assert f"after {'one repair attempt' if repairs == 1 else '2 repair attempts'}" in str(e.value)
    assert server.count == repairs + 1  # exactly max_repairs re-asks, then give up


def test_a_reply_rejected_twice_is_repaired_on_the_second_repair_turn(server):
    bad = dict(GAP, axis="dw")
    server.push(json.dumps(bad), json.dumps(bad), json.dumps(GAP))
    gap = _vlm(server).propose_gap("tilt", {"scene": b"\x89PNG-scene", "wrist": b"\x89PNG-wrist"})
    assert gap.axis == "dry" and server.count == 3  # the default: two repair turns
    assert [m["role"] for m in server.seen[2].body["messages"]][-4:] == [
        "assistant",
        "user",
        "assistant",
        "user",
    ]


@pytest.mark.parametrize(
    "reply, reason",
    [
        (dict(GAP, signed_magnitude_deg=400.0), "exceeds the bound 270"),
        (
            dict(GAP, axis="dx", signed_magnitude_deg=0.0, signed_magnitude_m=0.5),
            "exceeds the bound 0.3",
        ),
        (dict(GAP, signed_magnitude_m=0.1), "only one of"),
        (dict(GAP, signed_magnitude_deg=0.0), "zero magnitude"),
    ],
)
def test_gap_proposals_outside_the_rules_are_rejected(server, images, reply, reason):
    server.push(*[json.dumps(reply)] * 3)
    with pytest.raises(VLMError, match=reason):
        _vlm(server).propose_gap("tilt", images)


def test_plan_known_label_listed_as_gap_is_mapped_back_without_a_repair(server):
    wrong = dict(
        PLAN,
        primitive_sequence=[
            "Move the gripper to the bottle.",
            "close gripper",
            "tilt bottle forward",
        ],
        skill_gaps=["Move the gripper to the bottle.", "close gripper", "tilt bottle forward"],
    )
    server.push(json.dumps(wrong))
    plan = _vlm(server).plan("pour", VOCAB)
    assert plan.primitive_sequence == PLAN["primitive_sequence"]
    assert plan.skill_gaps == ["tilt bottle forward"] and server.count == 1


def test_plan_step_neither_known_nor_a_gap_is_rejected_then_repaired(server):
    wrong = dict(
        PLAN,
        primitive_sequence=["bring gripper to the bottle", "close gripper", "tilt bottle forward"],
    )
    server.push(json.dumps(wrong), json.dumps(PLAN))
    plan = _vlm(server).plan("pour", VOCAB)
    assert plan.primitive_sequence == PLAN["primitive_sequence"]
    assert (
        "neither a known primitive nor listed in skill_gaps"
        in server.seen[1].body["messages"][-1]["content"]
    )


def test_429_then_success(server):
    server.push(Reply(status=429, error="slow down"), json.dumps(PLAN))
    vlm = _vlm(server)
    assert vlm.plan("pour", VOCAB).primitive_sequence == PLAN["primitive_sequence"]
    assert server.count == 2 and vlm.ledger.records[-1].attempts == 2


def test_retry_after_is_honoured(server):
    server.push(Reply(status=429, headers={"Retry-After": "0.4"}), json.dumps(PLAN))
    start = time.monotonic()
    _vlm(server).plan("pour", VOCAB)
    assert time.monotonic() - start >= 0.4 and server.count == 2


def test_5xx_exhausted_is_transient(server):
    server.push(*[Reply(status=503)] * 3)
    with pytest.raises(VLMUnavailable) as e:
        _vlm(server).oracle("pour", b"\x89PNG-a", b"\x89PNG-b")
    assert isinstance(e.value, TransientError) and "3 attempts" in e.value.reason
    assert server.count == 3


def test_4xx_is_not_retried(server):
    server.push(Reply(status=400, error="bad image"), json.dumps(PLAN))
    with pytest.raises(VLMError, match="request refused: HTTP 400"):
        _vlm(server).plan("pour", VOCAB)
    assert server.count == 1


def test_timeout_is_retried(server):
    server.push(Reply(content=json.dumps(PLAN), delay_s=1.5), json.dumps(PLAN))
    vlm = _vlm(server, timeout_s=0.3)
    assert vlm.plan("pour", VOCAB).skill_gaps == ["tilt bottle forward"]
    assert server.count == 2


def test_key_never_in_logs_errors_or_files(server, images, tmp_store, caplog):
    caplog.set_level(logging.DEBUG)
    server.push(
        Reply(status=503, error=f"upstream rejected key {KEY}"),
        json.dumps(GAP),
        Reply(status=401, error=f"Incorrect API key provided: {KEY}"),
    )
    vlm = _vlm(server, store=tmp_store)
    vlm.propose_gap("tilt", images)
    with pytest.raises(VLMError) as e:
        vlm.plan("pour", VOCAB)
    assert server.seen[0].headers["authorization"] == f"Bearer {KEY}"  # the key was really used
    assert KEY not in str(e.value) and "[redacted]" in str(e.value)
    assert any("retry 1/2" in r.getMessage() for r in caplog.records)
    assert all(KEY not in r.getMessage() for r in caplog.records)
    written = [p for p in tmp_store.root.rglob("*") if p.is_file()]
    assert written and all(KEY not in p.read_text() for p in written)


def test_missing_key_for_hosted_openai_names_the_variable(monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY")
    with pytest.raises(VLMError, match="OPENAI_API_KEY"):
        make_vlm({"type": "openai", "model": "gpt-4o"})


def test_cache_second_identical_call_makes_no_request(server, images, tmp_store):
    server.push(json.dumps(GAP), json.dumps(GAP))
    vlm = _vlm(server, store=tmp_store)
    first = vlm.propose_gap("tilt", images)
    again = _vlm(server, store=tmp_store).propose_gap("tilt", images)  # a fresh process's view
    assert again == first and server.count == 1
    vlm.propose_gap("tilt", images[::-1])  # other images: a new request
    assert server.count == 2
    recs = vlm.ledger.for_run(None)
    assert [r.cached for r in recs] == [False, True, False]
    assert (tmp_store.root / "vlm-cache").is_dir()


def test_unknown_backend_suggests_the_closest():
    with pytest.raises(VLMError, match="did you mean 'openai'"):
        make_vlm({"type": "opena1"})
