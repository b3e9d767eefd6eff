"""The `vlm` method (the paper's): the VLM places boundaries over captioned, subsampled frames,
then each boundary is refined inside a local window; gripper transitions stay hard boundaries."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np

from insight.schemas import GripperEvent, Primitive
from insight.segmentation.aligner import frame_costs
from insight.segmentation.captions import Captions, GripperTransition, format_caption
from insight.segmentation.config import SegmentConfig
from insight.segmentation.models import EpisodeSegmentation, Segment, SegmentationError


class FrameAligner(Protocol):
    """The part of `insight.vlm.base.VLM` the `vlm` method needs."""

    def align_frames(
        self, plan_labels: Sequence[str], captions: Sequence[str], images: Sequence = ()
    ): ...

    def refine_boundary(
        self,
        before_label: str,
        after_label: str,
        captions: Sequence[str],
        images: Sequence = (),
        first_index: int = 0,
    ): ...


def _caption_lines(
    c: Captions, frames: Sequence[int], events: list[GripperTransition], first: int = 0
) -> list[str]:
    """Caption lines numbered by position (`first` + k), which is what the VLM answers in.

    A transition between two subsampled frames is reported on the later one."""
    lines = []
    prev = frames[0] - 1 if frames else 0
    for k, t in enumerate(frames):
        seen = [GripperTransition(t, e.event) for e in events if prev < e.frame <= t]
        lines.append(format_caption(c, t, seen).replace(f"Frame {t} ", f"Frame {first + k} ", 1))
        prev = t
    return lines


def _motion_refine(
    before: Primitive, after: Primitive, c: Captions, lo: int, hi: int, cfg: SegmentConfig
) -> int:
    """Change-point in (lo, hi]: frames before it fit `before`, frames from it fit `after`."""
    a = frame_costs(before, c, cfg.aligner)[lo:hi]
    b = frame_costs(after, c, cfg.aligner, order=1)[lo:hi]
    total = np.concatenate([[0.0], np.cumsum(a)]) + np.concatenate(
        [np.cumsum(b[::-1])[::-1], [0.0]]
    )
    return lo + 1 + int(np.argmin(total[1:]))


def _snap(after: Primitive, guess: int, lo: int, hi: int, events: list[GripperTransition]) -> int:
    """A gripper primitive starts at its transition (inside the window) whatever the guess."""
    if after.gripper_event is not GripperEvent.NONE:
        hits = [e.frame for e in events if e.event is after.gripper_event and lo < e.frame <= hi]
        if hits:
            return min(hits, key=lambda f: abs(f - guess))
    return guess


def _gripper_anchors(plan: list[Primitive], events: list[GripperTransition]) -> dict[int, int]:
    """Boundary index -> frame for each boundary into a gripper step, when the demo's transitions
    are the plan's gripper steps one to one and in order (the common case; a regrasp is not)."""
    steps = [j for j, p in enumerate(plan) if p.gripper_event is not GripperEvent.NONE and j > 0]
    wanted = [p.gripper_event for p in plan if p.gripper_event is not GripperEvent.NONE]
    first_is_gripper = bool(plan) and plan[0].gripper_event is not GripperEvent.NONE
    if first_is_gripper or [e.event for e in events] != wanted:
        return {}
    return {j - 1: e.frame for j, e in zip(steps, events, strict=True)}


def _fit(bounds: list[int], anchors: dict[int, int], n: int) -> list[int]:
    """`bounds` with the anchors in place and every other boundary moved as little as needed to
    keep them strictly increasing inside 1..n-1 (anchors are increasing themselves)."""
    out = list(bounds)
    for j, f in anchors.items():
        out[j] = f
    fixed = {-1: 0, len(out): n, **anchors}
    keys = sorted(fixed)
    for a, b in zip(keys, keys[1:], strict=False):  # the free boundaries between two fixed ones
        free = range(a + 1, b)
        for k, j in enumerate(free):
            low = (out[j - 1] if j - 1 in free else fixed[a]) + 1
            out[j] = min(max(out[j], low), fixed[b] - (len(free) - k))
    return out


