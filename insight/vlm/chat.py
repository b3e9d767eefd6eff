"""Shared machinery of the hosted/served backends: prompt → reply text → validated model.

Backends only implement `_send` (one HTTP request) and classify failures as transient (retried
with backoff) or permanent (reported at once). A reply that is not valid JSON, breaks the
schema or fails a request check gets up to `retry.max_repairs` repair turns that quote the problem.
"""

from __future__ import annotations

import json
import logging
import random
import time
from abc import abstractmethod
from dataclasses import dataclass, field
from pathlib import Path

from pydantic import ValidationError

from insight.schemas import HOME_STEP
from insight.vlm.base import ROLES, VLM, Answer, Request
from insight.vlm.cache import ResponseCache, cache_key
from insight.vlm.config import VLMConfig
from insight.vlm.errors import VLMError, VLMUnavailable, after_repairs
from insight.vlm.images import EncodedImage
from insight.vlm.prompting import Prompt, load_prompt
from insight.vlm.secrets import redact
from insight.vlm.validation import ReplyRejected, check_reply, parse_reply

log = logging.getLogger(__name__)

REQUIRED_IMAGES = {
    "propose_gap": ("scene", "wrist"),
    "oracle": ("before", "after"),
    "primitive_done": ("scene", "wrist"),
}
REPAIR = (
    "Your previous reply was rejected: {reason}. Reply again with only the corrected JSON "
    "object, following the format and rules given above."
)


class TransientFailure(Exception):
    """429, 5xx, timeout or dropped connection: worth another attempt after a pause."""

    def __init__(self, message: str, retry_after_s: float | None = None) -> None:
        super().__init__(message)
        self.retry_after_s = retry_after_s  # the server's Retry-After, when it sent one


class PermanentFailure(Exception):
    """A 4xx or malformed response: retrying the same request cannot help."""


@dataclass
class Turn:
    role: str  # "user" | "assistant"
    text: str
    images: list[EncodedImage] = field(default_factory=list)


@dataclass
class Completion:
    text: str
    input_tokens: int | None = None
    output_tokens: int | None = None


class ChatVLM(VLM):
    default_key_env: str = ""

    def __init__(self, config: VLMConfig, *, store_root: Path | None = None) -> None:
        super().__init__(config, store_root=store_root)
        unknown = set(config.prompts) - set(ROLES)
        if unknown:
            raise VLMError(
                "config", f"prompt pins for unknown roles {sorted(unknown)}; roles: {ROLES}"
            )
        self.prompts: dict[str, Prompt] = {r: load_prompt(r, config.prompts.get(r)) for r in ROLES}
        self.cache = (
            ResponseCache.in_store(self.store_root) if self.store_root and config.cache else None
        )

    @property
    def key_env(self) -> str:
        return self.config.api_key_env or self.default_key_env

    def prompt_ids(self) -> dict[str, str]:
        return {r: p.id for r, p in self.prompts.items()}

    @abstractmethod
    def _send(self, system: str, turns: list[Turn]) -> Completion:
        """One request; raise TransientFailure or PermanentFailure on failure."""

    def _answer(self, req: Request) -> Answer:
        missing = [k for k in REQUIRED_IMAGES.get(req.role, ()) if k not in req.images]
        if missing:
            raise VLMError(req.role, f"missing image(s): {', '.join(missing)}")
        prompt = self.prompts[req.role]
        text = prompt.render(**_render_fields(req))
        images = list(req.images.values())
        key = cache_key(
            {
                "backend": self.backend,
                "model": self.model,
                "base_url": self.config.base_url,
                "temperature": self.config.temperature,
                "max_output_tokens": self.config.max_output_tokens,
                "json_mode": self.config.json_mode,
                "role": req.role,
                "prompt": prompt.id,
                "text": text,
                "images": [im.sha256 for im in images],
                "bounds": self.config.bounds.model_dump(),
            }
        )
        model = req.response_model
        if self.cache and (hit := self.cache.get(key)) is not None:
            try:  # a cached reply passes the same checks as a fresh one
                return Answer(
                    check_reply(model.model_validate(hit["reply"]), req.fields, self.config.bounds),
                    prompt=prompt.id,
                    cached=True,
                )
            except (
                ValidationError,
                ReplyRejected,
            ) as e:  # older schema or checks: ask again, overwrite
                log.info("VLM %s: cache entry %s ignored (%s)", req.role, key[:12], e)

        turns = [Turn("user", text, images)]
        ans = Answer(result=None, prompt=prompt.id)  # type: ignore[arg-type]
        repairs = self.config.retry.max_repairs
        for attempt in range(repairs + 1):
            comp = self._send_with_retry(req.role, prompt.system, turns, ans)
            try:
                result = check_reply(parse_reply(comp.text, model), req.fields, self.config.bounds)
                break
            except ReplyRejected as e:
                if attempt == repairs:
                    raise VLMError(
                        req.role, f"invalid reply after {after_repairs(repairs)}: {e}"
                    ) from None
                log.info("VLM %s: reply rejected (%s); asking for a repair", req.role, e)
                turns += [Turn("assistant", comp.text), Turn("user", REPAIR.format(reason=e))]
        ans.result = result
        if self.cache:
            self.cache.put(
                key,
                {
                    "backend": self.backend,
                    "model": self.model,
                    "role": req.role,
                    "prompt": prompt.id,
                    "reply": result.model_dump(mode="json"),
                },
            )
        return ans

    def _send_with_retry(
        self, role: str, system: str, turns: list[Turn], ans: Answer
    ) -> Completion:
        """Retry transient failures with capped, jittered exponential backoff."""
        r = self.config.retry
        for attempt in range(r.max_retries + 1):
            ans.attempts += 1
            try:
                comp = self._send(system, turns)
            except PermanentFailure as e:
                raise VLMError(role, f"request refused: {redact(str(e))}") from None
            except TransientFailure as e:
                reason = redact(str(e))
                if attempt == r.max_retries:
                    raise VLMUnavailable(
                        role, f"gave up after {attempt + 1} attempts: {reason}"
                    ) from None
                delay = max(
                    r.backoff_s * 2**attempt * random.uniform(0.5, 1.0), e.retry_after_s or 0.0
                )
                delay = min(r.max_backoff_s, delay)
                log.warning(
                    "VLM %s: %s; retry %d/%d in %.2fs",
                    role,
                    reason,
                    attempt + 1,
                    r.max_retries,
                    delay,
                )
                time.sleep(delay)
                continue
            for name in ("input_tokens", "output_tokens"):
                if (n := getattr(comp, name)) is not None:
                    setattr(ans, name, (getattr(ans, name) or 0) + n)
            return comp
        raise AssertionError("unreachable")


