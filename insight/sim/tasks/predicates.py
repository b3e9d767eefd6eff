"""Privileged predicates over the sim state: success checks and "is this primitive done".

A predicate spec is `{name: {params}}`, or a combinator `{all: [...]}` / `{any: [...]}` /
`{not: spec}`. Every predicate reads only the simulator, never a policy's observation.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from insight.sim import geometry as geo
from insight.sim.tasks.config import split_call


def near(env, site: str, offset=(0.0, 0.0, 0.0), tol: float = 0.01) -> bool:
    """The tool centre point is within `tol` of a site (plus a world-frame offset)."""
    return bool(np.linalg.norm(env.tcp_pose()[0] - (env.site_pos(site) + np.asarray(offset))) <= tol)


def near_xy(env, site: str, tol: float = 0.02, min_z: float | None = None) -> bool:
    """The tcp is over a site in xy (and, if given, at least `min_z` above the table)."""
    tcp = env.tcp_pose()[0]
    ok = np.linalg.norm(tcp[:2] - env.site_pos(site)[:2]) <= tol
    return bool(ok and (min_z is None or tcp[2] >= min_z))


def gripper_closed(env, min_state: float = 0.2) -> bool:
    """Fingers have been commanded shut and stopped (on an object or on each other)."""
    return env._finger_goal < 1e-6 and env.gripper_state() >= min_state and env.finger_speed() < 0.01


def gripper_open(env, max_state: float = 0.1) -> bool:
    return env.gripper_state() <= max_state


def grasped(env, object: str) -> bool:
    return {"finger_l", "finger_r"} <= env.touching(object)


def lifted(env, object: str, height: float = 0.05) -> bool:
    """The object is at least `height` above its resting height (and so off the table)."""
    return bool(env.body_pose(object)[0][2] - env.parts[object].rest_z >= height)


def tcp_above(env, z: float) -> bool:
    return bool(env.tcp_pose()[0][2] >= z)


def tcp_below(env, z: float) -> bool:
    return bool(env.tcp_pose()[0][2] <= z)


def object_at(env, object: str, target: str, tol: float = 0.03) -> bool:
    return bool(np.linalg.norm(env.body_pose(object)[0][:2] - env.site_pos(target)[:2]) <= tol)


def resting(env, object: str, tol: float = 0.01) -> bool:
    """Down on the table (within `tol` of its resting height) and not held by the fingers."""
    low = env.body_pose(object)[0][2] - env.parts[object].rest_z <= tol
    return bool(low and not grasped(env, object))


def axis_up(env, object: str, axis=(0.0, 0.0, 1.0), max_deg: float = 20.0) -> bool:
    """An object's local axis points up within `max_deg` (e.g. a block's peg)."""
    world = geo.quat_to_mat(env.body_pose(object)[1]) @ np.asarray(axis, float)
    return bool(world[2] >= np.cos(np.radians(max_deg)))


def joint_above(env, joint: str, value: float) -> bool:
    return env.joint_q(joint) >= value


def joint_below(env, joint: str, value: float) -> bool:
    return env.joint_q(joint) <= value


PREDICATES: dict[str, Callable[..., bool]] = {
    f.__name__: f for f in (near, near_xy, gripper_closed, gripper_open, grasped, lifted, tcp_above,
                            tcp_below, object_at, resting, axis_up, joint_above, joint_below)
}
_COMBINATORS = ("all", "any", "not")


def check_predicate(spec: Any) -> None:
    """Validate a spec's names and nesting (parameters are checked when evaluated)."""
    name, params = split_call(spec, {**PREDICATES, **dict.fromkeys(_COMBINATORS)}, "predicate")
    if name in ("all", "any"):
        if not isinstance(params, list) or not params:
            raise ValueError(f"predicate {name!r} takes a non-empty list")
        for p in params:
            check_predicate(p)
    elif name == "not":
        check_predicate(params)


def evaluate(spec: dict, env) -> bool:
    name, params = split_call(spec, {**PREDICATES, **dict.fromkeys(_COMBINATORS)}, "predicate")
    if name == "all":
        return all(evaluate(p, env) for p in params)
    if name == "any":
        return any(evaluate(p, env) for p in params)
    if name == "not":
        return not evaluate(params, env)
    try:
        return bool(PREDICATES[name](env, **params))
    except TypeError as e:
        raise ValueError(f"predicate {name!r}: bad parameters {params}: {e}") from None