def _refine_vlm(
    vlm: FrameAligner,
    before: Primitive,
    after: Primitive,
    c: Captions,
    events: list[GripperTransition],
    frames: np.ndarray | None,
    guess: int,
    floor: int,
    ceil: int,
    cfg: SegmentConfig,
) -> tuple[int, int]:
    """(frame, calls): the VLM's boundary in a window of `refine_window` frames each side of the
    guess, inside (floor, ceil). An answer within two frames of an edge the window could have
    crossed says the change may lie beyond it (the coarse pass was more than a window off): the
    next window reaches `2 * refine_window` frames past that answer, keeping three frames on its
    side so a change that was there after all is read inside, up to `recenter` times."""
    w, calls = cfg.vlm.refine_window, 0
    lo, hi = max(floor, guess - w), min(ceil, guess + w) - 1
    for _ in range(cfg.vlm.recenter + 1):
        if hi - lo < 1:
            break
        window = list(range(lo, hi + 1))
        ans = vlm.refine_boundary(
            before.label,
            after.label,
            _caption_lines(c, window, events, lo),
            [frames[t] for t in window] if frames is not None else [],
            first_index=lo,
        )
        calls += 1
        guess = min(max(int(ans.frame), lo + 1), hi)
        low, high = guess <= lo + 2 and lo > floor, guess >= hi - 1 and hi < ceil - 1
        if low == high:  # inside the window (or a window too short to tell)
            break
        if low:
            lo, hi = max(floor, guess - 2 * w + 2), min(ceil - 1, guess + 3)
        else:
            lo, hi = max(floor, guess - 3), min(ceil - 1, guess + 2 * w - 2)
    return guess, calls


def align_with_vlm(
    vlm: FrameAligner,
    plan: list[Primitive],
    captions: Captions,
    events: list[GripperTransition],
    frames: np.ndarray | None,
    cfg: SegmentConfig,
    *,
    episode_index: int = 0,
    instruction: str = "",
) -> EpisodeSegmentation:
    """Segment one demo with VLM calls: one `align_frames`, then each motion boundary refined in
    a local window (`vlm.refine`: `refine_boundary` calls, moved on while the answer sits at the
    window's edge, or the motion change point). A boundary into a gripper step is its
    transition: the demo's transitions taken in order when they match the plan's gripper steps,
    else the transition nearest the refined guess inside its window.
    `frames` are the camera images (T, H, W, 3) or None."""
    n = len(captions)
    labels = [p.label for p in plan]
    sub = list(range(0, n, cfg.vlm.subsample))
    images = [frames[t] for t in sub] if frames is not None else []
    reply = vlm.align_frames(labels, _caption_lines(captions, sub, events), images)
    calls = 1
    if len(reply.boundaries) != len(plan) - 1:
        raise SegmentationError(
            f"VLM returned {len(reply.boundaries)} boundaries for {len(plan)} plan steps"
        )
    if reply.boundaries and not (0 < reply.boundaries[0] and reply.boundaries[-1] < len(sub)):
        raise SegmentationError(f"VLM boundaries {reply.boundaries} outside 1..{len(sub) - 1}")
    anchors = _gripper_anchors(plan, events)
    bounds = _fit([sub[b] for b in reply.boundaries], anchors, n)
    w = cfg.vlm.refine_window
    refined: list[int] = []
    for j, guess in enumerate(bounds):
        floor = refined[-1] if refined else 0
        if j in anchors:
            refined.append(max(guess, floor + 1))
            continue
        ceil = bounds[j + 1] if j + 1 < len(bounds) else n
        lo, hi = max(floor, guess - w), min(ceil, guess + w) - 1
        before, after = plan[j], plan[j + 1]
        if hi - lo >= 1 and w > 0:
            if cfg.vlm.refine == "vlm":
                guess, k = _refine_vlm(
                    vlm, before, after, captions, events, frames, guess, floor, ceil, cfg
                )
                calls += k
                lo, hi = max(floor, guess - w), min(ceil, guess + w) - 1
            else:
                guess = _motion_refine(before, after, captions, lo, hi + 1, cfg)
        guess = _snap(after, guess, lo, hi, events)
        refined.append(max(guess, floor + 1))
    if refined and refined[-1] >= n:
        raise SegmentationError(f"boundaries {refined} do not fit {n} frames")
    edges = [0, *refined, n]
    segments = [
        Segment(label=lab, start=a, end=b)
        for lab, a, b in zip(labels, edges, edges[1:], strict=False)
    ]
    return EpisodeSegmentation(
        episode_index=episode_index,
        instruction=instruction,
        num_frames=n,
        method="vlm",
        segments=segments,
        vlm_calls=calls,
    )