def _numbered(lines: list[str], start: int = 0) -> str:
    return "\n".join(f"{i} | {line}" for i, line in enumerate(lines, start))


def _failed_attempts(attempts: list[dict]) -> str:
    if not attempts:
        return ""
    lines = []
    for a in attempts:
        amount = (
            f"{a['signed_magnitude_deg']:+g} deg"
            if a["axis"].startswith("dr")
            else f"{a['signed_magnitude_m']:+g} m"
        )
        looked = {
            True: "looked done right after",
            False: "did not look done right after",
            None: "not checked right after",
        }[a["looked_done"]]
        lines.append(
            f"- {a['axis']} {amount}: the step {looked}; the task failed: "
            f"{a['oracle_reasoning'] or 'no reason given'}"
        )
    return "Earlier attempts at this step were rejected:\n" + "\n".join(lines)


def _render_fields(req: Request) -> dict[str, str]:
    f = req.fields
    if req.role in ("plan", "segment_plan"):
        out = {
            "instruction": f["instruction"],
            "vocabulary": "\n".join(f"- {v}" for v in f["vocabulary"]) or "(none yet)",
        }
        if req.role == "plan":
            out["home"] = HOME_STEP
            out["context"] = f"Scene: {f['context']}" if f["context"] else ""
            out["images"] = (
                "The attached image is the current scene camera view." if req.images else ""
            )
        return out
    frames_note = (
        "The attached images are the frames in the same order, one per line." if req.images else ""
    )
    if req.role == "align_frames":
        n = len(f["plan_labels"])
        return {
            "n_steps": str(n),
            "n_boundaries": str(n - 1),
            "labels": "\n".join(f"{i}. {lab}" for i, lab in enumerate(f["plan_labels"], 1)),
            "n_frames": str(len(f["captions"])),
            "captions": _numbered(f["captions"]),
            "images": frames_note,
        }
    if req.role == "refine_boundary":
        first = f["first_index"]
        return {
            "before_label": f["before_label"],
            "after_label": f["after_label"],
            "captions": _numbered(f["captions"], first),
            "images": frames_note,
            "first_plus": str(first + 1),
            "last": str(first + len(f["captions"]) - 1),
        }
    if req.role == "propose_gap":
        prev = f["previous"]
        return {
            "label": f["label"],
            "previous": (
                f"The step before this one was also new; its proposal was: {json.dumps(prev)}"
                if prev
                else ""
            ),
            "failed": _failed_attempts(f.get("failed", [])),
        }
    if req.role == "oracle":
        return {"task": f["task"]}
    return {"label": f["label"]}
