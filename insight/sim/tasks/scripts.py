"""Scripted demonstrator steps: each turns the current sim state into waypoints to follow.

Scripts read privileged state (they play the human teleoperator who can see the scene);
`Style` adds the per-demo variation a person would show.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from insight import rotations
from insight.sim.scene import HOME_QUAT


@dataclass
class Waypoint:
    pos: np.ndarray
    quat: np.ndarray
    grip: float  # gripper command, 1 = close
    settle: int = 0  # extra steps to hold (gripper transitions)
    tol: float = 0.004


@dataclass
class Style:
    """Per-demo variation: speed, jitter and the chance of a short pause after a primitive."""

    speed: float = 0.8  # fraction of the safety speed cap
    jitter_m: float = 0.0
    noise_m: float = 0.0
    noise_rad: float = 0.0
    pause_p: float = 0.0

    @classmethod
    def human(cls, rng: np.random.Generator) -> Style:
        return cls(
            speed=rng.uniform(0.45, 0.9),
            jitter_m=0.002,
            noise_m=0.0006,
            noise_rad=0.004,
            pause_p=0.35,
        )


def _jit(rng, style: Style, n: int = 2) -> np.ndarray:
    return np.concatenate([rng.uniform(-style.jitter_m, style.jitter_m, n), np.zeros(3 - n)])


def _aligned_quat(env, object: str, perpendicular_to) -> np.ndarray:
    """Top-down grasp yawed so the closing axis (gripper y) is horizontal and perpendicular to
    the object's `perpendicular_to` axis (for a block on its side: across the peg)."""
    a = rotations.quat_to_mat(env.body_pose(object)[1]) @ np.asarray(perpendicular_to, float)
    heading = math.atan2(a[1], a[0])
    yaw = rotations.wrap_angle(2 * heading) / 2  # closing axis is symmetric under a half turn
    return rotations.quat_mul(rotations.quat_from_rotvec([0, 0, yaw]), HOME_QUAT)


def reach(
    env,
    rng,
    style,
    site: str,
    offset=(0.0, 0.0, 0.0),
    approach=(0.0, 0.0, 0.06),
    align: str | None = None,
    perpendicular_to=(0.0, 0.0, 1.0),
    pitch: float = 0.0,
    yaw: float = 0.0,
    clear_z: float | None = None,
    grip: float = 0.0,
) -> list[Waypoint]:
    """To a pre-grasp point `approach` away from the site, then straight in onto it.

    `pitch` tips the top-down grasp about world y (-pi/2: gripper horizontal, pointing +x, a
    side grasp), then `yaw` turns it about world z (pi/2: pointing +y, where an arm standing at
    -x reaches a low side grasp); `align` yaws a top-down grasp to an object instead. With
    `clear_z` the hand first travels at that height, so a sideways approach does not sweep
    through the object.
    """
    goal = env.site_pos(site) + np.asarray(offset, float) + _jit(rng, style)
    if align:
        quat = _aligned_quat(env, align, perpendicular_to)
    else:
        quat = rotations.quat_mul(rotations.quat_from_rotvec([0.0, pitch, 0.0]), HOME_QUAT)
        if yaw:
            quat = rotations.quat_mul(rotations.quat_from_rotvec([0.0, 0.0, yaw]), quat)
    pre = goal + np.asarray(approach, float)
    path = [Waypoint(pre, quat, grip, tol=0.01), Waypoint(goal, quat, grip, tol=0.003)]
    if clear_z is not None:
        path.insert(
            0,
            Waypoint(
                np.array([pre[0], pre[1], max(clear_z, env.tcp_pose()[0][2])]), quat, grip, tol=0.02
            ),
        )
    return path


def gripper(env, rng, style, close: bool, settle: int = 8) -> list[Waypoint]:
    pos, quat = env.tcp_pose()
    return [Waypoint(pos, quat, 1.0 if close else 0.0, settle=settle + int(rng.integers(0, 3)))]


def move(env, rng, style, delta, grip: float = 1.0) -> list[Waypoint]:
    """Relative translation from where the hand is now (lift, lower)."""
    pos, quat = env.tcp_pose()
    return [Waypoint(pos + np.asarray(delta, float) + _jit(rng, style), quat, grip, tol=0.005)]


def move_to(
    env, rng, style, site: str, offset=(0.0, 0.0, 0.0), z: float | None = None, grip: float = 1.0
) -> list[Waypoint]:
    """Carry to a site in xy; keep the current height unless `z` is given."""
    pos, quat = env.tcp_pose()
    goal = env.site_pos(site) + np.asarray(offset, float) + _jit(rng, style)
    goal[2] = pos[2] if z is None else z
    return [Waypoint(goal, quat, grip, tol=0.004)]


def lower_to(env, rng, style, z: float, grip: float = 1.0) -> list[Waypoint]:
    pos, quat = env.tcp_pose()
    return [Waypoint(np.array([pos[0], pos[1], z]), quat, grip, tol=0.003)]


SCRIPTS: dict[str, Callable[..., list[Waypoint]]] = {
    f.__name__: f for f in (reach, gripper, move, move_to, lower_to)
}
