"""Per-frame motion captions (the paper's dominant-axis tag) and gripper transitions."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from insight.schemas import GripperEvent, MotionTag
from insight.segmentation.config import CaptionConfig

#: caption channels in the order of `Captions.magnitudes` columns
CHANNELS: tuple[MotionTag, ...] = (MotionTag.XY, MotionTag.Z, MotionTag.RXY, MotionTag.RZ)


@dataclass(frozen=True)
class Captions:
    """Motion summary of every frame of one demo (T frames)."""

    pose: np.ndarray  # (T, 6) x, y, z, roll, pitch, yaw (angles unwrapped)
    delta: np.ndarray  # (T, 6) smoothed pose change from frame t to t+1
    magnitudes: np.ndarray  # (T, 4) |dxy|, |dz|, |drxy|, |drz|
    scores: np.ndarray  # (T, 4) magnitudes / thresholds: >= 1 means the channel moves
    tags: tuple[MotionTag, ...]  # dominant channel, IDLE below every threshold
    signs: np.ndarray  # (T,) int: sign of dz (z) or drz (rz) for the tag, 0 otherwise

    def __len__(self) -> int:
        return len(self.tags)

    def signed_tag(self, t: int) -> str:
        """`-z`, `+rz`, `xy`, `idle`, ... for frame t."""
        sign = {1: "+", -1: "-"}.get(int(self.signs[t]), "")
        return f"{sign}{self.tags[t].value}"


@dataclass(frozen=True)
class GripperTransition:
    frame: int  # first frame whose command differs from the previous state
    event: GripperEvent


def _smooth(x: np.ndarray, window: int) -> np.ndarray:
    if window <= 1 or len(x) < 2:
        return x
    kernel = np.ones(window) / window
    pad = window // 2
    padded = np.pad(x, ((pad, window - 1 - pad), (0, 0)), mode="edge")
    return np.stack([np.convolve(padded[:, j], kernel, mode="valid") for j in range(x.shape[1])], 1)


def compute_captions(state: np.ndarray, cfg: CaptionConfig) -> Captions:
    """Caption every frame from the EE pose in `observation.state` (T, 7)."""
    pose = np.asarray(state, dtype=np.float64)[:, :6].copy()
    pose[:, 3:] = np.unwrap(pose[:, 3:], axis=0)
    raw = np.diff(pose, axis=0, append=pose[-1:])  # last frame: no motion after it
    delta = _smooth(raw, cfg.smoothing_window)
    mags = np.stack(
        [
            np.linalg.norm(delta[:, :2], axis=1),
            np.abs(delta[:, 2]),
            np.linalg.norm(delta[:, 3:5], axis=1),
            np.abs(delta[:, 5]),
        ],
        axis=1,
    )
    thresholds = np.array([cfg.xy_threshold, cfg.z_threshold, cfg.rxy_threshold, cfg.rz_threshold])
    scores = mags / thresholds
    best = scores.argmax(axis=1)
    moving = scores.max(axis=1) >= 1.0
    tags = tuple(CHANNELS[b] if m else MotionTag.IDLE for b, m in zip(best, moving, strict=True))
    signs = np.zeros(len(pose), dtype=int)
    for t, tag in enumerate(tags):
        if tag is MotionTag.Z:
            signs[t] = int(np.sign(delta[t, 2]))
        elif tag is MotionTag.RZ:
            signs[t] = int(np.sign(delta[t, 5]))
    return Captions(pose=pose, delta=delta, magnitudes=mags, scores=scores, tags=tags, signs=signs)


def gripper_transitions(command: np.ndarray, cfg: CaptionConfig) -> list[GripperTransition]:
    """Open/close transitions from the gripper command velocity (1 = close).

    A transition is a run of frames whose command changes faster than the velocity threshold;
    it counts when the run's total change reaches `gripper_min_change`. Its frame is the first
    frame carrying the changed command.
    """
    cmd = np.asarray(command, dtype=np.float64)
    vel = np.diff(cmd)
    fast = np.abs(vel) > cfg.gripper_velocity_threshold
    out: list[GripperTransition] = []
    t = 0
    while t < len(vel):
        if not fast[t]:
            t += 1
            continue
        end = t
        while end + 1 < len(vel) and fast[end + 1] and np.sign(vel[end + 1]) == np.sign(vel[t]):
            end += 1
        change = cmd[end + 1] - cmd[t]
        if abs(change) >= cfg.gripper_min_change:
            event = GripperEvent.CLOSE if change > 0 else GripperEvent.OPEN
            out.append(GripperTransition(frame=t + 1, event=event))
        t = end + 1
    return out


def format_caption(c: Captions, t: int, events: Sequence[GripperTransition] = ()) -> str:
    """The paper's caption line for frame t (VLM input), plus the gripper transition if any."""
    x, y, z, rx, ry, rz = c.pose[t]
    grip = "".join(f" | gripper={e.event.value}" for e in events if e.frame == t)
    dx, dy, dz = c.delta[t, :3]
    mxy, mz, mrxy, mrz = c.magnitudes[t]
    return (
        f"Frame {t} | EE x={x:+.3f} y={y:+.3f} z={z:+.3f} rx={rx:+.2f} ry={ry:+.2f} rz={rz:+.2f}"
        f" | d dx={dx:+.3f} dy={dy:+.3f} dz={dz:+.3f} |dxy|={mxy:.3f} |dz|={mz:.3f}"
        f" |drxy|={mrxy:.2f} |drz|={mrz:.2f} dom={c.signed_tag(t)}{grip}"
    )


def format_captions(
    c: Captions, events: Sequence[GripperTransition] = (), frames: list[int] | None = None
) -> str:
    """Caption lines for `frames` (all frames by default), one per line."""
    ts = range(len(c)) if frames is None else frames
    return "\n".join(format_caption(c, t, events) for t in ts)
