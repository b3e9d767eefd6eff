"""The one VLM interface: a method per role, each returning a validated pydantic model.

Role methods only package their inputs into a `Request`; backends answer requests in
`_answer`. Keeping every call on that one path gives all backends the same validation, the same
ledger records and the same request fingerprint (used by cassettes).
"""

from __future__ import annotations

import hashlib
import json
import time
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

from pydantic import BaseModel

from insight.schemas import HOME_STEP, GapAttempt, GapProposal, OracleVerdict, Plan, PrimitiveDone
from insight.schemas.vlm import BoundaryRefinement, FrameAlignment
from insight.vlm.config import VLMConfig
from insight.vlm.errors import VLMError
from insight.vlm.images import EncodedImage, ImageInput, encode_image
from insight.vlm.ledger import CallRecord, Ledger

RESPONSE_MODELS: dict[str, type[BaseModel]] = {
    "segment_plan": Plan,
    "align_frames": FrameAlignment,
    "refine_boundary": BoundaryRefinement,
    "plan": Plan,
    "propose_gap": GapProposal,
    "oracle": OracleVerdict,
    "primitive_done": PrimitiveDone,
}
ROLES = tuple(RESPONSE_MODELS)


@dataclass
class Request:
    """A role's inputs: JSON-able fields plus images named by what they show."""

    role: str
    fields: dict[str, Any]
    images: dict[str, EncodedImage] = field(
        default_factory=dict
    )  # ordered as the prompt names them

    @property
    def response_model(self) -> type[BaseModel]:
        return RESPONSE_MODELS[self.role]

    def fingerprint(self) -> str:
        """Backend-independent identity of the request (cassette lookup)."""
        blob = json.dumps(
            {
                "role": self.role,
                "fields": self.fields,
                "images": {k: v.sha256 for k, v in self.images.items()},
            },
            sort_keys=True,
            default=str,
        )
        return hashlib.sha256(blob.encode()).hexdigest()


@dataclass
class Answer:
    result: BaseModel
    prompt: str = "-"
    cached: bool = False
    attempts: int = 0
    input_tokens: int | None = None
    output_tokens: int | None = None


class VLMInfo(BaseModel):
    """What produced a VLM's answers; put it in a publication's lineage `extra`."""

    backend: str
    model: str
    prompts: dict[str, str]  # role -> prompt id ("plan.v1#1a2b3c4d"); empty for grounded backends


