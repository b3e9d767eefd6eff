"""Put every stream on one fixed-rate clock, then drop the idle head and tail."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from insight.ingest.profile import IdleSpec


def unique_stamps(stamps: np.ndarray, payloads: Sequence[bytes], policy: str) -> np.ndarray:
    """Mask of the samples to keep under a `duplicate_stamps` policy: `error` keeps all (the caller
    rejects repeats), `drop` drops a sample whose stamp repeats the previous one's, `dedupe` only
    when its payload does too."""
    keep = np.ones(len(stamps), dtype=bool)
    if policy != "error":
        for i in np.flatnonzero(np.diff(stamps) == 0) + 1:
            keep[i] = policy == "dedupe" and payloads[i] != payloads[i - 1]
    return keep


def make_clock(stamps: list[np.ndarray], fps: int) -> np.ndarray:
    """Ticks at `fps` over the span where every stream has started and none has ended."""
    start = max(int(s[0]) for s in stamps)
    end = min(int(s[-1]) for s in stamps)
    if end < start:
        return np.zeros(0, dtype=np.int64)
    step = 1e9 / fps
    n = int(np.floor((end - start) / step + 1e-6)) + 1
    return start + np.round(np.arange(n) * step).astype(np.int64)


def resample(
    stamps: np.ndarray, clock: np.ndarray, method: str, max_skew_ns: int
) -> tuple[np.ndarray, int]:
    """Index of the sample used at each tick, and the first tick with no sample within the skew
    (-1 when none). hold: the latest sample at or before the tick; nearest: the closest one."""
    after = np.searchsorted(stamps, clock, side="right")
    held = np.clip(after - 1, 0, len(stamps) - 1)
    if method == "nearest":
        nxt = np.clip(after, 0, len(stamps) - 1)
        idx = np.where(np.abs(stamps[nxt] - clock) < np.abs(clock - stamps[held]), nxt, held)
    else:
        idx = held
    skew = np.abs(clock - stamps[idx])
    bad = np.flatnonzero(skew > max_skew_ns)
    return idx, int(bad[0]) if len(bad) else -1


def active_span(state: np.ndarray, idle: IdleSpec) -> tuple[int, int]:
    """[start, stop) of frames to keep: from just before the first motion to just after the last."""
    n = len(state)
    if not idle.enabled or n < 2:
        return 0, n
    d = np.abs(np.diff(state, axis=0))
    moving = (
        (np.linalg.norm(d[:, :3], axis=1) > idle.position_m)
        | (np.abs(np.angle(np.exp(1j * d[:, 3:6]))).max(axis=1) > idle.angle_rad)
        | (d[:, 6] > idle.gripper)
    )
    steps = np.flatnonzero(moving)
    if len(steps) == 0:
        return 0, 0
    # step i moves frame i to i+1: keep the frame a motion starts from and the one it ends at
    return max(0, int(steps[0]) - idle.keep), min(n, int(steps[-1]) + 2 + idle.keep)
