"""Chat-completions backend (OpenAI SDK): OpenAI itself or any compatible server via base_url
(vLLM, Ollama, LM Studio serving a Qwen-VL-class model). Images travel as base64 data URLs."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import openai

from insight.vlm.chat import ChatVLM, Completion, PermanentFailure, TransientFailure, Turn
from insight.vlm.config import VLMConfig
from insight.vlm.registry import register_backend
from insight.vlm.secrets import api_key


@register_backend("openai")
class OpenAIVLM(ChatVLM):
    backend = "openai"
    default_key_env = "OPENAI_API_KEY"

    def __init__(self, config: VLMConfig, *, store_root: Path | None = None) -> None:
        super().__init__(config, store_root=store_root)
        # A self-hosted server usually needs no key; api.openai.com always does.
        key = api_key(self.key_env, role="config", required=config.base_url is None)
        self.client = openai.OpenAI(
            api_key=key or "unused",
            base_url=config.base_url,
            timeout=config.timeout_s,
            max_retries=0,  # retries are ours (ChatVLM)
        )

    def _messages(self, system: str, turns: list[Turn]) -> list[dict]:
        msgs: list[dict] = [{"role": "system", "content": system}]
        for t in turns:
            if t.images:
                content = [{"type": "text", "text": t.text}] + [
                    {"type": "image_url", "image_url": {"url": im.data_url()}} for im in t.images
                ]
                msgs.append({"role": t.role, "content": content})
            else:
                msgs.append({"role": t.role, "content": t.text})
        return msgs

    def _send(self, system: str, turns: list[Turn]) -> Completion:
        kwargs: dict[str, Any] = dict(
            model=self.model,
            messages=self._messages(system, turns),
            temperature=self.config.temperature,
            max_tokens=self.config.max_output_tokens,
        )
        if self.config.json_mode:
            kwargs["response_format"] = {"type": "json_object"}
        try:
            resp = self.client.chat.completions.create(**kwargs)
        except (openai.APITimeoutError, openai.APIConnectionError) as e:
            raise TransientFailure(f"{type(e).__name__}: {e}") from e
        except openai.APIStatusError as e:
            msg = f"HTTP {e.status_code}: {e.message}"
            if e.status_code in (408, 409, 429) or e.status_code >= 500:
                raise TransientFailure(msg, _retry_after(e.response)) from e
            raise PermanentFailure(msg) from e
        except openai.APIError as e:  # e.g. a 200 whose body is not a chat completion
            raise PermanentFailure(f"{type(e).__name__}: {e}") from e
        except (
            json.JSONDecodeError,
            UnicodeDecodeError,
            RecursionError,
        ) as e:  # cut off, or absurdly deep
            raise TransientFailure(f"response body is not valid JSON ({e})") from e
        return _completion(resp)


def _completion(resp: object) -> Completion:
    """The reply text and token counts, checked: the SDK builds responses without validating
    them."""
    if isinstance(
        resp, str
    ):  # a body that is not JSON at all (an HTML page from a proxy) comes back as text
        raise TransientFailure(f"response body is not JSON: {resp[:80]!r}")
    choices = getattr(resp, "choices", None)
    if not isinstance(choices, list) or not choices:
        raise PermanentFailure(
            f"response is not a chat completion (no choices list): {str(resp)[:80]!r}"
        )
    text = getattr(getattr(choices[0], "message", None), "content", None)
    if not isinstance(text, str):
        raise PermanentFailure(f"response has no text message content (got {type(text).__name__})")
    usage = getattr(resp, "usage", None)

    def count(name: str) -> int | None:
        n = getattr(usage, name, None)
        return n if isinstance(n, int) else None

    return Completion(
        text=text, input_tokens=count("prompt_tokens"), output_tokens=count("completion_tokens")
    )


def _retry_after(response) -> float | None:
    try:
        return float(response.headers.get("retry-after"))
    except (TypeError, ValueError):
        return None