class VLM(ABC):
    backend: ClassVar[str]

    def __init__(self, config: VLMConfig, *, store_root: Path | None = None) -> None:
        self.config = config
        self.store_root = Path(store_root) if store_root else None
        self.ledger = Ledger.in_store(self.store_root) if self.store_root else Ledger()

    @property
    def model(self) -> str:
        return self.config.model or self.backend

    def prompt_ids(self) -> dict[str, str]:
        return {}

    def info(self) -> VLMInfo:
        return VLMInfo(backend=self.backend, model=self.model, prompts=self.prompt_ids())

    # ------------------------------------------------------------------ roles
    def segment_plan(self, instruction: str, example_primitives: Sequence[str]) -> Plan:
        """Ordered primitives of a demonstrated task; labels outside the examples are gaps."""
        return self._run(
            Request(
                "segment_plan", {"instruction": instruction, "vocabulary": list(example_primitives)}
            )
        )

    def align_frames(
        self,
        plan_labels: Sequence[str],
        captions: Sequence[str],
        images: Sequence[ImageInput] = (),
    ) -> FrameAlignment:
        """First frame of each plan step after the first, over per-frame motion captions."""
        if len(plan_labels) < 1 or len(captions) < len(plan_labels):
            raise VLMError(
                "align_frames",
                f"need at least one frame per step "
                f"({len(captions)} frames, {len(plan_labels)} steps)",
            )
        return self._run(
            Request(
                "align_frames",
                {"plan_labels": list(plan_labels), "captions": list(captions)},
                self._frames(images, len(captions), "align_frames"),
            )
        )

    def refine_boundary(
        self,
        before_label: str,
        after_label: str,
        captions: Sequence[str],
        images: Sequence[ImageInput] = (),
        first_index: int = 0,
    ) -> BoundaryRefinement:
        """Refine one boundary inside a window of frames numbered from `first_index`."""
        if len(captions) < 2:
            raise VLMError("refine_boundary", "the window needs at least two frames")
        return self._run(
            Request(
                "refine_boundary",
                {
                    "before_label": before_label,
                    "after_label": after_label,
                    "captions": list(captions),
                    "first_index": first_index,
                },
                self._frames(images, len(captions), "refine_boundary"),
            )
        )

    def plan(
        self,
        instruction: str,
        vocabulary: Sequence[str],
        images: Sequence[ImageInput] = (),
        context: str = "",
    ) -> Plan:
        """Primitive sequence for a new task; steps outside `vocabulary` are skill gaps.

        `HOME_STEP` is always offered with the vocabulary (appended when absent): the robot runs
        it with its own homing routine, so a plan may home the arm between two parts of a task."""
        vocab = list(dict.fromkeys([*vocabulary, HOME_STEP]))
        return self._run(
            Request(
                "plan",
                {"instruction": instruction, "vocabulary": vocab, "context": context},
                {f"scene_{i}": self._img(im) for i, im in enumerate(images)},
            )
        )

    def propose_gap(
        self,
        label: str,
        images: Mapping[str, ImageInput] | Sequence[ImageInput | None],
        previous: GapProposal | None = None,
        failed: Sequence[GapAttempt] = (),
    ) -> GapProposal:
        """Single-axis motion for one gap; `images` is (scene, wrist) or an observation's dict.

        `previous`: the proposal for the gap right before this one in the same rollout (no known
        primitive in between). `failed`: earlier rejected attempts at this gap (failure-aware)."""
        scene, wrist = _scene_wrist(images)
        return self._run(
            Request(
                "propose_gap",
                {
                    "label": label,
                    "previous": previous.model_dump() if previous else None,
                    "failed": [a.model_dump() for a in failed],
                },
                self._named(scene=scene, wrist=wrist),
            )
        )

    def oracle(
        self, task: str, before_image: ImageInput | None, after_image: ImageInput | None
    ) -> OracleVerdict:
        """Was the task achieved, judged from scene images before and after the attempt."""
        return self._run(
            Request("oracle", {"task": task}, self._named(before=before_image, after=after_image))
        )

    def primitive_done(
        self, label: str, scene_image: ImageInput | None, wrist_image: ImageInput | None
    ) -> PrimitiveDone:
        """Has the running primitive finished (one vote; see CompletionVoter)."""
        return self._run(
            Request(
                "primitive_done",
                {"label": label},
                self._named(scene=scene_image, wrist=wrist_image),
            )
        )

    # -------------------------------------------------------------- plumbing
    def _img(self, image: ImageInput) -> EncodedImage:
        return encode_image(image, self.config.image_format)

    def _named(self, **images: ImageInput | None) -> dict[str, EncodedImage]:
        return {k: self._img(v) for k, v in images.items() if v is not None}

    def _frames(self, images: Sequence[ImageInput], n: int, role: str) -> dict[str, EncodedImage]:
        if images and len(images) != n:
            raise VLMError(role, f"{len(images)} images for {n} frame captions")
        return {f"frame_{i}": self._img(im) for i, im in enumerate(images)}

    def _run(self, req: Request) -> Any:
        start = time.perf_counter()
        rec = CallRecord(role=req.role, backend=self.backend, model=self.model, prompt="-")
        try:
            ans = self._answer(req)
        except VLMError as e:
            rec.ok, rec.error = False, e.reason[:200]
            rec.latency_s = time.perf_counter() - start
            self.ledger.add(rec)
            raise
        rec.prompt, rec.cached, rec.attempts = ans.prompt, ans.cached, ans.attempts
        rec.input_tokens, rec.output_tokens = ans.input_tokens, ans.output_tokens
        rec.cost_usd = self._cost(ans)
        rec.latency_s = time.perf_counter() - start
        self.ledger.add(rec)
        return ans.result

    def _cost(self, ans: Answer) -> float | None:
        p = self.config.pricing
        if ans.cached or ans.input_tokens is None or not (p.input_per_mtok or p.output_per_mtok):
            return None
        return (
            ans.input_tokens * p.input_per_mtok + (ans.output_tokens or 0) * p.output_per_mtok
        ) / 1e6

    @abstractmethod
    def _answer(self, req: Request) -> Answer:
        """Produce a validated answer or raise VLMError naming the role."""


def _scene_wrist(images) -> tuple[ImageInput | None, ImageInput | None]:
    if isinstance(images, Mapping):
        return images.get("scene"), images.get("wrist")
    if len(images) != 2:
        raise VLMError("propose_gap", f"expected (scene, wrist) images, got {len(images)}")
    return images[0], images[1]
