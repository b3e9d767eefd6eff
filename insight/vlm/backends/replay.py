"""Answers from a recorded cassette (JSONL, one call per line), for tests and demos.

Record one by wrapping any VLM in `CassetteRecorder`. Lookup is by the request fingerprint
(role, inputs, image hashes) or, with `replay.match: role_order`, by call order within a role
(for runs whose images differ from the recording). Replayed replies are re-validated.
"""

from __future__ import annotations

import json
from collections import defaultdict, deque
from pathlib import Path

from pydantic import ValidationError

from insight.vlm.base import VLM, Answer, Request
from insight.vlm.config import VLMConfig
from insight.vlm.errors import VLMError
from insight.vlm.registry import register_backend
from insight.vlm.validation import ReplyRejected, check_reply


@register_backend("replay")
class ReplayVLM(VLM):
    backend = "replay"

    def __init__(
        self, config: VLMConfig, *, store_root: Path | None = None, cassette: Path | None = None
    ) -> None:
        super().__init__(config, store_root=store_root)
        path = cassette or config.replay.cassette
        if path is None or not Path(path).is_file():
            raise VLMError("config", f"replay cassette not found: {path} (set vlm.replay.cassette)")
        self.entries = [json.loads(line) for line in Path(path).read_text().splitlines() if line]
        self._queues: dict[str, deque] = defaultdict(deque)
        by = "fingerprint" if config.replay.match == "exact" else "role"
        for e in self.entries:
            self._queues[e[by]].append(e)
        self._last: dict[str, dict] = {}
        self.recorded = {e.get("backend", "?") for e in self.entries}

    @property
    def model(self) -> str:
        return "+".join(sorted(self.recorded)) or "empty"

    def _answer(self, req: Request) -> Answer:
        key = req.fingerprint() if self.config.replay.match == "exact" else req.role
        queue = self._queues.get(key)
        if queue:  # serve recordings in order; the last one repeats for identical requests
            self._last[key] = queue.popleft()
        entry = self._last.get(key)
        if entry is None:
            raise VLMError(req.role, f"no cassette entry for this request ({key[:12]})")
        try:
            result = check_reply(
                req.response_model.model_validate(entry["reply"]), req.fields, self.config.bounds
            )
        except (ValidationError, ReplyRejected) as e:
            raise VLMError(req.role, f"cassette reply is invalid: {e}") from None
        return Answer(result, prompt=entry.get("prompt", "-"))


class CassetteRecorder(VLM):
    """Wraps a VLM and appends every answered call to a cassette file."""

    def __init__(self, inner: VLM, path: Path) -> None:
        super().__init__(inner.config)
        self.inner, self.path = inner, Path(path)
        self.ledger = inner.ledger
        self.backend = inner.backend  # type: ignore[misc]

    @property
    def model(self) -> str:
        return self.inner.model

    def prompt_ids(self) -> dict[str, str]:
        return self.inner.prompt_ids()

    def _answer(self, req: Request) -> Answer:
        ans = self.inner._answer(req)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with open(self.path, "a") as f:
            f.write(
                json.dumps(
                    {
                        "role": req.role,
                        "fingerprint": req.fingerprint(),
                        "backend": self.backend,
                        "prompt": ans.prompt,
                        "fields": req.fields,
                        "reply": ans.result.model_dump(mode="json"),
                    },
                    default=str,
                )
                + "\n"
            )
        return ans
