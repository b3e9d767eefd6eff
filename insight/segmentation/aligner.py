"""The `aligner` method: dynamic programming of plan primitives onto motion captions.

Gripper transitions are hard boundaries: the demo is cut at every transition and each chunk
starts with the plan's gripper primitive of that type, followed by the plan's motion primitives
up to the next gripper primitive. Within a chunk, a DP picks the boundaries that minimise the
per-frame cost of the frames' dominant-axis tags against each primitive's signature, subject to
min/max segment lengths.

Documented rules:
- Retry (regrasp): when the transitions show a gripper event followed by its undo and the same
  event again where the plan expects it once (close, open, close), the first event's chunk is
  labeled with that gripper primitive only, and the undo chunk with the opposite gripper
  primitive followed by the motion primitives that led to the event (the re-approach).
- Missing motion: a motion primitive whose aligned segment holds not one frame of its own motion
  is, with `missing_primitive: merge`, dropped and its chunk re-aligned (its frames go to the
  neighbours; the label is listed in `merged`); with `error` it raises `SegmentationError`. A
  chunk that cannot hold its primitives at `min_segment_frames` each is always an error.
- Idle frames between two motion primitives go to the earlier one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from insight.schemas import GripperEvent, MotionTag, Primitive
from insight.segmentation.captions import CHANNELS, Captions, GripperTransition
from insight.segmentation.config import AlignerConfig
from insight.segmentation.models import EpisodeSegmentation, Segment, SegmentationError

_OPPOSITE = {GripperEvent.OPEN: GripperEvent.CLOSE, GripperEvent.CLOSE: GripperEvent.OPEN}
_DEFAULT_GRIPPER_LABEL = {GripperEvent.OPEN: "open gripper", GripperEvent.CLOSE: "close gripper"}


def frame_costs(p: Primitive, captions: Captions, cfg: AlignerConfig, order: int = 0) -> np.ndarray:
    """Cost of labeling each frame with primitive p.

    0: p's motion alone; half the mismatch cost: p's channel moves but another one too (a
    diagonal approach); idle cost for still frames; the mismatch cost otherwise. Later
    primitives pay a hair more for idle and mixed frames, so those go to the earlier one.
    """
    tags = np.array([t.value for t in captions.tags])
    idle = tags == MotionTag.IDLE.value
    if p.gripper_event is not GripperEvent.NONE or p.dominant_axis is None:
        return np.where(idle, 0.0, cfg.mismatch_cost)
    ch = CHANNELS.index(p.dominant_axis)
    active = captions.scores >= 1.0
    own = active[:, ch]
    if p.direction and p.dominant_axis in (MotionTag.Z, MotionTag.RZ):  # xy/rxy carry no sign
        col = 2 if p.dominant_axis is MotionTag.Z else 5
        own &= np.sign(captions.delta[:, col]) == p.direction
    others = np.delete(active, ch, axis=1).any(axis=1)
    eps = 1e-3 * order
    cost = np.full(len(tags), cfg.mismatch_cost)
    cost[own & others] = 0.5 * cfg.mismatch_cost + eps
    cost[own & ~others] = 0.0
    cost[idle] = cfg.idle_cost + eps
    return cost


@dataclass(frozen=True)
class _Chunk:
    start: int
    end: int
    primitives: list[Primitive]  # first is the gripper primitive when the chunk starts at one


def _split_plan(
    plan: list[Primitive],
) -> tuple[list[Primitive], list[tuple[Primitive, list[Primitive]]]]:
    """(motion primitives before the first gripper primitive, [(gripper primitive, motions)])."""
    head: list[Primitive] = []
    blocks: list[tuple[Primitive, list[Primitive]]] = []
    for p in plan:
        if p.gripper_event is not GripperEvent.NONE:
            blocks.append((p, []))
        elif blocks:
            blocks[-1][1].append(p)
        else:
            head.append(p)
    return head, blocks


def _gripper_label(plan: list[Primitive], event: GripperEvent) -> Primitive:
    for p in plan:
        if p.gripper_event is event:
            return p
    return Primitive(label=_DEFAULT_GRIPPER_LABEL[event], gripper_event=event)


def _chunks(
    plan: list[Primitive], events: list[GripperTransition], num_frames: int
) -> list[_Chunk]:
    """Cut the demo at gripper transitions and give each piece its primitives (see rules)."""
    head, blocks = _split_plan(plan)
    observed = [e.event for e in events]
    expected = [g.gripper_event for g, _ in blocks]
    pieces: list[list[Primitive]] = [head]
    lead_in = head  # motions that led to the current plan block (re-done after a retry)
    i = j = 0
    while i < len(observed) and j < len(blocks):
        g, motions = blocks[j]
        retry = (
            observed[i] is g.gripper_event
            and i + 2 < len(observed)
            and observed[i + 1] is _OPPOSITE[g.gripper_event]
            and observed[i + 2] is g.gripper_event
            and len(observed) - i - 2 >= len(blocks) - j
        )
        if retry:
            pieces += [[g], [_gripper_label(plan, observed[i + 1]), *lead_in]]
            i += 2
            continue
        if observed[i] is not g.gripper_event:
            break
        pieces.append([g, *motions])
        lead_in = motions
        i += 1
        j += 1
    if i != len(observed) or j != len(blocks):
        raise SegmentationError(
            f"gripper transitions {[e.value for e in observed]} (at frames "
            f"{[e.frame for e in events]}) do not match the plan's {[e.value for e in expected]}"
        )
    cuts = [0, *(e.frame for e in events), num_frames]
    return [_Chunk(cuts[k], cuts[k + 1], prims) for k, prims in enumerate(pieces)]


def _dp_chunk(chunk: _Chunk, captions: Captions, cfg: AlignerConfig) -> list[Segment]:
    """Min-cost contiguous split of one chunk into its primitives, in order."""
    n, length = len(chunk.primitives), chunk.end - chunk.start
    lo, hi = cfg.min_segment_frames, cfg.max_segment_frames
    inf = float("inf")
    # D[k][e]: best cost of frames [0, e) as primitives 0..k-1; back[k][e]: where k-1 starts
    D = np.full((n + 1, length + 1), inf)
    back = np.full((n + 1, length + 1), -1, dtype=int)
    D[0][0] = 0.0
    for k, p in enumerate(chunk.primitives, start=1):
        c = frame_costs(p, captions, cfg, order=k)[chunk.start : chunk.end]
        P = np.concatenate([[0.0], np.cumsum(c)])
        base = D[k - 1] - P  # a segment [s, e) costs P[e] - P[s]
        for e in range(lo, length + 1):
            s_lo = max(0, e - hi)
            window = base[s_lo : e - lo + 1]
            s = int(np.argmin(window))
            if window[s] < inf:
                D[k][e], back[k][e] = window[s] + P[e], s + s_lo
    if not np.isfinite(D[n][length]):
        raise SegmentationError(
            f"plan has more primitives than frames {chunk.start}-{chunk.end} can hold "
            f"({n} x min {lo} frames): {[p.label for p in chunk.primitives]}"
        )
    segments: list[Segment] = []
    e = length
    for k in range(n, 0, -1):
        s = int(back[k][e])
        segments.append(
            Segment(label=chunk.primitives[k - 1].label, start=chunk.start + s, end=chunk.start + e)
        )
        e = s
    return segments[::-1]


def _has_motion(p: Primitive, seg: Segment, captions: Captions, cfg: AlignerConfig) -> bool:
    if p.gripper_event is not GripperEvent.NONE or p.dominant_axis is None:
        return True
    return bool(
        (frame_costs(p, captions, cfg)[seg.start : seg.end] < cfg.mismatch_cost * 0.75).any()
    )


def _align_chunk(
    chunk: _Chunk, captions: Captions, cfg: AlignerConfig
) -> tuple[list[Segment], list[str]]:
    """DP over one chunk, merging away (or refusing) motion primitives with no motion."""
    if not chunk.primitives:
        raise SegmentationError(f"frames {chunk.start}-{chunk.end} have no plan primitive")
    merged: list[str] = []
    prims = list(chunk.primitives)
    while True:
        segments = _dp_chunk(_Chunk(chunk.start, chunk.end, prims), captions, cfg)
        empty = [
            k
            for k, (p, seg) in enumerate(zip(prims, segments, strict=True))
            if not _has_motion(p, seg, captions, cfg)
        ]
        if not empty or len(prims) == 1:  # a lone primitive owns its chunk whatever the motion
            return segments, merged
        p, seg = prims[empty[0]], segments[empty[0]]
        if cfg.missing_primitive == "error":
            assert p.dominant_axis is not None  # _has_motion is True for a primitive without one
            raise SegmentationError(
                f"plan has more primitives than motion segments: {p.label!r} has no "
                f"{p.dominant_axis.value} motion in frames {seg.start}-{seg.end}"
            )
        merged.append(p.label)
        del prims[empty[0]]


def align(
    plan: list[Primitive],
    captions: Captions,
    events: list[GripperTransition],
    cfg: AlignerConfig,
    *,
    episode_index: int = 0,
    instruction: str = "",
) -> EpisodeSegmentation:
    """Segment one demo against its plan's primitives (signatures resolved)."""
    segments: list[Segment] = []
    merged: list[str] = []
    for chunk in _chunks(plan, events, len(captions)):
        segs, gone = _align_chunk(chunk, captions, cfg)
        segments += segs
        merged += gone
    return EpisodeSegmentation(
        episode_index=episode_index,
        instruction=instruction,
        num_frames=len(captions),
        method="aligner",
        segments=segments,
        merged=merged,
    )
