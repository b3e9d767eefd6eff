"""Expected motion signature of a primitive label: from a known spec, else from its words."""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping

from insight.schemas import GripperEvent, MotionTag, Primitive, PrimitiveSpec

# Ordered rules: the first whose pattern matches the label wins.
_RULES: tuple[tuple[str, MotionTag | None, int, GripperEvent], ...] = (
    (r"\b(close|shut)\b.*\bgripper\b|\bgrasp|\bgrip\b|\bgrab", None, 0, GripperEvent.CLOSE),
    (r"\bopen\b.*\bgripper\b|\brelease|\blet go|\bungrasp", None, 0, GripperEvent.OPEN),
    (r"\b(twist|unscrew|screw|turn|spin|yaw)", MotionTag.RZ, 0, GripperEvent.NONE),
    (r"\b(pour|tilt|pitch|flip|roll|upright|tip)\b", MotionTag.RXY, 0, GripperEvent.NONE),
    (r"\b(lift|raise|up|upward|upwards|ascend)\b", MotionTag.Z, 1, GripperEvent.NONE),
    (
        r"\b(lower|descend|down|downward|insert|press|scoop|dip)\b",
        MotionTag.Z,
        -1,
        GripperEvent.NONE,
    ),
)


def infer_signature(label: str) -> Primitive:
    """Signature of a label from simple word rules; translation in xy when nothing matches."""
    text = label.lower()
    for pattern, axis, direction, event in _RULES:
        if re.search(pattern, text):
            return Primitive(
                label=label, dominant_axis=axis, direction=direction, gripper_event=event
            )
    return Primitive(label=label, dominant_axis=MotionTag.XY)


def from_spec(spec: PrimitiveSpec) -> Primitive:
    return Primitive(
        label=spec.label,
        dominant_axis=spec.dominant_axis,
        direction=spec.direction,
        gripper_event=spec.gripper_event,
    )


def resolve_signatures(
    labels: Iterable[str], known: Mapping[str, Primitive] | None = None
) -> list[Primitive]:
    """Signatures for plan labels: a known entry (TaskSpec / vocabulary) wins over the rules."""
    known = known or {}
    return [known.get(label) or infer_signature(label) for label in labels]
