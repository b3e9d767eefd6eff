"""Workspace box and speed cap, applied to every command whatever produced it."""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SafetyLimits:
    """Limits in SI units. `box_min`/`box_max` bound the end-effector position in the base frame."""

    box_min: tuple[float, float, float]
    box_max: tuple[float, float, float]
    max_speed_m_s: float
    max_rot_speed_rad_s: float

    def __post_init__(self) -> None:
        if any(lo >= hi for lo, hi in zip(self.box_min, self.box_max, strict=False)):
            raise ValueError(
                f"workspace box_min {self.box_min} must be below box_max {self.box_max}"
            )
        if self.max_speed_m_s <= 0 or self.max_rot_speed_rad_s <= 0:
            raise ValueError("speed caps must be positive")


def clip_action(
    action: np.ndarray,
    position: np.ndarray,
    limits: SafetyLimits,
    control_hz: float,
    log_level: int = logging.WARNING,
) -> tuple[np.ndarray, list[str]]:
    """Clip an EE-delta action so the target stays in the box and under the speed caps.

    Returns the clipped action and a list of human-readable reasons (empty when untouched).
    Every clip is logged at `log_level` (a simulator, where a policy pressing on the table
    clips every step, may log below WARNING; hardware keeps WARNING).
    """
    a = np.asarray(action, dtype=np.float64).copy()
    if a.shape != (7,) or not np.all(np.isfinite(a)):
        raise ValueError(f"action must be 7 finite floats, got {action!r}")
    if not np.all(np.isfinite(position)):
        raise ValueError(f"measured position must be finite, got {position!r}")
    reasons: list[str] = []
    dt = 1.0 / control_hz
    max_step = limits.max_speed_m_s * dt
    norm = float(np.linalg.norm(a[:3]))
    if norm > max_step:
        a[:3] *= max_step / norm
        reasons.append(f"translation {norm:.4f} m/step > cap {max_step:.4f}")
    max_rot = limits.max_rot_speed_rad_s * dt
    rnorm = float(np.linalg.norm(a[3:6]))
    if rnorm > max_rot:
        a[3:6] *= max_rot / rnorm
        reasons.append(f"rotation {rnorm:.4f} rad/step > cap {max_rot:.4f}")
    target = np.asarray(position, dtype=np.float64) + a[:3]
    lo, hi = np.asarray(limits.box_min), np.asarray(limits.box_max)
    clipped_target = np.clip(target, lo, hi)
    if np.any(
        clipped_target != target
    ):  # exact: allclose's rtol let targets ~5 um past a face through
        reasons.append(f"target {np.round(target, 4).tolist()} outside workspace box")
        a[:3] = clipped_target - np.asarray(position, dtype=np.float64)
        if (
            n := float(np.linalg.norm(a[:3]))
        ) > max_step:  # from outside the box: toward it, at the cap
            a[:3] *= max_step / n
    g = float(np.clip(a[6], 0.0, 1.0))
    if g != a[6]:
        reasons.append(f"gripper command {a[6]:.3f} outside [0, 1]")
        a[6] = g
    for r in reasons:
        log.log(log_level, "safety clip: %s", r)
    return a.astype(np.float32), reasons
