"""The gemini backend: the google-genai SDK pointed at the local server via base_url."""

from __future__ import annotations

import base64
import json

import pytest

from insight.vlm import VLMError, make_vlm
from tests.vlm.server import Reply

KEY = "AIza-test-GEMINIkey-0099"


@pytest.fixture(autouse=True)
def _key(monkeypatch):
    monkeypatch.setenv("GEMINI_API_KEY", KEY)


def _b64(data: str) -> bytes:
    """The SDK sends bytes as URL-safe base64."""
    return base64.urlsafe_b64decode(data + "=" * (-len(data) % 4))


def _vlm(server, store=None):
    return make_vlm(
        {
            "type": "gemini",
            "model": "gemini-test",
            "base_url": server.url,
            "retry": {"max_retries": 2, "backoff_s": 0.01},
            "timeout_s": 5,
        },
        store=store,
    )


def test_request_carries_system_images_and_json_mode(server, images):
    server.push(json.dumps({"completed": True, "reasoning": "the drawer is shut"}))
    verdict = _vlm(server).oracle("close the drawer", *images)
    assert verdict.completed is True and verdict.reasoning == "the drawer is shut"
    (seen,) = server.seen
    assert seen.path.endswith("/models/gemini-test:generateContent")
    assert seen.headers["x-goog-api-key"] == KEY
    body = seen.body
    assert "BEFORE" in body["contents"][0]["parts"][0]["text"]
    blobs = [p["inlineData"] for p in body["contents"][0]["parts"][1:]]
    assert [b.get("mimeType", b.get("mime_type")) for b in blobs] == ["image/png", "image/png"]
    assert all(_b64(b["data"]).startswith(b"\x89PNG") for b in blobs)
    assert "fixed camera" in body["systemInstruction"]["parts"][0]["text"]
    assert body["generationConfig"]["responseMimeType"] == "application/json"


def test_repair_turn_is_sent_as_model_then_user(server, images):
    server.push('{"done": "maybe"}', json.dumps({"done": False, "reasoning": "gap visible"}))
    vlm = _vlm(server)
    assert vlm.primitive_done("lower gripper", *images).done is False
    roles = [c["role"] for c in server.seen[1].body["contents"]]
    assert roles == ["user", "model", "user"]
    rec = vlm.ledger.records[-1]
    assert (rec.attempts, rec.input_tokens, rec.output_tokens) == (2, 400, 40)


def test_429_then_success_and_4xx_not_retried(server, images):
    server.push(
        Reply(status=429),
        json.dumps({"done": True, "reasoning": "touching"}),
        Reply(status=403, error=f"API key {KEY} not valid"),
    )
    vlm = _vlm(server)
    assert vlm.primitive_done("move gripper to the cube", *images).done is True
    assert server.count == 2
    with pytest.raises(VLMError) as e:
        vlm.primitive_done("close gripper", *images)
    assert "HTTP 403" in e.value.reason and KEY not in str(e.value)
    assert server.count == 3


def test_cache_hit_skips_the_request(server, images, tmp_store):
    server.push(json.dumps({"completed": False, "reasoning": "cup still upright"}))
    a = _vlm(server, tmp_store).oracle("tip the cup", *images)
    b = _vlm(server, tmp_store).oracle("tip the cup", *images)
    assert a == b and server.count == 1


def test_missing_images_fail_before_any_request(server):
    with pytest.raises(VLMError, match="missing image"):
        _vlm(server).oracle("close the drawer", None, None)
    assert server.count == 0
