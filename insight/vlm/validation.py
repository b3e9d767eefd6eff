"""Strict reply parsing plus the checks a schema cannot express (they depend on the request)."""

from __future__ import annotations

import json
import math
import re
from typing import Any

from pydantic import BaseModel, ValidationError

from insight.schemas import HOME_STEP, GapProposal, Plan
from insight.schemas.vlm import BoundaryRefinement, FrameAlignment
from insight.vlm.config import BoundsConfig

_FENCE = re.compile(r"^```(?:json)?\s*\n(?P<body>.*)\n```$", re.S)


class ReplyRejected(ValueError):
    """A reply that is not valid JSON, violates the schema, or fails a request-level check."""


def _describe(err: ValidationError) -> str:
    parts = []
    for e in err.errors():
        loc = ".".join(str(x) for x in e["loc"]) or "reply"
        parts.append(f"{loc}: {e['msg']}")
    return "; ".join(parts)


def parse_reply[M: BaseModel](text: str, model: type[M]) -> M:
    """One JSON object (a surrounding ``` fence is tolerated, prose is not) validated as `model`."""
    body = text.strip()
    if m := _FENCE.match(body):
        body = m["body"].strip()
    try:
        data = json.loads(body)
    except json.JSONDecodeError as e:
        raise ReplyRejected(f"not valid JSON ({e.msg} at line {e.lineno} column {e.colno})") from e
    except RecursionError:  # a reply nested thousands deep: no schema has that shape
        raise ReplyRejected("JSON nested too deeply") from None
    if not isinstance(data, dict):
        raise ReplyRejected(f"expected a JSON object, got {type(data).__name__}")
    try:
        return model.model_validate(data)
    except ValidationError as e:
        raise ReplyRejected(f"schema violation: {_describe(e)}") from e


def check_reply[M: BaseModel](result: M, fields: dict[str, Any], bounds: BoundsConfig) -> M:
    """Reject replies that are well-formed but unusable for this request; return the reply,
    a plan with its near-miss rewordings of known labels mapped back (`canonical_plan`)."""
    if isinstance(result, Plan):
        return canonical_plan(result, fields.get("vocabulary", ()))  # type: ignore[return-value]
    if isinstance(result, GapProposal):
        _check_gap(result, bounds)
    elif isinstance(result, FrameAlignment):
        n_steps, n_frames = len(fields["plan_labels"]), len(fields["captions"])
        if len(result.boundaries) != n_steps - 1:
            raise ReplyRejected(
                f"expected {n_steps - 1} boundaries for {n_steps} steps, "
                f"got {len(result.boundaries)}"
            )
        bad = [b for b in result.boundaries if not 0 < b < n_frames]
        if bad:
            raise ReplyRejected(f"boundaries outside frames 1..{n_frames - 1}: {bad}")
    elif isinstance(result, BoundaryRefinement):
        lo, hi = fields["first_index"] + 1, fields["first_index"] + len(fields["captions"]) - 1
        if not lo <= result.frame <= hi:
            raise ReplyRejected(f"frame {result.frame} outside the window {lo}..{hi}")
    return result


_ARTICLES = {"a", "an", "the"}


def normalize_label(label: str) -> str:
    """Case, punctuation, articles and spacing removed: "Move the gripper to the block." and
    "move gripper to block" are one label."""
    words = re.sub(r"[^a-z0-9]+", " ", label.lower()).split()
    return " ".join(w for w in words if w not in _ARTICLES)


def canonical_plan(plan: Plan, vocabulary) -> Plan:
    """Every step must be a vocabulary label, `HOME_STEP` (known to every robot, whatever the
    vocabulary) or a listed skill gap. A step or gap that is a near-miss rewording of a known label
    (`normalize_label` equal) becomes that label, so a known step never reaches the gap controller;
    anything else unlisted rejects the plan (re-ask)."""
    vocabulary = list(dict.fromkeys([*vocabulary, HOME_STEP]))
    known = {normalize_label(v): v for v in vocabulary}
    gaps = {normalize_label(g): g for g in plan.skill_gaps if normalize_label(g) not in known}

    def resolve(step: str) -> str:
        if step in vocabulary:
            return step
        key = normalize_label(step)
        if key in known:
            return known[key]
        if key in gaps:
            return gaps[key]
        raise ReplyRejected(
            f"plan step {step!r} is neither a known primitive nor listed in skill_gaps"
        )

    steps = [resolve(s) for s in plan.primitive_sequence]
    missing = [g for g in gaps.values() if g not in steps]
    if missing:
        raise ReplyRejected(f"skill_gaps {missing} do not appear in primitive_sequence")
    if plan.step_notes and len(plan.step_notes) != len(steps):
        raise ReplyRejected(f"step_notes has {len(plan.step_notes)} entries for {len(steps)} steps")
    gap_list = list(dict.fromkeys(s for s in steps if s in gaps.values()))
    return plan.model_copy(
        update={
            "primitive_sequence": steps,
            "skill_gaps": gap_list,
            "requires_new_primitive": bool(gap_list),
        }
    )


def _check_gap(gap: GapProposal, bounds: BoundsConfig) -> None:
    if not (math.isfinite(gap.signed_magnitude_m) and math.isfinite(gap.signed_magnitude_deg)):
        raise ReplyRejected("signed magnitude is not a finite number")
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
