"""Demonstrations by hand-guiding the xArm (teach mode), written in the sim recorder's layout.

Each recorded frame is the observation at tick t and, as its action, the motion to tick t+1:
position delta [m, base frame], rotation delta [rad, gripper-local frame] and the gripper state
reached at t+1 as the (absolute) gripper command. Ctrl-C / SIGTERM end the recording between
samples, so the file is always complete and valid.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from insight.robots.recorder import DemoRecorder
from insight.robots.xarm import XArmEnv
from insight.rotations import local_delta


def demo_action(state_from: np.ndarray, state_to: np.ndarray) -> np.ndarray:
    """The action (robots.base convention) that takes `state_from` to `state_to`."""
    a = np.empty(7, dtype=np.float64)
    a[:3] = np.asarray(state_to[:3], dtype=np.float64) - state_from[:3]
    a[3:6] = local_delta(state_from[3:6], state_to[3:6])
    a[6] = state_to[6]
    return a.astype(np.float32)


@contextmanager
def stop_requested() -> Iterator[list[bool]]:
    """Yields a one-item flag set to True by SIGINT/SIGTERM (main thread; elsewhere never set)."""
    flag = [False]
    saved: dict[signal.Signals, Any] = {}

    def handler(_signum: int, _frame: Any) -> None:
        flag[0] = True

    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            saved[sig] = signal.signal(sig, handler)
    try:
        yield flag
    finally:
        for sig, h in saved.items():
            signal.signal(sig, h)


def record_teach_demo(
    env: XArmEnv, recorder: DemoRecorder, *, max_frames: int | None = None
) -> int:
    """Sample `env` at its control rate in teach mode until Ctrl-C (or `max_frames`); return
    frames."""
    env.manual_mode()
    try:
        with stop_requested() as stop:
            prev = env.observe()
            while not stop[0] and (max_frames is None or recorder.num_frames < max_frames - 1):
                env.wait_tick()
                cur = env.observe()
                recorder.write(prev, demo_action(prev.state, cur.state))
                prev = cur
            recorder.write(prev, demo_action(prev.state, prev.state))  # last frame: hold still
    finally:
        if env.connected:  # after a failure the env has already stopped and disconnected
            env.hold_mode()
    return recorder.num_frames
