"""Gemini backend (google-genai SDK). `base_url` redirects the SDK, e.g. to a proxy or a test
server; images are sent inline as bytes."""

from __future__ import annotations

import json
from pathlib import Path

import httpx
import httpx2
from google import genai
from google.genai import errors as genai_errors
from google.genai import types
from pydantic import ValidationError

from insight.config import first_error
from insight.vlm.chat import ChatVLM, Completion, PermanentFailure, TransientFailure, Turn
from insight.vlm.config import VLMConfig
from insight.vlm.registry import register_backend
from insight.vlm.secrets import api_key


@register_backend("gemini")
class GeminiVLM(ChatVLM):
    backend = "gemini"
    default_key_env = "GEMINI_API_KEY"

    def __init__(self, config: VLMConfig, *, store_root: Path | None = None) -> None:
        super().__init__(config, store_root=store_root)
        key = api_key(self.key_env, role="config")
        self.client = genai.Client(
            api_key=key,
            http_options=types.HttpOptions(
                base_url=config.base_url,
                timeout=int(config.timeout_s * 1000),
                retry_options=types.HttpRetryOptions(attempts=1),  # retries are ours (ChatVLM)
            ),
        )

    @property
    def model(self) -> str:
        return self.config.model or "gemini-3-flash-preview"

    def contents(self, turns: list[Turn]) -> list[types.Content]:
        return [
            types.Content(
                role="model" if t.role == "assistant" else "user",
                parts=[types.Part.from_text(text=t.text)]
                + [types.Part.from_bytes(data=im.data, mime_type=im.mime_type) for im in t.images],
            )
            for t in turns
        ]

    def _send(self, system: str, turns: list[Turn]) -> Completion:
        config = types.GenerateContentConfig(
            system_instruction=system,
            temperature=self.config.temperature,
            max_output_tokens=self.config.max_output_tokens,
            response_mime_type="application/json" if self.config.json_mode else None,
        )
        try:
            resp = self.client.models.generate_content(
                model=self.model, contents=self.contents(turns), config=config
            )
        except genai_errors.APIError as e:
            msg = f"HTTP {e.code}: {e.message or e.status}"
            if e.code in (408, 429) or e.code >= 500:
                raise TransientFailure(msg) from e
            raise PermanentFailure(msg) from e
        except (
            httpx.TransportError,
            httpx2.TransportError,
        ) as e:  # the SDK uses httpx2 where installed
            raise TransientFailure(f"{type(e).__name__}: {e}") from e
        except (
            json.JSONDecodeError,
            UnicodeDecodeError,
            RecursionError,
        ) as e:  # HTML, cut off, or absurd
            raise TransientFailure(f"response body is not valid JSON ({e})") from e
        except (ValidationError, TypeError) as e:  # JSON, but not a generateContent response
            detail = first_error(e, "response") if isinstance(e, ValidationError) else str(e)
            raise PermanentFailure(f"response is not a generateContent reply ({detail})") from e
        text = resp.text
        if not text:
            raise PermanentFailure("response has no text (blocked or empty candidate)")
        usage = resp.usage_metadata
        return Completion(
            text=text,
            input_tokens=usage.prompt_token_count if usage else None,
            output_tokens=usage.candidates_token_count if usage else None,
        )
