"""Ground-truth single-axis motions for acquisition primitives, from the current geometry.

Each returns the `GapMotion` a perfect proposer would give: the axis and the SI magnitude
(rotations in the gripper frame, translations in the base frame).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from insight import rotations
from insight.schemas import Axis, GapMotion
from insight.sim.tasks.calls import split_call

_ROT_INDEX = {"drx": 0, "dry": 1, "drz": 2}


def rotate_upright(env, object: str, about: Axis = "dry", axis=(0.0, 0.0, 1.0)) -> GapMotion:
    """Rotation about one gripper axis that turns the held object's `axis` to world up."""
    rg = rotations.quat_to_mat(env.tcp_pose()[1])
    ro = rotations.quat_to_mat(env.body_pose(object)[1])
    k = np.eye(3)[_ROT_INDEX[about]]
    p = rg.T @ ro @ np.asarray(axis, float)
    u = rg.T @ np.array([0.0, 0.0, 1.0])
    p, u = p - k * (p @ k), u - k * (u @ k)  # project onto the plane of rotation
    angle = float(np.arctan2(k @ np.cross(p, u), p @ u))
    return GapMotion(axis=about, magnitude=angle)


def tilt_toward(
    env, object: str, site: str, angle: float, about: Axis = "dry", axis=(0.0, 0.0, 1.0)
) -> GapMotion:
    """Tilt the held object by `angle` about one gripper axis, in the sense that tips its
    `axis` (a bottle's mouth) towards `site` (the bowl).

    The default is a pitch (dry, about the line through the fingertips): with a side grasp it
    swings the object's top in the plane of the approach axis and world up, so the site should
    lie ahead of the object along the approach, as in the pour task."""
    rg = rotations.quat_to_mat(env.tcp_pose()[1])
    ro = rotations.quat_to_mat(env.body_pose(object)[1])
    k = rg @ np.eye(3)[_ROT_INDEX[about]]  # the rotation axis in the world
    a = ro @ np.asarray(axis, float)
    to_site = env.site_pos(site) - env.body_pose(object)[0]
    tipped = np.cross(k, a)  # direction the axis moves for a small positive rotation
    sign = 1.0 if tipped[:2] @ to_site[:2] >= 0 else -1.0
    return GapMotion(axis=about, magnitude=sign * abs(angle))


def joint_travel(
    env, joint: str, to: float, axis: Axis, scale: float = 1.0, extra: float = 0.0
) -> GapMotion:
    """Move a joint (drawer slide, cap hinge) to `to`; `scale` maps joint units onto the axis."""
    mag = scale * (to - env.joint_q(joint))
    return GapMotion(axis=axis, magnitude=float(mag + np.sign(mag) * extra))


def translate_past(
    env, site: str, axis: Axis, half_extent: float, extra: float = 0.02
) -> GapMotion:
    """Translate along `axis` until the tcp is past the far edge of a region centred on `site`."""
    i = "xyz".index(axis[1])
    tcp = env.tcp_pose()[0][i]
    centre = env.site_pos(site)[i]
    sign = 1.0 if tcp <= centre else -1.0
    return GapMotion(axis=axis, magnitude=float(centre + sign * (half_extent + extra) - tcp))


GAPS: dict[str, Callable[..., GapMotion]] = {
    f.__name__: f for f in (rotate_upright, tilt_toward, joint_travel, translate_past)
}


def gap_motion(spec: dict, env) -> GapMotion:
    name, params = split_call(spec, GAPS, "gap motion")
    try:
        return GAPS[name](env, **params)
    except TypeError as e:
        raise ValueError(f"gap motion {name!r}: bad parameters {params}: {e}") from None
