"""Issue 20, finding 5: a 200 whose body is HTML, cut off or not a reply is a VLMError (retried
when it may pass: a proxy page, a truncated body), never a bare AttributeError/JSONDecodeError."""

from __future__ import annotations

import pytest

from insight.vlm import VLMError, VLMUnavailable, make_vlm
from tests.vlm.server import Reply

BOTH, NEITHER = {"openai", "gemini"}, set()
BODIES = {  # name -> (reply, the backends that retry it)
    "html": (
        Reply(raw=b"<html><body>502 Bad Gateway</body></html>", content_type="text/html"),
        BOTH,
    ),
    "html-as-json": (Reply(raw=b"<html>proxy</html>"), BOTH),
    "truncated": (Reply(raw=b'{"id": "chatcmpl-1", "choices": [{"message": {"cont'), BOTH),
    "empty": (Reply(raw=b""), {"openai"}),  # the Gemini SDK reads it as an empty candidate list
    "not-utf8": (Reply(raw=b"\xff\xfe\x00"), BOTH),
    "deep": (Reply(raw=b"[" * 20_000 + b"]" * 20_000), BOTH),  # json's RecursionError
    "list": (Reply(raw=b"[]"), NEITHER),
    "wrong-types": (Reply(raw=b'{"choices": "none", "candidates": 7}'), NEITHER),
    "number-content": (
        Reply(
            raw=b'{"choices": [{"message": {"content": 5}}], '
            b'"candidates": [{"content": {"parts": [{"text": 5}]}}]}'
        ),
        NEITHER,
    ),
}


@pytest.mark.parametrize("backend", ["openai", "gemini"])
@pytest.mark.parametrize("body", sorted(BODIES))
def test_hostile_200_bodies_are_vlm_errors(server, images, monkeypatch, backend, body):
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test")
    monkeypatch.setenv("GEMINI_API_KEY", "g-test")
    reply, retrying = BODIES[body]
    retried = backend in retrying
    server.push(reply, reply, reply)
    vlm = make_vlm(
        {
            "type": backend,
            "model": "m",
            "base_url": server.url + ("/v1" if backend == "openai" else ""),
            "timeout_s": 5.0,
            "retry": {"max_retries": 2, "backoff_s": 0.01},
        }
    )
    with pytest.raises(VLMError) as e:
        vlm.propose_gap("tilt bottle forward", images)
    assert isinstance(e.value, VLMUnavailable) == retried, e.value
    assert server.count == (3 if retried else 1)


@pytest.mark.parametrize("backend", ["openai", "gemini"])
def test_a_reply_slower_than_the_timeout_is_retried_then_unavailable(
    server, images, monkeypatch, backend
):
    """The Gemini SDK sends through httpx2 where it is installed: its timeouts are transient too."""
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test")
    monkeypatch.setenv("GEMINI_API_KEY", "g-test")
    server.push(*[Reply(content="{}", delay_s=1.5)] * 2)
    vlm = make_vlm(
        {
            "type": backend,
            "model": "m",
            "base_url": server.url + ("/v1" if backend == "openai" else ""),
            "timeout_s": 0.5,
            "retry": {"max_retries": 1, "backoff_s": 0.01},
        }
    )
    with pytest.raises(VLMUnavailable, match="gave up after 2 attempts"):
        vlm.propose_gap("tilt bottle forward", images)
