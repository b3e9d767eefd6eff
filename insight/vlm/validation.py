"""Strict reply parsing plus the checks a schema cannot express (they depend on the request)."""

from __future__ import annotations

import json
import re
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from insight.schemas import GapProposal, Plan
from insight.schemas.vlm import BoundaryRefinement, FrameAlignment
from insight.vlm.config import BoundsConfig

M = TypeVar("M", bound=BaseModel)
_FENCE = re.compile(r"^```(?:json)?\s*\n(?P<body>.*)\n```$", re.S)


class ReplyRejected(ValueError):
    """A reply that is not valid JSON, violates the schema, or fails a request-level check."""


def _describe(err: ValidationError) -> str:
    parts = []
    for e in err.errors():
        loc = ".".join(str(x) for x in e["loc"]) or "reply"
        parts.append(f"{loc}: {e['msg']}")
    return "; ".join(parts)


def parse_reply(text: str, model: type[M]) -> M:
    """One JSON object (a surrounding ``` fence is tolerated, prose is not) validated as `model`."""
    body = text.strip()
    if m := _FENCE.match(body):
        body = m["body"].strip()
    try:
        data = json.loads(body)
    except json.JSONDecodeError as e:
        raise ReplyRejected(f"not valid JSON ({e.msg} at line {e.lineno} column {e.colno})") from e
    if not isinstance(data, dict):
        raise ReplyRejected(f"expected a JSON object, got {type(data).__name__}")
    try:
        return model.model_validate(data)
    except ValidationError as e:
        raise ReplyRejected(f"schema violation: {_describe(e)}") from e


def check_reply(result: BaseModel, fields: dict[str, Any], bounds: BoundsConfig) -> None:
    """Reject replies that are well-formed but unusable for this request."""
    if isinstance(result, Plan):
        known = set(fields.get("vocabulary", ()))
        in_vocab = [g for g in result.skill_gaps if g in known]
        if in_vocab:
            raise ReplyRejected(f"skill_gaps already in the vocabulary: {in_vocab}")
        if result.step_notes and len(result.step_notes) != len(result.primitive_sequence):
            raise ReplyRejected(
                f"step_notes has {len(result.step_notes)} entries for "
                f"{len(result.primitive_sequence)} steps"
            )
    elif isinstance(result, GapProposal):
        _check_gap(result, bounds)
    elif isinstance(result, FrameAlignment):
        n_steps, n_frames = len(fields["plan_labels"]), len(fields["captions"])
        if len(result.boundaries) != n_steps - 1:
            raise ReplyRejected(
                f"expected {n_steps - 1} boundaries for {n_steps} steps, got {len(result.boundaries)}"
            )
        bad = [b for b in result.boundaries if not 0 < b < n_frames]
        if bad:
            raise ReplyRejected(f"boundaries outside frames 1..{n_frames - 1}: {bad}")
    elif isinstance(result, BoundaryRefinement):
        lo, hi = fields["first_index"] + 1, fields["first_index"] + len(fields["captions"]) - 1
        if not lo <= result.frame <= hi:
            raise ReplyRejected(f"frame {result.frame} outside the window {lo}..{hi}")


def _check_gap(gap: GapProposal, bounds: BoundsConfig) -> None:
    if abs(gap.signed_magnitude_m) > bounds.max_translation_m:
        raise ReplyRejected(
            f"|signed_magnitude_m| = {abs(gap.signed_magnitude_m):g} m exceeds the bound "
            f"{bounds.max_translation_m:g} m"
        )
    if abs(gap.signed_magnitude_deg) > bounds.max_rotation_deg:
        raise ReplyRejected(
            f"|signed_magnitude_deg| = {abs(gap.signed_magnitude_deg):g} deg exceeds the bound "
            f"{bounds.max_rotation_deg:g} deg"
        )
    if not gap.already_complete and gap.magnitude == 0.0:
        raise ReplyRejected("zero magnitude while already_complete is false: no motion proposed")
